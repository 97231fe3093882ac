#!/usr/bin/env bash
# cpack -G DEB from this build tree: dsr-consensus holds the programs, scripts and man pages and
# depends on Fast DDS, Fast CDR, Boost.Program_options, gnuplot and Graphviz; dsr-consensus-dev
# holds the headers, the library and the CMake package. Unpacked in a scratch root (dpkg-deb -x),
# the programs run from there, every program has a man page that opens with man -l, and nothing
# names the build or source tree (the package's files are stripped).
#   package_test.sh BUILD_DIR PROJECT_VERSION
set -euo pipefail
build=$(cd "$1" && pwd) version="$2"
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
work=$(mktemp -d /tmp/dsr-package-test.XXXXXX)
trap 'rm -rf "$work"' EXIT
fail() { echo "package_test: $*" >&2; exit 1; }

cpack -G DEB --config "$build/CPackConfig.cmake" -B "$work/packages" > "$work/cpack.log" 2>&1 ||
  { cat "$work/cpack.log"; fail "cpack failed"; }
arch=$(dpkg --print-architecture)
deb="$work/packages/dsr-consensus_${version}_$arch.deb"
dev="$work/packages/dsr-consensus-dev_${version}_$arch.deb"
[ -s "$deb" ] && [ -s "$dev" ] || fail "no $(basename "$deb") and $(basename "$dev"): $(ls "$work/packages")"

dpkg-deb -c "$deb" > "$work/contents.txt"
for f in usr/bin/dsr-agent usr/bin/dsr-source usr/bin/dsr-monitor usr/bin/dsr-sim usr/bin/dsr-bench \
         usr/bin/dsr-run usr/bin/dsr-plot usr/bin/dsr-make-security usr/share/man/man1/dsr-agent.1.gz \
         usr/share/dsr-consensus/scenarios/paper-grid.ini; do
  grep -q " \./$f\$" "$work/contents.txt" || { cat "$work/contents.txt"; fail "$f not in $(basename "$deb")"; }
done
depends=$(dpkg-deb -f "$deb" Depends)
for package in libfastrtps2.9 libfastcdr1 libboost-program-options1.74.0 gnuplot graphviz; do
  grep -q "\b$package\b" <<<"$depends" || fail "Depends has no $package: $depends"
done
grep -q " \./usr/include/dsr/core/dsr_law.hpp\$" <<<"$(dpkg-deb -c "$dev")" || fail "no dsr_law.hpp in $(basename "$dev")"
grep -q "/cmake/DsrConsensus/DsrConsensusConfig.cmake\$" <<<"$(dpkg-deb -c "$dev")" || fail "no DsrConsensusConfig.cmake in $(basename "$dev")"
grep -q "libeigen3-dev" <<<"$(dpkg-deb -f "$dev" Depends)" || fail "$(basename "$dev") does not depend on libeigen3-dev"

scratch="$work/root"
dpkg-deb -x "$deb" "$scratch"
dpkg-deb -x "$dev" "$scratch"
"$scratch/usr/bin/dsr-sim" --paper > "$work/paper.md" || fail "dsr-sim --paper failed"
grep -q "^|" "$work/paper.md" || { cat "$work/paper.md"; fail "dsr-sim --paper printed no table"; }
[ "$("$scratch/usr/bin/dsr-agent" --version)" = "dsr-agent $version (Fast DDS $(dpkg-query -W -f='${Version}' libfastrtps2.9 | sed 's/[+~-].*//'))" ] ||
  fail "dsr-agent --version: $("$scratch/usr/bin/dsr-agent" --version)"
# The Python module, where this build made it: in Debian's dist-packages, importable from there.
if [ -n "$(find "$build/python" -name '_core*.so' 2>/dev/null)" ]; then
  grep -q " \./usr/lib/python3/dist-packages/dsr_consensus/__init__.py\$" "$work/contents.txt" ||
    fail "no dsr_consensus in $(basename "$deb")"
  PYTHONPATH="$scratch/usr/lib/python3/dist-packages" /usr/bin/python3 -c \
    'import dsr_consensus as d; assert d.simulate("grid:5x5", steps=2000).metrics["settling_steps"] == 151' ||
    fail "dsr_consensus from $(basename "$deb") does not import and simulate"
fi
pages=0
for page in "$scratch"/usr/share/man/man1/*.1.gz; do
  name=$(basename "$page" .1.gz)
  [ -x "$scratch/usr/bin/$name" ] || fail "man page $name.1 of no program"
  text=$(MANWIDTH=100 man -l "$page" 2>"$work/man.err") || fail "man -l $name.1 failed: $(cat "$work/man.err")"
  grep -q "^NAME" <<<"$text" && grep -q "^ *$name - " <<<"$text" && grep -q "^DESCRIPTION" <<<"$text" ||
    { echo "$text" | head -20; fail "man -l $name.1: no NAME, no '$name - ...', or no DESCRIPTION"; }
  pages=$((pages + 1))
done
for program in "$scratch"/usr/bin/*; do
  [ -s "$scratch/usr/share/man/man1/$(basename "$program").1.gz" ] || fail "no man page for $(basename "$program")"
done
while IFS= read -r -d '' f; do
  if case "$f" in *.gz) zcat "$f" ;; *) cat "$f" ;; esac | grep -aF -e "$build" -e "$root" > /dev/null; then
    fail "${f#"$scratch"/} names the build or source tree"
  fi
done < <(find "$scratch" -type f -print0)
echo "package_test: ok ($(basename "$deb"), $(basename "$dev"), $pages man pages; Depends: $depends)"
