#!/usr/bin/env bash
# The network spread over several hosts, shown on one machine: every host is a network namespace
# with its own IP on a bridge (10.77.0.H/24) and its own /dev/shm. Every process gets the one
# file a real deployment gives them, a placement of the processes on hosts (runs/<name>/
# placement.txt; see docs/multihost.md): with graph discovery, the default, each announces itself
# to its peers' hosts at their fixed ports, so discovery grows with each agent's degree, not n.
# Host 1 runs the source and the monitor; the agents are split across the hosts in blocks. The
# trajectory is checked bit for bit against dsr-sim. Needs root (network namespaces).
#   launch/multihost.sh                       # the paper's 5x5 grid on 3 hosts
#   launch/multihost.sh --hosts 8 --graph grid:20x20 --steps 300
#   launch/multihost.sh --host-impair 2=loss=0.2,delay=5   # host 2's processes send through a bad link
# Own options: --hosts N (2..9, default 3), --host-impair H=SPEC (the processes of host H run
# with --impair SPEC; repeat per host), --name NAME, --runs-dir DIR, --build-dir DIR, --no-build,
# --quiet. Every other option goes to every program.
set -euo pipefail

here=$(cd "$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")" && pwd)  # through links: where the script is
self=$(readlink -f "${BASH_SOURCE[0]}")
# In the source tree the programs are built in build/; the installed copy
# (bin/dsr-multihost, written by cmake/install.cmake) says installed=1 and runs those beside it.
installed=0  # rewritten by the install
# The project's shell library (dsr_stop), for the roles inside the namespaces.
if [ "$installed" = 1 ]; then lib="$libexec/lib.sh"; else lib="$here/lib.sh"; fi

# --- Role 3: one host. Runs its share of the processes in the background, by PID. -------------
if [ "${DSR_MULTIHOST_ROLE:-}" = host ]; then
  : "${HOST:?}" "${DIR:?}" "${AGENT:?}" "${SOURCE:?}" "${MONITOR:?}"
  # shellcheck source=lib.sh
  . "$lib"
  mount -t tmpfs -o size=64m dsr-shm /dev/shm  # this host's own shared memory
  read -r -a common < "$DIR/common.args"
  read -r -a ids < "$DIR/host-$HOST/agents"
  hostdir="$DIR/host-$HOST"
  profile=(--placement "$DIR/placement.txt")
  # --host-impair: what this host's processes send goes through the impaired transport.
  [ -s "$hostdir/impair" ] && profile+=(--impair "$(cat "$hostdir/impair")")
  pids=()
  trap 'dsr_stop "${pids[@]}"; exit 143' TERM INT
  for i in "${ids[@]}"; do
    "$AGENT" --id "$i" "${common[@]}" "${profile[@]}" > "$hostdir/agent-$i.log" 2>&1 &
    pids+=($!)
  done
  monitor_pid=""
  if [ "$HOST" = 1 ]; then
    "$SOURCE" "${common[@]}" "${profile[@]}" > "$hostdir/source.log" 2>&1 &
    pids+=($!)
    quiet=(); [ "${QUIET:-0}" = 1 ] && quiet=(--quiet)
    "$MONITOR" "${common[@]}" "${profile[@]}" "${quiet[@]}" --csv "$DIR/trajectory.csv" \
      --metrics-json "$DIR/metrics.json" > >(tee "$hostdir/monitor.log") 2> "$hostdir/monitor.err" &
    monitor_pid=$!
    pids+=("$monitor_pid")
  fi
  # What this host's sockets are bound to, while its processes start and run: the test checks
  # it. Listed at every look, since a short run may be over before the look after its GO.
  : > "$hostdir/sockets.txt"
  for _ in $(seq 400); do
    ss -uanH >> "$hostdir/sockets.txt" 2>&1 || true
    grep -q ": GO " "$hostdir/agent-${ids[0]}.log" 2>/dev/null && break
    sleep 0.05  # polling a log, bounded at 20 s
  done
  ss -uanH >> "$hostdir/sockets.txt" 2>&1 || true
  ip -br -4 addr > "$hostdir/interfaces.txt" 2>&1 || true
  failed=0
  for p in "${pids[@]}"; do wait "$p" || failed=1; done
  [ -n "$(ls -A /dev/shm)" ] && echo "multihost.sh: host $HOST: /dev/shm not empty: $(ls /dev/shm)" >&2
  exit "$failed"
