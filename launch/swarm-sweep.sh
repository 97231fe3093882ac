#!/usr/bin/env bash
# The swarm turn in dsr-sim against the turn angle and the ramp time, the standard law (beta 0)
# beside DSR (--beta, 0.95 unless given), --dim 2:
#   OUT.csv   one row per point: angle, ramp time, law, heading lag, turn radius, distortion
#   OUT.png   distortion against the angle (at --ramp-time 0.25) and heading lag against the
#             ramp time (at 90 degrees)
# Usage: launch/swarm-sweep.sh OUT [dsr-sim options: --graph, --steps, ...]
set -euo pipefail
case "${1:-}" in -h|--help|"") sed -n '2,8p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;; esac
out="$1"; shift
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
sim="${DSR_SIM:-$here/../build/sim/dsr-sim}"
[ -x "$sim" ] || { echo "swarm-sweep.sh: $sim: no dsr-sim (set DSR_SIM)" >&2; exit 2; }
command -v gnuplot >/dev/null || { echo "swarm-sweep.sh: gnuplot is not installed" >&2; exit 2; }
dsr_beta=0.95
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
echo "axis,turn_angle,ramp_time,beta,settling_steps,heading_lag_steps,turn_radius_mean,formation_distortion_max,formation_distortion_mean" >"$out.csv"
point() {  # axis angle ramp beta
  "$sim" --dim 2 --profile turn "${@:5}" --turn-angle "$2" --ramp-time "$3" --beta "$4" --metrics-json "$work/m.json" >/dev/null
  value() { v=$(sed -n "s/^  \"$1\": \([^,]*\),*$/\1/p" "$work/m.json"); echo "${v:-null}"; }
  echo "$1,$2,$3,$4,$(value settling_steps),$(value heading_lag_steps),$(value turn_radius_mean),$(value formation_distortion_max),$(value formation_distortion_mean)" >>"$out.csv"
}
for beta in 0 "$dsr_beta"; do
  for angle in 30 60 90 135 180; do point angle "$angle" 0.25 "$beta" "$@"; done
  for ramp in 0.1 0.25 0.5 1; do point ramp 90 "$ramp" "$beta" "$@"; done
done
gnuplot <<GP
set terminal pngcairo size 1200,500 font "sans,10"
set output "$out.png"
set datafile separator ","
set multiplot layout 1,2 title "$(basename "$out"): $* (dsr-sim, --dim 2 --profile turn)"
set grid
set key top left
set logscale y
set xlabel "turn angle [degrees] (--ramp-time 0.25)"; set ylabel "formation distortion, max [m]"
plot "$out.csv" using (stringcolumn(1) eq "angle" && \$4 == 0 ? \$2 : NaN):8 with linespoints lw 2 title "standard law", \
     "" using (stringcolumn(1) eq "angle" && \$4 != 0 ? \$2 : NaN):8 with linespoints lw 2 title "DSR $dsr_beta"
unset logscale y
set xlabel "ramp time [s] (90 degrees)"; set ylabel "heading lag [steps]"
plot "$out.csv" using (stringcolumn(1) eq "ramp" && \$4 == 0 ? \$3 : NaN):6 with linespoints lw 2 title "standard law", \
     "" using (stringcolumn(1) eq "ramp" && \$4 != 0 ? \$3 : NaN):6 with linespoints lw 2 title "DSR $dsr_beta"
unset multiplot
GP
echo "swarm-sweep.sh: $out.csv, $out.png"
