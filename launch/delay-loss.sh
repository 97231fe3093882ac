#!/usr/bin/env bash
# Settling time and Delta* against a communication delay and against loss, for the standard law
# (beta 0), DSR with beta 0.95 and DSR with the beta tuned for each point's delay: the model
# (dsr-sim sweeps of launch/scenarios/delay-loss.ini, unstable points run with --allow-unstable
# and shown as never settling), every point as a real-time network (launch/run.sh --mode realtime
# --impair delay=D*dt or loss=P, one run at a time), and the model run with each run's measured
# staleness (--delay-dist its metrics.json). Writes OUT.csv, OUT.png, OUT.dat and OUT.gp.
#   launch/delay-loss.sh [--out PREFIX] [--delays LIST] [--losses LIST] [--model-only] [--no-plot]
#                        [--build-dir DIR] [--runs-dir DIR] [--name NAME] [-- OPTIONS for every program]
# Defaults: --out docs/figures/delay-loss, --delays 0:8:1, --losses 0:0.3:0.1, runs in
# runs/delay-loss-<date>/. LIST is a dsr-sim sweep list (from:to:step or v1,v2,...).
set -euo pipefail

here=$(cd "$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")" && pwd)
root=$(cd "$here/.." && pwd)
build="${DSR_BUILD_DIR:-$root/build}" runs="$root/runs" name="delay-loss-$(date +%Y%m%d-%H%M%S)"
out="$root/docs/figures/delay-loss" delays="0:8:1" losses="0:0.3:0.1" measure=1 plot=1
scenario="$root/launch/scenarios/delay-loss.ini"
while [ $# -gt 0 ]; do
  case "$1" in
    --out) out="$2"; shift 2 ;;
    --delays) delays="$2"; shift 2 ;;
    --losses) losses="$2"; shift 2 ;;
    --model-only) measure=0; shift ;;
    --no-plot) plot=0; shift ;;
    --build-dir) build="$2"; shift 2 ;;
    --runs-dir) runs="$2"; shift 2 ;;
    --name) name="$2"; shift 2 ;;
    -h|--help) sed -n '2,11p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    --) shift; break ;;
    *) echo "delay-loss.sh: unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
done
pass=("$@")
sim="$build/sim/dsr-sim"
[ -x "$sim" ] || { echo "delay-loss.sh: no $sim (build it, or give --build-dir)" >&2; exit 2; }
work=$(mktemp -d /tmp/dsr-delay-loss-XXXXXX)
trap 'rm -rf "$work"' EXIT
dir="$runs/$name"
laws=(0 0.95 tuned)
law_names=(standard beta-0.95 tuned)

