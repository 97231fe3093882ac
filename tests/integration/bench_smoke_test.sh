#!/usr/bin/env bash
# dsr-bench end to end, small: every row run twice, taking turns; the lockstep row bit-identical,
# each run's figure printed beside the median, the real-time rows with their clock floor. Speed is
# printed, never asserted here.
set -euo pipefail
bench="$1"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
shm_before=$(ls /dev/shm | sort)
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
fail() { cat "$work/out.txt" "$work/err.txt"; echo "bench_smoke_test: $1" >&2; exit 1; }
# Its domains leased by dsr-bench itself, as every test's are (support/domain_lease.hpp).
"$bench" --grids 3x3 --bench-steps 300 --realtime-dts 0.003 --secure-grids "" --repeat 2 \
  --work-dir "$work/bench" > "$work/out.txt" 2> "$work/err.txt" ||
  fail "dsr-bench exited with $?"
grep -q "^each row: the median of 2 runs" "$work/out.txt" || fail "no repetition line"
grep -Eq '^\| grid:3x3 lockstep \| 11 \| [0-9]+ \| [0-9]+ / [0-9]+ \|.*\| yes \|$' "$work/out.txt" ||
  fail "no bit-identical grid:3x3 row with two runs"
rt_rows=$(grep -Ec '^\| grid:5x5 real time, dt = 0.003 s[^|]* \| [0-9.]+% \| [0-9.]+% \([0-9.]+%\) / [0-9.]+% \([0-9.]+%\) \|' "$work/out.txt")
[ "$rt_rows" = 4 ] || fail "expected 4 real-time rows (the default and 3 levers), got $rt_rows"
[ "$(grep -c "^dsr-bench: round 2 of 2: " "$work/err.txt")" = 5 ] || fail "expected 5 rows in round 2"
! grep -q "failed" "$work/out.txt" || fail "a run failed"
domains=$(sed -n 's/^dsr-bench: DDS domains //p' "$work/err.txt")
[ -n "$domains" ] || fail "dsr-bench did not say its DDS domains"
# shellcheck disable=SC2086  # one argument per domain
left=$("$root/launch/shm-left-behind.sh" $domains <<<"$shm_before")
[ -z "$left" ] || { echo "bench_smoke_test: /dev/shm entries left: $left" >&2; exit 1; }
echo "bench_smoke_test: ok"
