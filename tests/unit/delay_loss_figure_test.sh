#!/usr/bin/env bash
# The generator of docs/figures/delay-loss: its model part on a few points (--model-only), the
# CSV's columns and rows, the unstable points shown (not settled) rather than hidden, the tuned
# beta computed per delay, and what the figure is about: at D = 1 the delay-tuned beta settles
# no slower than the standard law. Also the figure itself when gnuplot is there.
#   delay_loss_figure_test.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
src="$1" build="$2"
work=$(mktemp -d /tmp/dsr-delay-loss-test-XXXXXX)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

plot=--no-plot
command -v gnuplot >/dev/null && plot=""
"$src/launch/delay-loss.sh" --build-dir "$build" --model-only $plot --delays 0,1 --losses 0,0.2 --out "$work/fig" \
  2>"$work/err" || { cat "$work/err" >&2; fail "delay-loss.sh exited with status $?"; }
csv="$work/fig.csv"
[ "$(head -1 "$csv")" = "axis,x,law,beta,model_settled,model_settling_time,model_delta_star" ] ||
  fail "unexpected header: $(head -1 "$csv")"
[ "$(tail -n +2 "$csv" | wc -l)" = 12 ] || fail "expected 12 rows (2 delays and 2 losses, 3 laws each)"
for axis in delay-steps loss; do
  for law in 0 0.95 tuned; do
    [ "$(awk -F, -v a="$axis" -v l="$law" '$1 == a && $3 == l' "$csv" | wc -l)" = 2 ] || fail "$axis $law: not 2 rows"
  done
done
cell() { awk -F, -v a="$1" -v x="$2" -v l="$3" -v c="$4" 'NR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i; next }
  $1 == a && $2 == x && $3 == l { print $col[c] }' "$csv"; }
# beta 0.95 is unstable at D = 1 on this grid: run anyway and shown as never settling.
[ "$(cell delay-steps 1 0.95 model_settled)" = false ] || fail "beta 0.95 at D = 1 should not settle"
# The tuned beta is the point's own: different at D = 0 and D = 1, in (0, 1).
b0=$(cell delay-steps 0 tuned beta) b1=$(cell delay-steps 1 tuned beta)
awk -v a="$b0" -v b="$b1" 'BEGIN { exit !(a != b && b > 0 && b < 1) }' || fail "tuned beta $b0 at D = 0, $b1 at D = 1"
[ "$(cell delay-steps 1 tuned model_settled)" = true ] || fail "the tuned beta does not settle at D = 1"
ts_tuned=$(cell delay-steps 1 tuned model_settling_time) ts_standard=$(cell delay-steps 1 0 model_settling_time)
awk -v t="$ts_tuned" -v s="$ts_standard" 'BEGIN { exit !(t <= s) }' ||
  fail "at D = 1 the tuned beta settles in $ts_tuned s, the standard law in $ts_standard s"
if [ -z "$plot" ]; then
  [ -s "$work/fig.png" ] && [ -s "$work/fig.gp" ] && [ -s "$work/fig.dat" ] || fail "no figure"
  [ "$(grep -c '^# ' "$work/fig.dat")" = 6 ] || fail "fig.dat: expected 6 blocks (2 axes, 3 laws)"
fi
echo "ok: D = 1: tuned beta $b1 settles in $ts_tuned s, the standard law in $ts_standard s"
