#!/usr/bin/env bash
# Installs the Debian 12 packages this project builds, tests and runs with.
# Used by both README quick-start commands and by .ci/run; a no-op when all are present.
set -euo pipefail

packages=(
  build-essential cmake ninja-build git pkg-config
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools
  libeigen3-dev libboost-program-options-dev libgtest-dev
  iproute2 procps util-linux
  gnuplot-nox graphviz
  clang libclang-rt-14-dev
  openssl libssl-dev  # libssl-dev: the security tests read certificates as Fast DDS does
  cyclonedds-dev cyclonedds-tools  # tests only: another DDS reading an --interop run (tests/interop)
  help2man man-db dpkg-dev  # man pages from --help, man -l, dpkg-shlibdeps for cpack -G DEB
  python3-dev pybind11-dev python3-pybind11 python3-numpy  # the Python module dsr_consensus (python/)
  python3-pytest python3-matplotlib  # its tests and examples
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0

sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
echo "install-deps: installing ${missing[*]}" >&2
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
