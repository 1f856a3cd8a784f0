#!/usr/bin/env python3
"""Side by side, in one run: 100,000 3-D range solves through `import uwbkit`
(uwbkit.multilaterate), through the C++ batch (bench/batch_solve.cpp, both its paths) and
through scipy.optimize.least_squares, on the problems of bench/compare_scipy.py (the same
generator, seed and sigma). Prints each rate and the ratios the issue sets targets for:
uwbkit-from-Python within 1.3x the C++ batch, and >= 150x scipy.

The Python call is timed around uwbkit.multilaterate alone (arrays already built), repeated
until --min-seconds, as the C++ batch times its solve loop alone. scipy solves a prefix
(--scipy-n, default 2000: at ~1 ms a solve, the full 100,000 take minutes; the rate is per solve).

Usage: /usr/bin/python3 bench/python_multilaterate.py --batch build/bench/uwb_batch_solve
        [--n 100000] [--scipy-n 2000] [--min-seconds 2] [--rounds 3] [--seed 1]
(PYTHONPATH must reach the built package: build/python.)
"""
import argparse
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from compare_scipy import make_problems, scipy_solve  # noqa: E402  (the shared harness)

import uwbkit  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--n", type=int, default=100000)
    ap.add_argument("--scipy-n", type=int, default=2000)
    ap.add_argument("--anchors", type=int, default=6)
    ap.add_argument("--sigma", type=float, default=0.1)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--min-seconds", type=float, default=2.0)
    ap.add_argument("--rounds", type=int, default=3, help="alternating rounds; each side keeps its best")
    ap.add_argument("--batch", default="build/bench/uwb_batch_solve")
    args = ap.parse_args()
    if not os.path.exists(args.batch):
        sys.exit(f"python_multilaterate: {args.batch} not found (cmake --build build --target uwb_batch_solve)")

    rng = np.random.default_rng(args.seed)
    anchors, truth, ranges = make_problems(args.n, args.anchors, args.sigma, rng)
    print(f"seed {args.seed}, {args.n} problems, {args.anchors} anchors (one set per problem), "
          f"sigma {args.sigma} m, uwbkit from {uwbkit.__file__}")

    def python_rate():
        # uwbkit from Python: anchors (n, m, 3), ranges (n, m), Gauss-Newton (the C++ batch's solver).
        passes, t0 = 0, time.perf_counter()
        while True:
            out = uwbkit.multilaterate(anchors, ranges, sigma=args.sigma)
            passes += 1
            dt = time.perf_counter() - t0
            if dt >= args.min_seconds:
                return args.n * passes / dt, out

    # The machine is shared: Python and C++ alternate for --rounds rounds and each keeps its
    # best rate, so a busy moment does not decide the ratio.
    rates = {"python": 0.0, "span": 0.0, "fixed": 0.0}
    est = {}
    with tempfile.TemporaryDirectory() as tmp:
        src = os.path.join(tmp, "problems.txt")
        with open(src, "w") as f:
            f.write(f"{args.n} {args.anchors}\n")
            for a, r in zip(anchors, ranges):
                f.write(" ".join([repr(args.sigma)] + [repr(v) for v in a.ravel()] + [repr(v) for v in r]) + "\n")
        for rnd in range(args.rounds):
            rate, (p, cov, status) = python_rate()
            print(f"round {rnd + 1}: uwbkit.multilaterate (Python): {rate:.0f} solves/s ({1e6 / rate:.3f} us/solve)")
            rates["python"] = max(rates["python"], rate)
            for path in ("span", "fixed"):
                dst = os.path.join(tmp, f"est_{path}.txt")
                run = subprocess.run([args.batch, src, dst, "--min-seconds", str(args.min_seconds), "--path", path],
                                     check=True, capture_output=True, text=True)
                print(f"round {rnd + 1}: " + run.stdout.strip())
                rates[path] = max(rates[path], float(run.stdout.split(" solves/s")[0].rsplit(" ", 1)[1]))
                est[path] = np.loadtxt(dst, usecols=(0, 1, 2))
    rate_py = rates["python"]

    ns = min(args.scipy_n, args.n)
    t0 = time.perf_counter()
    est_sp = scipy_solve(anchors[:ns], ranges[:ns])
    dt = time.perf_counter() - t0
    rate_sp = ns / dt
    print(f"scipy least_squares(lm): {ns} problems in {dt:.2f} s: {rate_sp:.0f} solves/s ({1e6 / rate_sp:.1f} us/solve)")

    ok = uwbkit.usable(status)
    print(f"uwbkit: {int(ok.sum())}/{args.n} usable; largest distance to the C++ batch (span, fixed): "
          f"{np.max(np.linalg.norm(p - est['span'], axis=1)):.2e}, {np.max(np.linalg.norm(p - est['fixed'], axis=1)):.2e} m; "
          f"to scipy on the shared problems: {np.max(np.linalg.norm(p[:ns] - est_sp, axis=1)):.2e} m")
    print(f"best of {args.rounds}: uwbkit from Python {rate_py:.0f}, C++ span {rates['span']:.0f}, "
          f"C++ fixed {rates['fixed']:.0f}, scipy {rate_sp:.0f} solves/s")
    print(f"time per solve, uwbkit from Python / C++ batch: {rates['span'] / rate_py:.3f}x the span path, "
          f"{rates['fixed'] / rate_py:.3f}x the fixed path (target <= 1.3x)")
    print(f"uwbkit-from-Python / scipy rate ratio: {rate_py / rate_sp:.0f}x (target >= 150x)")


if __name__ == "__main__":
    main()
