#!/usr/bin/env bash
# The install as a user makes it, from this build tree into a temporary prefix:
#  - cmake --install puts the programs, scripts, data, man pages, library, headers and the CMake
#    package where docs/install.md says, and nothing installed names the build or source tree
#    (ELF files read without their debug information, which names the sources by design) or
#    carries an RPATH into it;
#  - examples/controller, configured with only CMAKE_PREFIX_PATH=prefix, builds and runs the DSR
#    law bit-identical to dsr::Simulate, settling where the installed dsr-sim says; the package's
#    version rules hold; the dds component links;
#  - a 3x3 network of the installed dsr-source, 9 dsr-agent and dsr-monitor
#    (examples/network/run-3x3.sh), and the installed dsr-run from another directory with the
#    build tree off PATH, are bit-identical to the installed dsr-sim, and so is a run() of the
#    installed Python module; /dev/shm as before.
#   install_test.sh BUILD_DIR PROJECT_VERSION
set -euo pipefail
build=$(cd "$1" && pwd) version="$2"
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
source "$root/tests/support/domain_lease.sh"
dsr_lease_domain
work=$(mktemp -d /tmp/dsr-install-test.XXXXXX)
trap 'rm -rf "$work"' EXIT
prefix="$work/prefix"
fail() { echo "install_test: $*" >&2; exit 1; }
logged() {  # runs "$@" with its output in $work/$1.log, shown if it fails
  local log="$work/$1.log"; shift
  "$@" > "$log" 2>&1 || { cat "$log"; fail "failed: $*"; }
}

logged install cmake --install "$build" --prefix "$prefix"
for f in bin/dsr-sim bin/dsr-agent bin/dsr-source bin/dsr-monitor bin/dsr-bench bin/dsr-pingpong \
         bin/dsr-clock-floor bin/dsr-floor bin/dsr-run bin/dsr-plot bin/dsr-multihost bin/dsr-make-security \
         libexec/dsr-consensus/shm-left-behind.sh share/dsr-consensus/scenarios/paper-grid.ini \
         share/dsr-consensus/scenarios/directed.ini share/dsr-consensus/graphs/directed6.txt \
         share/dsr-consensus/profiles/shm-only.xml share/man/man1/dsr-agent.1.gz \
         share/man/man1/dsr-run.1.gz include/dsr/core/dsr_law.hpp include/dsr/core/version.hpp \
         include/dsr/dds/participant.hpp include/dsr/idl/dsr_messages.h; do
  [ -s "$prefix/$f" ] || fail "$f not installed"
done
for f in DsrConsensusConfig.cmake DsrConsensusConfigVersion.cmake DsrConsensusCoreTargets.cmake \
         DsrConsensusDdsTargets.cmake libdsr_core.a; do
  [ -n "$(find "$prefix" -name "$f")" ] || fail "$f not installed"
done

# Nothing installed names the build tree (inside the source tree here) or the source tree.
scan="$work/scan"
while IFS= read -r -d '' f; do
  case "$(head -c 4 "$f" | od -An -c | tr -d ' ')" in
    177ELF|'!<ar') objcopy --strip-debug "$f" "$scan" ;;  # programs and static libraries
    *) case "$f" in *.gz) zcat "$f" > "$scan" ;; *) cp "$f" "$scan" ;; esac ;;
  esac
  ! grep -qaF -e "$build" -e "$root" "$scan" || fail "${f#"$prefix"/} names $(grep -aoF -e "$build" -e "$root" "$scan" | head -1)"
