#!/usr/bin/env bash
# uwbkit hanyang run on the four Hanyang LOS cases: skips (exit 0) when ../shared/data/hanyang is
# absent. The default pipeline prints both scores (own and held at the LS instants) and the NEES,
# and passes --check and --check --check-eskf; the per-epoch --track variant fails --check on the
# held score (B3); eval prints the held column; a bad --pipeline gives exit 2 with one line.
set -euo pipefail
uwbkit=$1; src=$2; work=$3
rm -rf "$work"; mkdir -p "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }
L=$src/../shared/data/hanyang/Dynamic_measurements/LOS
if [ ! -d "$L" ]; then
  echo "SKIP: Hanyang data not found at $L"
  exit 0
fi
C="$L/Trajectory_A/Case_1 $L/Trajectory_A/Case_2 $L/Trajectory_B/Case_3 $L/Trajectory_B/Case_4"

# shellcheck disable=SC2086
"$uwbkit" hanyang run $C --check --check-eskf > "$work/run.txt" 2> "$work/run.err" \
  || fail "default pipeline fails --check --check-eskf: $(cat "$work/run.txt")"
cat "$work/run.txt"
grep -q "^pipeline: ekf" "$work/run.txt" || fail "default pipeline is not the range EKF"
for h in held_2d miss nees ESKF@LS; do grep -q "$h" "$work/run.txt" || fail "column $h missing"; done
# shellcheck disable=SC2086
"$uwbkit" hanyang run $C --check > /dev/null 2>&1 || fail "default pipeline fails --check"
# shellcheck disable=SC2086
if "$uwbkit" hanyang run $C --track --check > "$work/track.txt" 2>/dev/null; then
  fail "--track passes --check although its held score loses to LS on B3"
fi
grep -q "^pipeline: epochs" "$work/track.txt" || fail "--track does not imply the epochs pipeline"
# shellcheck disable=SC2086
"$uwbkit" hanyang eval $C > "$work/eval.txt"
grep -q "held_2d" "$work/eval.txt" || fail "eval has no held_2d column"
set +e
"$uwbkit" hanyang run "$L/Trajectory_A/Case_1" --pipeline bogus > /dev/null 2> "$work/err.txt"
rc=$?
set -e
[ "$rc" = 2 ] || fail "--pipeline bogus: exit $rc, expected 2"
[ "$(wc -l < "$work/err.txt")" = 1 ] || fail "--pipeline bogus: expected one line, got: $(cat "$work/err.txt")"
echo "hanyang_cli: ok"
