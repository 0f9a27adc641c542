# A command the daemon sent (fleet/agent_command). World frame.
string agent_id
Vector2 acceleration    # m/s^2
uint64 tick             # coordinator tick it was computed for
uint8 mode              # AgentStatus MODE_* constants; MODE_BRAKING marks the safe fallback
uint64 state_tick       # the agent's state tick it answers
uint64 valid_through_tick
float64 state_wait      # s