fi

# --- Role 2: the switch. A private network and mount namespace holding the bridge. ----------
if [ "${DSR_MULTIHOST_ROLE:-}" = switch ]; then
  : "${HOSTS:?}" "${DIR:?}"
  # shellcheck source=lib.sh
  . "$lib"
  mount --make-rprivate /
  mkdir -p /run/netns && mount -t tmpfs dsr-netns /run/netns  # these namespaces vanish with us
  ip link add br0 type bridge
  ip link set br0 up
  for h in $(seq "$HOSTS"); do
    ip netns add "host$h"
    ip link add "veth$h" type veth peer name eth0 netns "host$h"
    ip link set "veth$h" master br0 up
    ip -n "host$h" addr add "10.77.0.$h/24" dev eth0
    ip -n "host$h" link set eth0 up
    ip -n "host$h" link set lo up
  done
  hosts_pids=()
  trap 'dsr_stop --grace 15 "${hosts_pids[@]}"; exit 143' TERM INT
  for h in $(seq "$HOSTS"); do
    # A mount namespace per host, so each has its own /dev/shm.
    DSR_MULTIHOST_ROLE=host HOST=$h ip netns exec "host$h" unshare --mount -- "$self" &
    hosts_pids+=($!)
  done
  failed=0
  for h in $(seq "$HOSTS"); do
    wait "${hosts_pids[$((h - 1))]}" || { failed=1; echo "multihost.sh: host $h failed; logs in $DIR/host-$h" >&2; }
  done
  exit "$failed"
fi

# --- Role 1: the launcher, outside the namespaces. --------------------------------------------
if [ "$installed" = 1 ]; then
  root="" build="${DSR_BUILD_DIR:-}" runs="$PWD/runs"
else
  root=$(cd "$here/.." && pwd) build="${DSR_BUILD_DIR:-$root/build}" runs="$root/runs"
fi
name="multihost-$(date +%Y%m%d-%H%M%S)-$$"
hosts=3 do_build=1 quiet=0
pass=()
host_impair=()
while [ $# -gt 0 ]; do
  case "$1" in
    --hosts) hosts="$2"; shift 2 ;;
    --name) name="$2"; shift 2 ;;
    --runs-dir) runs="$2"; shift 2 ;;
    --build-dir) build="$2"; shift 2 ;;
    --no-build) do_build=0; shift ;;
    --quiet) quiet=1; shift ;;
    --host-impair) host_impair+=("$2"); shift 2 ;;
    -h|--help) sed -n '2,14p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    --dds-profile|--placement|--discovery|--discovery-port)
      echo "multihost.sh: $1 is set per host by this script" >&2; exit 2 ;;
    *) pass+=("$1"); shift ;;
  esac
done
case "$hosts" in [2-9]) ;; *) echo "multihost.sh: --hosts: expected 2..9, got '$hosts'" >&2; exit 2 ;; esac
case "$name" in *[!A-Za-z0-9_.-]*|"") echo "multihost.sh: --name: use [A-Za-z0-9_.-]" >&2; exit 2 ;; esac
declare -A impair_of=()
for item in "${host_impair[@]}"; do
  h=${item%%=*} spec=${item#*=}
  case "$h" in [1-9]) ;; *) echo "multihost.sh: --host-impair: expected H=SPEC with H in 1..$hosts, got '$item'" >&2; exit 2 ;; esac
  [ "$h" -le "$hosts" ] || { echo "multihost.sh: --host-impair $item: there are only $hosts hosts" >&2; exit 2; }
  [ -n "$spec" ] && [ "$spec" != "$item" ] ||
    { echo "multihost.sh: --host-impair: expected H=SPEC (SPEC as --impair takes it), got '$item'" >&2; exit 2; }
  case "$spec" in *[!A-Za-z0-9.,=]*) echo "multihost.sh: --host-impair $item: SPEC is KEY=VALUE,... (see --impair)" >&2; exit 2 ;; esac
  [ -z "${impair_of[$h]:-}" ] || { echo "multihost.sh: --host-impair: host $h given twice" >&2; exit 2; }
  impair_of[$h]=$spec
