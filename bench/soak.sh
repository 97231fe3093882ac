#!/usr/bin/env bash
# The soak: one long real-time run of grid:5x5 at the paper's dt (10 minutes by default), each
# process's resident memory (VmRSS of /proc/PID/status) sampled at GO, after every minute of
# the run and, for the last, 10 s before its end (the processes end with it), and the late updates of each minute, from the line every agent prints after each
# minute of its clock ("agent I: real time: minute M: L of U updates late"). Prints a Markdown
# table per minute, the start and end RSS of every process with the difference, and the verdict
# "RSS flat within 5 MB: yes/no". Not part of CI: it takes as long as it runs.
#   bench/soak.sh                    # 10 minutes, the Release build in build-bench/ (built first)
#   bench/soak.sh --minutes 2 --build-dir build-test --no-build
# Other arguments go to every program, e.g. --topics per-sender. Exit status 1 if the run failed
# or the RSS was not flat.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build="${DSR_BENCH_BUILD_DIR:-$root/build-bench}"
minutes=10
dt=0.00075131
graph=grid:5x5
do_build=1
flat_mb=5
pass=()
while [ $# -gt 0 ]; do
  case "$1" in
    --minutes) minutes=$2; shift 2 ;;
    --dt) dt=$2; shift 2 ;;
    --build-dir) build=$(cd "$2" && pwd); shift 2 ;;
    --no-build) do_build=0; shift ;;
    -h|--help) sed -n '2,11p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) pass+=("$1"); shift ;;
  esac
done
[[ "$minutes" =~ ^[1-9][0-9]*$ ]] || { echo "soak.sh: --minutes: expected a positive whole number, got '$minutes'" >&2; exit 2; }
if [ "$do_build" = 1 ]; then
  "$root/scripts/install-deps.sh"
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DBUILD_TESTING=OFF >/dev/null
  cmake --build "$build" -j "$(nproc)" --target dsr-agent dsr-source dsr-monitor dsr-sim >/dev/null
fi
agent="$build/agent/dsr-agent" source_bin="$build/source/dsr-source" monitor="$build/monitor/dsr-monitor"
for p in "$agent" "$source_bin" "$monitor"; do [ -x "$p" ] || { echo "soak.sh: no $p (build it, or --build-dir)" >&2; exit 2; }; done
# A stall of this shared 2-core machine has silenced a process for the default 0.8 s a few
# seconds into a run: over minutes it would end most soaks, which watch memory and lateness, not
# fault detection. Unless the caller sets it, 5 s.
case " ${pass[*]:-} " in *" --liveliness"*) ;; *) pass+=(--liveliness 5) ;; esac
# Whole minutes of the agents' clock (round(60 s / dt) updates each, as they count them).
steps=$(awk -v m="$minutes" -v dt="$dt" 'BEGIN { printf "%d", m * int(60 / dt + 0.5) }')
n=$("$build/sim/dsr-sim" --graph "$graph" --print-agents)

# shellcheck source=../launch/lib.sh
. "$root/launch/lib.sh"
dsr_lease_domain
dir=$(mktemp -d /tmp/dsr-soak.XXXXXX)
common=(--graph "$graph" --mode realtime --dt "$dt" --steps "$steps" --domain "$DSR_DOMAIN" --run-id "soak-$$"
        "${pass[@]}")
