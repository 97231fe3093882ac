#!/usr/bin/env bash
# Another DDS implementation watching a run: a Cyclone DDS program (cyclone_probe.c) discovers a
# grid:3x3 --interop lockstep network, reads agent 5's states and the source's values and finds
# them bit-identical to dsr-sim's; a second one writes forged samples on state/3, which agents 2
# and 6 drop and count; the run's CSV equals dsr-sim's byte for byte and every process exits 0.
# Then the same under --ros2-names, and with --dim 2 (every component read); a process without --interop named by the fingerprint; the
# options that contradict --interop refused.
# Run by ctest inside tests/integration/in_netns.sh (a namespace with only `lo`).
set -euo pipefail
probe="$1" agent="$2" source_bin="$3" monitor="$4" sim="$5"
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
source "$root/tests/support/domain_lease.sh"
dsr_lease_domain
work=$(mktemp -d)
pids=()
cleanup() {  # SIGTERM first: a process killed outright leaves its shared-memory ports behind
  dsr_stop --groups --grace 10 "${pids[@]}"
  rm -rf "$work"
}
trap cleanup EXIT
fail() {  # the end of every log, then the reason
  local log
  for log in "$work"/*.log; do
    echo "--- ${log##*/}" >&2
    grep -v "^\(state agent\|source step\|  dsr-sim\)" "$log" | tail -n 4 >&2
  done
  echo "interop_test: $*" >&2
  exit 1
}
# Starts "$@" in a process group of its own, output to log $1. The run's programs go through
# `timeout` (the probes have --timeout): a hung process ends with 124 instead of outliving the test.
spawn() {
  local log="$1"; shift
  setsid "$@" > "$work/$log" 2>&1 &
  pids+=($!)
  eval "pid_${log//[-.]/_}=$!"
}
wait_for_text() {  # file text seconds
  local deadline=$((SECONDS + $3))
  until grep -q "$2" "$work/$1" 2>/dev/null; do
    [ $SECONDS -lt "$deadline" ] || { cat "$work/$1" >&2; fail "no '$2' in $1 after $3 s"; }
    sleep 0.1  # polling a log file, not synchronising processes
  done
}
exit_status() {  # waits for the process writing log $1; its exit status in $status
  local var="pid_${1//[-.]/_}"
  status=0
  wait "${!var}" || status=$?
}

steps=4000
scenario=(--graph grid:3x3 --steps "$steps")
"$sim" "${scenario[@]}" --csv "$work/sim.csv" > "$work/sim.log" 2>&1 || { cat "$work/sim.log"; fail "dsr-sim failed"; }

# Cyclone: loopback only, no multicast, every Fast DDS participant reached by unicast on
# 127.0.0.1. The run's participants hold RTPS ids 0..10 (source, agents 1..9, monitor) and send
# their announcements to ids 0..18 (dds/src/participant.cpp: the run's processes + 8), so the
# probes take fixed ids 12 and 13 inside that range, and announce themselves to ids 0..19
# (Cyclone announces to a peer without a port at the indices below MaxAutoParticipantIndex).
cyclone_config() {
  echo "<CycloneDDS><Domain id=\"any\"><General><Interfaces><NetworkInterface name=\"lo\"/></Interfaces>\
<AllowMulticast>false</AllowMulticast></General><Discovery><ParticipantIndex>$1</ParticipantIndex>\
<MaxAutoParticipantIndex>20</MaxAutoParticipantIndex><Peers><Peer address=\"127.0.0.1\"/></Peers></Discovery>\
</Domain></CycloneDDS>"
}

