#!/usr/bin/env bash
# ThreadSanitizer job (docs/concurrency.md): one clang build with -fsanitize=thread, which also
# compiles with -Werror=thread-safety (the annotated locking of sync/), then the unit and protocol
# tests and one grid:3x3 distributed run, whose child programs are the TSan-built ones. Any report,
# in a test or in a child, fails: halt_on_error=1 makes the process exit with status 66, and the
# tests assert every child's exit status. Usage: scripts/test-tsan.sh [GTEST_FILTER of the run]
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build="${DSR_TSAN_BUILD_DIR:-$root/build-tsan}"
run_filter="${1:-DistributedRun.ReliableStreamsGiveTheSameBits:DistributedRun.RealTimeModeRecordsEveryStepAndReportsLateness}"
started=$(date +%s)

unit=(dsr_sync_tests dsr_unit_tests dsr_option_tests dsr_rtps_datagram_tests dsr_port_claim_tests
      dsr_placement_tests dsr_cli_tests dsr_support_tests dsr_sweep_tests dsr_node_options_tests
      dsr_machine_host_tests
      dsr_protocol_agent_tests dsr_protocol_monitor_tests dsr_protocol_source_tests
      dsr_writer_thread_tests)

"$root/scripts/install-deps.sh"
CC=clang CXX=clang++ cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DBUILD_TESTING=ON -DDSR_SANITIZE=thread >/dev/null
# Only what runs below: the distributed test brings dsr-agent, dsr-source, dsr-monitor, dsr-sim.
cmake --build "$build" -j "$(nproc)" --target "${unit[@]}" dsr_integration_tests
built=$(date +%s)

# exitcode=66 is TSan's default, named so the logs say what a 66 is. Only Fast DDS's own frames
# are suppressed (tsan.supp says why, one by one).
export TSAN_OPTIONS="halt_on_error=1 exitcode=66 second_deadlock_stack=1 history_size=4 suppressions=$root/scripts/tsan.supp ${TSAN_OPTIONS:-}"
# clang 14's TSan refuses a randomized layout it does not expect ("FATAL: ThreadSanitizer:
# unexpected memory mapping", kernels with vm.mmap_rnd_bits above 28): without address space
# randomization every layout is the one it expects. The children inherit the personality.
norandom=()
if setarch "$(uname -m)" -R true 2>/dev/null; then norandom=(setarch "$(uname -m)" -R); fi

status=0
for test in "${unit[@]}"; do
  binary=$(find "$build/tests" -type f -name "$test" | head -1)
  log="$build/tsan-$test.log"
  if "${norandom[@]}" "$binary" --gtest_brief=1 >"$log" 2>&1; then
    echo "tsan: $test ok"
  else
    echo "tsan: $test FAILED ($log):"
    grep -a -A30 -m1 -E "WARNING: ThreadSanitizer|FAILED|FATAL" "$log" || tail -30 "$log"
    status=1
  fi
done
# The children's logs are in the test's directory, printed by the test when a child fails.
log="$build/tsan-dsr_integration_tests.log"
if "${norandom[@]}" "$build/tests/integration/dsr_integration_tests" --gtest_filter="$run_filter" >"$log" 2>&1; then
  echo "tsan: dsr_integration_tests ($run_filter) ok"
else
  echo "tsan: dsr_integration_tests ($run_filter) FAILED ($log):"
  grep -a -B2 -A40 -m1 -E "WARNING: ThreadSanitizer|Failure" "$log" || tail -40 "$log"
  status=1
fi
ended=$(date +%s)
echo "tsan: build $((built - started)) s, tests $((ended - built)) s"
exit $status
