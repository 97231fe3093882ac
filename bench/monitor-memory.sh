#!/usr/bin/env bash
# The monitor's memory over a long run: a network asked for 10 million steps (grid:5x5 unless
# --graph), stopped after --seconds S (default 60) with SIGINT as a terminal's Ctrl-C sends it.
# Prints the monitor's resident memory every --every S seconds (default 10), then its peak
# (VmHWM), the steps it kept and whether they are bit-identical to dsr-sim's first steps.
#   bench/monitor-memory.sh [--build-dir DIR] [--graph G] [--seconds S] [--every S] [--steps N]
# The programs come from DIR (default build-bench, as bench/run.sh builds it); nothing is built.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build="${DSR_BENCH_BUILD_DIR:-$root/build-bench}" graph=grid:5x5 seconds=60 every=10 steps=10000000
while [ $# -gt 0 ]; do
  case "$1" in
    --build-dir) build="$2"; shift 2 ;;
    --graph) graph="$2"; shift 2 ;;
    --seconds) seconds="$2"; shift 2 ;;
    --every) every="$2"; shift 2 ;;
    --steps) steps="$2"; shift 2 ;;
    *) echo "monitor-memory.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
[ -x "$build/monitor/dsr-monitor" ] || { echo "monitor-memory.sh: no $build/monitor/dsr-monitor (bench/run.sh builds it)" >&2; exit 2; }
source "$root/launch/lib.sh"
dsr_lease_domain
work=$(mktemp -d)
run_pid=""
finish() {
  [ -n "$run_pid" ] && kill -TERM -- "-$run_pid" 2>/dev/null || true
  rm -rf "$work"
}
trap finish EXIT

# Its own process group, with SIGINT as a terminal's foreground job has it (not ignored).
setsid env --default-signal=INT "$root/launch/run.sh" --no-build --build-dir "$build" --runs-dir "$work" \
  --name memory --graph "$graph" --steps "$steps" --no-reference --no-plots --domain "$DSR_DOMAIN" \
  >"$work/run.log" 2>&1 &
run_pid=$!
monitor=""
for _ in $(seq 600); do  # up to 60 s for run.sh to start the monitor
  monitor=$(ps -o pid= -o comm= --ppid "$run_pid" | awk '$2 == "dsr-monitor" { print $1 }')
  [ -n "$monitor" ] && break
  sleep 0.1
done
[ -n "$monitor" ] || { cat "$work/run.log"; echo "monitor-memory.sh: no monitor started" >&2; exit 1; }
mib() { awk -v key="$1:" '$1 == key { printf "%.1f", $2 / 1024 }' "/proc/$monitor/status"; }
echo "| seconds | monitor RSS [MB] | steps recorded |"
echo "|---|---|---|"
for ((t = every; t <= seconds; t += every)); do
  sleep "$every"
  kill -0 "$monitor" 2>/dev/null || { tail -n 5 "$work/run.log"; echo "monitor-memory.sh: the run ended early" >&2; exit 1; }
  step=$(tr '\r' '\n' <"$work/run.log" | awk '/ step [0-9]+ of / { for (i = 1; i < NF; ++i) if ($i == "step") s = $(i + 1) } END { print s + 0 }')
  echo "| $t | $(mib VmRSS) | $step |"
done
peak=$(mib VmHWM)
kill -INT -- "-$run_pid"
set +e; wait "$run_pid"; set -e
run_pid=""
csv="$work/memory/trajectory.csv"
kept=$(($(wc -l <"$csv") - 2))
"$build/sim/dsr-sim" --graph "$graph" --steps "$kept" --csv "$work/reference.csv" >/dev/null
same=no; cmp -s "$csv" "$work/reference.csv" && same=yes
echo "monitor-memory.sh: $graph, $steps steps asked, stopped by SIGINT after $seconds s: monitor peak RSS" \
  "$peak MB; kept steps 0..$kept, bit-identical to dsr-sim: $same"
