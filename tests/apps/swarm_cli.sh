#!/usr/bin/env bash
# uwbkit study swarm-montecarlo (thesis Table 3.5) and uwbkit swarm (Figs 3.23-3.24), small runs:
# --help works; the seed is printed; CSVs (and PNGs when gnuplot is there) are written; in (a)
# a bias mu_eta moves the ground fix by mu_eta and the spread grows with sigma_eta; in (b)
# sigma_rho = 500 mm widens the errors; the figure-8 run's error sd is below 2 m and wider with
# noisier ranges; outputs are identical with 1 and 2 threads; bad input exits 2 with one line.
set -euo pipefail
uwbkit=$1; src=$2; work=$3
rm -rf "$work"; mkdir -p "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }
: "$src"

"$uwbkit" study swarm-montecarlo --help > "$work/help" || fail "study --help"
for o in --trials --seed --threads --out; do
  grep -q -- "$o" "$work/help" || fail "swarm-montecarlo --help lacks $o"
done
"$uwbkit" swarm --help > "$work/help2" || fail "swarm --help"
grep -q -- "--runs" "$work/help2" || fail "swarm --help lacks --runs"

for th in 1 2; do
  "$uwbkit" study swarm-montecarlo --trials 300 --seed 7 --threads $th -q -o "$work/mc$th" \
    > "$work/mc$th.log" 2> "$work/mc$th.err" || { cat "$work/mc$th.err" >&2; fail "study $th"; }
  "$uwbkit" swarm --runs 6 --epochs 60 --seed 7 --threads $th -q -o "$work/f8_$th" \
    > "$work/f8_$th.log" 2> "$work/f8_$th.err" || { cat "$work/f8_$th.err" >&2; fail "swarm $th"; }
done
grep -q "seed 7" "$work/mc1.log" || fail "study: seed not printed"
grep -q "seed 7" "$work/f8_1.log" || fail "swarm: seed not printed"
for f in mc1/swarm_montecarlo.csv f8_1/swarm_tracks.csv f8_1/swarm_hist.csv f8_1/summary.txt; do
  [ -s "$work/$f" ] || fail "no $f"
done
if command -v gnuplot > /dev/null; then
  for f in mc1/swarm_montecarlo.png f8_1/swarm.png; do [ -s "$work/$f" ] || fail "no $f"; done
fi
cmp "$work/mc1/swarm_montecarlo.csv" "$work/mc2/swarm_montecarlo.csv" \
  || fail "swarm-montecarlo CSV differs between 1 and 2 threads"
cmp "$work/f8_1/swarm_tracks.csv" "$work/f8_2/swarm_tracks.csv" \
  || fail "swarm tracks differ between 1 and 2 threads"

# A noisier run must widen the figure-8 error (a property that fails if noise is ignored).
"$uwbkit" swarm --runs 6 --epochs 60 --seed 7 -q --range-bias 0 --range-sigma 0.05 \
  -o "$work/f8_quiet" > "$work/f8_quiet.log" || fail "swarm low noise"

# The WAY start (ranges only, UAV 0's known turn) runs and stays within a few metres.
"$uwbkit" swarm --runs 4 --epochs 40 --seed 7 -q --way-start --range-bias 0 --range-sigma 0.1 \
  -o "$work/way" > "$work/way.log" || fail "swarm --way-start"
grep -q "median" "$work/way.log" || fail "swarm --way-start: no summary"
python3 - "$work/way.log" <<'PY'
import re, sys
m = re.search(r"median ([0-9.]+), p95 ([0-9.]+)", open(sys.argv[1]).read())
assert m and float(m.group(1)) < 1.0, m and m.group(0)
print(f"--way-start: median {m.group(1)} m, p95 {m.group(2)} m")
PY

