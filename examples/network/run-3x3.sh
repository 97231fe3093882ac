#!/usr/bin/env bash
# A 3x3 network from the installed programs, started by hand as on robots: dsr-source (the
# leader's desired speed and the run's coordinator), one dsr-agent per robot, dsr-monitor (the
# record), each its own process on DDS; then the record compared with dsr-sim's bit for bit.
#   examples/network/run-3x3.sh [--prefix P] [--domain D] [--steps N] [--out DIR]
# --prefix P: the programs in P/bin (default: those on PATH); --domain: the DDS domain (0);
# --steps: control periods (300); --out: where the logs and CSVs go (a new temporary directory).
set -euo pipefail

prefix="" domain=0 steps=300 out=""
while [ $# -gt 0 ]; do
  case "$1" in
    --prefix) prefix="$2"; shift 2 ;;
    --domain) domain="$2"; shift 2 ;;
    --steps) steps="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    -h|--help) sed -n '2,7p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "run-3x3.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done
program() {
  if [ -n "$prefix" ]; then echo "$prefix/bin/$1"; else command -v "$1" || echo "$1"; fi
}
sim=$(program dsr-sim) agent=$(program dsr-agent) source_bin=$(program dsr-source) monitor=$(program dsr-monitor)
# The project's shell library (dsr_stop: ends the processes this script started, by PID), from the
# installation the programs come from, else from the source tree this example is in.
lib="$(dirname "$agent")/../libexec/dsr-consensus/lib.sh"
[ -f "$lib" ] || lib="$(dirname "${BASH_SOURCE[0]}")/../../launch/lib.sh"
# shellcheck source=../../launch/lib.sh
. "$lib"
for p in "$sim" "$agent" "$source_bin" "$monitor"; do
  [ -x "$p" ] || { echo "run-3x3.sh: no program $p (--prefix P, or P/bin on PATH)" >&2; exit 2; }
done
[ -n "$out" ] || out=$(mktemp -d)
mkdir -p "$out"

# The same options for every process: the run id keeps this run apart from any other.
common=(--graph grid:3x3 --steps "$steps" --domain "$domain" --run-id "run-3x3-$$")
pids=() names=()
stop() { dsr_stop "${pids[@]}"; }  # every process this script started
trap stop EXIT
# Each process under a deadline: a run that hangs ends, the script reports it.
limit=(timeout --kill-after=5 120)
"${limit[@]}" "$source_bin" "${common[@]}" > "$out/source.log" 2>&1 &
pids+=($!) names+=(source)
for id in $(seq 1 9); do
  "${limit[@]}" "$agent" --id "$id" "${common[@]}" > "$out/agent-$id.log" 2>&1 &
  pids+=($!) names+=("agent-$id")
done
"${limit[@]}" "$monitor" "${common[@]}" --quiet --csv "$out/trajectory.csv" > "$out/monitor.log" 2>&1 &
pids+=($!) names+=(monitor)
failed=0
for i in "${!pids[@]}"; do
  wait "${pids[$i]}" || { failed=1; echo "run-3x3.sh: ${names[$i]} failed: $(tail -n 1 "$out/${names[$i]}.log")" >&2; }
done
pids=()
[ "$failed" = 0 ] || exit 1

"$sim" "${common[@]}" --csv "$out/reference.csv" > /dev/null
if cmp -s "$out/trajectory.csv" "$out/reference.csv"; then
  echo "run-3x3.sh: $(tail -n 1 "$out/monitor.log")"
  echo "run-3x3.sh: 9 agents from $(dirname "$agent"): bit-identical to dsr-sim ($out/reference.csv)"
else
  echo "run-3x3.sh: the trajectory DIFFERS from dsr-sim: $(cmp "$out/trajectory.csv" "$out/reference.csv" | head -1)" >&2
  exit 1
fi
