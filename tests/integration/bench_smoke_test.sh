#!/usr/bin/env bash
# dsr-bench end to end, small: every row run twice, taking turns; the lockstep row bit-identical,
# each run's figure printed beside the median, the real-time rows with their clock floor. Then
# beside a baseline (this build's own programs, $2..$5: dsr-agent, dsr-source, dsr-monitor,
# dsr-sim): both rows and the ratio column; a baseline whose dsr-agent lacks an option; a
# --baseline-bin without programs. Speed is printed, never asserted here.
set -euo pipefail
bench="$1"
programs=("$2" "$3" "$4" "$5")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
# shellcheck source=../../launch/lib.sh
. "$root/launch/lib.sh"
shm_before=$(dsr_shm_listing)
fail() { cat "$work/out.txt" "$work/err.txt"; echo "bench_smoke_test: $1" >&2; exit 1; }
"$bench" --grids 3x3 --bench-steps 300 --realtime-dts 0.003 --secure-grids "" --repeat 2 \
  --work-dir "$work/bench" > "$work/out.txt" 2> "$work/err.txt" ||
  fail "dsr-bench exited with $?"
domains_used() { sed -n 's/^dsr-bench: DDS domains //p' "$work/err.txt"; }  # leased by dsr-bench itself
domains=$(domains_used)
grep -q "^each row: the median of 2 runs" "$work/out.txt" || fail "no repetition line"
grep -Eq '^\| grid:3x3 lockstep \| 11 \| [0-9]+ \| [0-9]+ / [0-9]+ \|.*\| yes \|$' "$work/out.txt" ||
  fail "no bit-identical grid:3x3 row with two runs"
rt_rows=$(grep -Ec '^\| grid:5x5 real time, dt = 0.003 s[^|]* \| [0-9.]+% \| [0-9.]+% \([0-9.]+%\) / [0-9.]+% \([0-9.]+%\) \|' "$work/out.txt")
[ "$rt_rows" = 5 ] || fail "expected 5 real-time rows (the default and 4 levers), got $rt_rows"
[ "$(grep -c "^dsr-bench: round 2 of 2: " "$work/err.txt")" = 7 ] || fail "expected 6 rows and the floor in round 2"
# The floor beside grid:3x3 (its median and two runs), ours / floor and the threads measured.
grep -Eq '^\| grid:3x3 lockstep \| 11 \|( [^|]+ \|){9} [0-9]+ \([0-9]+ / [0-9]+\) \| [0-9.]+ \| [0-9.]+ \| [0-9]+ / [0-9]+ / [0-9]+ \| yes \|$' \
  "$work/out.txt" || fail "no floor, ours / floor and threads in the grid:3x3 row"
! grep -q "failed" "$work/out.txt" || fail "a run failed"

# Beside a baseline. The defaults given explicitly leave the lever rows out: one lockstep row and
# one real-time row, each run by both.
mkdir "$work/baseline-bin" "$work/old-bin" "$work/empty"
ln -s "${programs[@]}" "$work/baseline-bin/"
"$bench" --grids 3x3 --bench-steps 300 --realtime-dts 0.003 --secure-grids "" --repeat 2 \
  --extra "--topics auto --scheduling batch --rt-write clock --cpu-affinity auto" --baseline-bin "$work/baseline-bin" \
  --work-dir "$work/bench" > "$work/out.txt" 2> "$work/err.txt" ||
  fail "dsr-bench --baseline-bin exited with $?"
domains="$domains $(domains_used)"
grep -qF '| scenario | build | processes | steps/s | steps/s this build / baseline (each round) | each run' \
  "$work/out.txt" || fail "no build and ratio columns in the lockstep table"
grep -Eq '^\| grid:3x3 lockstep \| baseline \| 11 \| [0-9]+ \| - \| [0-9]+ / [0-9]+ \|.*\| yes \|$' "$work/out.txt" ||
  fail "no bit-identical baseline row"
grep -Eq '^\| grid:3x3 lockstep \| this build \| 11 \| [0-9]+ \| [0-9.]+ \([0-9.]+ / [0-9.]+\) \| [0-9]+ / [0-9]+ \|.*\| yes \|$' \
  "$work/out.txt" || fail "no bit-identical row of this build with its ratio"
grep -Eq '^\| grid:5x5 real time, dt = 0.003 s \| baseline \| [0-9.]+% \| - \| [0-9.]+% \(' "$work/out.txt" ||
  fail "no real-time baseline row"
grep -Eq '^\| grid:5x5 real time, dt = 0.003 s \| this build \| [0-9.]+% \| late [-+][0-9.]+ points, staleness [0-9.]+ \| [0-9.]+% \(' \
  "$work/out.txt" || fail "no real-time row of this build with its comparison"
[ "$(grep -c "^dsr-bench: round 2 of 2: .* (baseline): " "$work/err.txt")" = 2 ] || fail "expected 2 baseline runs in round 2"
[ "$(grep -c "^dsr-bench: round 2 of 2: .* (this build): " "$work/err.txt")" = 2 ] ||
  fail "expected 2 runs of this build in round 2"
! grep -q "failed" "$work/out.txt" || fail "a run failed"

# A baseline whose dsr-agent predates an option given: its row is left to this build, one line
# says why, and the exit status that a row is missing.
ln -s "${programs[@]:1}" "$work/old-bin/"
{
  echo '#!/bin/sh'
  echo 'for a in "$@"; do [ "$a" != --scheduling ] || { echo "dsr-agent: unrecognised option '"'--scheduling'"'" >&2; exit 2; }; done'
  echo "exec \"${programs[0]}\" \"\$@\""
} > "$work/old-bin/dsr-agent"
chmod +x "$work/old-bin/dsr-agent"
status=0
"$bench" --grids 3x3 --bench-steps 300 --realtime-dts "" --secure-grids "" --repeat 1 --extra "--scheduling batch" \
  --baseline-bin "$work/old-bin" --work-dir "$work/bench" \
  > "$work/out.txt" 2> "$work/err.txt" || status=$?
[ "$status" = 1 ] || fail "expected exit status 1 with the baseline's row refused, got $status"
domains="$domains $(domains_used)"
refusal="dsr-agent: unrecognised option '--scheduling'"
[ "$(grep -v -e "^dsr-bench: round " -e "^dsr-bench: DDS domains " "$work/err.txt")" = "dsr-bench: baseline cannot run \"grid:3x3 lockstep\": $refusal" ] ||
  fail "expected one line naming the refused option"
grep -qxF "| grid:3x3 lockstep | baseline | 11 | - | - | - | - | - | - | - | - | - | - | - | - | - | - | - | not run: $refusal" \
  "$work/out.txt" || fail "no baseline row saying why it was not run"
grep -Eq '^\| grid:3x3 lockstep \| this build \| 11 \| [0-9]+ \| - \| [0-9]+ \|.*\| yes \|$' "$work/out.txt" ||
  fail "no bit-identical row of this build beside the refused one"

if "$bench" --baseline-bin "$work/empty" > "$work/out.txt" 2> "$work/err.txt"; then fail "accepted an empty --baseline-bin"; fi
[ "$(cat "$work/err.txt")" = "dsr-bench: --baseline-bin: no executable dsr-agent in $work/empty" ] ||
  fail "expected one line naming the missing program"

[ -n "${domains// /}" ] || fail "dsr-bench did not say its DDS domains"
# shellcheck disable=SC2086  # one argument per domain
dsr_expect_no_shm_left bench_smoke_test "$shm_before" $domains || exit 1
echo "bench_smoke_test: ok"
