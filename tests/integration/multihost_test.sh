#!/usr/bin/env bash
# launch/multihost.sh on the paper's grid over 3 namespace hosts, placed by one file: bit-identical
# to dsr-sim, every host's sockets bound to its own address only, the agents really split, no
# discovery server, nothing left in /dev/shm.
# Then again with host 2 sending through a lossy, delayed link (--host-impair): still bit-identical,
# and only host 2's processes impaired what they sent.
set -euo pipefail
build="$1"
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
source "$root/tests/support/domain_lease.sh"
dsr_lease_domain
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "multihost_test: $*" >&2; exit 1; }
shm_before=$(dsr_shm_listing)
name="multihost-test-$$"
set +e
"$root/launch/multihost.sh" --no-build --build-dir "$build" --runs-dir "$work" --name "$name" --quiet \
  --graph grid:5x5 --steps 600 --domain "$DSR_DOMAIN" > "$work/out.log" 2>&1
status=$?
set -e
[ "$status" = 77 ] && { cat "$work/out.log"; exit 77; }
[ "$status" = 0 ] || { cat "$work/out.log"; tail -n 3 "$work/$name"/host-*/*.log; fail "multihost.sh exited $status"; }
grep -q "bit-identical to dsr-sim" "$work/out.log" || { cat "$work/out.log"; fail "not compared"; }
agents=0
for h in 1 2 3; do
  d="$work/$name/host-$h"
  grep -q "10.77.0.$h/24" "$d/interfaces.txt" || fail "host $h has no address 10.77.0.$h: $(cat "$d/interfaces.txt")"
  [ -s "$d/sockets.txt" ] || fail "host $h: no socket list"
  # Column 4 of `ss -uanH` is the local address:port.
  others=$(awk -v ip="10.77.0.$h" '{ a = $4; sub(/:[0-9]+$/, "", a); if (a != ip) print a }' "$d/sockets.txt")
  [ -z "$others" ] || fail "host $h binds beyond 10.77.0.$h: $others"
  for f in "$d"/agent-*.log; do grep -q "GO" "$f" || fail "$f never started"; agents=$((agents + 1)); done
done
[ "$agents" = 25 ] || fail "$agents agent logs, expected 25"
grep -qx "10.77.0.1 source monitor 1-8" "$work/$name/placement.txt" ||
  fail "host 1 is not placed with the source, the monitor and agents 1-8: $(cat "$work/$name/placement.txt")"
! ls "$work/$name"/host-1/discovery-server.log 2>/dev/null || fail "a discovery server ran: graph discovery needs none"

name="multihost-impaired-$$"
set +e
"$root/launch/multihost.sh" --no-build --build-dir "$build" --runs-dir "$work" --name "$name" --quiet \
  --graph grid:5x5 --steps 300 --domain "$DSR_DOMAIN" --host-impair 2=loss=0.2,delay=2,jitter=1,seed=4 \
  --liveliness 3 > "$work/impaired.log" 2>&1  # a waiting agent's republishes lag on a busy machine
status=$?
set -e
[ "$status" = 0 ] || { cat "$work/impaired.log"; fail "multihost.sh --host-impair exited $status"; }
grep -q "bit-identical to dsr-sim" "$work/impaired.log" || { cat "$work/impaired.log"; fail "impaired run not compared"; }
for f in "$work/$name"/host-2/agent-*.log; do
  grep -Eq -- "--impair: [0-9]+ state datagrams to a destination: [1-9][0-9]* dropped" "$f" ||
    fail "$f: host 2 dropped nothing: $(grep -- --impair "$f")"
done
for f in "$work/$name"/host-[13]/*.log; do
  ! grep -q -- "--impair" "$f" || fail "$f: impaired, but only host 2 should be"
done
dsr_expect_no_shm_left "$(basename "$0")" "$shm_before" "$DSR_DOMAIN" || exit 1
echo "multihost_test: ok"
