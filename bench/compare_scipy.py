#!/usr/bin/env python3
"""Side-by-side: the same generated range problems solved by uwbkit and by
scipy.optimize.least_squares, in one run. Prints both rates, their ratio, and each one's
mean squared error against the CRLB.

Problems: 3-D, M anchors (default 6) on a 20 m x 20 m x 3 m hall, tag uniform inside, range
noise N(0, sigma^2) with sigma = 0.1 m; seed fixed (printed). uwbkit runs its Gauss-Newton
(linear start included) through bench/batch_solve.cpp; scipy runs least_squares (method 'lm',
the closest to Gauss-Newton, with the analytic Jacobian) from the same kind of linear start,
computed with numpy and timed with it. Use the system python3 (Debian numpy/scipy).

Usage: python3 bench/compare_scipy.py [--n 100000] [--scipy-n 100000] [--anchors 6]
        [--batch build/bench/uwb_batch_solve] [--seed 1]
"""
import argparse
import os
import subprocess
import sys
import tempfile
import time

import numpy as np
import scipy
from scipy.optimize import least_squares


def make_problems(n, m, sigma, rng):
    anchors = np.empty((n, m, 3))
    for i in range(m):
        ang = 2 * np.pi * i / m + 0.2 * rng.random(n)
        anchors[:, i, 0] = 10 + 10 * np.cos(ang)
        anchors[:, i, 1] = 10 + 10 * np.sin(ang)
        anchors[:, i, 2] = 3.0 if i % 2 else 0.3
    truth = np.column_stack([4 + 12 * rng.random(n), 4 + 12 * rng.random(n), 0.5 + 2 * rng.random(n)])
    ranges = np.linalg.norm(anchors - truth[:, None, :], axis=2) + rng.normal(0, sigma, (n, m))
    return anchors, truth, ranges


def crlb_trace(anchors, truth, sigma):
    u = truth[:, None, :] - anchors
    u /= np.linalg.norm(u, axis=2, keepdims=True)
    fim = np.einsum("nmi,nmj->nij", u, u) / sigma**2
    return np.trace(np.linalg.inv(fim), axis1=1, axis2=2)


def linear_start(a, r):
    ref = a[0]
    A = 2 * (a[1:] - ref)
    b = np.sum(a[1:] ** 2, axis=1) - np.sum(ref**2) - r[1:] ** 2 + r[0] ** 2
    return np.linalg.lstsq(A, b, rcond=None)[0]


def scipy_solve(anchors, ranges):
    out = np.empty((len(anchors), 3))
    for k, (a, r) in enumerate(zip(anchors, ranges)):
        def fun(p):
            return np.linalg.norm(p - a, axis=1) - r

        def jac(p):
            d = p - a
            return d / np.linalg.norm(d, axis=1)[:, None]

        out[k] = least_squares(fun, linear_start(a, r), jac=jac, method="lm", xtol=1e-9).x
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--n", type=int, default=100000, help="problems for uwbkit (and the error study)")
    ap.add_argument("--scipy-n", type=int, default=100000, help="problems scipy solves (a prefix)")
    ap.add_argument("--anchors", type=int, default=6)
    ap.add_argument("--sigma", type=float, default=0.1)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--batch", default="build/bench/uwb_batch_solve")
    ap.add_argument("--uwbkit", help=argparse.SUPPRESS)  # accepted from `make bench`
    args = ap.parse_args()
    if not os.path.exists(args.batch):
        sys.exit(f"compare_scipy: {args.batch} not found (build it: make bench)")

    print(f"seed {args.seed}, {args.n} problems, {args.anchors} anchors, sigma {args.sigma} m, "
          f"numpy {np.__version__}, scipy {scipy.__version__}")
    rng = np.random.default_rng(args.seed)
    anchors, truth, ranges = make_problems(args.n, args.anchors, args.sigma, rng)
    crlb = crlb_trace(anchors, truth, args.sigma)

    rates, results = {}, {}
    with tempfile.TemporaryDirectory() as tmp:
        src = os.path.join(tmp, "problems.txt")
        with open(src, "w") as f:
            f.write(f"{args.n} {args.anchors}\n")
            for a, r in zip(anchors, ranges):
                f.write(" ".join([repr(args.sigma)] + [repr(v) for v in a.ravel()] + [repr(v) for v in r]) + "\n")
        for path in ("span", "fixed"):
            dst = os.path.join(tmp, f"estimates_{path}.txt")
            run = subprocess.run([args.batch, src, dst, "--min-seconds", "2", "--path", path],
                                 check=True, capture_output=True, text=True)
            print(run.stdout.strip())
            rates[path] = float(run.stdout.split(" solves/s")[0].rsplit(" ", 1)[1])
            results[path] = (np.loadtxt(dst, usecols=(0, 1, 2)), np.loadtxt(dst, usecols=3, dtype=str))
    est_uwb, status = results["span"]
    if np.max(np.abs(results["fixed"][0] - est_uwb)) > 1e-12:
        sys.exit("compare_scipy: the fixed and span paths disagree")
    rate_uwb = rates["span"]

    ns = min(args.scipy_n, args.n)
    t0 = time.perf_counter()
    est_sp = scipy_solve(anchors[:ns], ranges[:ns])
    dt = time.perf_counter() - t0
    rate_sp = ns / dt
    print(f"scipy least_squares(lm): {ns} problems in {dt:.2f} s: {rate_sp:.0f} solves/s ({1e6 / rate_sp:.1f} us/solve)")

    ok = status == "ok"
    mse_uwb = np.mean(np.sum((est_uwb[ok] - truth[ok]) ** 2, axis=1)) / np.mean(crlb[ok])
    mse_sp = np.mean(np.sum((est_sp - truth[:ns]) ** 2, axis=1)) / np.mean(crlb[:ns])
    agree = np.max(np.linalg.norm(est_uwb[:ns] - est_sp, axis=1))
    others = {str(k): int(v) for k, v in zip(*np.unique(status[~ok], return_counts=True))}
    print(f"uwbkit: {ok.sum()}/{args.n} ok {others if others else ''}; mean squared error / CRLB trace = {mse_uwb:.4f}")
    if (~ok).any():
        k = int(np.flatnonzero(~ok)[0])
        print(f"  first not ok: problem {k}, truth {truth[k]}, uwbkit {est_uwb[k]}"
              + (f", scipy {est_sp[k]}" if k < ns else ""))
    print(f"scipy:  mean squared error / CRLB trace = {mse_sp:.4f}")
    print(f"largest distance between the two estimates on the shared problems: {agree:.2e} m")
    print(f"rate ratio uwbkit / scipy = {rate_uwb / rate_sp:.0f}x (solve_gauss_newton, Result out); "
          f"{rates['fixed'] / rate_sp:.0f}x (FixedMultilateration, allocation-free)")


if __name__ == "__main__":
    main()