python3 - "$work" <<'PY'
import csv, sys
w = sys.argv[1]
rows = list(csv.DictReader(open(f"{w}/mc1/swarm_montecarlo.csv")))
a = {(float(r["mu_mm"]), float(r["sigma_mm"])): r for r in rows if r["part"] == "a"}
assert len(a) == 12, len(a)
for s in (100, 300, 700, 1500):
    for mu in (500, 1000):
        for ax in ("x", "y"):
            d = float(a[(mu, s)][f"mean_{ax}_mm"]) - float(a[(0, s)][f"mean_{ax}_mm"])
            assert abs(d - mu) < 0.1 * mu, f"bias {mu} moved the fix by {d} on {ax} (sigma {s})"
sd = [float(a[(0, s)]["sd_x_mm"]) for s in (100, 300, 700, 1500)]
assert sd == sorted(sd) and sd[-1] > 3 * sd[0], f"(a) sd does not grow with sigma_eta: {sd}"
b = {(float(r["mu_mm"]), float(r["sigma_mm"]), r["entity"]): r for r in rows if r["part"] == "b"}
assert len(b) == 28, len(b)
for e in ("p1", "p4", "T"):
    lo = float(b[(0, 100, e)]["sd_y_mm"]); hi = float(b[(0, 500, e)]["sd_y_mm"])
    assert hi > 2 * lo, f"(b) {e}: sigma_rho 500 sd {hi} not above 2 x {lo}"
print(f"(a) sd_x {sd} mm; (b) T sd_y {b[(0, 100, 'T')]['sd_y_mm'][:6]} -> "
      f"{b[(0, 500, 'T')]['sd_y_mm'][:6]} mm")

def sd_f8(d):
    e = [(float(r["x_hat_m"]) - float(r["x_m"]), float(r["y_hat_m"]) - float(r["y_m"]))
         for r in csv.DictReader(open(f"{w}/{d}/swarm_tracks.csv")) if r["epoch"] != "0"]
    assert len(e) == 360, len(e)
    out = []
    for k in (0, 1):
        m = sum(x[k] for x in e) / len(e)
        out.append((sum((x[k] - m) ** 2 for x in e) / (len(e) - 1)) ** 0.5)
    return out
noisy, quiet = sd_f8("f8_1"), sd_f8("f8_quiet")
print(f"figure-8 sd: mu=sigma=0.5 m {noisy}, sigma 0.05 m {quiet}")
assert max(noisy) < 2.0, f"figure-8 error sd {noisy} m too large"
assert sum(quiet) < sum(noisy), "noisier ranges did not widen the figure-8 error"
PY

bad() {  # bad ARGS...: exit 2 and one line on stderr
  set +e
  "$uwbkit" "$@" > /dev/null 2> "$work/err"; local rc=$?
  set -e
  [ $rc -eq 2 ] || fail "'$*' exit $rc, expected 2"
  [ "$(wc -l < "$work/err")" -eq 1 ] || { cat "$work/err" >&2; fail "'$*': not one line"; }
  grep -q "error" "$work/err" || fail "'$*': no error message"
}
bad study swarm-montecarlo --trials 1 -o "$work/bad"
bad study swarm-montecarlo --threads 0 -o "$work/bad"
bad study swarm-montecarlo --epochs 0 -o "$work/bad"
bad swarm --runs 0 -o "$work/bad"
bad swarm --range-sigma -1 -o "$work/bad"
bad swarm --max-separation 0 -o "$work/bad"
# A missing -o is a usage error (CLI11's own two-line message): exit 2.
set +e; "$uwbkit" swarm --runs 2 > /dev/null 2>&1; rc=$?; set -e
[ $rc -eq 2 ] || fail "swarm without -o: exit $rc, expected 2"
# --check-sd: a bound the run cannot meet exits 1.
set +e
"$uwbkit" swarm --runs 2 --epochs 20 -q --check-sd 0.01 -o "$work/chk" > /dev/null 2>&1; rc=$?
set -e
[ $rc -eq 1 ] || fail "--check-sd 0.01: exit $rc, expected 1"
echo "swarm CLI: all checks passed"
