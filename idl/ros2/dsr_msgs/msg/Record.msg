# A batch of consecutive values of one agent (agent 0: the source) for the monitor
# (topic /dsr/<run>/record).
uint64 run_id
uint32 agent
int64 first_step
float64[<=64] values
uint32 axis             # --dim 2|3: the component the values are of, 0 x, 1 y, 2 z
