# One control tick's budget (fleet/diagnostics).
string coordinator
uint64 tick
float64 period          # s
float64 compute_ms
float64 late_ms
uint32 agents_served
uint32 stale_agents
uint32 qp_components
uint32 qp_fast
uint32 qp_ipopt
uint32 fallbacks
uint64 ticks
uint64 overruns
float64 on_time_ratio
float64 oldest_state_ms
float64 max_margin_m