pids=() names=() logs=()
shm_before=$(dsr_shm_listing)
cleanup() {
  local status=$? p
  trap - EXIT INT TERM
  dsr_stop "${pids[@]}"
  if [ "$status" != 0 ]; then
    dsr_remove_shm_left_behind "$shm_before" "$DSR_DOMAIN"
    echo "soak.sh: logs kept in $dir" >&2
  else
    rm -rf "$dir"
  fi
  exit "$status"
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

"$source_bin" "${common[@]}" > "$dir/source.log" 2>&1 &
pids+=($!) names+=(source) logs+=(source.log)
for i in $(seq 1 "$n"); do
  "$agent" --id "$i" "${common[@]}" > "$dir/agent-$i.log" 2>&1 &
  pids+=($!) names+=("agent $i") logs+=("agent-$i.log")
done
"$monitor" "${common[@]}" --quiet --metrics-json "$dir/run.json" > "$dir/monitor.log" 2>&1 &
pids+=($!) names+=(monitor) logs+=(monitor.log)
echo "soak.sh: $graph real time, dt = $dt s, $steps steps ($minutes min), $n agents, the source and the monitor; DDS domain $DSR_DOMAIN; logs in $dir" >&2

rss_kib() {  # builtins only: 27 processes are read within milliseconds even on a loaded machine
  local key value rest
  while read -r key value rest; do
    if [ "$key" = VmRSS: ]; then echo "$value"; return 0; fi
  done 2>/dev/null < "/proc/$1/status" || true
}
sample() {  # one line: the RSS in KiB of every process, in the order of pids ("-" if gone)
  local p line="" v
  for p in "${pids[@]}"; do
    # A read can come back empty from a live process on a loaded machine (seen once in 270
    # reads, 2026-12-20): ask again before calling it gone.
    for _ in 1 2 3; do
      v=$(rss_kib "$p")
      [ -z "$v" ] && kill -0 "$p" 2>/dev/null || break
    done
    line+="${v:--} "
  done
  echo "$line"
}
deadline=$((SECONDS + 180))
until grep -q " GO " "$dir/source.log" 2>/dev/null; do
  [ $SECONDS -lt $deadline ] || { echo "soak.sh: no GO within 180 s" >&2; exit 1; }
  for p in "${pids[@]}"; do kill -0 "$p" 2>/dev/null || { echo "soak.sh: a process ended before GO" >&2; exit 1; }; done
  sleep 0.1  # polling the log, bounded by the deadline
done
go=$(date +%s.%N)
samples=("$(sample)")  # samples[m]: at GO + m minutes, the last one 10 s before the end
all_alive() {
  local p
  for p in "${pids[@]}"; do kill -0 "$p" 2>/dev/null || return 1; done
}
ended_early=""
for m in $(seq 1 "$minutes"); do
  at=$(awk -v go="$go" -v m="$m" -v last="$minutes" 'BEGIN { printf "%.3f", go + 60 * m - (m == last ? 10 : 0) }')
  while true; do  # the sampling period, in slices of at most a second to notice a process ending
    wait_s=$(awk -v at="$at" -v now="$(date +%s.%N)" 'BEGIN { d = at - now; printf "%.3f", (d > 1 ? 1 : d > 0 ? d : 0) }')
    [ "$wait_s" != 0.000 ] || break
    all_alive || { ended_early="a process ended during minute $m"; break 2; }
    sleep "$wait_s"
  done
  samples+=("$(sample)")
done
sampled=$((${#samples[@]} - 1))  # minutes with a sample at their end

status=0
for i in "${!pids[@]}"; do
  s=0; wait "${pids[$i]}" || s=$?
  if [ "$s" != 0 ]; then
    status=1
    echo "soak.sh: ${names[$i]} exited with status $s: $(tail -n 1 "$dir/${logs[$i]}")" >&2
  fi
done
pids=()

mb() { awk -v k="$1" 'BEGIN { if (k == "-") print "-"; else printf "%.1f", k / 1024 }'; }
echo "soak: $graph real time, dt = $dt s, $steps steps ($minutes min), $(date -u +%Y-%m-%d), $(nproc) cores, $(uname -r); load at the end: $(cut -d' ' -f1-3 /proc/loadavg)"
echo
echo "| minute | late updates (all agents) | late fraction | RSS source MB | RSS monitor MB | RSS max agent MB |"
echo "|---|---|---|---|---|---|"
for m in $(seq 1 "$sampled"); do
  late=$(cat "$dir"/agent-*.log | awk -v m="$m" '$0 ~ ": real time: minute " m ": " {
    sub(/.*: real time: minute [0-9]+: /, ""); late += $1; all += $3 } END { printf "%d %d", late, all }')
  read -r l u <<<"$late"
  read -ra rss <<<"${samples[$m]}"
  max=0
  for ((i = 1; i <= n; i++)); do
    if [ "${rss[$i]}" != - ] && [ "${rss[$i]}" -gt "$max" ]; then max=${rss[$i]}; fi
  done
  fraction=$(awk -v l="$l" -v u="$u" 'BEGIN { if (u > 0) printf "%.3f%%", 100 * l / u; else print "-" }')
  counted="$l of $u"
  [ "$u" != 0 ] || counted="- (no agent's line)"
  echo "| $m | $counted | $fraction | $(mb "${rss[0]}") | $(mb "${rss[$((n + 1))]}") | $(mb "$max") |"
done
echo
echo "| process | RSS at GO MB | RSS at the end MB (minute $sampled) | difference MB |"
echo "|---|---|---|---|"
read -ra first <<<"${samples[0]}"
read -ra last <<<"${samples[$sampled]}"
flat=yes worst=0
for i in "${!names[@]}"; do
  if [ "${first[$i]}" = - ] || [ "${last[$i]}" = - ]; then
    flat=no
    echo "| ${names[$i]} | $(mb "${first[$i]}") | $(mb "${last[$i]}") | - |"
    continue
  fi
  d=$((last[i] - first[i]))
  if [ "${d#-}" -gt "$worst" ]; then worst=${d#-}; fi
  if [ "${d#-}" -gt $((flat_mb * 1024)) ]; then flat=no; fi
  echo "| ${names[$i]} | $(mb "${first[$i]}") | $(mb "${last[$i]}") | $(awk -v d="$d" 'BEGIN { printf "%+.1f", d / 1024 }') |"
done
echo
overall=$({ grep -o '"late_fraction": [0-9.e+-]*' "$dir/run.json" 2>/dev/null || true; } | awk '{ printf "%.3f%%", 100 * $2 }')
echo "the whole run: ${overall:-no metrics} late (the monitor's late_fraction); largest RSS change $(mb "$worst") MB"
[ -z "$ended_early" ] || { flat=no; echo "$ended_early: the table stops at the last minute all ran through"; }
echo "RSS flat within $flat_mb MB: $flat"
[ "$status" = 0 ] || { echo "soak.sh: the run failed" >&2; exit 1; }
[ "$flat" = yes ] || exit 1
