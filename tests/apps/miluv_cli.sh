#!/usr/bin/env bash
# uwbkit miluv passive and ranges on the real MILUV experiment: skips (exit 0) when
# ../shared/data/miluv is absent. passive: the table prints every group with finite bias and
# sigma, the per-measurement CSV is written, a bad --skew gives exit 2. ranges: every range
# recomputed within 5 mm with the README's three wraps, per-link errors printed, consistent
# per-epoch matrices written as JSON lines, exit 2 with one line on a bad --epoch, --reduce or
# --experiment.
set -euo pipefail
uwbkit=$1; src=$2; work=$3
rm -rf "$work"; mkdir -p "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }
dir=$src/../shared/data/miluv/cirObstacles_3_random_0
if [ ! -d "$dir" ]; then
  echo "SKIP: MILUV data not found at $dir"
  exit 0
fi

"$uwbkit" miluv passive --dir "$dir" -o "$work/passive.csv" > "$work/table.txt"
cat "$work/table.txt"
for g in "anchor 0" "anchor 5" "tag responders" "LOS anchors" "NLOS anchors" "all"; do
  grep -q "^$g" "$work/table.txt" || fail "group '$g' missing from the table"
done
python3 - "$work/table.txt" "$work/passive.csv" <<'PY'
import csv, math, sys
rows = [l.split() for l in open(sys.argv[1]) if l.startswith(("anchor", "all", "LOS", "NLOS", "tag"))]
for r in rows:
    # the numbers are the last 9 fields: n gated bias sigma median rsigma out% bias_in sigma_in
    n, bias, sigma, rsigma = int(r[-9]), float(r[-7]), float(r[-6]), float(r[-4])
    assert n > 0, r
    assert all(math.isfinite(v) for v in (bias, sigma, rsigma)), r
    assert abs(bias) < 1.0 and 0 < sigma < 2.0, r
allrow = [r for r in rows if r[0] == "all"][0]
meas = list(csv.DictReader(open(sys.argv[2])))
assert len(meas) > 500, len(meas)
ok = [m for m in meas if m["status"] == "ok"]
assert int(allrow[-9]) <= len(ok), (allrow, len(ok))
PY
if "$uwbkit" miluv passive --dir "$dir" --skew bogus > /dev/null 2> "$work/err.txt"; then
  fail "--skew bogus accepted"
else
  [ $? -eq 2 ] || fail "--skew bogus: expected exit 2"
fi
grep -q -- "--skew" "$work/err.txt" || fail "--skew error does not name the option"

# --- miluv ranges ---
data=$src/../shared/data/miluv
"$uwbkit" miluv ranges --help > "$work/ranges_help.txt"
for o in --data --experiment --epoch --reduce --matrices; do
  grep -q -- "$o" "$work/ranges_help.txt" || fail "ranges --help does not list $o"
done
"$uwbkit" miluv ranges --data "$data" --experiment cirObstacles_3_random_0 --epoch 0.5 \
  --matrices "$work/matrices.jsonl" > "$work/ranges.txt"
cat "$work/ranges.txt"
grep -q "317 DS-TWR exchanges (123 duplicate rows dropped)" "$work/ranges.txt" \
  || fail "ranges: expected 317 exchanges, 123 duplicates"
grep -q "317/317 within 5 mm" "$work/ranges.txt" || fail "ranges: recomputation not within 5 mm"
grep -q "wraps unwrapped: 3 in 3 rows (ifo003:9, ifo003:15, ifo003:135)" "$work/ranges.txt" \
  || fail "ranges: expected the README's three ifo003 wraps"
python3 - "$work/ranges.txt" "$work/matrices.jsonl" <<'PY'
import json, math, re, sys
txt = open(sys.argv[1]).read()
m = re.search(r"max ([0-9.]+) mm, p99 ([0-9.]+) mm", txt)
assert m and float(m.group(1)) < 5.0 and float(m.group(2)) <= float(m.group(1)), m
for g in ("tag-anchor LOS", "tag-anchor NLOS", "tag-tag, two robots", "all"):
    row = [l for l in txt.splitlines() if l.startswith(g)][0].split()
    # the numbers are the last 6 fields: n bias sigma median rsigma out%
    n, bias, sigma = int(row[-6]), float(row[-5]), float(row[-4])
    assert n > 50 and abs(bias) < 0.5 and 0 < sigma < 1.0, row
