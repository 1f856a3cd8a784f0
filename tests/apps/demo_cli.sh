#!/usr/bin/env bash
# uwbkit demo end to end, small (5 tags, 5 s, into a temp folder): exit 0, the summary lines,
# every output file, rows in the SQLite file, and a finite RMSE below a sane bound. Also the
# overrides' bad-input path (exit 2, one line).
set -euo pipefail
uwbkit=$1; src=$2; work=$3
rm -rf "$work"; mkdir -p "$work"; cd "$work"
"$uwbkit" demo --tags 5 --duration 5 --seed 3 -o out > out.txt 2> err.txt || { cat out.txt err.txt; exit 1; }
grep -q '^demo: 5 tags, 5 s' out.txt || { echo "no summary line"; cat out.txt; exit 1; }
grep -q '^demo: overall RMSE 2-D' out.txt || { echo "no RMSE line"; cat out.txt; exit 1; }
grep -q '^demo: anomalies detected:' out.txt || { echo "no anomalies line"; cat out.txt; exit 1; }
grep -q '^W4 ' out.txt || { echo "no per-tag row for W4"; cat out.txt; exit 1; }
# The covariance line (issue 22, 6): a 2-D NEES mean near 2 (+/-20 %, loose for 5 s of 5 tags)
# and at most 1 % outside the 99.7 % ellipse.
python3 - out.txt <<'PY'
import re, sys
line = next(l for l in open(sys.argv[1]) if l.startswith("demo: covariance of the"))
m = re.search(r"2-D NEES mean ([0-9.]+) .*?, ([0-9.]+) % outside their 99.7 % ellipse", line)
assert m, line
mean, outside = float(m.group(1)), float(m.group(2))
assert 1.6 <= mean <= 2.4 and outside <= 1.0, line
PY
for f in demo.sqlite positions.csv truth.csv demo.png; do
  [ -s "out/$f" ] || { echo "missing out/$f"; ls -l out; exit 1; }
done
head -c 8 out/demo.png | od -An -c | grep -q 'P   N   G' || { echo "demo.png is not a PNG"; exit 1; }
python3 - out/demo.sqlite <<'PY'
import math, sqlite3, sys
db = sqlite3.connect(sys.argv[1])
q = lambda sql: db.execute(sql).fetchone()[0]
assert q("pragma journal_mode") == "wal", "not WAL"
n_pos, n_truth = q("select count(*) from positions"), q("select count(*) from truth")
ids = q("select count(distinct id) from positions")
# 5 s of 18 ms cycles: at most 277 fixes per tag; the pipeline must deliver most of them.
assert ids == 5 and n_pos > 5 * 100, f"positions: {n_pos} rows over {ids} tags"
assert n_truth >= 5 * 45, f"truth: {n_truth} rows"
assert q("select count(*) from tag_summary") == 5
rmse = q("select value from summary where key = 'rmse_2d_m'")
p95 = q("select value from summary where key = 'p95_2d_m'")
avail = q("select value from summary where key = 'availability'")
assert math.isfinite(rmse) and 0 < rmse < 1.0, f"2-D RMSE {rmse} m"
assert math.isfinite(p95) and p95 < 2.0, f"2-D p95 {p95} m"
assert 0.5 < avail <= 1.0, f"availability {avail}"
print(f"sqlite: {n_pos} positions, {n_truth} truth, 2-D RMSE {rmse:.3f} m, p95 {p95:.3f} m, availability {avail:.3f}")
PY
head -1 out/positions.csv | grep -q 'cov_xx' || { head -1 out/positions.csv; exit 1; }
[ "$(($(wc -l < out/positions.csv) - 1))" -gt 500 ] || { echo "positions.csv too short"; exit 1; }
# Bad input: an override the scenario cannot take is one line and exit 2.
set +e
"$uwbkit" demo --scenario "$src/scenarios/lab-2.5.yaml" --tags 3 -o bad > bad.txt 2>&1; rc=$?
set -e
[ $rc -eq 2 ] && grep -q 'lab-2.5.yaml.*tags.*exactly one tag group' bad.txt || { echo "rc $rc"; cat bad.txt; exit 1; }
echo "demo CLI: all checks passed"
