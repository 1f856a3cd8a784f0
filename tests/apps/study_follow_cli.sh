#!/usr/bin/env bash
# uwbkit study follow-baseline | follow-bias | follow-repeats (thesis Figs 3.6-3.8), small runs:
# --help works; the seed is printed; CSVs (and PNGs when gnuplot is there) are written; the
# mean error falls from b = 0.1 to 0.2 to 0.5 m and NLLS beats LLS at b = 0.2 m (Fig. 3.6);
# NLLS's error grows with the uncompensated bias (Fig. 3.7); averaging N_rep = 25 fixes shrinks
# NLLS's R by more than 10x (Fig. 3.8); the output is identical with 1 and 2 threads; bad input
# (--trials 0, --threads 0, a bad distance range) exits 2 with a one-line error.
set -euo pipefail
uwbkit=$1; src=$2; work=$3
rm -rf "$work"; mkdir -p "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }
: "$src"

for s in follow-baseline follow-bias follow-repeats; do
  "$uwbkit" study "$s" --help > "$work/help" || fail "$s --help"
  grep -q -- "--trials" "$work/help" || fail "$s --help lacks --trials"
  grep -q -- "--threads" "$work/help" || fail "$s --help lacks --threads"
done

run() {  # run NAME OUTDIR THREADS [args...]
  local name=$1 out=$2 threads=$3; shift 3
  set +e
  "$uwbkit" study "$name" --seed 7 --quiet --threads "$threads" -o "$out" "$@" \
    > "$out.log" 2> "$out.err"; local rc=$?
  set -e
  [ $rc -eq 0 ] || { cat "$out.log" "$out.err" >&2; fail "$name exit $rc"; }
  grep -q "seed 7" "$out.log" || fail "$name: seed not printed"
}

run follow-baseline "$work/base2" 2 --trials 2600
run follow-baseline "$work/base1" 1 --trials 2600
run follow-bias "$work/bias" 2 --trials 400
run follow-repeats "$work/rep2" 2 --trials 300
run follow-repeats "$work/rep1" 1 --trials 300

for f in base2/follow_baseline.csv bias/follow_bias.csv bias/follow_bias_hist.csv \
         rep2/follow_repeats.csv rep2/follow_repeats_hist.csv; do
  [ -s "$work/$f" ] || fail "no $f"
done
if command -v gnuplot > /dev/null; then
  for f in base2/follow_baseline.png bias/follow_bias.png rep2/follow_repeats.png; do
    [ -s "$work/$f" ] || fail "no $f"
  done
fi

# Thread count does not change the output.
cmp "$work/base1/follow_baseline.csv" "$work/base2/follow_baseline.csv" \
  || fail "follow-baseline CSV differs between 1 and 2 threads"
cmp "$work/rep1/follow_repeats.csv" "$work/rep2/follow_repeats.csv" \
  || fail "follow-repeats CSV differs between 1 and 2 threads"
diff <(grep -v thread "$work/base1.log" | grep -v "^wrote") \
     <(grep -v thread "$work/base2.log" | grep -v "^wrote") > /dev/null \
  || fail "follow-baseline table differs between 1 and 2 threads"

python3 - "$work" <<'PY'
import csv, sys
w = sys.argv[1]
base = {(round(float(r["b_m"]), 4), r["method"]): float(r["mean_error_m"])
        for r in csv.DictReader(open(f"{w}/base2/follow_baseline.csv"))}
for b in (0.1, 0.2, 0.5):
    print(f"b = {b}: LLS {base[(b, 'LLS')]:.4f} m, NLLS {base[(b, 'NLLS')]:.4f} m")
for m in ("LLS", "NLLS"):
    assert base[(0.1, m)] > base[(0.2, m)] > base[(0.5, m)], f"{m} error does not fall with b"
assert base[(0.2, "NLLS")] < base[(0.2, "LLS")], "NLLS does not beat LLS at b = 0.2 m"
assert len(base) == 26, f"expected 13 baselines x 2 methods, got {len(base)}"

bias = {(float(r["bias_m"]), r["method"]): float(r["mean_error_m"])
        for r in csv.DictReader(open(f"{w}/bias/follow_bias.csv"))}
nl = [bias[(b, "NLLS")] for b in (0.0, 0.05, 0.1, 0.15, 0.2)]
print("bias NLLS", [f"{x:.4f}" for x in nl])
assert nl[0] < nl[2] < nl[4], "NLLS error does not grow with the bias"

rep = {(r["case"], r["n_rep"], r["method"]): r
       for r in csv.DictReader(open(f"{w}/rep2/follow_repeats.csv"))}
tr = lambda r: float(r["r_xx_m2"]) + float(r["r_yy_m2"])
one, many = tr(rep[("fig3.8", "1", "NLLS")]), tr(rep[("fig3.8", "25", "NLLS")])
print(f"trace R NLLS: N_rep 1 {one:.5f}, N_rep 25 {many:.5f} m^2, ratio {one / many:.1f}")
assert one / many > 10, "averaging 25 fixes did not shrink R"
assert 0.01 < one / 2 < 0.1, f"per-axis R {one / 2:.4f} m^2 far from the ~0.035 m^2 expected"
PY

bad() {  # bad ARGS...: exit 2 and one line on stderr
  set +e
  "$uwbkit" study "$@" > /dev/null 2> "$work/err"; local rc=$?
  set -e
  [ $rc -eq 2 ] || fail "'$*' exit $rc, expected 2"
  [ "$(wc -l < "$work/err")" -eq 1 ] || { cat "$work/err" >&2; fail "'$*': not one line"; }
  grep -q "error" "$work/err" || fail "'$*': no error message"
}
bad follow-baseline --trials 0
bad follow-baseline --trials 12
bad follow-bias --trials 0
bad follow-repeats --trials 1
bad follow-bias --threads 0
bad follow-repeats --distance-min 5 --distance-max 3
bad follow-tracking --runs 0
bad follow-tracking --duration 2

# Fig. 3.10: the closed loop over seeded runs; the same histogram on one thread and on two.
for th in 1 2; do
  "$uwbkit" study follow-tracking --runs 2 --duration 30 --seed 5 --threads $th -q \
    -o "$work/trk$th" > "$work/trk$th.out" || fail "follow-tracking --threads $th"
done
cmp -s "$work/trk1/follow_tracking_hist.csv" "$work/trk2/follow_tracking_hist.csv" \
  || fail "follow-tracking: thread count changed the histogram"
[ -s "$work/trk1/follow_tracking.png" ] || fail "follow-tracking: no PNG"
cat "$work/trk1.out"
python3 - "$work/trk1.out" <<'PY'
import sys
rows = {}
for l in open(sys.argv[1]):
    for name in ("scenario path", "walker (turn", "walker, --retreat"):
        if l.startswith(name):
            f = l.split("|")
            rows[name] = (float(f[3].split()[0]), float(f[4].split("/")[1]))
assert len(rows) == 3, rows
rmse, _ = rows["scenario path"]
assert rmse < 0.2, f"tracking RMSE {rmse} m on the scenario path"
_, p5 = rows["walker (turn"]
_, p5r = rows["walker, --retreat"]
assert p5r > p5, f"retreat did not keep the leader further away (p5 {p5r} vs {p5})"
print(f"follow-tracking: path RMSE {rmse:.3f} m; walker p5 distance {p5:.2f} -> {p5r:.2f} m with retreat")
PY
echo "study follow CLI: all checks passed"
