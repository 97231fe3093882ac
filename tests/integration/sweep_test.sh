#!/usr/bin/env bash
# launch/run.sh --sweep end to end: a small beta sweep on grid:3x3, every point a distributed run;
# the CSV has a row per point, each bit-identical to dsr-sim, with the metrics dsr-sim's own sweep
# gives; the same for a --dim 2 turn swept over its angle; a point that cannot run is a row with its reason; nothing left in /dev/shm.
set -euo pipefail
build="$1"
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
source "$root/tests/support/domain_lease.sh"
dsr_lease_domain
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
shm_before=$(dsr_shm_listing)
name="sweep-test-$$"
fail() { cat "$work/out.log" >&2; echo "sweep_test: $*" >&2; exit 1; }

"$root/launch/run.sh" --no-build --build-dir "$build" --runs-dir "$work" --name "$name" \
  --graph grid:3x3 --steps 200 --beta 0.3 --sweep beta=0,0.5,0.95 --domain "$DSR_DOMAIN" \
  > "$work/out.log" 2>&1 || fail "run.sh --sweep failed"
csv="$work/$name/sweep.csv"
[ -s "$csv" ] || fail "no sweep.csv"
head -1 "$csv" | grep -q '^beta,status,bit_identical,n,gamma_bar,gamma,beta,settled,settling_steps,' ||
  fail "sweep.csv header: $(head -1 "$csv")"
rows=$(tail -n +2 "$csv" | wc -l)
[ "$rows" = 3 ] || fail "sweep.csv has $rows rows, not 3"
identical=$(tail -n +2 "$csv" | awk -F, '$2 == "ok" && $3 == "yes"' | wc -l)
[ "$identical" = 3 ] || fail "$identical of 3 rows bit-identical"
# The values swept, in order, and the metrics as dsr-sim's sweep computes them alone.
[ "$(tail -n +2 "$csv" | cut -d, -f1 | paste -sd' ')" = "0 0.5 0.95" ] || fail "swept values"
"$build/sim/dsr-sim" --graph grid:3x3 --steps 200 --sweep beta=0,0.5,0.95 --sweep-csv "$work/ref.csv" >/dev/null 2>&1
[ "$(cut -d, -f4- "$csv")" = "$(cut -d, -f3- "$work/ref.csv")" ] || fail "metrics differ from dsr-sim's sweep"
for point in "$work/$name"/points/point-0{1,2,3}-beta-*/; do
  for f in trajectory.csv reference.csv agent-9.log source.log monitor.log; do
    [ -s "$point/$f" ] || fail "$point$f missing"
  done
done
if command -v gnuplot >/dev/null; then
  [ -s "$work/$name/sweep.png" ] || fail "sweep.png missing"
fi

# --dim 2: the turn swept over the angle, each point a distributed planar run bit-identical to
# dsr-sim, the table the swarm's metrics of dsr-sim's own vector sweep.
"$root/launch/run.sh" --no-build --build-dir "$build" --runs-dir "$work" --name "$name-turn" \
  --graph grid:3x3 --dim 2 --profile turn --steps 200 --sweep turn-angle=30,90 --domain "$DSR_DOMAIN" \
  > "$work/out.log" 2>&1 || fail "run.sh --sweep turn-angle=... --dim 2 failed"
csv="$work/$name-turn/sweep.csv"
head -1 "$csv" | grep -q '^turn-angle,status,bit_identical,n,dim,gamma_bar,gamma,beta,settled,settling_steps,.*,heading_lag_steps,' ||
  fail "--dim 2 sweep.csv header: $(head -1 "$csv")"
[ "$(tail -n +2 "$csv" | awk -F, '$2 == "ok" && $3 == "yes"' | wc -l)" = 2 ] || fail "--dim 2: not 2 rows bit-identical"
"$build/sim/dsr-sim" --graph grid:3x3 --dim 2 --profile turn --steps 200 --sweep turn-angle=30,90 \
  --sweep-csv "$work/turn-ref.csv" >/dev/null 2>&1
[ "$(cut -d, -f4- "$csv")" = "$(cut -d, -f3- "$work/turn-ref.csv")" ] || fail "--dim 2: metrics differ from dsr-sim's sweep"

# A point that cannot run (gamma above gamma_bar) is a row with the reason; the others run.
"$root/launch/run.sh" --no-build --build-dir "$build" --runs-dir "$work" --name "$name-bad" --no-plots \
  --graph grid:2x2 --steps 100 --sweep gamma=0.1,5 --domain "$DSR_DOMAIN" > "$work/out.log" 2>&1 ||
  fail "run.sh --sweep with an unstable point failed"
sed -n 2p "$work/$name-bad/sweep.csv" | grep -q '^0.1,ok,yes,' || fail "gamma 0.1 row"
sed -n 3p "$work/$name-bad/sweep.csv" | grep -Eq '^5,"?--gamma 5 is not below the stability bound.*,-,' || fail "gamma 5 row"

# A malformed sweep: one line naming --sweep, status 2, no run started.
set +e
"$root/launch/run.sh" --no-build --build-dir "$build" --runs-dir "$work" --name "$name-malformed" \
  --sweep beta=0:1:0 > "$work/out.log" 2>&1
status=$?
set -e
[ "$status" = 2 ] || fail "malformed sweep: status $status, not 2"
grep -q "^dsr-sim: --sweep beta=0:1:0: the step is 0" "$work/out.log" || fail "malformed sweep message"
[ ! -e "$work/$name-malformed" ] || fail "a malformed sweep made a run directory"

dsr_expect_no_shm_left sweep_test "$shm_before" "$DSR_DOMAIN" || exit 1
echo "sweep_test: ok"