# One run: $1 a name, $2 the run id, $3 the state topic prefix, $4 the source topic, $5.. the
# extra options of the run's processes (and --ros2 for the probes when they include --ros2-names).
run_watched() {
  local name="$1" run="$2" state_prefix="$3" source_topic="$4"; shift 4
  local options=("$@") ros2=()
  case " ${options[*]} " in *" --ros2-names "*) ros2=(--ros2) ;; esac
  local common=("${scenario[@]}" --domain "$DSR_DOMAIN" --run-id "$run" "${options[@]}")
  CYCLONEDDS_URI=$(cyclone_config 12) spawn "$name-reader.log" "$probe" read --domain "$DSR_DOMAIN" --run-id "$run" \
    --state "${state_prefix}5" --agent 5 --source "$source_topic" --csv "$work/sim.csv" --until $((steps - 50)) \
    --timeout 120 "${ros2[@]}"
  CYCLONEDDS_URI=$(cyclone_config 13) spawn "$name-injector.log" "$probe" inject --domain "$DSR_DOMAIN" --run-id "$run" \
    --state "${state_prefix}3" --agent 3 --claim 5 --timeout 120 "${ros2[@]}"
  wait_for_text "$name-reader.log" "cyclone-probe: ready" 30
  wait_for_text "$name-injector.log" "cyclone-probe: ready" 30
  spawn "$name-source.log" timeout -k 5 120 "$source_bin" "${common[@]}"
  for id in 1 2 3 4 5 6 7 8 9; do spawn "$name-agent-$id.log" timeout -k 5 120 "$agent" --id "$id" "${common[@]}"; done
  spawn "$name-monitor.log" timeout -k 5 120 "$monitor" "${common[@]}" --quiet --csv "$work/$name.csv"
  for log in source agent-{1..9} monitor; do
    exit_status "$name-$log.log"
    [ "$status" = 0 ] || { cat "$work/$name-$log.log" >&2; fail "$name: $log exited with $status"; }
  done
  cmp -s "$work/$name.csv" "$work/sim.csv" || fail "$name: the run's CSV differs from dsr-sim's"
  exit_status "$name-reader.log"
  [ "$status" = 0 ] || { cat "$work/$name-reader.log" >&2; fail "$name: the Cyclone reader exited with $status"; }
  grep -q "^cyclone-probe: read [1-9][0-9]* states of agent 5 .* 0 differing from dsr-sim, 0 of another run$" \
    "$work/$name-reader.log" || { cat "$work/$name-reader.log" >&2; fail "$name: the reader's summary"; }
  grep "^cyclone-probe: \(topic\|read\|.* matched\)" "$work/$name-reader.log"
  grep -m1 "^state agent" "$work/$name-reader.log"
  grep -m1 "^source step" "$work/$name-reader.log"
  local pid_var="pid_${name//[-.]/_}_injector_log"
  kill -TERM "${!pid_var}"
  exit_status "$name-injector.log"
  [ "$status" = 0 ] || { cat "$work/$name-injector.log" >&2; fail "$name: the Cyclone injector exited with $status"; }
  grep "^cyclone-probe: followed" "$work/$name-injector.log"
  grep -q "injected [1-9][0-9]\{2,\}$" "$work/$name-injector.log" || fail "$name: fewer than 100 samples injected"
  # Agent 3's listeners in grid:3x3 are 2 and 6: each dropped and counted every kind.
  for id in 2 6; do
    local line
    line=$(grep "^agent $id: dropped [0-9]* bad sample" "$work/$name-agent-$id.log") ||
      { cat "$work/$name-agent-$id.log" >&2; fail "$name: agent $id counted no bad sample"; }
    for reason in "not finite" "too far ahead" "of another run" "naming another agent than its topic"; do
      [[ "$line" =~ [1-9][0-9]*\ $reason ]] || fail "$name: agent $id counted none $reason: $line"
    done
  done
  echo "interop_test: $name: bit-identical, read by Cyclone DDS, forged samples dropped"
}

