#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (ASan + UBSan) and runs each for SECONDS (default 60)
# on a copy of its corpus, so the committed corpus never grows. Fails on any crash, hang or
# broken invariant, leaving the input in $build/artifacts. Usage: fuzz/run.sh [SECONDS [TARGET...]]
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build="${DSR_FUZZ_BUILD_DIR:-$root/build-fuzz}"
seconds="${1:-60}"
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] ||
  targets=(graph_file_fuzz graph_spec_fuzz profile_csv_fuzz trajectory_csv_fuzz config_ini_fuzz impair_spec_fuzz staleness_json_fuzz beta_schedule_fuzz)

"$root/scripts/install-deps.sh"
CC=clang CXX=clang++ cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DDSR_FUZZ=ON -DDSR_WITH_DDS=OFF -DBUILD_TESTING=OFF >/dev/null
cmake --build "$build" -j "$(nproc)" --target "${targets[@]}"

work="$build/run"
rm -rf "$work"
mkdir -p "$work" "$build/artifacts"
status=0
for target in "${targets[@]}"; do
  cp -r "$root/fuzz/corpus/$target" "$work/$target"
  dict=()
  [ -f "$root/fuzz/dict/$target.dict" ] && dict=(-dict="$root/fuzz/dict/$target.dict")
  log="$work/$target.log"
  if "$build/fuzz/$target" "$work/$target" "${dict[@]}" -max_total_time="$seconds" -timeout=10 \
      -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$build/artifacts/$target-" \
      >"$log" 2>&1; then
    result=ok
  else
    result=FAILED
    status=1
  fi
  done_line=$(grep -a -E '^#[0-9]+[[:space:]]+DONE' "$log" | tail -1 || true)
  execs=$(grep -a -oE 'stat::number_of_executed_units: [0-9]+' "$log" | grep -oE '[0-9]+$' || echo 0)
  rate=$(grep -a -oE 'stat::average_exec_per_sec: *[0-9]+' "$log" | grep -oE '[0-9]+$' || echo 0)
  cov=$(sed -nE 's/.*cov: ([0-9]+) ft: ([0-9]+) corp: ([0-9]+).*/cov \1, features \2, corpus \3/p' \
    <<<"$done_line")
  printf 'fuzz: %-20s %-6s %10s execs %7s exec/s  %s\n' "$target" "$result" "$execs" "$rate" \
    "${cov:-no coverage line}"
  if [ "$result" = FAILED ]; then
    grep -a -E -A3 'dsr fuzz:|ERROR: libFuzzer|runtime error|terminate called|SUMMARY' "$log" |
      head -20 >&2 || true
    echo "fuzz: $target: full log $log, inputs in $build/artifacts/" >&2
  fi
done
exit $status
