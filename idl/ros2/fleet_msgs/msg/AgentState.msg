# An agent's measured state (docs/wire-protocol.md, fleet/agent_state). World frame.
string agent_id
Vector2 position        # metres
Vector2 velocity        # m/s
builtin_interfaces/Time stamp
uint64 tick             # the agent's control tick
uint32 command_lag      # ticks between the state a command answered and its use
