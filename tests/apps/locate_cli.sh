#!/usr/bin/env bash
# uwbkit locate on the shipped example: every solver runs, writes one position per epoch with a
# status, the robust solver beats Gauss-Newton during A3's NLoS bias, and bad input gives exit 2
# with one line naming the file, line and field.
set -euo pipefail
uwbkit=$1; src=$2; work=$3
rm -rf "$work"; mkdir -p "$work"
ex=$src/data/examples
fail() { echo "FAIL: $*" >&2; exit 1; }

"$uwbkit" --version | grep -q '^uwbkit ' || fail "--version"
"$uwbkit" locate --help | grep -q -- '--solver' || fail "locate --help"

for s in lls wls gn lm robust; do
  "$uwbkit" locate --site "$ex/site.json" --in "$ex/ranges.jsonl" --solver $s -o "$work/$s.csv" 2> "$work/$s.log"
  n=$(($(wc -l < "$work/$s.csv") - 1))
  [ "$n" -eq 100 ] || fail "$s: expected 100 fixes, got $n"
  grep -q 'ignored 100 truth records' "$work/$s.log" || fail "$s: truth records not reported as ignored"
done
"$uwbkit" locate --site "$ex/site.json" --in "$ex/tdoa.jsonl" --solver gn -o "$work/tdoa.jsonl" 2> /dev/null
[ "$(grep -c '"type":"position"' "$work/tdoa.jsonl")" -eq 100 ] || fail "tdoa: expected 100 position records"
"$uwbkit" locate --site "$ex/site.json" --in "$ex/ranges.jsonl" --height 1.2 -o "$work/h.csv" 2> /dev/null

# Error against truth inside the NLoS interval: robust must beat Gauss-Newton there.
python3 - "$ex/ranges.jsonl" "$work/gn.csv" "$work/robust.csv" "$work/h.csv" <<'PY'
import csv, json, math, sys
truth = {}
for line in open(sys.argv[1]):
    r = json.loads(line)
    if r["type"] == "truth":
        truth[round(r["t"], 3)] = (r["x"], r["y"], r["z"])
def errs(path, lo=-1, hi=1e9, statuses=("ok",)):
    out = []
    for row in csv.DictReader(open(path)):
        t = float(row["t"])
        if lo <= t < hi and row["status"] in statuses:
            g = truth[round(t, 3)]
            out.append(math.dist(g, (float(row["x"]), float(row["y"]), float(row["z"]))))
    return out
# Gauss-Newton's fixes during the NLoS bias fail its residual test and are written
# `inconsistent`, and only those: the flag says which fixes the bias spoiled.
rows = list(csv.DictReader(open(sys.argv[2])))
flagged = [float(r["t"]) for r in rows if r["status"] == "inconsistent"]
in_nlos = [r for r in rows if 8.0 <= float(r["t"]) < 11.0]
assert flagged and all(8.0 <= t < 11.0 for t in flagged), f"gn flagged outside the NLoS interval: {flagged}"
assert len(flagged) >= 0.8 * len(in_nlos), f"gn flagged {len(flagged)} of {len(in_nlos)} NLoS fixes"
gn = errs(sys.argv[2], 8.0, 11.0, ("ok", "inconsistent"))
rb = errs(sys.argv[3], 8.0, 11.0)
print(f"NLoS interval: gn mean {sum(gn)/len(gn):.3f} m, robust mean {sum(rb)/len(rb):.3f} m")
assert sum(rb) / len(rb) < 0.5 * sum(gn) / len(gn), "robust does not beat gn under NLoS"
allr = errs(sys.argv[3])
rmse = math.sqrt(sum(e * e for e in allr) / len(allr))
print(f"robust 3-D RMSE over the walk {rmse:.3f} m")
assert rmse < 0.3, rmse
h = errs(sys.argv[4], 0, 8.0)
assert all(e < 0.5 for e in h), "known-height fixes off"
PY

# A 10 Hz tag (issue 22): six anchors, all ranged at t = 1.0, 1.1, ... as decimal seconds, one
# record missing in round 7. Every round is one fix of its own instant, at the default window.
python3 - "$work" <<'PY'
import json, math, sys
work = sys.argv[1]
anchors = [("A0", 0, 0, 0.2), ("A1", 20, 0, 6.1), ("A2", 20, 15, 0.5), ("A3", 0, 15, 5.0),
           ("A4", 10, -1, 3.0), ("A5", 10, 16, 1.5)]
json.dump({"anchors": [{"id": a, "x": x, "y": y, "z": z} for a, x, y, z in anchors]},
          open(f"{work}/site6.json", "w"))
with open(f"{work}/tag10hz.jsonl", "w") as f:
    for k in range(300):
        t = (10 + k) / 10
        p = (4 + 0.03 * k, 5 + 0.02 * k, 1.2)
        for j, (a, x, y, z) in enumerate(anchors):
            if k == 7 and j == 0:
                continue
            f.write(json.dumps({"type": "range", "t": t, "tag": "T", "anchor": a,
                                "range_m": math.dist(p, (x, y, z))}) + "\n")
PY
"$uwbkit" locate --site "$work/site6.json" --in "$work/tag10hz.jsonl" --solver gn --dim 3 -o "$work/tag10hz.csv" 2> /dev/null
python3 - "$work/tag10hz.csv" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert len(rows) == 300, f"10 Hz tag: {len(rows)} fixes for 300 rounds"
used = sorted(int(r["n_used"]) for r in rows)
assert used == [5] + [6] * 299, f"10 Hz tag: measurements per fix {set(used)}"
PY

# Bad input: one line, exit 2, naming file, line and field.
printf '{"type":"range","t":0,"tag":"T","anchor":"A0","range_m":1}\n{"type":"range","t":0.1,"tag":"T","anchor":"A0","range_m":-2}\n' > "$work/bad.jsonl"
set +e
"$uwbkit" locate --site "$ex/site.json" --in "$work/bad.jsonl" -o "$work/x.csv" 2> "$work/err.txt"; rc=$?
set -e
[ $rc -eq 2 ] || fail "bad range: exit $rc, expected 2"
[ "$(wc -l < "$work/err.txt")" -eq 1 ] || fail "bad range: expected one line: $(cat "$work/err.txt")"
grep -q 'bad.jsonl:2: range_m' "$work/err.txt" || fail "bad range message: $(cat "$work/err.txt")"
printf '{"type":"range","t":0,"tag":"T","anchor":"A9","range_m":1}\n' > "$work/unk.jsonl"
set +e
"$uwbkit" locate --site "$ex/site.json" --in "$work/unk.jsonl" -o "$work/x.csv" 2> "$work/err2.txt"; rc=$?
set -e
[ $rc -eq 2 ] || fail "unknown anchor: exit $rc"
grep -q 'A9' "$work/err2.txt" || fail "unknown anchor message: $(cat "$work/err2.txt")"
# Lenient: skipped and counted, not silent.
"$uwbkit" locate --site "$ex/site.json" --in "$work/bad.jsonl" --lenient -o "$work/y.csv" 2> "$work/len.txt"
grep -q '1 skipped' "$work/len.txt" || fail "lenient summary: $(cat "$work/len.txt")"
set +e
"$uwbkit" locate --site "$ex/site.json" --in "$ex/ranges.jsonl" --solver magic -o "$work/x.csv" 2> /dev/null; rc=$?
set -e
[ $rc -eq 2 ] || fail "unknown solver: exit $rc"
echo "locate CLI: all checks passed"
