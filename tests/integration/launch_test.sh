#!/usr/bin/env bash
# launch/run.sh end to end on a small graph: exit 0, bit-identical to dsr-sim, every output and
# figure written, no process left behind, /dev/shm as before; then real time, --compare (D = 1
# and 2), and two runs at once that each take a free domain.
set -euo pipefail
build="$1"
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
source "$root/tests/support/domain_lease.sh"
dsr_lease_domain
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
shm_before=$(dsr_shm_listing)
name="launch-test-$$"
# A distributed vector run does not wait on faults: --dim 2 --on-fault wait is refused in one
# line, before any process starts.
set +e
"$root/launch/run.sh" --no-build --build-dir "$build" --runs-dir "$work" --name "$name-dim" --dim 2 --zd 0.02,0 \
  --on-fault wait > "$work/dim.log" 2>&1
dim_status=$?
set -e
if [ "$dim_status" != 2 ] || [ "$(wc -l < "$work/dim.log")" != 1 ] || ! grep -q '^run.sh: --dim 2: ' "$work/dim.log" ||
   [ -e "$work/$name-dim" ]; then
  cat "$work/dim.log"; echo "launch_test: --dim 2 --on-fault wait was not refused in one line (status $dim_status)" >&2; exit 1
fi
# --dim 2: the distributed turn's vector CSV is dsr-sim's, bit for bit.
"$root/launch/run.sh" --no-build --build-dir "$build" --runs-dir "$work" --name "$name-planar" --no-plots \
  --dim 2 --profile turn --graph grid:3x3 --steps 200 --domain "$DSR_DOMAIN" > "$work/planar.log" 2>&1 || {
  cat "$work/planar.log"; echo "launch_test: run.sh --dim 2 failed" >&2; exit 1; }
grep -q "bit-identical to dsr-sim" "$work/planar.log" || { cat "$work/planar.log"; exit 1; }
head -1 "$work/$name-planar/trajectory.csv" | grep -q '^step,t,zs_x,zs_y,z1_x,z1_y,' ||
  { echo "launch_test: --dim 2 wrote no vector CSV" >&2; exit 1; }
"$root/launch/run.sh" --no-build --build-dir "$build" --runs-dir "$work" --name "$name" \
  --graph grid:3x3 --steps 300 --domain "$DSR_DOMAIN" > "$work/out.log" 2>&1 || {
  cat "$work/out.log"; echo "launch_test: run.sh failed" >&2; exit 1; }
grep -q "bit-identical to dsr-sim" "$work/out.log" || { cat "$work/out.log"; exit 1; }
for f in trajectory.csv metrics.json reference.csv network.dot agent-9.log source.log monitor.log \
         command.txt; do
  [ -s "$work/$name/$f" ] || { echo "launch_test: $f missing" >&2; exit 1; }
done
if command -v gnuplot >/dev/null; then
  for f in states.png formation.png; do
    [ -s "$work/$name/$f" ] || { echo "launch_test: $f missing" >&2; exit 1; }
  done
fi
# Ctrl-C (SIGINT to run.sh's process group, as a terminal sends it) in the middle of a long run:
# every process ends and the rows every agent completed are kept, bit-identical to dsr-sim's.
# A background job of a script starts with SIGINT ignored; a terminal's foreground job does not.
setsid env --default-signal=INT "$root/launch/run.sh" --no-build --build-dir "$build" --runs-dir "$work" --name "$name-int" \
  --graph grid:3x3 --steps 2000000 --domain "$DSR_DOMAIN" > "$work/int.log" 2>&1 &
int_pid=$!
for _ in $(seq 300); do  # up to 30 s for the readout to pass step 1000
  grep -qE "step [0-9]{4,} of 2000000" "$work/int.log" 2>/dev/null && break
  sleep 0.1
done
kill -INT -- "-$int_pid"
set +e; wait "$int_pid"; int_status=$?; set -e
[ "$int_status" = 130 ] || { cat "$work/int.log"; echo "launch_test: Ctrl-C gave status $int_status" >&2; exit 1; }
json="$work/$name-int/metrics.json"
grep -q '"complete": false' "$json" && grep -q '"fault": "stopped by signal' "$json" || {
  cat "$work/int.log" "$json"; echo "launch_test: Ctrl-C: no incomplete metrics" >&2; exit 1; }
kept=$(($(wc -l <"$work/$name-int/trajectory.csv") - 2))
[ "$kept" -ge 1000 ] || { cat "$work/int.log"; echo "launch_test: Ctrl-C kept only $kept steps" >&2; exit 1; }
"$build/sim/dsr-sim" --graph grid:3x3 --steps "$kept" --csv "$work/int-reference.csv" >/dev/null
cmp -s "$work/$name-int/trajectory.csv" "$work/int-reference.csv" || {
  echo "launch_test: Ctrl-C: the kept steps 0..$kept differ from dsr-sim" >&2; exit 1; }
