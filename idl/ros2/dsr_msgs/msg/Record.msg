# A batch of consecutive values of one agent (agent 0: the source) for the monitor
# (topic /dsr/<run>/record).
uint64 run_id
uint32 agent
int64 first_step
float64[<=64] values