# The run ids have '-', which Cyclone refuses in a topic name: --interop writes it '_'.
run="interop-$$"
run_watched plain "$run" "dsr/interop_$$/state/" "dsr/interop_$$/source" --interop
ros_run="interop-ros-$$"
ros_token="interop_ros_$$"
run_watched ros2 "$ros_run" "rt/dsr/$ros_token/state/agent_" "rt/dsr/$ros_token/source" --interop --ros2-names

# A vector state (--dim 2, the turn): Cyclone reads x in z, z_prev and zs and y in z_more,
# z_prev_more and zs_more, each bit-identical to dsr-sim's vector CSV.
steps=4000  # as long as the scalar runs: the injector must match before the run ends
scenario=(--graph grid:3x3 --steps "$steps" --dim 2 --profile turn)
"$sim" "${scenario[@]}" --csv "$work/sim.csv" > "$work/sim.log" 2>&1 || { cat "$work/sim.log"; fail "dsr-sim --dim 2 failed"; }
run_watched planar "interop-planar-$$" "dsr/interop_planar_$$/state/" "dsr/interop_planar_$$/source" --interop
steps=4000
scenario=(--graph grid:3x3 --steps "$steps")

# --interop is part of the fingerprint: agent 5 with the same layout by explicit options but
# without --interop (a run id without '-', so the topic names agree) is named by everyone, and
# every process stops non-zero before any step.
fp_run="interopfp$$"
fp=("${scenario[@]}" --domain "$DSR_DOMAIN" --run-id "$fp_run" --no-monitor)
spawn fp-source.log timeout -k 5 120 "$source_bin" "${fp[@]}" --interop
for id in 1 2 3 4 6 7 8 9; do spawn "fp-agent-$id.log" timeout -k 5 120 "$agent" --id "$id" "${fp[@]}" --interop; done
spawn fp-agent-5.log timeout -k 5 120 "$agent" --id 5 "${fp[@]}" --discovery simple --topics per-sender \
  --delivery transport
for log in source agent-{1..9}; do
  exit_status "fp-$log.log"
  [ "$status" != 0 ] || { cat "$work/fp-$log.log" >&2; fail "fingerprint: $log exited with 0"; }
  grep -q "agent 5 runs a different scenario" "$work/fp-$log.log" ||
    { cat "$work/fp-$log.log" >&2; fail "fingerprint: $log does not name agent 5"; }
  ! grep -q ": GO " "$work/fp-$log.log" || fail "fingerprint: $log saw GO"
done
echo "interop_test: a process without --interop is named by the fingerprint"

# Options that contradict --interop (or ROS 2's names), each refused in one line with status 2.
refused() {  # expected line, then the options
  local expected="$1"; shift
  local s=0
  "$agent" --id 1 --graph grid:3x3 --domain "$DSR_DOMAIN" "$@" > "$work/refused.log" 2>&1 || s=$?
  [ "$s" = 2 ] || { cat "$work/refused.log" >&2; fail "$* exited with $s, not 2"; }
  [ "$(cat "$work/refused.log")" = "dsr-agent: $expected" ] ||
    fail "$*: expected 'dsr-agent: $expected', got '$(cat "$work/refused.log")'"
}
refused "--discovery server: not with --interop (the discovery server is Fast DDS's own protocol); use --discovery simple" \
  --interop --discovery server
refused "--topics per-receiver: not with --interop (an agent's state would travel in its listeners' inboxes, not on a topic of its own); use --topics per-sender" \
  --interop --topics per-receiver
refused "--delivery data-sharing: not with --interop (Fast DDS's shared-memory pools, which no other DDS reads); use --delivery transport" \
  --interop --delivery data-sharing
refused "--transport shm: not with --interop (other DDS implementations need UDP); use --transport shm+udp or udp" \
  --interop --transport shm
refused "--run-id 2026-12-17: with --ros2-names its ROS 2 name '2026_12_17' starts with a digit, which ROS 2 names may not; start it with a letter and use single '-', '.' or '_'" \
  --ros2-names --run-id 2026-12-17
echo "interop_test: ok"