# Scenario values the runs need: dt (for --impair delay=MS) and steps, as dsr-sim reads them.
ini() { awk -F' *= *' -v k="$1" '$1 == k { print $2 }' "$scenario"; }
dt=$(ini dt)
for ((i = 0; i < ${#pass[@]}; ++i)); do [ "${pass[$i]}" = --dt ] && dt="${pass[$((i + 1))]}"; done

# A key of a one-key-per-line JSON (the metrics files), "" when missing.
json() { awk -v key="\"$2\":" '$1 == key { v = $2; sub(/,$/, "", v); print v }' "$1"; }

# 1. The model with the nominal delay or loss: one dsr-sim sweep per axis.
model_sweep() {  # AXIS LIST -> $work/model-AXIS.csv
  "$sim" --config "$scenario" --allow-unstable "${pass[@]}" --sweep "$1=$2" --sweep beta=0,0.95,tuned \
    --sweep-csv "$work/model-$1.csv" >"$work/model-$1.txt" 2>"$work/model-$1.err" ||
    { cat "$work/model-$1.err" >&2; exit 1; }
}
model_sweep delay-steps "$delays"
model_sweep loss "$losses"

# One row per (axis, x, law) of the model sweeps: axis x law beta settled settling_time delta_star.
model_rows() {  # AXIS
  awk -F, -v axis="$1" 'NR == 1 { for (i = 1; i <= NF; ++i) col[$i] = col[$i] ? col[$i] : i; next }
    { beta_run = $(col["status"] + 4)  # gamma_bar, gamma, then the beta run (after n)
      print axis, $1, $2, beta_run, $(col["settled"]), $(col["settling_time"]), $(col["delta_star"]) }' \
    "$work/model-$1.csv"
}
{ model_rows delay-steps; model_rows loss; } >"$work/model.rows"

# 2. Each point as a real-time network, then the model with its measured staleness.
measure_point() {  # AXIS X LAW BETA -> one line of measured columns
  local axis="$1" x="$2" law="$3" beta="$4" run impair=()
  if [ "$axis" = delay-steps ]; then
    run="delay-$x-$law"
    [ "$x" != 0 ] && impair=(--impair "delay=$(awk -v d="$x" -v dt="$dt" 'BEGIN { printf "%.6g", d * dt * 1000 }')")
  else
    run="loss-$x-$law"
    if awk -v p="$x" 'BEGIN { exit !(p == 0) }'; then run="delay-0-$law"; else impair=(--impair "loss=$x,seed=1"); fi
  fi
  # Without an impairment, the same UDP path the impaired runs take. --liveliness 3: on a busy
  # 2-core machine a stall of 0.8 s (the default) now and then ends a run as a lost peer.
  [ ${#impair[@]} -eq 0 ] && impair=(--transport udp --delivery transport)
  if [ ! -f "$dir/$run/metrics.json" ] || [ "$(json "$dir/$run/metrics.json" complete)" != true ]; then
    echo "delay-loss.sh: real-time run $run (beta $beta ${impair[*]})" >&2
    "$root/launch/run.sh" --no-build --build-dir "$build" --no-plots --no-reference --no-sweep --runs-dir "$dir" \
      --name "$run" --config "$scenario" --mode realtime --liveliness 3 --beta "$beta" "${impair[@]}" "${pass[@]}" \
      >"$dir/$run.log" 2>&1 || echo "delay-loss.sh: $run failed (see $dir/$run.log)" >&2
  fi
  local m="$dir/$run/metrics.json"
  if [ ! -f "$m" ] || [ "$(json "$m" complete)" != true ]; then
    echo "failed - - - - - - - - - - - -"
    return
  fi
  # The model on the measured staleness (its summary line says the delays and loss it read).
  local t="$dir/$run/measured-model.json" tune="$dir/$run/measured-model.txt"
  "$sim" --config "$scenario" --sweep none --allow-unstable "${pass[@]}" --beta "$beta" --delay-dist "$m" \
    --metrics-json "$t" >"$tune" 2>&1 || true
  local mean_delay lost
  mean_delay=$(sed -n 's/.*(mean \([^ ]*\) steps;.*/\1/p' "$tune" | head -1)
  lost=$(sed -n 's/.*, \([0-9.e+-]*\)% of samples lost.*/\1/p' "$tune" | head -1)
  echo "$run $(json "$m" settled) $(json "$m" settling_time) $(json "$m" delta_star) $(json "$m" late_fraction)" \
       "$(json "$m" staleness_mean_steps) $(json "$m" staleness_p50_steps) $(json "$m" staleness_p90_steps)" \
       "${mean_delay:--} ${lost:-0} $(json "$t" settled) $(json "$t" settling_time) $(json "$t" delta_star)"
}

header="axis,x,law,beta,model_settled,model_settling_time,model_delta_star"
if [ "$measure" = 1 ]; then
  mkdir -p "$dir"
  header+=",run,rt_settled,rt_settling_time,rt_delta_star,rt_late_fraction,rt_staleness_mean,rt_staleness_p50"
  header+=",rt_staleness_p90,measured_mean_delay,measured_loss_percent,measured_model_settled"
  header+=",measured_model_settling_time,measured_model_delta_star"
fi
: >"$work/rows"
while read -r axis x law beta settled ts ds; do
  row="$axis $x $law $beta $settled $ts $ds"
  [ "$measure" = 1 ] && row+=" $(measure_point "$axis" "$x" "$law" "$beta")"
  echo "$row" >>"$work/rows"
done <"$work/model.rows"

mkdir -p "$(dirname "$out")"
{ echo "$header"; awk '{ $1 = $1; gsub(/ /, ","); gsub(/null/, ""); print }' "$work/rows"; } >"$work/out.csv"
mv "$work/out.csv" "$out.csv"
echo "delay-loss.sh: $out.csv" >&2
[ "$plot" = 1 ] || exit 0

# 3. The figure: settling time (top) and Delta* (bottom) against delay (left) and loss (right).
# OUT.dat: a block per axis and law (x, then model, measured, model on the measured staleness:
# settling time, Delta*, and "never" where the point ran and did not settle).
never=12  # seconds, above the 9 s horizon
: >"$out.dat"
for axis in delay-steps loss; do
  for law in "${laws[@]}"; do
    awk -F, -v never="$never" -v axis="$axis" -v law="$law" 'NR == 1 { for (i = 1; i <= NF; ++i) c[$i] = i; next }
      function v(name) { return (name in c) && $c[name] != "" && $c[name] != "-" ? $c[name] : "NaN" }
      function nv(settled) { return (settled in c) && $c[settled] == "false" ? never : "NaN" }
      function ts(settled, time) { return (settled in c) && $c[settled] == "true" ? v(time) : "NaN" }
      BEGIN { print "# " axis ", beta " law ": x, model T_s, Delta*, never; real time ...; model on the measured staleness ..." }
      $c["axis"] == axis && $c["law"] == law {
        print (axis == "loss" ? 100 * $c["x"] : $c["x"]),
              ts("model_settled", "model_settling_time"), v("model_delta_star"), nv("model_settled"),
              ts("rt_settled", "rt_settling_time"), v("rt_delta_star"), nv("rt_settled"),
              ts("measured_model_settled", "measured_model_settling_time"), v("measured_model_delta_star"),
              nv("measured_model_settled") }
      END { print ""; print "" }' "$out.csv" >>"$out.dat"
  done
done
cat >"$out.gp" <<EOF
# Redraw with: gnuplot $(basename "$out").gp (written by launch/delay-loss.sh)
set terminal pngcairo size 1100,800 font "sans,9" noenhanced
set output "$(basename "$out").png"
set datafile missing "NaN"
set multiplot layout 2,2 title "grid:3x3, dt = $dt s: lines the model (nominal delay or loss), dashed the model with each run's measured staleness, points the real-time runs; top row: $never s = never settles"
set grid
set key bottom right
colour(law) = law == 0 ? 0x1f77b4 : (law == 1 ? 0xd62728 : 0x2ca02c)
name(law) = law == 0 ? "beta 0" : (law == 1 ? "beta 0.95" : "tuned beta")
set logscale y
set yrange [0.1:$((never + 4))]
set label 1 "never settles" at graph 0.02, first $never offset 0,0.8
set ylabel "settling time [s]"
set xlabel "delay D [steps] (real time: --impair delay=D dt)"
plot for [l=0:2] "$(basename "$out").dat" index l using 1:2 with linespoints lw 2 pt 7 ps 0.5 lc rgb colour(l) title name(l)." model", \\
     for [l=0:2] "" index l using 1:8 with linespoints dt 2 pt 6 lc rgb colour(l) title name(l)." model, measured staleness", \\
     for [l=0:2] "" index l using 1:5 with points pt 5 ps 1.2 lc rgb colour(l) title name(l)." real time", \\
     for [l=0:2] "" index l using 1:4 with points pt 2 ps 1.5 lc rgb colour(l) notitle, \\
     for [l=0:2] "" index l using 1:7 with points pt 4 ps 1.8 lc rgb colour(l) notitle
set xlabel "loss [%] (real time: --impair loss=P)"
set key off
plot for [l=3:5] "$(basename "$out").dat" index l using 1:2 with linespoints lw 2 pt 7 ps 0.5 lc rgb colour(l-3), \\
     for [l=3:5] "" index l using 1:8 with linespoints dt 2 pt 6 lc rgb colour(l-3), \\
     for [l=3:5] "" index l using 1:5 with points pt 5 ps 1.2 lc rgb colour(l-3), \\
     for [l=3:5] "" index l using 1:4 with points pt 2 ps 1.5 lc rgb colour(l-3), \\
     for [l=3:5] "" index l using 1:7 with points pt 4 ps 1.8 lc rgb colour(l-3)
unset logscale y
set yrange [0:*]
set ylabel "Delta* [1/s]"
set xlabel "delay D [steps]"
plot for [l=0:2] "$(basename "$out").dat" index l using 1:3 with linespoints lw 2 pt 7 ps 0.5 lc rgb colour(l), \\
     for [l=0:2] "" index l using 1:9 with linespoints dt 2 pt 6 lc rgb colour(l), \\
     for [l=0:2] "" index l using 1:6 with points pt 5 ps 1.2 lc rgb colour(l)
set xlabel "loss [%]"
plot for [l=3:5] "$(basename "$out").dat" index l using 1:3 with linespoints lw 2 pt 7 ps 0.5 lc rgb colour(l-3), \\
     for [l=3:5] "" index l using 1:9 with linespoints dt 2 pt 6 lc rgb colour(l-3), \\
     for [l=3:5] "" index l using 1:6 with points pt 5 ps 1.2 lc rgb colour(l-3)
unset multiplot
EOF
(cd "$(dirname "$out")" && gnuplot "$(basename "$out").gp" 2>&1 | { grep -v "no valid points" >&2 || true; })
echo "delay-loss.sh: $out.png (redraw: gnuplot $out.gp)" >&2
