# The source value Zs[k] (topic /dsr/<run>/source), read by the pinned agents.
uint64 run_id
int64 step
float64 zs
