# Sourced by the launch, bench and test scripts: what they share.
#
# dsr_lease_domain takes a DDS domain as tests/support/domain_lease.hpp does (the lowest free one
# of 1..232, an exclusive flock on /tmp/dsr-domains/<domain>.lock), so a script's runs share no
# domain with any test, benchmark or other script. It sets DSR_DOMAIN; the lock is held by file
# descriptor $dsr_lease_fd, which every process the script starts inherits: the domain is free
# again once the script and all of them have ended. Domain 0, the programs' default, is left to
# processes started by hand.
dsr_lease_domain() {
  local dir=/tmp/dsr-domains d file
  [ -d "$dir" ] || mkdir -m 1777 "$dir" 2>/dev/null || [ -d "$dir" ] || {
    echo "dsr_lease_domain: cannot make $dir" >&2; return 1; }
  for ((d = 1; d <= 232; d++)); do
    file="$dir/$d.lock"
    [ -e "$file" ] || (umask 022; : > "$file") 2>/dev/null
    { exec {dsr_lease_fd}<"$file"; } 2>/dev/null || continue  # braces: exec 2>/dev/null would stay
    if flock -n "$dsr_lease_fd"; then
      DSR_DOMAIN=$d
      return 0
    fi
    exec {dsr_lease_fd}<&-
  done
  echo "dsr_lease_domain: every DDS domain 1..232 is taken (lock files in $dir)" >&2
  return 1
}

dsr_lib_dir=$(dirname "${BASH_SOURCE[0]}")

# dsr_stop [--groups] [--grace S] ID...: ends processes the script started, by PID (never by
# name): TERM, up to S seconds (default 5) for them to go, then KILL for any still there. With
# --groups each ID is a process group the script started with setsid (its leader's PID), and the
# whole group is ended.
dsr_stop() {
  local groups=0 grace=5 alive=() p _ left
  while [ $# -gt 0 ]; do
    case "$1" in
      --groups) groups=1; shift ;;
      --grace) grace="$2"; shift 2 ;;
      *) break ;;
    esac
  done
  for p in "$@"; do
    [ "$groups" = 1 ] && p="-$p"
    kill -0 -- "$p" 2>/dev/null && alive+=("$p")
  done
  [ ${#alive[@]} -gt 0 ] || return 0
  kill -TERM -- "${alive[@]}" 2>/dev/null || true
  for _ in $(seq $((grace * 10))); do
    left=0
    for p in "${alive[@]}"; do kill -0 -- "$p" 2>/dev/null && left=1; done
    [ "$left" = 0 ] && return 0
    sleep 0.1  # polling for the processes to end, bounded by the grace
  done
  for p in "${alive[@]}"; do kill -KILL -- "$p" 2>/dev/null || true; done
}

# dsr_shm_listing: the sorted entries of /dev/shm, taken before a run: the BEFORE of
# dsr_remove_shm_left_behind and dsr_expect_no_shm_left.
dsr_shm_listing() { ls /dev/shm | sort; }

# dsr_expect_no_shm_left NAME BEFORE [DOMAIN...]: status 1 and one line "NAME: /dev/shm entries
# left: ..." when processes of the run (in DOMAIN..., if given) left entries in /dev/shm since
# BEFORE (shm-left-behind.sh), status 0 otherwise.
dsr_expect_no_shm_left() {
  local name=$1 before=$2 left
  shift 2
  left=$("$dsr_lib_dir/shm-left-behind.sh" "$@" <<<"$before")
  [ -z "$left" ] && return 0
  echo "$name: /dev/shm entries left: $left" >&2
  return 1
}

# dsr_remove_shm_left_behind BEFORE [DOMAIN...]: removes what killed processes of the run (in
# DOMAIN..., if given) left in /dev/shm since BEFORE, the sorted `ls /dev/shm` taken before it;
# never an entry a live process holds (shm-left-behind.sh).
dsr_remove_shm_left_behind() {
  local before=$1 entry
  shift
  "$dsr_lib_dir/shm-left-behind.sh" "$@" <<<"$before" | while read -r entry; do rm -f "/dev/shm/$entry"; done
}