done < <(find "$prefix" -type f -print0)
for f in "$prefix"/bin/*; do
  [ "$(head -c 4 "$f" | od -An -c | tr -d ' ')" = 177ELF ] || continue
  rpath=$(readelf -d "$f" | grep -E '\((RPATH|RUNPATH)\)' || true)
  [ -z "$rpath" ] || fail "${f#"$prefix"/} has an RPATH: $rpath"
done

# examples/controller against the prefix alone.
logged controller-configure cmake -S "$root/examples/controller" -B "$work/controller" \
  -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF -DCMAKE_BUILD_TYPE=Release
grep -q "DsrConsensus_DIR:PATH=$prefix/" "$work/controller/CMakeCache.txt" || fail "the controller did not find the installed package"
logged controller-build cmake --build "$work/controller"
"$work/controller/dsr-controller" 600 > "$work/controller.out" || { cat "$work/controller.out"; fail "dsr-controller failed"; }
grep -q "^DsrConsensus $version (package $version): 9 robots of grid:3x3" "$work/controller.out" || { cat "$work/controller.out"; fail "no version line"; }
grep -q "bit-identical to dsr::Simulate's" "$work/controller.out" || { cat "$work/controller.out"; fail "not bit-identical"; }
"$prefix/bin/dsr-sim" --graph grid:3x3 --steps 600 --metrics-json "$work/sim.json" > /dev/null
settling=$(awk '$1 == "\"settling_steps\":" { v = $2; sub(/,$/, "", v); print v }' "$work/sim.json")
grep -q "^settled within 2% of Zd = 0.02 m/s at k = $settling " "$work/controller.out" ||
  { cat "$work/controller.out"; fail "the controller's settling is not dsr-sim's k = $settling"; }

# The version rules (SameMajorVersion): 1.0 up to the installed version is found; the next major
# version, or a minor version newer than the installed one, is not.
IFS=. read -r major minor _ <<<"$version"
mkdir -p "$work/versions"
for ask in "1.0 found" "$version found" "$((major + 1)).0 not" "$major.$((minor + 1)) not"; do
  set -- $ask
  printf 'cmake_minimum_required(VERSION 3.16)\nproject(v LANGUAGES NONE)\nfind_package(DsrConsensus %s CONFIG QUIET)\nif(DsrConsensus_FOUND)\n  message(STATUS "DsrConsensus found")\nendif()\n' "$1" \
    > "$work/versions/CMakeLists.txt"
  rm -rf "$work/versions/build"
  got=not
  cmake -S "$work/versions" -B "$work/versions/build" -DCMAKE_PREFIX_PATH="$prefix" > "$work/versions.log"
  grep -q "^-- DsrConsensus found" "$work/versions.log" && got=found
  [ "$got" = "$2" ] || fail "find_package(DsrConsensus $1) with $version installed: $got, expected $2"
done

# The DDS layer's component.
logged dds-configure cmake -S "$root/tests/install/dds_component" -B "$work/dds" \
  -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF -DCMAKE_BUILD_TYPE=Release
logged dds-build cmake --build "$work/dds"
"$work/dds/uses-dds" | grep "^DsrConsensus::dds $version (Fast DDS [0-9.]*): .* state step 7$" > /dev/null || fail "uses-dds: $("$work/dds/uses-dds")"

# The installed programs as a network, twice: started by hand, and by the installed dsr-run.
shm_before=$(dsr_shm_listing)
logged network "$root/examples/network/run-3x3.sh" --prefix "$prefix" --domain "$DSR_DOMAIN" --steps 300 --out "$work/network"
grep -q "bit-identical to dsr-sim" "$work/network.log" || { cat "$work/network.log"; fail "run-3x3.sh: not bit-identical"; }
mkdir "$work/elsewhere"
(cd "$work/elsewhere" && logged dsr-run env PATH=/usr/bin:/bin "$prefix/bin/dsr-run" --name installed \
   --graph grid:3x3 --steps 300 --domain "$DSR_DOMAIN")
grep -q "bit-identical to dsr-sim" "$work/dsr-run.log" || { cat "$work/dsr-run.log"; fail "dsr-run: not bit-identical"; }
[ -s "$work/elsewhere/runs/installed/trajectory.csv" ] || fail "dsr-run: no runs/installed/ in the current directory"
if command -v gnuplot > /dev/null; then
  [ -s "$work/elsewhere/runs/installed/states.png" ] || fail "dsr-run: dsr-plot drew no states.png"
fi
# The Python module, where this build made it: Debian's python3 imports it from the prefix alone,
# simulates as dsr-sim does and runs the installed programs (docs/python.md).
if [ -n "$(find "$build/python" -name '_core*.so' 2>/dev/null)" ]; then
  (cd "$work/elsewhere" && logged python env PATH=/usr/bin:/bin PYTHONPATH="$prefix/lib/python3/dist-packages" \
     /usr/bin/python3 -c '
import sys
import dsr_consensus as dsr
assert dsr.__file__.startswith(sys.argv[1] + "/"), dsr.__file__
assert dsr.simulate("grid:5x5", beta=0.95, steps=2000).metrics["settling_steps"] == 151
r = dsr.run("grid:3x3", steps=300, domain=int(sys.argv[2]), runs_dir="python-runs")
assert r.bit_identical is True, r
' "$prefix" "$DSR_DOMAIN")
fi
[ "$("$prefix/bin/dsr-sim" --config "$prefix/share/dsr-consensus/scenarios/directed.ini" --print-agents)" = 6 ] ||
  fail "the installed directed.ini does not find its graph"
dsr_expect_no_shm_left install_test "$shm_before" "$DSR_DOMAIN" || exit 1
echo "install_test: ok"
