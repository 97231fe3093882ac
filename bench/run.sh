#!/usr/bin/env bash
# The benchmark: builds in Release, runs the distributed scenarios and the one-hop ping-pong,
# and prints one Markdown table. Extra arguments go to dsr-bench, e.g.
#   bench/run.sh --grids 5x5 --bench-steps 10000 --repeat 5
#   bench/run.sh --extra "--reliable"
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build="${DSR_BENCH_BUILD_DIR:-$root/build-bench}"
"$root/scripts/install-deps.sh"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DBUILD_TESTING=OFF >/dev/null
cmake --build "$build" -j "$(nproc)" --target dsr-bench >/dev/null
echo "dsr-bench on $(nproc) cores, $(uname -r), $(date -u +%Y-%m-%d)"
case " $* " in *" --cpu-affinity"*) ;; *) set -- --cpu-affinity auto "$@" ;; esac
"$build/bench/dsr-bench" "$@"
