#!/usr/bin/env bash
# uwbkit demo runs end to end and reports both solvers.
set -euo pipefail
uwbkit=$1; src=$2; work=$3
rm -rf "$work"; mkdir -p "$work"; cd "$work"
"$uwbkit" demo -q > out.txt
grep -q '^gn: 100 fixes' out.txt && grep -q '^robust: 100 fixes' out.txt || { cat out.txt; exit 1; }
[ -s uwbkit-demo/positions_robust.csv ]
echo "demo CLI: all checks passed"
