# The source value Zs[k] (topic /dsr/<run>/source), read by the pinned agents.
uint64 run_id
int64 step
float64 zs
float64[<=2] zs_more   # --dim 2|3: Zs's y[, z] (zs is x); empty for --dim 1
