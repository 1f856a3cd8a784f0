#!/usr/bin/env bash
# uwbkit way (thesis 2.2) and uwbkit study way-montecarlo (Table 2.2), small runs.
# way: --help works; on the shipped scenario for 12 s the outputs exist, the flip is resolved
# and correct, every node is within 0.25 m of the truth after the evaluation fit (the channel's
# ~0.12 m range bias dominates), and the measured update rate matches eq. (2.15),
# 1 / (Delta (n - 1)^2) = 8 Hz, within 2 %; a scenario whose protocol is not `way`, and a bad
# option, exit 2 with one line.
# way-montecarlo: sigma_rho = 0 is exact (< 1e-6 m), the per-axis sigma grows with sigma_rho
# roughly linearly (sigma / sigma_rho within 0.5-1.2 at every level), and the output is
# identical with 1 and 2 threads.
set -euo pipefail
uwbkit=$1; src=$2; work=$3
rm -rf "$work"; mkdir -p "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }

"$uwbkit" way --help > "$work/help" || fail "way --help"
grep -q -- "--window" "$work/help" || fail "way --help lacks --window"
"$uwbkit" study way-montecarlo --help > "$work/help2" || fail "way-montecarlo --help"
grep -q -- "--threads" "$work/help2" || fail "way-montecarlo --help lacks --threads"

"$uwbkit" way "$src/scenarios/way-2.2.yaml" -o "$work/w" --duration 12 --seed 3 --quiet \
  > "$work/w.log" 2> "$work/w.err" || { cat "$work/w.log" "$work/w.err" >&2; fail "way exit"; }
for f in way.csv path.csv summary.json records.jsonl; do
  [ -s "$work/w/$f" ] || fail "no $f"
done
if command -v gnuplot > /dev/null; then [ -s "$work/w/way.png" ] || fail "no way.png"; fi
python3 - "$work/w/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
assert s["seed"] == 3, s["seed"]
u = s["update_rate"]
assert abs(u["eq_2_15_hz"] - 8.0) < 1e-9, u
assert abs(u["measured_hz"] / u["eq_2_15_hz"] - 1) < 0.02, u
assert s["flip"]["resolved"] and s["flip"]["correct"], s["flip"]
assert s["epochs"]["ok"] >= 4, s["epochs"]
for node, e in s["error"].items():
    assert e["epochs"] == s["epochs"]["ok"], (node, e)
    assert e["rms_m"] < 0.25, (node, e)
assert s["path_error"]["rms_m"] < 0.25, s["path_error"]
PY

bad() {  # bad NAME args...: exit 2 and one line on stderr
  local name=$1; shift
  set +e; "$uwbkit" "$@" > "$work/bad.out" 2> "$work/bad.err"; local rc=$?; set -e
  [ $rc -eq 2 ] || fail "$name: exit $rc, want 2"
  [ "$(wc -l < "$work/bad.err")" -eq 1 ] || { cat "$work/bad.err" >&2; fail "$name: not one line"; }
}
bad "protocol not way" way "$src/scenarios/follow-3.1.yaml" -o "$work/x"
bad "negative window" way "$src/scenarios/way-2.2.yaml" -o "$work/x" --window -1
bad "trials 1" study way-montecarlo --trials 1 -o "$work/x"
bad "threads 0" study way-montecarlo --threads 0 -o "$work/x"

for t in 1 2; do
  "$uwbkit" study way-montecarlo --trials 100 --seed 5 --threads $t --quiet -o "$work/mc$t" \
    > "$work/mc$t.log" 2> "$work/mc$t.err" || { cat "$work/mc$t.err" >&2; fail "study exit"; }
done
grep -q "seed 5" "$work/mc1.log" || fail "study: seed not printed"
cmp "$work/mc1/way_montecarlo.csv" "$work/mc2/way_montecarlo.csv" \
  || fail "way-montecarlo CSV differs between 1 and 2 threads"
diff <(grep -v thread "$work/mc1.log" | grep -v "^wrote") \
     <(grep -v thread "$work/mc2.log" | grep -v "^wrote") > /dev/null \
  || fail "way-montecarlo table differs between 1 and 2 threads"
python3 - "$work/mc1/way_montecarlo.csv" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
by = {}
for r in rows:
    by.setdefault(float(r["sigma_rho_mm"]), []).append(r)
assert sorted(by) == [0, 100, 200, 300, 400], sorted(by)
for r in by[0]:
    assert int(r["usable"]) >= 90, r
    for k in ("mu_s_mm", "mu_u_mm", "sigma_s_mm", "sigma_u_mm"):
        assert abs(float(r[k])) < 1e-3, (k, r)   # mm: < 1e-6 m
prev = 0
for s in (100, 200, 300, 400):
    sd = sum(float(r["sigma_s_mm"]) + float(r["sigma_u_mm"]) for r in by[s]) / 8
    assert 0.5 < sd / s < 1.2, (s, sd)
    assert sd > prev, (s, sd, prev)
    prev = sd
PY
echo "way_cli: OK"
