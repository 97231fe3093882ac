#!/usr/bin/env bash
# The paper's network as real processes: one dsr-agent per agent, dsr-source, dsr-monitor.
# Builds if needed (in the source tree), shows the monitor's live readout, writes runs/<name>/
# and checks the run against the reference simulator. Every other option goes to every program:
#   launch/run.sh --beta 0 --steps 2000
#   launch/run.sh --graph my-network.txt --profile ramp --name my-run
#   launch/run.sh --compare          # the same network without DSR, with DSR, with the tuned beta
#   launch/run.sh --sweep beta=0,0.5,0.95   # a distributed run per point (launch/sweep.sh)
# Own options: --name NAME, --runs-dir DIR, --build-dir DIR, --no-build, --no-reference,
# --compare, --no-plots, --no-sweep (ignore a sweep of --config: one point of launch/sweep.sh).
# Installed (dsr-run), it runs the installed programs and builds nothing (--build-dir DIR: that
# build tree's instead); runs/ is then made in the current directory.
set -euo pipefail

here=$(cd "$(dirname "$(readlink -f "${BASH_SOURCE[0]}")")" && pwd)  # through links: where the script is
# In the source tree the programs are built in build/; the installed copy
# (bin/dsr-run, written by cmake/install.cmake) says installed=1 and runs the programs beside it.
installed=0  # rewritten by the install
if [ "$installed" = 1 ]; then
  root="" build="${DSR_BUILD_DIR:-}" runs="$PWD/runs"
  plot="$here/dsr-plot" sweep_script="$libexec/sweep.sh"
  lib="$libexec/lib.sh" swarm_plot="$libexec/swarm-plot.sh"
else
  root=$(cd "$here/.." && pwd) build="${DSR_BUILD_DIR:-$root/build}" runs="$root/runs"
  plot="$root/launch/plot.sh"
  sweep_script="$root/launch/sweep.sh" lib="$root/launch/lib.sh" swarm_plot="$root/launch/swarm-plot.sh"
fi
name="run-$(date +%Y%m%d-%H%M%S)-$$"
do_build=1
reference=1
compare=0
plots=1
sweep=1
pass=()
while [ $# -gt 0 ]; do
  case "$1" in
    --name) name="$2"; shift 2 ;;
    --runs-dir) runs="$2"; shift 2 ;;
    --build-dir) build="$2"; shift 2 ;;
    --no-build) do_build=0; shift ;;
    --no-reference) reference=0; shift ;;
    --compare) compare=1; shift ;;
    --no-plots) plots=0; shift ;;
    --no-sweep) sweep=0; shift ;;
    -h|--help) sed -n '2,11p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) pass+=("$1"); shift ;;
  esac
done
case "$name" in *[!A-Za-z0-9_.-]*|"") echo "run.sh: --name: use [A-Za-z0-9_.-]" >&2; exit 2 ;; esac

if [ "$do_build" = 1 ] && [ "$installed" = 0 ]; then
  "$root/scripts/install-deps.sh"
  if [ ! -f "$build/CMakeCache.txt" ]; then
    cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DBUILD_TESTING=OFF >/dev/null
  fi
  cmake --build "$build" -j "$(nproc)" --target dsr-agent dsr-source dsr-monitor dsr-sim >/dev/null
fi
if [ -n "$build" ]; then
  sim="$build/sim/dsr-sim" agent="$build/agent/dsr-agent"
  source_bin="$build/source/dsr-source" monitor="$build/monitor/dsr-monitor"
else
  sim="$here/dsr-sim" agent="$here/dsr-agent" source_bin="$here/dsr-source" monitor="$here/dsr-monitor"
fi
# dsr-sim's options: the programs', and, for one point of a sweep, no sweep from --config.
sim_args=("${pass[@]}")
[ "$sweep" = 0 ] && sim_args+=(--sweep none)

if [ "$sweep" = 1 ]; then
  # --sweep (or a sweep in --config): a run per point, each checked as a single run is.
  points=$("$sim" "${pass[@]}" --sweep-points) || exit 2
  if [ -n "$points" ] && [ "$compare" = 1 ]; then
    echo "run.sh: --compare runs three laws of one scenario; it does not take a sweep" >&2; exit 2
  fi
  if [ -n "$points" ]; then
    own=(--run "$(readlink -f "${BASH_SOURCE[0]}")" --sim "$sim" --runs-dir "$runs" --name "$name")
    [ -n "$build" ] && own+=(--build-dir "$build")
    [ "$reference" = 0 ] && own+=(--no-reference)
    [ "$plots" = 0 ] && own+=(--no-plots)
    exec "$sweep_script" "${own[@]}" -- "${pass[@]}"
  fi
