#!/usr/bin/env bash
# uwbkit dop: the map has the expected cells, PDoP is smallest inside the anchors and grows
# outside, the PNG is written, and a malformed --area is rejected with exit 2.
set -euo pipefail
uwbkit=$1; src=$2; work=$3
rm -rf "$work"; mkdir -p "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }
"$uwbkit" dop --site "$src/data/examples/site.json" --area -6,18,-4,12 --step 1 --z 1.2 -o "$work/map.csv" \
  --plot "$work/map.png" 2> "$work/log"
[ "$(($(wc -l < "$work/map.csv") - 1))" -eq $((25 * 17)) ] || fail "cell count"
[ -s "$work/map.png" ] || fail "no png"
python3 - "$work/map.csv" <<'PY'
import csv, sys
cells = {(float(r["x"]), float(r["y"])): r for r in csv.DictReader(open(sys.argv[1]))}
inside, outside = float(cells[(6.0, 4.0)]["pdop"]), float(cells[(-6.0, -4.0)]["pdop"])
print(f"PDoP centre {inside:.3f}, corner {outside:.3f}")
assert inside < 1.2 and outside > 1.5 * inside
PY
set +e
"$uwbkit" dop --site "$src/data/examples/site.json" --area 1,2,3 --step 1 -o "$work/x.csv" 2> "$work/err"; rc=$?
set -e
[ $rc -eq 2 ] || fail "bad area exit $rc"
grep -q -- '--area' "$work/err" || fail "bad area message"
echo "dop CLI: all checks passed"
