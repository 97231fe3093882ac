# Real-time mode: what an agent saw of its own clock and its neighbours' data
# (topic /dsr/<run>/report).
uint64 run_id
uint32 agent
int64 updates
int64 late
int64 stale_sum
int64 stale_max
int64 stale_inputs
int64 fresh_inputs
