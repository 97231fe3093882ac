#!/usr/bin/env bash
# Runs a command in a new network namespace where only the loopback interface exists (and is up).
# Exit 77 (skipped) where namespaces cannot be made, e.g. without root.
set -u
if ! unshare --net true 2>/dev/null; then
  echo "in_netns.sh: cannot create a network namespace here (needs root): skipped" >&2
  exit 77
fi
exec unshare --net -- bash -c 'ip link set lo up && DSR_IN_NETNS=1 exec "$@"' in_netns "$@"