fi

if [ "$compare" = 1 ]; then
  # Three runs of the same network: the standard law, DSR with the chosen beta (default 0.95),
  # and DSR with the beta that minimises the spectral radius (dsr-sim --tune).
  others=() beta=0.95
  for ((i = 0; i < ${#pass[@]}; ++i)); do
    if [ "${pass[$i]}" = --beta ]; then beta="${pass[$((i + 1))]}"; ((++i)); else others+=("${pass[$i]}"); fi
  done
  # Tuned at beta 0, which every delay leaves stable: the best beta does not depend on the chosen one.
  # A vector run is tuned as its scalar law (the same law per component): without its --dim,
  # --zd, --profile, --turn-angle and --ramp-time.
  cmp_dim=$("$sim" "${others[@]}" --print-dim) || exit 2
  scalar=()
  for ((i = 0; i < ${#others[@]}; ++i)); do
    case "${others[$i]}" in
      --dim|--zd|--profile|--turn-angle|--ramp-time) [ "$cmp_dim" != 1 ] && { ((++i)); continue; } ;;
      --dim=*|--zd=*|--profile=*|--turn-angle=*|--ramp-time=*) [ "$cmp_dim" != 1 ] && continue ;;
    esac
    scalar+=("${others[$i]}")
  done
  tuned=$("$sim" "${scalar[@]}" --beta 0 --tune | awk '/best beta/ { sub(/.*beta /, ""); sub(/:.*/, ""); print; exit }')
  flags=(--no-build --runs-dir "$runs")
  [ -n "$build" ] && flags+=(--build-dir "$build")
  [ "$reference" = 0 ] && flags+=(--no-reference)
  [ "$plots" = 0 ] && flags+=(--no-plots)
  for variant in "standard 0" "dsr $beta" "tuned $tuned"; do
    set -- $variant
    echo "run.sh --compare: $1 law, beta = $2"
    "$0" "${flags[@]}" --name "$name-$1" "${others[@]}" --beta "$2" || exit 1
  done
  json() { awk -v key="\"$2\":" '$1 == key { v = $2; sub(/,$/, "", v); print v }' "$runs/$name-$1/metrics.json"; }
  echo
  if [ "$cmp_dim" != 1 ]; then
    # A vector run: the swarm's metrics of the three distributed runs, and its figure drawn from
    # their swarm.csv (each computed from the run's trajectory.csv: dsr-sim --swarm-from).
    echo "| law | beta | settling time T_s [s] | heading lag [steps] | turn radius, mean [m] | formation distortion, max [m] | distortion / standard |"
    echo "|---|---|---|---|---|---|---|"
    for law in standard dsr tuned; do
      awk -v law="$law" -v b="$(json $law beta)" -v ts="$(json $law settling_time)" -v s="$(json $law settled)" \
          -v lag="$(json $law heading_lag_steps)" -v al="$(json $law aligned)" -v r="$(json $law turn_radius_mean)" \
          -v d="$(json $law formation_distortion_max)" -v d0="$(json standard formation_distortion_max)" 'BEGIN {
        tss = s == "true" ? sprintf("%.4g", ts) : "not settled"
        lags = al == "true" ? lag : "not aligned"
        ratio = d0 > 0 ? d / d0 : 0
        printf "| %s | %.4g | %s | %s | %.4g | %.4g | %.3f |\n", law, b, tss, lags, r, d, ratio }'
    done
    if [ "$plots" = 1 ] && [ "$cmp_dim" = 2 ] && command -v gnuplot >/dev/null; then
      "$swarm_plot" "$runs/$name-compare.png" \
        "$name: ${others[*]} ($(date -u +%F), $(nproc) cores) (distributed, --dim 2)" \
        "$runs/$name-standard/swarm.csv" "$runs/$name-dsr/swarm.csv" "$beta" "$runs/$name-tuned/swarm.csv" "$tuned"
      echo "run.sh --compare: the swarm's paths, headings and distortion in $runs/$name-compare.png"
    elif [ "$plots" = 1 ] && [ "$cmp_dim" != 2 ]; then
      echo "run.sh --compare: --dim $cmp_dim: the swarm figure draws the plane (--dim 2); swarm.csv of each run beside"
    fi
    exit 0
  fi
  echo "| law | beta | settling time T_s [s] | Delta | Zd * Delta | Delta* [1/s] | T_s / standard | Delta* / standard |"
  echo "|---|---|---|---|---|---|---|---|"
  for law in standard dsr tuned; do
    awk -v law="$law" -v b="$(json $law beta)" -v ts="$(json $law settling_time)" -v d="$(json $law delta)" \
        -v dz="$(json $law delta_zd)" -v ds="$(json $law delta_star)" \
        -v ts0="$(json standard settling_time)" -v ds0="$(json standard delta_star)" 'BEGIN {
      ratio = (ts == "null" || ts0 == "null") ? "-" : sprintf("%.3f", ts / ts0)
      dratio = (ds == "null" || ds0 == "null") ? "-" : sprintf("%.3f", ds / ds0)
      tss = ts == "null" ? "not settled" : sprintf("%.4g", ts)
      dss = ds == "null" ? "-" : sprintf("%.4g", ds)
      printf "| %s | %.4g | %s | %.4g | %.4g | %s | %s | %s |\n", law, b, tss, d, dz, dss, ratio, dratio }'
  done
  if [ "$plots" = 1 ] && command -v gnuplot >/dev/null; then
    gnuplot <<GP
set terminal pngcairo size 1500,500 font "sans,10"
set output "$runs/$name-compare.png"
set datafile separator ","
set multiplot layout 1,3 title "the same network without DSR, with DSR, with the tuned beta"
set xlabel "time t [s]"
set ylabel "Z [m/s]"
set grid
$(for law in standard dsr tuned; do
  f="$runs/$name-$law/trajectory.csv"; n=$(head -1 "$f" | awk -F, '{print NF - 3}')
  echo "set title \"$law (beta $(json $law beta | awk '{ printf "%g", $1 }'))\""
  echo "plot for [i=4:$((n + 3))] \"$f\" every ::1 using 2:i with lines notitle, \"$f\" every ::1 using 2:3 with lines lw 3 dt 2 lc rgb \"black\" title \"Z_s\""
done)
unset multiplot
GP
    echo "run.sh --compare: side by side in $runs/$name-compare.png"
  fi
  exit 0
fi

# The scenario is validated once here, with one clear line, before any process starts.
n=$("$sim" "${sim_args[@]}" --print-agents) || exit 2
# A vector run (--dim 2|3) runs lockstep or real time, not --on-fault wait: refused here in one
# line, before any process starts, as each program would refuse it.
dim=$("$sim" "${sim_args[@]}" --print-dim) || exit 2
if [ "$dim" != 1 ]; then
  case " ${pass[*]:-} " in
    *" --on-fault wait "*|*" --on-fault=wait "*)
      echo "run.sh: --dim $dim: --on-fault wait (custody, --resume) runs --dim 1" >&2; exit 2 ;;
  esac
fi
dir="$runs/$name"
mkdir -p "$dir"
common=(--run-id "$name" "${pass[@]}")
# shellcheck source=lib.sh
. "$lib"
# A domain of its own unless one is given: no other run, test or benchmark of this host uses it.
domain_note=""
case " ${pass[*]:-} " in *" --domain "*|*" --domain="*) ;; *)
  dsr_lease_domain || exit 2
  common+=(--domain "$DSR_DOMAIN")
  domain_note=" in domain $DSR_DOMAIN" ;;
