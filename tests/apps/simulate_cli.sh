#!/usr/bin/env bash
# uwbkit simulate: every shipped scenario runs; a TWR room simulated to a file and located by
# `uwbkit locate` unchanged gives positions near the truth; JSONL and CSV hold the same records;
# the same seed gives the same bytes and another seed does not; bad scenarios exit 2 with one
# line naming the file, line and YAML path.
set -euo pipefail
uwbkit=$1; src=$2; work=$3
rm -rf "$work"; mkdir -p "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }

"$uwbkit" simulate --help | grep -q -- '--format' || fail "simulate --help"

# Every thesis scenario parses and runs (shortened with a duration override file).
for f in "$src"/scenarios/*.yaml; do
  n=$(basename "$f" .yaml)
  sed -E 's/^duration_s: .*/duration_s: 0.3/' "$f" > "$work/$n.yaml"
  "$uwbkit" simulate "$work/$n.yaml" -o "$work/$n" -q > "$work/$n.log" || fail "$n did not run"
  [ -s "$work/$n/records.jsonl" ] || fail "$n wrote no records"
  [ -s "$work/$n/site.json" ] && [ -s "$work/$n/summary.json" ] || fail "$n: site/summary missing"
done
grep -q '"type":"twr"' "$work/follow-3.1/records.jsonl" || fail "follow: no twr records"
grep -q '"type":"imu"' "$work/follow-3.1/records.jsonl" || fail "follow: no imu records"
grep -q '"m_rx1"' "$work/lab-2.5/records.jsonl" || fail "lab: anchors relay no master stamps"

# A room with four fixed anchors and a tag doing DS-TWR, located by the existing pipeline.
cat > "$work/room.yaml" <<'YAML'
name: room
duration_s: 4
seed: 5
site: {bounds: {min: [0, 0, 0], max: [8, 6, 3]}}
channel: {preset: hanyang}
clock_defaults: {jitter_s: 0.01e-9}
bodies:
  - {id: walker, kind: person, trajectory: {type: figure8, center: [4, 3, 1.2], half_x: 2.5, half_y: 1.5, period_s: 20}}
anchors:
  - {id: A0, position: [0.2, 0.2, 2.8]}
  - {id: A1, position: [7.8, 0.2, 0.5]}
  - {id: A2, position: [7.8, 5.8, 2.8]}
  - {id: A3, position: [0.2, 5.8, 0.5]}
tags:
  - {id: T, on: walker, offset: [0, 0, 0]}
protocol: {type: twr, scheme: ds, slot_s: 2.5e-3}
outputs: {truth_rate_hz: 100}
YAML
"$uwbkit" simulate "$work/room.yaml" -o "$work/room" -q | grep -q 'simulate room (seed 5' || fail "summary line"
# The sigma covers the preset's uncorrected bias (about 10 cm per range) as well as its 3 cm of
# noise: with --sigma 0.03 the residuals say otherwise, and the consistency test writes 92 % of
# the fixes `inconsistent` (locate's summary then says that the sigma looks too small).
"$uwbkit" locate --site "$work/room/site.json" --in "$work/room/records.jsonl" --solver gn \
  --window 0.01 --sigma 0.1 -o "$work/room_fix.csv" 2> /dev/null
python3 - "$work/room/records.jsonl" "$work/room_fix.csv" <<'PY'
import csv, json, math, sys
truth = {}
for line in open(sys.argv[1]):
    r = json.loads(line)
    if r["type"] == "truth" and r["id"] == "T":
        truth[round(r["t"], 2)] = (r["x"], r["y"], r["z"])
errs = []
for row in csv.DictReader(open(sys.argv[2])):
    if row["status"] != "ok":
        continue
    g = truth[round(float(row["t"]), 2)]
    errs.append(math.dist(g, (float(row["x"]), float(row["y"]), float(row["z"]))))
rmse = math.sqrt(sum(e * e for e in errs) / len(errs))
print(f"room: {len(errs)} fixes, 3-D RMSE {rmse:.3f} m")
assert len(errs) > 300, len(errs)
assert rmse < 0.5, rmse   # Hanyang bias (~10 cm per range) uncorrected, 4 anchors
PY

# CSV holds the same records as JSONL.
"$uwbkit" simulate "$work/room.yaml" -o "$work/room_csv" --format csv -q > /dev/null
for t in range twr truth; do
  a=$(grep -c "\"type\":\"$t\"" "$work/room/records.jsonl")
  b=$(($(wc -l < "$work/room_csv/$t.csv") - 1))
  [ "$a" -eq "$b" ] || fail "$t: $a JSONL records but $b CSV rows"
done

# Deterministic for a seed; --seed changes the draws.
"$uwbkit" simulate "$work/room.yaml" -o "$work/again" -q > /dev/null
cmp -s "$work/room/records.jsonl" "$work/again/records.jsonl" || fail "same seed, different output"
"$uwbkit" simulate "$work/room.yaml" -o "$work/seed6" --seed 6 -q > /dev/null
cmp -s "$work/room/records.jsonl" "$work/seed6/records.jsonl" && fail "--seed changed nothing"

# Bad input: exit 2, one line naming file, line and path.
expect_bad() {  # $1 = yaml text, $2 = expected message fragment
  printf '%s\n' "$1" > "$work/bad.yaml"
  set +e; "$uwbkit" simulate "$work/bad.yaml" -o "$work/bad" -q 2> "$work/bad.err"; rc=$?; set -e
  [ $rc -eq 2 ] || fail "bad scenario: exit $rc, expected 2 ($2)"
  [ "$(wc -l < "$work/bad.err")" -eq 1 ] || fail "bad scenario: more than one line on stderr"
  grep -qF -- "$2" "$work/bad.err" || fail "expected '$2', got: $(cat "$work/bad.err")"
}
expect_bad "name: x
duration_s: -1" "bad.yaml:2: duration_s:"
expect_bad "$(sed 's/^seed: 5/seed: 5\ncolour: red/' "$work/room.yaml")" "colour"
expect_bad "$(sed 's/  - {id: A1, position: \[7.8, 0.2, 0.5\]}/  - {id: A1, position: [9.8, 0.2, 0.5]}/' "$work/room.yaml")" "anchors[1].position"
expect_bad "$(sed 's/clock_defaults: {jitter_s: 0.01e-9}/clock_defaults: {jitter_s: 0.01e-9, skew_ppm: 150}/' "$work/room.yaml")" "skew_ppm"
expect_bad "$(sed 's/protocol: {type: twr, scheme: ds, slot_s: 2.5e-3}/protocol: {type: twr, scheme: ds, slot_s: 0.7e-3}/' "$work/room.yaml")" "protocol.slot_s: shorter than one exchange"
echo "simulate: ok"
