# The monitor's heartbeat every 20 ms (topic /dsr/<run>/monitor).
uint64 run_id
int64 complete_through
bool leaving