esac
printf '%q ' "$0" "$@" > "$dir/command.txt"; echo >> "$dir/command.txt"

pids=()
cleanup() {
  local status=$?
  trap - EXIT INT TERM
  dsr_stop "${pids[@]}"
  # What killed processes left in /dev/shm (a clean run leaves nothing; a run beside keeps its own).
  if [ -n "${shm_before+x}" ] && [ "$status" != 0 ]; then dsr_remove_shm_left_behind "$shm_before"; fi
  # A stopped or failed run keeps what the monitor recorded (its steps 0..K, marked incomplete in
  # metrics.json): draw the figures of what there is.
  if [ "$status" != 0 ] && [ -n "${dir:-}" ] && [ -f "$dir/trajectory.csv" ] &&
     [ "$(wc -l <"$dir/trajectory.csv")" -gt 2 ]; then
    echo "run.sh: kept the $(($(wc -l <"$dir/trajectory.csv") - 1)) steps recorded in $dir" >&2
    if [ "$plots" = 1 ] && command -v gnuplot >/dev/null; then
      "$sim" "${pass[@]}" --dot "$dir/network.dot" --print-agents >/dev/null 2>&1 || true
      "$plot" "$dir" "$name (stopped)" >/dev/null 2>&1 || true
    fi
  fi
  exit "$status"
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

shm_before=$(dsr_shm_listing)
launch_time=$(date +%s.%N)
# The source first: with --discovery server it is the run's discovery server.
"$source_bin" "${common[@]}" >"$dir/source.log" 2>&1 &
source_pid=$!
# Every agent a process of its own, forked by one dsr-agent: they share its loaded libraries.
"$agent" --ids all --log-dir "$dir" "${common[@]}" >"$dir/agents.log" 2>&1 &
agents_pid=$!
pids+=("$agents_pid" "$source_pid")
echo "run.sh: $n agents, the source and the monitor; run id $name$domain_note; output in $dir"
waiting=0
case " ${pass[*]} " in *" --on-fault wait "*|*" --on-fault=wait "*) waiting=1 ;; esac
if [ "$waiting" = 1 ]; then
  echo "run.sh: --on-fault wait: a lost agent I (its pid on the first line of $dir/agent-I.log)"
  echo "  pauses the run; to resume it, run (in $PWD):"
  echo "  $(printf '%q ' "$agent" --id I --resume "${common[@]}")"