# Real time: a trajectory of its own, not compared bit for bit, and still exit 0 with the figures.
"$root/launch/run.sh" --no-build --build-dir "$build" --runs-dir "$work" --name "$name-rt" --mode realtime \
  --graph grid:3x3 --steps 300 --dt 0.003 --domain "$DSR_DOMAIN" > "$work/rt.log" 2>&1 || {
  cat "$work/rt.log"; echo "launch_test: run.sh --mode realtime failed" >&2; exit 1; }
grep -q "real time, so not compared bit for bit" "$work/rt.log" || { cat "$work/rt.log"; exit 1; }
grep -q "^monitor: lockstep " "$work/rt.log" || { cat "$work/rt.log"; echo "launch_test: no lockstep row" >&2; exit 1; }
if command -v gnuplot >/dev/null; then
  [ -s "$work/$name-rt/states.png" ] || { echo "launch_test: real-time states.png missing" >&2; exit 1; }
fi
# --compare: three runs (standard, DSR, tuned beta), one table, the plots side by side.
"$root/launch/run.sh" --no-build --build-dir "$build" --runs-dir "$work" --name "$name-cmp" --compare \
  --graph grid:3x3 --steps 300 --domain "$DSR_DOMAIN" > "$work/compare.log" 2>&1 || {
  cat "$work/compare.log"; echo "launch_test: run.sh --compare failed" >&2; exit 1; }
for law in standard dsr tuned; do
  grep -q "^| $law | " "$work/compare.log" || { cat "$work/compare.log"; echo "launch_test: no $law row" >&2; exit 1; }
done
if command -v gnuplot >/dev/null; then
  [ -s "$work/$name-cmp-compare.png" ] || { echo "launch_test: compare.png missing" >&2; exit 1; }
fi
# --compare --dim 2: the three distributed turns, the swarm's table, and the swarm figure drawn
# from their swarm.csv, each the swarm of its trajectory.csv and so dsr-sim's to the byte.
"$root/launch/run.sh" --no-build --build-dir "$build" --runs-dir "$work" --name "$name-swarm" --compare \
  --dim 2 --profile turn --graph grid:3x3 --steps 200 --domain "$DSR_DOMAIN" > "$work/swarm.log" 2>&1 || {
  cat "$work/swarm.log"; echo "launch_test: run.sh --compare --dim 2 failed" >&2; exit 1; }
[ "$(grep -c "bit-identical to dsr-sim" "$work/swarm.log")" = 3 ] || { cat "$work/swarm.log"; exit 1; }
for law in standard dsr tuned; do
  grep -q "^| $law | .* | .* | .* | .* | .* | .* |$" "$work/swarm.log" ||
    { cat "$work/swarm.log"; echo "launch_test: --dim 2: no $law row" >&2; exit 1; }
done
"$build/sim/dsr-sim" --dim 2 --profile turn --graph grid:3x3 --steps 200 --beta 0.95 \
  --swarm-csv "$work/swarm-reference.csv" >/dev/null
cmp -s "$work/$name-swarm-dsr/swarm.csv" "$work/swarm-reference.csv" ||
  { echo "launch_test: --dim 2: the run's swarm.csv differs from dsr-sim --swarm-csv" >&2; exit 1; }
if command -v gnuplot >/dev/null; then
  [ -s "$work/$name-swarm-compare.png" ] || { echo "launch_test: the swarm figure is missing" >&2; exit 1; }
fi
# Two runs at once without --domain: each takes a free domain of its own, and both are bit-identical.
for i in 1 2; do
  "$root/launch/run.sh" --no-build --build-dir "$build" --runs-dir "$work" --name "$name-both-$i" \
    --graph grid:3x3 --steps 300 > "$work/both-$i.log" 2>&1 &
  both[$i]=$!
done
for i in 1 2; do
  wait "${both[$i]}" || { cat "$work/both-$i.log"; echo "launch_test: concurrent run $i failed" >&2; exit 1; }
  grep -q "bit-identical to dsr-sim" "$work/both-$i.log" || { cat "$work/both-$i.log"; exit 1; }
done
domain_of() { sed -n 's/.* in domain \([0-9]*\);.*/\1/p' "$work/both-$1.log"; }
d1=$(domain_of 1) d2=$(domain_of 2)
[ -n "$d1" ] && [ -n "$d2" ] && [ "$d1" != "$d2" ] && [ "$d1" != "$DSR_DOMAIN" ] && [ "$d2" != "$DSR_DOMAIN" ] || {
  echo "launch_test: the concurrent runs took domains '$d1' and '$d2' (this test holds $DSR_DOMAIN)" >&2; exit 1; }
dsr_expect_no_shm_left "$(basename "$0")" "$shm_before" "$DSR_DOMAIN" || exit 1
echo "launch_test: ok"