lines = [json.loads(l) for l in open(sys.argv[2])]
assert len(lines) == 156, len(lines)
ranges = 0
for ep in lines:
    assert ep["type"] == "distance_matrix" and ep["t_begin"] < ep["t"] < ep["t_end"], ep["t"]
    nodes = ep["nodes"]
    assert nodes == [0, 1, 2, 3, 4, 5, 10, 11, 20, 21, 30, 31], nodes
    n = len(nodes)
    meas, mask, cnt, truth = ep["measured_m"], ep["mask"], ep["n_ranges"], ep["truth_m"]
    for i in range(n):
        for j in range(n):
            assert mask[i][j] == mask[j][i] and cnt[i][j] == cnt[j][i]
            assert (mask[i][j] == 1) == (cnt[i][j] > 0)
            if i != j:
                assert (meas[i][j] is None) == (mask[i][j] == 0), (i, j)
            if meas[i][j] is not None:
                assert meas[i][j] == meas[j][i] and math.isfinite(meas[i][j])
            p, q = ep["truth_p_world"][i], ep["truth_p_world"][j]
            if p is not None and q is not None:
                assert abs(truth[i][j] - math.dist(p, q)) < 1e-9
    ranges += sum(cnt[i][j] for i in range(n) for j in range(i + 1, n))
assert ranges == 317, ranges
PY
expect_bad() {  # expect_bad <option the message must name> <args...>
  local opt=$1; shift
  if "$uwbkit" miluv ranges --data "$data" "$@" > /dev/null 2> "$work/err.txt"; then
    fail "miluv ranges $* accepted"
  else
    [ $? -eq 2 ] || fail "miluv ranges $*: expected exit 2"
  fi
  [ "$(wc -l < "$work/err.txt")" -eq 1 ] || fail "miluv ranges $*: expected one line on stderr"
  grep -q -- "$opt" "$work/err.txt" || fail "miluv ranges $*: error does not name $opt"
}
expect_bad --epoch --epoch 0
expect_bad --reduce --reduce mode
expect_bad --experiment --experiment no_such_experiment
# relative: SMACOF per epoch from the ranges, scored against mocap after alignment; with the
# surveyed anchor-anchor distances every 10 s epoch maps in 2-D, within 1 m RMSE on average;
# ranges only, 3-D, the 10 s graphs are not rigid and are reported, not returned as maps.
"$uwbkit" miluv relative --data "$src/../shared/data/miluv" --epoch 10 --dim 2 --anchor-links \
  -o "$work/relative.csv" > "$work/relative.txt" || { cat "$work/relative.txt"; fail "relative"; }
cat "$work/relative.txt"
grep -q "epochs by status: ok 8$" "$work/relative.txt" || fail "relative: not every epoch mapped"
python3 - "$work/relative.csv" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
r = [float(x["rmse_m"]) for x in rows if x["rmse_m"]]
assert len(r) == 8 and sum(r) / len(r) < 1.0, r
print(f"relative 2-D + anchor links: mean RMSE {sum(r) / len(r):.3f} m over {len(r)} epochs")
PY
"$uwbkit" miluv relative --data "$src/../shared/data/miluv" --epoch 10 > "$work/rel3.txt" || true
grep -q "epochs by status: not-rigid 8$" "$work/rel3.txt" \
  || { cat "$work/rel3.txt"; fail "relative 3-D ranges only: non-rigid epochs not reported"; }
set +e
"$uwbkit" miluv relative --data "$src/../shared/data/miluv" --dim 4 > /dev/null 2> "$work/err"; rc=$?
set -e
[ $rc -eq 2 ] && [ "$(wc -l < "$work/err")" -eq 1 ] || fail "relative --dim 4: exit $rc"
echo "miluv_cli: ok"
