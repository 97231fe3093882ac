#!/usr/bin/env bash
# Every program's --version, as built: "<program> <project version> (Fast DDS <version>)", the
# versions CMake found (the project() call, find_package(fastrtps)); dsr-sim, which does not use
# DDS, "dsr-sim <project version>". Exit 0 and nothing on stderr.
#   version_test.sh PROJECT_VERSION FASTDDS_VERSION dsr-sim=PATH dsr-agent=PATH ...
set -euo pipefail
version="$1" fastdds="$2"
shift 2
failed=0
for pair in "$@"; do
  name="${pair%%=*}" path="${pair#*=}"
  expected="$name $version (Fast DDS $fastdds)"
  [ "$name" = dsr-sim ] && expected="dsr-sim $version"
  err=$(mktemp)
  out=$("$path" --version 2>"$err") || { echo "version_test: $name --version exited $?" >&2; failed=1; }
  if [ "$out" != "$expected" ]; then
    echo "version_test: $name --version printed '$out', expected '$expected'" >&2
    failed=1
  fi
  [ ! -s "$err" ] || { echo "version_test: $name --version wrote on stderr: $(cat "$err")" >&2; failed=1; }
  rm -f "$err"
done
[ "$failed" = 0 ] && echo "version_test: $# programs ok"
exit "$failed"
