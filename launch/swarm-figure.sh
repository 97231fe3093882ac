#!/usr/bin/env bash
# The swarm turn in dsr-sim: the standard law, DSR and the tuned beta on one graph, --dim 2.
#   OUT.png   paths in the plane without and with DSR side by side (start and end formations
#             marked), every agent's heading against time, the formation distortion against time
#   OUT.csv   one row per law: settling, heading lag, turn radii, distortion (the metrics JSON's)
# Usage: launch/swarm-figure.sh OUT [dsr-sim options: --graph, --turn-angle, --ramp-time, ...]
# The paths are drawn with the layout shrunk so that the formation spans a third of the way the
# flock travels (the metrics do not depend on it: only offsets between neighbours count).
set -euo pipefail
case "${1:-}" in -h|--help|"") sed -n '2,8p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;; esac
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

n=$(head -1 "$work/dsr.csv" | tr ',' '\n' | grep -c '^heading_[0-9]')
rows=$(( $(wc -l <"$work/dsr.csv") - 1 ))
every=$(( rows / 2000 + 1 ))
# Paths: x, y per agent per row with the layout shrunk by f (the same f for both laws).
for law in standard dsr; do
  awk -F, -v n="$n" -v every="$every" -v rows="$rows" '
    NR == 1 { next }
    NR == 2 { for (i = 1; i <= n; ++i) { x0[i] = $(4 + n + 2 * i - 1); y0[i] = $(4 + n + 2 * i) } }
    { last = $0 }
    (NR - 2) % every == 0 || NR == rows + 1 { line[++kept] = $0 }
    END {
      split(last, e, ","); span = 0; travel = 0
      for (i = 1; i <= n; ++i) {
        dx = e[4 + n + 2 * i - 1] - x0[i]; dy = e[4 + n + 2 * i] - y0[i]
        d = sqrt(dx * dx + dy * dy); if (d > travel) travel = d
        for (j = 1; j <= n; ++j) { s = sqrt((x0[i] - x0[j]) ^ 2 + (y0[i] - y0[j]) ^ 2); if (s > span) span = s }
      }
      f = span > 0 ? travel / (3 * span) : 1
      for (i = 1; i <= n; ++i) {
        for (r = 1; r <= kept; ++r) {
          split(line[r], c, ",")
          print x0[i] * f + c[4 + n + 2 * i - 1] - x0[i], y0[i] * f + c[4 + n + 2 * i] - y0[i], (r == 1 ? 1 : r == kept ? 2 : 0)
        }
        print ""; print ""
      }
    }' "$work/$law.csv" >"$work/$law-paths.dat"
done

title="$(basename "$out"): $* ($(date -u +%F), $(nproc) cores)"
# A tic step for the narrow path panels: about three tics over the wider of the two x ranges.
xtic=$(awk 'NF >= 2 { if (!seen++ || $1 < lo) lo = $1; if (seen == 1 || $1 > hi) hi = $1 }
  END { r = (hi - lo) / 3; if (r <= 0) r = 1; p = 10 ^ int(log(r) / log(10) - (r < 1)); m = r / p
        print (m >= 5 ? 5 : m >= 2 ? 2 : 1) * p }' "$work/standard-paths.dat" "$work/dsr-paths.dat")
gnuplot <<GP
set terminal pngcairo size 1400,1000 font "sans,10"
set output "$out.png"
set datafile separator ","
set multiplot layout 2,2 title "$title (dsr-sim, --dim 2 --profile turn)"
set grid
set size ratio -1
set xlabel "x [m]"; set ylabel "y [m]"
set xtics $xtic rotate by -45
set key below horizontal
set datafile separator whitespace
set title "standard law (beta 0): paths, start (o) and end (x) formations"
plot "$work/standard-paths.dat" using 1:2 with lines lc rgb "#999999" notitle, \
     "" using (\$3 == 1 ? \$1 : NaN):2 with points pt 6 lc rgb "blue" title "start", \
     "" using (\$3 == 2 ? \$1 : NaN):2 with points pt 2 lc rgb "red" title "end"
set title "DSR (beta 0.95): paths, start (o) and end (x) formations"
plot "$work/dsr-paths.dat" using 1:2 with lines lc rgb "#999999" notitle, \
     "" using (\$3 == 1 ? \$1 : NaN):2 with points pt 6 lc rgb "blue" title "start", \
     "" using (\$3 == 2 ? \$1 : NaN):2 with points pt 2 lc rgb "red" title "end"
set size noratio
set xtics autofreq norotate
set key inside top right
set datafile separator ","
set xlabel "time t [s]"; set ylabel "heading [degrees]"
set title "heading of every agent: standard law (red), DSR (blue), source (black)"
plot for [i=5:$((n + 4))] "$work/standard.csv" every $every::1 using 2:i with lines lc rgb "#e06060" notitle, \
     for [i=5:$((n + 4))] "$work/dsr.csv" every $every::1 using 2:i with lines lc rgb "#4060e0" notitle, \
     "$work/dsr.csv" every $every::1 using 2:4 with lines lw 2 lc rgb "black" notitle
set ylabel "largest neighbour-pair deviation [m]"
set title "formation distortion against time"
set logscale y
plot "$work/standard.csv" every $every::2 using 2:3 with lines lw 2 lc rgb "#e06060" title "standard law", \
     "$work/dsr.csv" every $every::2 using 2:3 with lines lw 2 lc rgb "#4060e0" title "DSR 0.95", \
     "$work/tuned.csv" every $every::2 using 2:3 with lines lw 2 dt 2 lc rgb "#208020" title "tuned beta $tuned"
unset multiplot
GP
echo "swarm-figure.sh: $out.png, $out.csv"
