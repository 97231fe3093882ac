#!/usr/bin/env bash
# The swarm turn in dsr-sim: the standard law, DSR and the tuned beta on one graph, --dim 2.
#   OUT.png   paths in the plane without and with DSR side by side (start and end formations
#             marked), every agent's heading against time, the formation distortion against time
#   OUT.csv   one row per law: settling, heading lag, turn radii, distortion (the metrics JSON's)
# Usage: launch/swarm-figure.sh OUT [dsr-sim options: --graph, --turn-angle, --ramp-time, ...]
# The figure is launch/swarm-plot.sh's, as launch/run.sh --compare --dim 2 draws it.
set -euo pipefail
case "${1:-}" in -h|--help|"") sed -n '2,7p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;; esac
out="$1"; shift
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
sim="${DSR_SIM:-$here/../build/sim/dsr-sim}"
[ -x "$sim" ] || { echo "swarm-figure.sh: $sim: no dsr-sim (set DSR_SIM)" >&2; exit 2; }
command -v gnuplot >/dev/null || { echo "swarm-figure.sh: gnuplot is not installed" >&2; exit 2; }
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

# The tuned beta of the scalar law (the same law per component): dsr-sim --tune's "best beta".
tuned=$("$sim" "$@" --dim 1 --profile step --zd 0.02 --tune | sed -n 's/^  best beta *: gamma [^,]*, beta \([^:]*\):.*/\1/p')
[ -n "$tuned" ] || { echo "swarm-figure.sh: no tuned beta from dsr-sim --tune" >&2; exit 1; }
echo "law,beta,settling_steps,heading_lag_steps,source_turn_radius,turn_radius_min,turn_radius_max,formation_distortion_max,formation_distortion_mean" >"$out.csv"
for law in standard dsr tuned; do
  case $law in standard) beta=0 ;; dsr) beta=0.95 ;; tuned) beta=$tuned ;; esac
  "$sim" --dim 2 --profile turn "$@" --beta "$beta" --swarm-csv "$work/$law.csv" --metrics-json "$work/$law.json" >/dev/null
  value() { sed -n "s/^  \"$1\": \([^,]*\),*$/\1/p" "$work/$law.json"; }
  echo "$law,$beta,$(value settling_steps),$(value heading_lag_steps),$(value source_turn_radius),$(value turn_radius_min),$(value turn_radius_max),$(value formation_distortion_max),$(value formation_distortion_mean)" >>"$out.csv"
done

title="$(basename "$out"): $* ($(date -u +%F), $(nproc) cores) (dsr-sim, --dim 2 --profile turn)"
"$here/swarm-plot.sh" "$out.png" "$title" "$work/standard.csv" "$work/dsr.csv" 0.95 "$work/tuned.csv" "$tuned"
echo "swarm-figure.sh: $out.png, $out.csv"
