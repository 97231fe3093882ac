#!/usr/bin/env bash
# Wake-ups per agent-step of a lockstep run with the programs' defaults: launch/run.sh run with a
# short and a long horizon, taking turns, --rounds times; the difference of the two runs' context
# switches and CPU (getrusage of the whole process tree, /usr/bin/time) over the difference of
# their steps, so the start-up and the end cancel out. Voluntary switches are a thread going to
# sleep (a wait for a sample, a lock, a timer): each is one wake-up later.
#   bench/wakeups.sh [--graph G] [--short N] [--long M] [--rounds R] [--build-dir DIR]
# Every other option goes to launch/run.sh (e.g. --topics per-sender). Prints one row per round
# and the median.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
graph=grid:5x5 short=2000 long=12000 rounds=3 build="$root/build"
pass=()
while [ $# -gt 0 ]; do
  case "$1" in
    --graph) graph="$2"; shift 2 ;;
    --short) short="$2"; shift 2 ;;
    --long) long="$2"; shift 2 ;;
    --rounds) rounds="$2"; shift 2 ;;
    --build-dir) build="$2"; shift 2 ;;
    -h|--help) sed -n '2,9p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) pass+=("$1"); shift ;;
  esac
done
[ -x /usr/bin/time ] || { echo "wakeups.sh: needs /usr/bin/time (Debian package time)" >&2; exit 2; }
[ "$long" -gt "$short" ] || { echo "wakeups.sh: --long must exceed --short" >&2; exit 2; }
agents=$("$build/sim/dsr-sim" --graph "$graph" --print-agents) ||
  { echo "wakeups.sh: no $build/sim/dsr-sim, or a bad --graph (build first, or --build-dir)" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# One run; prints "voluntary involuntary cpu_seconds steps_per_s".
run() {
  local steps=$1 name="wakeups-$$-$1-$2"
  /usr/bin/time -o "$work/time" -f "%w %c %U %S" "$root/launch/run.sh" --no-build --build-dir "$build" \
    --runs-dir "$work" --name "$name" --no-plots --graph "$graph" --steps "$steps" "${pass[@]}" \
    > "$work/out" 2>&1 || { tail -n 5 "$work/out" >&2; echo "wakeups.sh: the run failed" >&2; exit 1; }
  grep -q "bit-identical" "$work/out" || { echo "wakeups.sh: the run was not bit-identical" >&2; exit 1; }
  local rate
  rate=$(grep -o '"steps_per_s": *[0-9.e+-]*' "$work/$name/metrics.json" | awk -F: '{ print $2 + 0 }')
  read -r vol invol user sys < "$work/time"
  echo "$vol $invol $(awk -v u="$user" -v s="$sys" 'BEGIN { print u + s }') $rate"
  rm -rf "${work:?}/$name"
}

echo "| round | steps/s (long run) | voluntary switches per agent-step | involuntary per agent-step | CPU per agent-step [us] |"
echo "|---|---|---|---|---|"
rows=()
for r in $(seq "$rounds"); do
  read -r v1 i1 c1 _ <<<"$(run "$short" "$r")"
  read -r v2 i2 c2 rate <<<"$(run "$long" "$r")"
  row=$(awk -v v="$((v2 - v1))" -v i="$((i2 - i1))" -v c1="$c1" -v c2="$c2" -v n="$agents" -v d="$((long - short))" \
    'BEGIN { printf "%.2f %.2f %.1f", v / (n * d), i / (n * d), 1e6 * (c2 - c1) / (n * d) }')
  rows+=("$row")
  read -r pv pi pc <<<"$row"
  echo "| $r | $(printf '%.0f' "$rate") | $pv | $pi | $pc |"
done
printf '%s\n' "${rows[@]}" | sort -n -k1,1 | awk -v m="$(( (rounds + 1) / 2 ))" 'NR == m { printf "median (of the voluntary switches): %s voluntary, %s involuntary switches and %s us of CPU per agent-step\n", $1, $2, $3 }'
