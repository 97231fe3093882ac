# An agent's state after step k (topic /dsr/<run>/state/agent_<I>). z_prev and v_prev complete
# the agent's DSR state, so a lost sample is recovered from the next one.
uint64 run_id   # FNV-1a hash of --run-id
uint32 agent
int64 step      # -1: the agent is leaving
float64 z
float64 z_prev
float64 v_prev
# --dim 2|3: components y[, z] of z, z_prev, v_prev (the fields above are x); empty for --dim 1
float64[<=2] z_more
float64[<=2] z_prev_more
float64[<=2] v_prev_more
