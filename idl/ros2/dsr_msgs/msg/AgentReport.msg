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
# stale_inputs per staleness: [0] newer than k, [s + 1] staleness s, [33] 32 or older
int64[34] stale_counts