fi
set +e
# In the background and waited for, so a signal to this script runs the cleanup at once. The tees
# ignore Ctrl-C: they must outlive the monitor, which writes what it recorded when it stops.
"$monitor" "${common[@]}" --launch-time "$launch_time" --csv "$dir/trajectory.csv" \
  --metrics-json "$dir/metrics.json" > >(trap '' INT; exec tee "$dir/monitor.log") \
  2> >(trap '' INT; exec tee "$dir/monitor.err" >&2) &
monitor_pid=$!
pids+=("$monitor_pid")
wait "$monitor_pid"
monitor_status=$?
failed=0
wait "$agents_pid"
agents_status=$?
# dsr-agent --ids names each agent that did not end with 0: "dsr-agent: agent I ended with status S".
while read -r _ _ i _ _ _ s; do
  if [ "$waiting" = 1 ] && [ "$s" = 137 ] && [ "$monitor_status" = 0 ]; then
    # Killed, and the run finished all the same: a process started with --resume took its place.
    echo "run.sh: agent $i was killed (SIGKILL); the run resumed it and finished" >&2
    continue
  fi
  failed=1
  echo "run.sh: agent $i exited with status $s: $(tail -n 1 "$dir/agent-$i.log")" >&2
done < <(grep -E '^dsr-agent: agent [0-9]+ ended with status [0-9]+$' "$dir/agents.log")
if [ "$agents_status" != 0 ] && ! grep -qE '^dsr-agent: agent [0-9]+ ended' "$dir/agents.log"; then
  failed=1
  echo "run.sh: the agents' dsr-agent exited with status $agents_status: $(tail -n 1 "$dir/agents.log")" >&2
fi
wait "$source_pid"
s=$?
if [ "$s" != 0 ]; then
  failed=1
  echo "run.sh: source exited with status $s: $(tail -n 1 "$dir/source.log")" >&2
fi
pids=()
set -e
if [ "$monitor_status" != 0 ] || [ "$failed" != 0 ]; then
  echo "run.sh: the run failed (monitor status $monitor_status); logs in $dir" >&2
  exit 1
fi

if [ "$reference" = 1 ]; then
  "$sim" "${sim_args[@]}" --csv "$dir/reference.csv" --metrics-json "$dir/reference.json" >"$dir/reference.log"
  if grep -q '"mode": "realtime"' "$dir/metrics.json"; then
    # Each agent used the newest inputs it had: not meant to equal the lockstep bits. The
    # monitor's summary puts its settling time and Delta* beside the lockstep ones.
    echo "run.sh: real time, so not compared bit for bit; the lockstep reference is $dir/reference.csv"
  elif cmp -s "$dir/trajectory.csv" "$dir/reference.csv"; then
    echo "run.sh: the distributed trajectory is bit-identical to dsr-sim ($dir/reference.csv)"
  else
    echo "run.sh: the distributed trajectory DIFFERS from dsr-sim: $(cmp "$dir/trajectory.csv" "$dir/reference.csv" | head -1)" >&2
    exit 1
  fi
fi
"$sim" "${sim_args[@]}" --dot "$dir/network.dot" --print-agents >/dev/null
if [ "$dim" != 1 ]; then
  # The swarm per step (distortion, headings, positions) of the recorded trajectory, for the
  # figure of --compare.
  "$sim" "${sim_args[@]}" --swarm-from "$dir/trajectory.csv" --swarm-csv "$dir/swarm.csv" >/dev/null
  echo "run.sh: --dim $dim: the swarm per step in $dir/swarm.csv (run.sh --compare --dim 2 draws the swarm figure)"
elif [ "$plots" = 1 ] && command -v gnuplot >/dev/null; then
  beta=$(awk '$1 == "\"beta\":" { v = $2; sub(/,$/, "", v); print v + 0 }' "$dir/metrics.json")
  "$plot" "$dir" "$name ($n agents, beta = $beta)" >/dev/null || echo "run.sh: plotting failed" >&2
fi
echo "run.sh: results in $dir (trajectory.csv, metrics.json, states.png, formation.png, network.png, logs)"
