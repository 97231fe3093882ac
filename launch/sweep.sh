#!/usr/bin/env bash
# launch/run.sh --sweep NAME=LIST [--sweep NAME=LIST]: every point of the sweep run by the real
# distributed network (launch/run.sh, one run each), checked bit for bit against dsr-sim. The run
# directory runs/<name>/ holds sweep.csv (dsr-sim's sweep table with a bit_identical column),
# sweep.png (with sweep.dat and sweep.gp), points.tsv and points/<point>/ (each run's logs, CSV
# and figures) with points/<point>.log (what run.sh printed). Called by launch/run.sh:
#   sweep.sh --run RUN_SH --sim DSR_SIM --runs-dir DIR --name NAME [--build-dir DIR] [--no-reference]
#            [--no-plots] -- OPTIONS
set -euo pipefail

run_sh="" sim="" build="" runs="" name="" reference=1 plots=1
while [ $# -gt 0 ]; do
  case "$1" in
    --run) run_sh="$2"; shift 2 ;;
    --sim) sim="$2"; shift 2 ;;
    --build-dir) build="$2"; shift 2 ;;
    --runs-dir) runs="$2"; shift 2 ;;
    --name) name="$2"; shift 2 ;;
    --no-reference) reference=0; shift ;;
    --no-plots) plots=0; shift ;;
    --) shift; break ;;
    *) echo "sweep.sh: unknown option $1 (it is called by launch/run.sh)" >&2; exit 2 ;;
  esac
done
pass=("$@")
dir="$runs/$name"

# The options every point shares: the command line's without the sweep and without the swept
# options, which each point sets itself (an option given twice is refused).
base_options() {
  local swept=" $1 " i a
  for ((i = 0; i < ${#pass[@]}; ++i)); do
    a="${pass[$i]}"
    case "$a" in
      --sweep=*) continue ;;
      --sweep) ((++i)); continue ;;
    esac
    case "$a" in
      --?*) case "$swept" in *" ${a%%=*} "*) [ "$a" = "${a%%=*}" ] && ((++i)); continue ;; esac ;;
    esac
    printf '%s\0' "$a"
  done
}

# A run directory's name for a point: its number and its options, e.g. point-02-beta-0.5.
point_name() {
  local index="$1"; shift
  local label
  label=$(printf '%s-' "$@" | sed 's/^--//; s/-\{0,1\}--/-/g; s/-$//; s/[^A-Za-z0-9_.-]/_/g')
  printf 'point-%02d-%s' "$index" "$label"
}

# Runs one point with launch/run.sh; prints its bit_identical value: yes, no (the trajectories
# differ), failed (the run did not complete) or not compared (--no-reference).
run_point() {
  local point="$1"; shift
  local flags=(--no-sweep --no-build --runs-dir "$dir/points" --name "$point")
  [ -n "$build" ] && flags+=(--build-dir "$build")
  [ "$reference" = 0 ] && flags+=(--no-reference)
  [ "$plots" = 0 ] && flags+=(--no-plots)
  if "$run_sh" "${flags[@]}" "${base[@]}" "$@" >"$dir/points/$point.log" 2>&1; then
    if [ "$reference" = 0 ]; then echo "not compared"
    elif grep -q "bit-identical to dsr-sim" "$dir/points/$point.log"; then echo yes
    else echo "not compared"; fi  # real time: not meant to equal the lockstep bits
  elif grep -q "DIFFERS from dsr-sim" "$dir/points/$point.log"; then echo no
  else echo failed; fi
}

mkdir -p "$dir/points"
printf '%q ' "$run_sh" "${pass[@]}" > "$dir/command.txt"; echo >> "$dir/command.txt"
"$sim" "${pass[@]}" --sweep-points > "$dir/points.tsv" || exit 2
swept=$(awk -F'\t' 'NR == 1 { for (i = 3; i <= NF; i += 2) printf "%s ", $i }' "$dir/points.tsv")
base=()
while IFS= read -r -d '' a; do base+=("$a"); done < <(base_options "$swept")

count=$(wc -l < "$dir/points.tsv")
echo "run.sh --sweep: $count points, each a distributed run checked against dsr-sim; output in $dir"
: > "$dir/bit_identical.txt"
failures=0
while IFS=$'\t' read -r -a fields <&3; do
  index="${fields[0]}" status="${fields[1]}" options=("${fields[@]:2}")
  point=$(point_name "$index" "${options[@]}")
  printf '\rrun.sh --sweep: point %s of %s: %s\033[K' "$index" "$count" "${options[*]}" >&2
  if [ "$status" != ok ]; then
    echo "-" >> "$dir/bit_identical.txt"  # dsr-sim's row says why it cannot run
    continue
  fi
  result=$(run_point "$point" "${options[@]}")
  echo "$result" >> "$dir/bit_identical.txt"
  case "$result" in
    yes|"not compared") ;;
    *) failures=$((failures + 1))
       printf '\rrun.sh --sweep: point %s (%s): %s; see %s\033[K\n' "$index" "${options[*]}" "$result" \
         "$dir/points/$point.log" >&2 ;;
  esac
done 3< "$dir/points.tsv"
printf '\rrun.sh --sweep: %s points run\033[K\n' "$count" >&2

table=(--sweep-column "bit_identical=$dir/bit_identical.txt" --sweep-csv "$dir/sweep.csv")
# A vector run's sweep (--dim 2|3) is a table of the swarm's metrics: no settling figure.
dim=$("$sim" "${base[@]}" --print-dim) || exit 2
[ "$plots" = 1 ] && [ "$dim" = 1 ] && command -v gnuplot >/dev/null && table+=(--sweep-plot "$dir/sweep.png")
"$sim" "${pass[@]}" "${table[@]}" 2>/dev/null | tee "$dir/sweep.txt"
identical=$(grep -cx yes "$dir/bit_identical.txt" || true)
echo "run.sh --sweep: $identical of $count points bit-identical to dsr-sim; results in $dir (sweep.csv$([ -f "$dir/sweep.png" ] && echo ", sweep.png"), points/)"
[ "$failures" = 0 ] || { echo "run.sh --sweep: $failures points failed or differ from dsr-sim" >&2; exit 1; }
