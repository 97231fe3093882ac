#!/usr/bin/env bash
# dsr-floor (bench/floor.cpp) end to end: its trajectory is dsr-sim's byte for byte on grid:3x3
# over 200 steps, with a delivery model and on a directed graph too; a killed agent process ends
# the run with one line naming it and status 1, SIGINT with status 130, no agent left behind and
# nothing in /dev/shm; a real-time --mode is refused with status 2.
set -euo pipefail
floor="$1" sim="$2" data="$3"
work=$(mktemp -d)
started=()
cleanup() {
  for p in "${started[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
  rm -rf "$work"
}
trap cleanup EXIT
fail() { echo "floor_test: $*" >&2; for f in "$work"/*.log; do [ -f "$f" ] && { echo "--- $f"; cat "$f"; }; done; exit 1; }

same_as_sim() {  # NAME SCENARIO...: dsr-floor's CSV equals dsr-sim's
  local name=$1; shift
  "$floor" "$@" --csv "$work/$name.csv" > "$work/$name.log" 2>&1 || fail "$name: dsr-floor exited with $?"
  grep -q "^floor bit-identical to the reference simulator: yes$" "$work/$name.log" || fail "$name: not identical by its own check"
  grep -Eq "^floor steps/s: [0-9.e+]+ \(the slowest agent" "$work/$name.log" || fail "$name: no steps/s line"
  grep -Eq "^floor CPU per agent-step: [0-9.e+-]+ us" "$work/$name.log" || fail "$name: no CPU line"
  grep -q "^floor threads per agent process: 1$" "$work/$name.log" || fail "$name: an agent process with more than one thread"
  "$sim" "$@" --csv "$work/$name-sim.csv" > "$work/$name-sim.log" 2>&1 || fail "$name: dsr-sim exited with $?"
  cmp "$work/$name.csv" "$work/$name-sim.csv" || fail "$name: the CSV differs from dsr-sim's"
}
same_as_sim grid --graph grid:3x3 --steps 200
same_as_sim delayed --graph grid:3x3 --steps 200 --beta 0.3 --delay-steps 1 --loss 0.2 --seed 7
same_as_sim directed --graph "$data/directed6.txt" --steps 200 --cpu-affinity none --scheduling normal

# The agents of a dsr-floor started in the background: its children, once all 9 exist.
children_of() {
  local pid=$1 deadline=$((SECONDS + 30)) list
  while [ $SECONDS -lt $deadline ]; do
    list=$(cat "/proc/$pid/task/$pid/children" 2>/dev/null || true)
    [ "$(wc -w <<<"$list")" = 9 ] && { echo "$list"; return 0; }
    kill -0 "$pid" 2>/dev/null || return 1
    sleep 0.05  # polling for the forks, bounded by the deadline
  done
  return 1
}
none_left() {  # PIDS...: every one of them gone
  local p
  for p in "$@"; do ! kill -0 "$p" 2>/dev/null || fail "agent process $p outlived dsr-floor"; done
}

"$floor" --graph grid:3x3 --steps 50000000 > "$work/killed.log" 2>&1 &
pid=$!; started+=("$pid")
agents=$(children_of "$pid") || fail "dsr-floor did not start its 9 agents"
victim=$(awk '{ print $4 }' <<<"$agents")
kill -KILL "$victim"
status=0; wait "$pid" || status=$?
[ "$status" = 1 ] || fail "a killed agent: expected status 1, got $status"
grep -Eq "^dsr-floor: agent [0-9]+ was killed by signal 9 at step [0-9]+; ending the agents$" "$work/killed.log" ||
  fail "a killed agent: no line naming it"
# shellcheck disable=SC2086  # one pid each
none_left $agents

"$floor" --graph grid:3x3 --steps 50000000 > "$work/interrupted.log" 2>&1 &
pid=$!; started+=("$pid")
agents=$(children_of "$pid") || fail "dsr-floor did not start its 9 agents"
kill -INT "$pid"
status=0; wait "$pid" || status=$?
[ "$status" = 130 ] || fail "SIGINT: expected status 130, got $status"
grep -q "^dsr-floor: SIGINT: stopped; ending the agents$" "$work/interrupted.log" || fail "SIGINT: no line saying so"
# shellcheck disable=SC2086
none_left $agents

for p in "${started[@]}"; do
  ! ls /dev/shm 2>/dev/null | grep -q "^dsr-floor-$p-" || fail "dsr-floor $p left its segment in /dev/shm"
done

status=0; "$floor" --mode realtime > "$work/realtime.log" 2>&1 || status=$?
[ "$status" = 2 ] || fail "--mode realtime: expected status 2, got $status"
[ "$(cat "$work/realtime.log")" = "dsr-floor: --mode: dsr-floor runs the lockstep only" ] || fail "--mode realtime: not one clear line"
echo "floor_test: ok"
