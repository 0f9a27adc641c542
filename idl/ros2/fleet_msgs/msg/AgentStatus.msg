# The daemon's view of one agent (fleet/agent_status).
uint8 MODE_IDLE=0
uint8 MODE_NAVIGATING=1
uint8 MODE_PERTURBING=2
uint8 MODE_ARRIVED=3
uint8 MODE_BRAKING=4
uint8 MODE_STALE=5
uint8 MODE_REJECTED=6
string agent_id
uint8 mode
uint64 tick
Vector2 goal            # world frame, metres
bool has_pseudo_goal
Vector2 pseudo_goal     # world frame, metres
string reason
