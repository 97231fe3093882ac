#!/usr/bin/env bash
# Installs the dependencies, builds everything with the tests, and runs them all through ctest
# (labels: unit, integration), then runs the ThreadSanitizer job (scripts/test-tsan.sh: a clang
# build with -fsanitize=thread and -Werror=thread-safety; skipped when DSR_SKIP_TSAN is set) and
# fuzzes the parsers for 60 s each (fuzz/run.sh; skipped when DSR_SKIP_FUZZ is set). Extra
# arguments go to ctest, e.g. scripts/test.sh -L unit
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build="${DSR_TEST_BUILD_DIR:-$root/build-test}"

"$root/scripts/install-deps.sh"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DBUILD_TESTING=ON >/dev/null
cmake --build "$build" -j "$(nproc)"
ctest --test-dir "$build" --output-on-failure -j "$(nproc)" "$@"
[ -n "${DSR_SKIP_TSAN:-}" ] || "$root/scripts/test-tsan.sh"
[ -n "${DSR_SKIP_FUZZ:-}" ] || "$root/fuzz/run.sh" 60
