#!/usr/bin/env bash
# Prints, one per line, the /dev/shm entries that are not in the list read from stdin (the entries
# before a run, one per line) and that no live process maps or holds open: what killed processes
# left, never a segment of a run going on beside. The same rule as SharedMemoryLeftBehind in
# support/: Fast DDS opens a port's semaphore sem.<port>_mutex only while it uses it, so the
# semaphore counts as held while its port segment is; glibc's sem_open makes and removes a
# sem.XXXXXX of its own in passing, never left.
# Arguments, if any, are the DDS domains of the run: a Fast DDS port's entries of another domain
# (fastrtps_port<P>..., P = 7400 + 250 * domain + offset) are then not its (SharedMemoryLeftBy).
set -u
domains=" $* "
before=$(sort)
in_use=$({
  cat /proc/[0-9]*/maps 2>/dev/null | grep -o '/dev/shm/[^ ]*'
  for fd in /proc/[0-9]*/fd/*; do readlink "$fd"; done 2>/dev/null | grep '^/dev/shm/'
} | sed 's|^/dev/shm/||' | sort -u)
comm -13 <(echo "$before") <(ls /dev/shm | sort) | while read -r entry; do
  [ -n "$entry" ] || continue
  [[ "$entry" =~ ^sem\.[A-Za-z0-9]{6}$ ]] && continue
  if [ "$domains" != "  " ] && [[ "${entry#sem.}" =~ ^fastrtps_port([0-9]{4,5}) ]] &&
     [ "${BASH_REMATCH[1]}" -ge 7400 ] && [[ "$domains" != *" $(( (BASH_REMATCH[1] - 7400) / 250 )) "* ]]; then
    continue
  fi
  port=$entry
  case "$entry" in sem.*_mutex) port=${entry#sem.}; port=${port%_mutex} ;; esac
  grep -qxF -e "$entry" -e "$port" <<<"$in_use" || echo "$entry"
done
