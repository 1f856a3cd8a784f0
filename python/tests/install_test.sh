#!/usr/bin/env bash
# Installs the built tree into a scratch prefix and imports uwbkit from the installed
# site-packages (not the build tree): proves `make install PREFIX=...` gives a working module.
set -euo pipefail
build=$1 prefix=$2 python=$3 sitedir=$4
rm -rf "$prefix"
cmake --install "$build" --prefix "$prefix" > /dev/null
cd "$prefix"
PYTHONPATH="$prefix/$sitedir" "$python" -c "
import sys, numpy as np, uwbkit
assert uwbkit.__file__.startswith('$prefix'), uwbkit.__file__
a = np.array([[0, 0, 0.3], [10, 0, 3], [10, 10, 0.3], [0, 10, 3]], float)
p, cov, st = uwbkit.multilaterate(a, np.linalg.norm(a - [4, 5, 1], axis=1)[None])
assert st[0] == 0 and np.allclose(p, [4, 5, 1])
print('uwbkit imported from', uwbkit.__file__)
"
