#!/usr/bin/env bash
# An installed uwbkit finds what it ships (share/uwbkit: scenarios, example records) relative to
# its own prefix: install into a scratch prefix, move the prefix elsewhere, remove the source
# tree from reach (run from an empty folder; the binary holds no source path), and run the demo
# and every study, small, from there.
#   relocate_test.sh BUILD_DIR SCRATCH_DIR
set -euo pipefail
build=$1; scratch=$2
fail() { echo "FAIL: $*" >&2; exit 1; }
rm -rf "$scratch"; mkdir -p "$scratch"
cmake --install "$build" --prefix "$scratch/first" > /dev/null
mv "$scratch/first" "$scratch/moved"
u=$scratch/moved/bin/uwbkit
[ -x "$u" ] || fail "no bin/uwbkit in the install"
for f in scenarios/demo-lab.yaml scenarios/lab-2.5.yaml scenarios/leader-follower.yaml examples/site.json; do
  [ -s "$scratch/moved/share/uwbkit/$f" ] || fail "share/uwbkit/$f not installed"
done
src=$(cd "$(dirname "$0")/../.." && pwd)
if grep -q -a -F "$src/scenarios" "$u"; then fail "the binary holds the source path $src/scenarios"; fi
mkdir -p "$scratch/run"; cd "$scratch/run"
run() {  # run NAME ARGS...: exit 0, output kept in NAME.log
  local name=$1; shift
  local rc=0
  "$u" "$@" > "$name.log" 2>&1 || rc=$?
  [ $rc -eq 0 ] || { cat "$name.log" >&2; fail "$name: exit $rc"; }
}
run demo demo --duration 10 --tags 3 --seed 2 -o demo
grep -q '^demo: overall RMSE 2-D' demo.log || fail "demo: no RMSE line"
python3 - demo/demo.sqlite "$scratch/moved/share/uwbkit/scenarios/demo-lab.yaml" <<'PY'
import sqlite3, sys
v = sqlite3.connect(sys.argv[1]).execute(
    "select value from summary where key = 'scenario_file'").fetchone()[0]
assert v == sys.argv[2], f"demo read {v}, not the moved prefix's {sys.argv[2]}"
PY
# Every study, small: the ones that read a shipped scenario and the ones that do not.
run dtdoa-uncertainty study dtdoa-uncertainty --cycles 50 --tolerance 100 -q
run dtdoa-delta study dtdoa-delta --cycles 50 -q
run dtdoa-moving study dtdoa-moving --cycles 50 -q
run follow-baseline study follow-baseline --trials 26 --threads 1 -q -o fb
run follow-bias study follow-bias --trials 4 --threads 1 -q -o fbias
run follow-repeats study follow-repeats --trials 4 --threads 1 -q -o frep
run follow-tracking study follow-tracking --runs 1 --duration 10 --threads 1 -q -o ft
run scalability study scalability --max-sim-tags 10 -q -o sc
run swarm-montecarlo study swarm-montecarlo --trials 4 --epochs 5 --threads 1 -q -o sw
run way-montecarlo study way-montecarlo --trials 4 --threads 1 -q -o wm
n=$("$u" study --help | sed -n '/^Subcommands:/,$p' | grep -c '^  [a-z]')
[ "$n" -eq 10 ] || fail "uwbkit study lists $n studies; this test runs 10: add the new one here"
echo "relocated install: demo and every study ran from $scratch/moved"
