#!/usr/bin/env bash
# uwbkit dtdoa: a simulated DTDoA lab located by the tag pipeline from its rx records alone,
# positions near the truth, anomalies reported; bad input exits 2 with one line.
set -euo pipefail
uwbkit=$1; src=$2; work=$3
rm -rf "$work"; mkdir -p "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }

"$uwbkit" dtdoa --help | grep -q -- '--site' || fail "dtdoa --help"
sed -E 's/^duration_s: .*/duration_s: 5/' "$src/scenarios/lab-2.5.yaml" > "$work/lab.yaml"
"$uwbkit" simulate "$work/lab.yaml" -o "$work/lab" -q > /dev/null
"$uwbkit" dtdoa --site "$work/lab/site.json" --in "$work/lab/records.jsonl" \
  -o "$work/pos.csv" --tdoa "$work/tdoa.jsonl" 2> "$work/log"
grep -q '2 tags' "$work/log" || fail "expected 2 tags: $(cat "$work/log")"
grep -q 'clock resets' "$work/log" || fail "no anomaly summary"
# --track: the tracking filter's estimates, one per fix, nearer the truth than the raw fixes.
"$uwbkit" dtdoa --site "$work/lab/site.json" --in "$work/lab/records.jsonl" -o "$work/trk.csv" --track 2> "$work/log2"
python3 - "$work/lab/records.jsonl" "$work/pos.csv" "$work/tdoa.jsonl" "$work/trk.csv" <<'PY'
import csv, json, math, sys, bisect
truth = {}
for line in open(sys.argv[1]):
    r = json.loads(line)
    if r["type"] == "truth":
        truth.setdefault(r["id"], []).append((r["t"], (r["x"], r["y"], r["z"])))
def at(tid, t):
    tr = truth[tid]; ts = [x[0] for x in tr]
    i = min(max(bisect.bisect_left(ts, t), 1), len(tr) - 1)
    (t0, p0), (t1, p1) = tr[i - 1], tr[i]
    w = (t - t0) / (t1 - t0) if t1 > t0 else 0
    return tuple(a + w * (b - a) for a, b in zip(p0, p1))
def rmse(path):
    rows = list(csv.DictReader(open(path)))
    e = [math.dist(at(r["id"], float(r["t"])), (float(r["x"]), float(r["y"]), float(r["z"]))) for r in rows]
    return len(rows), math.sqrt(sum(x * x for x in e) / len(e))
(n_raw, raw), (n_trk, trk) = rmse(sys.argv[2]), rmse(sys.argv[4])
print(f"dtdoa: {n_raw} fixes, 3-D RMSE {raw:.3f} m")
assert n_raw > 2 * 250, n_raw                 # two tags, ~278 cycles each in 5 s
assert raw < 0.5, raw
n = sum(1 for line in open(sys.argv[3]) if '"type":"tdoa"' in line)
assert n > 4 * n_raw, n                       # about five differences per fix
print(f"dtdoa --track: {n_trk} estimates, 3-D RMSE {trk:.3f} m")
assert n_trk == n_raw, (n_trk, n_raw)
assert trk < 0.9 * raw, (trk, raw)
PY
# Bad input: a site without a master, exit 2 with one line.
echo '{"anchors": [{"id": "A", "x": 0, "y": 0, "z": 0}]}' > "$work/nomaster.json"
set +e; "$uwbkit" dtdoa --site "$work/nomaster.json" --in "$work/lab/records.jsonl" -o "$work/x.csv" 2> "$work/err"; rc=$?; set -e
[ $rc -eq 2 ] || fail "no master: exit $rc"
grep -q 'master' "$work/err" || fail "no master: $(cat "$work/err")"
echo "dtdoa: ok"
