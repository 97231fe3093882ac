#!/usr/bin/env bash
# The swarm figure of three runs of one planar turn (--dim 2), from their swarm CSVs
# (dsr-sim --swarm-csv: step,t,distortion,heading_s,heading_1..n,x1,y1,...):
#   paths in the plane without and with DSR side by side (start and end formations marked),
#   every agent's heading against time, the formation distortion against time.
# Usage: swarm-plot.sh OUT.png TITLE STANDARD.csv DSR.csv DSR_BETA TUNED.csv TUNED_BETA
# Drawn by launch/swarm-figure.sh (dsr-sim's runs) and launch/run.sh --compare --dim 2 (the
# distributed runs', their swarm CSVs computed from trajectory.csv by dsr-sim --swarm-from).
# The paths are drawn with the layout shrunk so that the formation spans a third of the way the
# flock travels (the metrics do not depend on it: only offsets between neighbours count).
set -euo pipefail
case "${1:-}" in -h|--help|"") sed -n '2,10p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;; esac
[ $# = 7 ] || { echo "swarm-plot.sh: expected OUT.png TITLE STANDARD.csv DSR.csv DSR_BETA TUNED.csv TUNED_BETA" >&2; exit 2; }
out="$1" title="$2" standard="$3" dsr="$4" dsr_beta="$5" tuned="$6" tuned_beta="$7"
for f in "$standard" "$dsr" "$tuned"; do
  head -1 "$f" 2>/dev/null | grep -q '^step,t,distortion,heading_s,' ||
    { echo "swarm-plot.sh: $f: not a swarm CSV (step,t,distortion,heading_s,...)" >&2; exit 2; }
done
command -v gnuplot >/dev/null || { echo "swarm-plot.sh: gnuplot is not installed" >&2; exit 2; }
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

n=$(head -1 "$dsr" | tr ',' '\n' | grep -c '^heading_[0-9]')
rows=$(( $(wc -l <"$dsr") - 1 ))
every=$(( rows / 2000 + 1 ))
# Paths: x, y per agent per row with the layout shrunk by f (each law its own f).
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
    }' "${!law}" >"$work/$law-paths.dat"
done

# A tic step for the narrow path panels: about three tics over the wider of the two x ranges.
xtic=$(awk 'NF >= 2 { if (!seen++ || $1 < lo) lo = $1; if (seen == 1 || $1 > hi) hi = $1 }
  END { r = (hi - lo) / 3; if (r <= 0) r = 1; p = 10 ^ int(log(r) / log(10) - (r < 1)); m = r / p
        print (m >= 5 ? 5 : m >= 2 ? 2 : 1) * p }' "$work/standard-paths.dat" "$work/dsr-paths.dat")
gnuplot <<GP
set terminal pngcairo size 1400,1000 font "sans,10"
set output "$out"
set datafile separator ","
set multiplot layout 2,2 title "$title"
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
set title "DSR (beta $dsr_beta): paths, start (o) and end (x) formations"
plot "$work/dsr-paths.dat" using 1:2 with lines lc rgb "#999999" notitle, \
     "" using (\$3 == 1 ? \$1 : NaN):2 with points pt 6 lc rgb "blue" title "start", \
     "" using (\$3 == 2 ? \$1 : NaN):2 with points pt 2 lc rgb "red" title "end"
set size noratio
set xtics autofreq norotate
set key inside top right
set datafile separator ","
set xlabel "time t [s]"; set ylabel "heading [degrees]"
set title "heading of every agent: standard law (red), DSR (blue), source (black)"
plot for [i=5:$((n + 4))] "$standard" every $every::1 using 2:i with lines lc rgb "#e06060" notitle, \
     for [i=5:$((n + 4))] "$dsr" every $every::1 using 2:i with lines lc rgb "#4060e0" notitle, \
     "$dsr" every $every::1 using 2:4 with lines lw 2 lc rgb "black" notitle
set ylabel "largest neighbour-pair deviation [m]"
set title "formation distortion against time"
set logscale y
plot "$standard" every $every::2 using 2:3 with lines lw 2 lc rgb "#e06060" title "standard law", \
     "$dsr" every $every::2 using 2:3 with lines lw 2 lc rgb "#4060e0" title "DSR $dsr_beta", \
     "$tuned" every $every::2 using 2:3 with lines lw 2 dt 2 lc rgb "#208020" title "tuned beta $tuned_beta"
unset multiplot
GP
