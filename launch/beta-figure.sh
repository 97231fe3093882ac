#!/usr/bin/env bash
# The figure of runs of one scenario with different betas, from their run directories
# (launch/run.sh's): beta against time (a run's beta-schedule.csv with --beta adaptive, else the
# fixed beta its label gives), and the largest relative error max_i |z_i - Zs| / |Zs| against
# time, the 2% band marked.
# Usage: beta-figure.sh OUT.png TITLE RUN_DIR=LABEL [RUN_DIR=LABEL ...]
#   a LABEL "beta 0.897191" draws that beta as a constant; any other label (e.g. "adaptive")
#   takes the run's beta-schedule.csv
set -euo pipefail
case "${1:-}" in -h|--help|"") sed -n '2,8p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;; esac
[ $# -ge 3 ] || { echo "beta-figure.sh: expected OUT.png TITLE RUN_DIR=LABEL..." >&2; exit 2; }
out="$1" title="$2"
shift 2
command -v gnuplot >/dev/null || { echo "beta-figure.sh: gnuplot is not installed" >&2; exit 2; }
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

errors=() betas=() n=0
for arg in "$@"; do
  dir="${arg%%=*}" label="${arg#*=}"
  [ "$dir" != "$arg" ] || { echo "beta-figure.sh: $arg: expected RUN_DIR=LABEL" >&2; exit 2; }
  head -1 "$dir/trajectory.csv" 2>/dev/null | grep -q '^step,t,zs,z1' ||
    { echo "beta-figure.sh: $dir/trajectory.csv: not a scalar run's trajectory (step,t,zs,z1,...)" >&2; exit 2; }
  n=$((n + 1))
  # The error per row, every row (a real-time run's rows are its steps).
  awk -F, 'NR > 1 { e = 0; for (i = 4; i <= NF; ++i) { d = $i - $3; if (d < 0) d = -d; if (d > e) e = d }
                    z = $3 < 0 ? -$3 : $3; if (z > 0) print $2, e / z }' "$dir/trajectory.csv" >"$work/error-$n.dat"
  dt=$(awk -F, 'NR == 3 { print $2; exit }' "$dir/trajectory.csv")
  last=$(tail -1 "$dir/trajectory.csv" | cut -d, -f2)
  case "$label" in
    "beta "*)
      printf '0 %s\n%s %s\n' "${label#beta }" "$last" "${label#beta }" >"$work/beta-$n.dat" ;;
    *)
      [ -f "$dir/beta-schedule.csv" ] ||
        { echo "beta-figure.sh: $dir: no beta-schedule.csv (a fixed beta's label is 'beta B')" >&2; exit 2; }
      # A step function: each row's beta from its from_step to the next row's.
      awk -F, -v dt="$dt" -v last="$last" 'NR > 1 { if (seen++) print $1 * dt, prev; print $1 * dt, $2; prev = $2 }
        END { print last, prev }' "$dir/beta-schedule.csv" >"$work/beta-$n.dat" ;;
  esac
  errors+=("\"$work/error-$n.dat\" using 1:2 with lines lw 1.5 title \"$label\"")
  betas+=("\"$work/beta-$n.dat\" using 1:2 with lines lw 1.5 title \"$label\"")
done
join() { local IFS=,; echo "$*"; }

gnuplot <<GP
set terminal pngcairo size 1200,800 font "sans,10"
set output "$out"
set multiplot layout 2,1 title "$title"
set grid
set key outside right
set xlabel "time t [s]"
set ylabel "beta"
set yrange [-0.05:1]
set title "beta in force"
plot $(join "${betas[@]}")
set yrange [*:*]
set logscale y
set yrange [1e-17:1e4]  # a diverging run leaves at the top
set format y "10^{%L}"
set ylabel "max_i |z_i - Zs| / |Zs|"
set title "the largest relative error (2% band dashed)"
plot $(join "${errors[@]}"), 0.02 with lines dt 2 lc rgb "black" title "2%"
GP
echo "beta-figure.sh: $out"
