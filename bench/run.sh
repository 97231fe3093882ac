#!/usr/bin/env bash
# The benchmark: builds in Release, runs the distributed scenarios, the one-hop ping-pong and,
# beside each grid, the same lockstep without middleware (dsr-floor), and prints one Markdown
# table. Extra arguments go to dsr-bench, e.g.
#   bench/run.sh --grids 5x5 --bench-steps 10000 --repeat 5
#   bench/run.sh --extra "--reliable"
#   bench/run.sh --peer-dir DIR    # DIR/run.sh STEPS, an external grid:5x5 lockstep printing its
#                                  # steps/s, run in the same rounds and set against ours
# --baseline REV (a git revision of this repository) builds REV in Release too, in a git worktree
# under the build directory (removed afterwards), and runs every row with both builds' programs,
# taking turns in every round, side by side with the ratio. This code against the commit before:
#   bench/run.sh --baseline HEAD~1
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build="${DSR_BENCH_BUILD_DIR:-$root/build-bench}"
baseline=""
args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --baseline)
      [ $# -ge 2 ] || { echo "bench/run.sh: --baseline needs a git revision" >&2; exit 2; }
      baseline=$2
      shift 2 ;;
    --baseline=*) baseline=${1#--baseline=}; shift ;;
    *) args+=("$1"); shift ;;
  esac
done
set -- "${args[@]}"
has_option() {  # whether dsr-bench's arguments already hold option $1
  local a
  for a in "${args[@]}"; do case "$a" in "$1" | "$1"=*) return 0 ;; esac; done
  return 1
}
if [ -n "$baseline" ]; then
  ! has_option --baseline-bin || { echo "bench/run.sh: --baseline and --baseline-bin: give one of them" >&2; exit 2; }
  baseline_commit=$(git -C "$root" rev-parse --verify --quiet "$baseline^{commit}") ||
    { echo "bench/run.sh: --baseline: '$baseline' is not a commit of $root" >&2; exit 2; }
fi
"$root/scripts/install-deps.sh"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DBUILD_TESTING=OFF >/dev/null
cmake --build "$build" -j "$(nproc)" --target dsr-bench >/dev/null
header="dsr-bench on $(nproc) cores, $(uname -r), $(date -u +%Y-%m-%d)"
if [ -n "$baseline" ]; then
  this=$(git -C "$root" rev-parse --short=7 HEAD)
  [ -z "$(git -C "$root" status --porcelain)" ] || this="$this-dirty"  # uncommitted changes built too
  short=$(git -C "$root" rev-parse --short=7 "$baseline_commit")
  tree="$build/baseline-$short"
  log="$build/baseline-$short.log"
  remove_tree() {
    git -C "$root" worktree remove --force "$tree" 2>/dev/null || { rm -rf "$tree"; git -C "$root" worktree prune; }
  }
  [ ! -e "$tree" ] || remove_tree  # left by a run that was killed
  trap remove_tree EXIT
  trap 'exit 130' INT
  trap 'exit 143' TERM
  # --force: also where a killed run's worktree is gone but still registered
  git -C "$root" worktree add --force --detach --quiet "$tree" "$baseline_commit"
  launcher=()
  if command -v ccache >/dev/null; then
    launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
    export CCACHE_BASEDIR="$tree"  # paths relative to the worktree: a rebuild of REV hits the cache
  fi
  echo "bench/run.sh: building --baseline $baseline ($short) in $tree" >&2
  { cmake -S "$tree" -B "$tree/build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DBUILD_TESTING=OFF \
      -DCMAKE_RUNTIME_OUTPUT_DIRECTORY="$tree/build/bin" "${launcher[@]}" &&
    cmake --build "$tree/build" -j "$(nproc)" --target dsr-agent dsr-source dsr-monitor dsr-sim; } >"$log" 2>&1 ||
    { tail -n 20 "$log" >&2; echo "bench/run.sh: building --baseline $baseline ($short) failed, log in $log" >&2; exit 1; }
  rm -f "$log"
  set -- --baseline-bin "$tree/build/bin" "$@"
  has_option --baseline-label || set -- --baseline-label "baseline $short" "$@"
  has_option --label || set -- --label "this build $this" "$@"
  header="$header, this build $this against baseline $short ($baseline)"
fi
echo "$header"
"$build/bench/dsr-bench" "$@"
