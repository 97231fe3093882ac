# --on-fault wait: what a listener of a lost agent holds of it (topic /dsr/<run>/custody).
uint64 run_id
uint32 pause
uint32 agent
uint32 holder
bool held
int64 step
float64 z
float64 z_prev
float64 v_prev
int64 first
float64[<=256] values