done
case " ${pass[*]:-} " in *" --impair"*)
  [ ${#impair_of[@]} = 0 ] || { echo "multihost.sh: --impair (every host) and --host-impair: use one" >&2; exit 2; } ;;
esac
if [ "$(id -u)" != 0 ] || ! unshare --net true 2>/dev/null; then
  echo "multihost.sh: needs root to create network namespaces" >&2
  exit 77
fi
case " ${pass[*]:-} " in *" --graph"*) ;; *) pass+=(--graph grid:5x5) ;; esac
for arg in "${pass[@]}"; do
  case "$arg" in *[[:space:]]*) echo "multihost.sh: options with spaces are not supported: '$arg'" >&2; exit 2 ;; esac
done

if [ "$do_build" = 1 ] && [ "$installed" = 0 ]; then
  "$root/scripts/install-deps.sh"
  [ -f "$build/CMakeCache.txt" ] ||
    cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DBUILD_TESTING=OFF >/dev/null
  cmake --build "$build" -j "$(nproc)" --target dsr-agent dsr-source dsr-monitor dsr-sim >/dev/null
fi
if [ -n "$build" ]; then
  sim="$build/sim/dsr-sim" agent="$build/agent/dsr-agent"
  source_bin="$build/source/dsr-source" monitor="$build/monitor/dsr-monitor"
else
  sim="$here/dsr-sim" agent="$here/dsr-agent" source_bin="$here/dsr-source" monitor="$here/dsr-monitor"
fi
n=$("$sim" "${pass[@]}" --print-agents) || exit 2
dir="$runs/$name"
mkdir -p "$dir"
echo "--run-id $name ${pass[*]}" > "$dir/common.args"

# Agents in contiguous blocks: host h gets ids (h-1)*n/hosts+1 .. h*n/hosts; host 1 the hubs too.
echo "# ADDRESS WHO... (launch/multihost.sh: $n agents on $hosts hosts)" > "$dir/placement.txt"
for h in $(seq "$hosts"); do
  first=$(((h - 1) * n / hosts + 1)) last=$((h * n / hosts))
  echo "10.77.0.$h $([ "$h" = 1 ] && echo "source monitor ")$first-$last" >> "$dir/placement.txt"
  mkdir -p "$dir/host-$h"
  echo $(seq "$first" "$last") > "$dir/host-$h/agents"
  if [ -n "${impair_of[$h]:-}" ]; then echo "${impair_of[$h]}" > "$dir/host-$h/impair"; else rm -f "$dir/host-$h/impair"; fi
done
printf '%q ' "$0" "$@" > "$dir/command.txt"; echo >> "$dir/command.txt"

echo "multihost.sh: $n agents on $hosts hosts (10.77.0.1..$hosts), placed by $dir/placement.txt"
for h in $(seq "$hosts"); do
  echo "multihost.sh:   host $h: agents $(awk '{ print $1 ($NF != $1 ? ".." $NF : "") }' "$dir/host-$h/agents")$([ "$h" = 1 ] && echo " + source, monitor")$([ -n "${impair_of[$h]:-}" ] && echo "; sends with --impair ${impair_of[$h]}")"
done
set +e
DSR_MULTIHOST_ROLE=switch HOSTS=$hosts DIR=$dir AGENT=$agent SOURCE=$source_bin MONITOR=$monitor QUIET=$quiet unshare --mount --net -- "$self" &
switch=$!
trap 'kill -TERM "$switch" 2>/dev/null; wait "$switch"; exit 130' INT TERM
wait "$switch"
status=$?
set -e
if [ "$status" != 0 ]; then
  echo "multihost.sh: the run failed; logs in $dir/host-*" >&2
  exit 1
fi
"$sim" "${pass[@]}" --csv "$dir/reference.csv" > "$dir/reference.log"
if cmp -s "$dir/trajectory.csv" "$dir/reference.csv"; then
  echo "multihost.sh: the trajectory over $hosts hosts is bit-identical to dsr-sim ($dir/reference.csv)"
else
  echo "multihost.sh: the trajectory DIFFERS from dsr-sim: $(cmp "$dir/trajectory.csv" "$dir/reference.csv" | head -1)" >&2
  exit 1
fi
