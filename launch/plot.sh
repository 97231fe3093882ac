#!/usr/bin/env bash
# Figures of one run directory (trajectory.csv, network.dot): the paper's Figs. 2-5.
#   states.png     every agent's Z over time with the source's Zs (Figs. 3 and 4)
#   formation.png  initial and final positions, X[k+1] = X[k] + dt Z[k] (Fig. 5)
#   network.png    the network, the pinned (leader) agents in red (Fig. 2)
# Usage: launch/plot.sh RUN_DIR [TITLE]
set -euo pipefail
case "${1:-}" in -h|--help) sed -n '2,6p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;; esac
dir="${1:?usage: plot.sh RUN_DIR [TITLE]}"
title="${2:-$(basename "$dir")}"
csv="$dir/trajectory.csv"
[ -f "$csv" ] || { echo "plot.sh: $csv: no trajectory" >&2; exit 2; }
command -v gnuplot >/dev/null || { echo "plot.sh: gnuplot is not installed (apt-get install gnuplot-nox)" >&2; exit 2; }
n=$(head -1 "$csv" | awk -F, '{print NF - 3}')
# A long run is drawn from every step-th row (about 5000 points a curve); the formation below
# integrates every row.
step=$(( $(wc -l <"$csv") / 5000 + 1 ))

gnuplot <<GP
set terminal pngcairo size 1000,600 font "sans,11"
set output "$dir/states.png"
set datafile separator ","
set title "$title: agent states Z_i and source Z_s"
set xlabel "time t [s]"
set ylabel "Z (velocity) [m/s]"
set key outside right top
set grid
plot for [i=4:$((n + 3))] "$csv" every $step::1 using 2:i with lines lw 1 notitle, \
     "$csv" every $step::1 using 2:3 with lines lw 3 dt 2 lc rgb "black" title "Z_s (source)", \
     NaN with lines lw 1 lc rgb "gray" title "Z_{1} ... Z_{$n} (agents)"
GP

# Formation: integrate each agent's velocity; positions come from the DOT layout.
if [ -f "$dir/network.dot" ]; then
  awk -F, -v dot="$dir/network.dot" '
    BEGIN {
      while ((getline line < dot) > 0)
        if (line ~ /^  [0-9]+ \[.*pos="/) {
          id = line; sub(/^  /, "", id); sub(/ .*/, "", id)
          p = line; sub(/.*pos="/, "", p); sub(/!".*/, "", p); split(p, xy, ",")
          x0[id] = xy[1]; y[id] = xy[2]
        }
    }
    NR == 1 { n = NF - 3; next }
    { if (NR > 2) for (i = 1; i <= n; ++i) shift[i] += dt * prev[i]
      dt = (NR == 2) ? 0 : $2 - t; t = $2
      for (i = 1; i <= n; ++i) prev[i] = $(i + 3) }
    END {
      mean = 0; for (i = 1; i <= n; ++i) mean += shift[i]; mean /= n
      worst = 0; for (i = 1; i <= n; ++i) { d = shift[i] - mean; if (d < 0) d = -d; if (d > worst) worst = d }
      # Magnify the distortion so it shows at the scale of the spacing (1).
      gain = worst > 0 ? 0.3 / worst : 1
      printf "# gain %g worst %g\n", gain, worst
      for (i = 1; i <= n; ++i) printf "%s %s %s %.17g\n", x0[i], y[i], x0[i] + gain * (shift[i] - mean), shift[i] - mean
    }' "$csv" > "$dir/formation.dat"
  gain=$(awk 'NR == 1 {print $3}' "$dir/formation.dat")
  worst=$(awk 'NR == 1 {print $5}' "$dir/formation.dat")
  gnuplot <<GP
set terminal pngcairo size 800,700 font "sans,11"
set output "$dir/formation.png"
set title "$title: formation, initial (black) and final (red)\nfinal distortion from a rigid shift: max $worst m, drawn x $gain"
set xlabel "x [m] (direction of motion; the common shift removed)"
set ylabel "y [m]"
set size ratio -1
set grid
set key outside bottom center horizontal
plot "$dir/formation.dat" using 1:2 with points pt 7 ps 2 lc rgb "black" title "initial", \
     "$dir/formation.dat" using 3:2 with points pt 6 ps 2 lw 2 lc rgb "red" title "final"
GP
  command -v neato >/dev/null && neato -Tpng -Gdpi=80 "$dir/network.dot" -o "$dir/network.png"
fi
echo "plot.sh: $dir/states.png${gain:+ $dir/formation.png $dir/network.png}"
