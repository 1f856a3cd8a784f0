#!/usr/bin/env bash
# uwbkit calibrate + uwbkit follow, end to end: simulate the thesis-3.1 rig (scripted flight),
# calibrate the three anchors from its range and truth records (thesis 3.1.2; the scenario's
# biases are Table 3.1's, so the fitted biases must come back within a few mm), then fly the
# closed loop of scenarios/leader-follower.yaml with that calibration: it must track the leader
# (RMSE bound via --check-rmse, exit 1 otherwise), write its four outputs, keep the UAV near d*,
# and refuse bad input with exit 2 and one line naming the problem.
set -euo pipefail
uwbkit=$1; src=$2; work=$3
rm -rf "$work"; mkdir -p "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }

"$uwbkit" follow --help | grep -q -- "--calibration" || fail "follow --help"
"$uwbkit" calibrate --help | grep -q -- "--affine" || fail "calibrate --help"

# 1. Calibration data: the scripted rig of follow-3.1 (UAV 2 m behind the walking leader).
"$uwbkit" simulate "$src/scenarios/follow-3.1.yaml" -o "$work/cal" --seed 4 > /dev/null 2>&1 \
  || fail "simulate follow-3.1"
"$uwbkit" calibrate "$work/cal/records.jsonl" -o "$work/cal.json" > "$work/cal.out" \
  || { cat "$work/cal.out"; fail "calibrate"; }
cat "$work/cal.out"
python3 - "$work/cal.json" <<'PY'
import json, sys
cal = json.load(open(sys.argv[1]))["anchors"]
want = {"U0": (0.584, 0.041), "U1": (0.695, 0.048), "U2": (0.617, 0.038)}
assert [a["id"] for a in cal] == ["U0", "U1", "U2"], cal
for a in cal:
    b, s = want[a["id"]]
    assert a["status"] == "ok", a
    assert abs(a["bias_m"] - b) < 0.005, (a["id"], a["bias_m"], b)
    assert abs(a["sigma_m"] / s - 1) < 0.15, (a["id"], a["sigma_m"], s)
print("calibration: biases within 5 mm and sigmas within 15 % of the scenario's (Table 3.1)")
PY

# 2. The closed loop with that calibration.
"$uwbkit" follow "$src/scenarios/leader-follower.yaml" -o "$work/run" --calibration "$work/cal.json" \
  --duration 40 --seed 2 --check-rmse 0.2 -q > "$work/run.out" 2> "$work/run.err" \
  || { cat "$work/run.out" "$work/run.err"; fail "follow"; }
cat "$work/run.out"
grep -q "seed 2" "$work/run.out" || fail "seed not printed"
for f in follow.csv records.jsonl summary.json follow.png; do
  [ -s "$work/run/$f" ] || fail "missing $f"
done
python3 - "$work/run/summary.json" "$work/run/follow.csv" <<'PY'
import csv, json, sys
s = json.load(open(sys.argv[1]))
assert s["calibration"].endswith("cal.json"), s["calibration"]
d = s["distance_m"]
assert 1.9 < d["mean"] < 3.0 and d["min"] > 1.0 and d["max"] < 5.0, d
rows = list(csv.DictReader(open(sys.argv[2])))
assert len(rows) == s["steps"] and len(rows) > 40 * 30, len(rows)
assert all(float(r["ranges"]) >= 15 for r in rows[1:]), "a step with fewer than 3 x 5 ranges"
print(f"distance mean {d['mean']:.2f} m, tracking RMSE {s['tracking_error']['rmse_m']:.3f} m")
PY

# 3. A tight bound fails with exit 1 (the check can fail).
set +e
"$uwbkit" follow "$src/scenarios/leader-follower.yaml" -o "$work/tight" --duration 10 \
  --check-rmse 0.001 -q > /dev/null 2> "$work/tight.err"; rc=$?
set -e
[ $rc -eq 1 ] || fail "--check-rmse 0.001 exit $rc"
grep -q "above --check-rmse" "$work/tight.err" || fail "tight message"

# 4. Bad input: exit 2, one line.
bad() {
  local want=$1; shift
  set +e
  "$uwbkit" "$@" > /dev/null 2> "$work/bad.err"; local rc=$?
  set -e
  [ $rc -eq 2 ] || fail "$* exit $rc"
  [ "$(wc -l < "$work/bad.err")" -eq 1 ] || { cat "$work/bad.err"; fail "$*: not one line"; }
  grep -q -- "$want" "$work/bad.err" || { cat "$work/bad.err"; fail "$*: no '$want'"; }
}
bad "needs a twr protocol" follow "$src/scenarios/lab-2.5.yaml" -o "$work/x"
bad "no body 'drone'" follow "$src/scenarios/leader-follower.yaml" -o "$work/x" --uav drone
bad "method" follow "$src/scenarios/leader-follower.yaml" -o "$work/x" --method foo
echo '{"anchors": [{"id": "U0", "bias_m": 0.5, "sigma_m": 0.04}]}' > "$work/short.json"
bad "no entry for the UAV's anchor 'U1'" follow "$src/scenarios/leader-follower.yaml" -o "$work/x" \
  --calibration "$work/short.json"
echo "follow CLI: ok"
