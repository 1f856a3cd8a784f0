#!/usr/bin/env python3
"""Side-by-side: uwbkit's relative maps (bench/mds_rate.cpp) and sklearn.manifold.MDS on the same
distance matrices, in one run. Prints both rates, their ratio, and both stresses.

Cases (seed fixed, printed): 6 nodes uniform in a 15 x 15 m square (the thesis's WAY set-up,
225 m^2) and 100 nodes at the same density (a 60 x 60 m square); ranges with sigma 0.1 m,
symmetric. uwbkit: classical MDS (2.3)-(2.7) and SMACOF from the classical start (at most 300
iterations, relative tolerance 1e-9, the default; and 1e-4, an early stop closer to sklearn's
eps). sklearn: MDS(n_components=2, metric=True,
dissimilarity="precomputed") with its defaults (n_init=4 random starts, max_iter=300, eps=1e-3,
random_state=seed), and, as a second, kinder line, n_init=1 started from the classical solution
(computed in numpy, outside the timing). Stress is the raw stress sum_{i<j} (delta_ij - d_ij)^2
recomputed here from each returned configuration for both (sklearn's own stress_ belongs to the
iterate before its last update). Each side is timed over all matrices, best of --rounds.
Use the system python3 (Debian python3-sklearn): /usr/bin/python3.

Usage: /usr/bin/python3 bench/compare_sklearn_mds.py [--seed 1] [--count6 200] [--count100 10]
        [--rounds 3] [--min-seconds 2] [--bench build/bench/uwb_mds_rate]
"""
import argparse
import os
import subprocess
import sys
import tempfile
import time
import warnings

import numpy as np
import sklearn
from sklearn.manifold import MDS

SIGMA = 0.1


def make_matrices(n, count, rng):
    side = 15.0 if n <= 6 else 6.0 * np.sqrt(n)
    out = []
    for _ in range(count):
        p = rng.uniform(0.0, side, size=(n, 2))
        r = np.linalg.norm(p[:, None, :] - p[None, :, :], axis=2)
        e = np.triu(SIGMA * rng.standard_normal((n, n)), 1)
        out.append(r + e + e.T)
    return out


def stress(r, x):
    d = np.linalg.norm(x[:, None, :] - x[None, :, :], axis=2)
    return float(((r - d) ** 2)[np.triu_indices(len(r), 1)].sum())


def classical(r):
    n = len(r)
    h = np.eye(n) - np.ones((n, n)) / n
    g = -0.5 * h @ (r * r) @ h
    w, v = np.linalg.eigh(g)
    return v[:, ::-1][:, :2] * np.sqrt(np.maximum(w[::-1][:2], 0))


def time_sklearn(ms, rounds, seed, inits=None):
    best = float("inf")
    xs = None
    for _ in range(rounds):
        t0 = time.perf_counter()
        out = []
        for k, r in enumerate(ms):
            if inits is None:
                mds = MDS(n_components=2, metric=True, dissimilarity="precomputed",
                          random_state=seed, normalized_stress=False)
                out.append(mds.fit_transform(r))
            else:
                mds = MDS(n_components=2, metric=True, dissimilarity="precomputed",
                          random_state=seed, n_init=1, normalized_stress=False)
                out.append(mds.fit_transform(r, init=inits[k]))
        best = min(best, (time.perf_counter() - t0) / len(ms))
        xs = out
    return best * 1e9, xs


def run_uwb(bench, method, ms, tmp, min_seconds, rounds, tolerance=None):
    src = os.path.join(tmp, f"in_{method}_{len(ms[0])}.txt")
    dst = os.path.join(tmp, f"out_{method}_{len(ms[0])}.txt")
    n = len(ms[0])
    with open(src, "w") as f:
        f.write(f"{len(ms)} {n}\n")
        for r in ms:
            f.write("\n".join(" ".join(repr(float(v)) for v in row) for row in r) + "\n")
    cmd = [bench, "--method", method, "--input", src, "--output", dst,
           "--min-seconds", str(min_seconds), "--rounds", str(rounds)]
    if tolerance is not None:
        cmd += ["--tolerance", str(tolerance)]
    run = subprocess.run(cmd, check=True, capture_output=True, text=True)
    vals = {}
    for line in run.stdout.splitlines():
        parts = line.split()
        keys = ("ns_per_solve", "mean_iterations", "mean_stress", "status_not_ok")
        if len(parts) == 2 and parts[0] in keys:
            vals[parts[0]] = float(parts[1])
    with open(dst) as f:
        lines = f.read().split("\n")
    xs = []
    k = 0
    for _ in ms:
        k += 1  # the stress line
        xs.append(np.array([[float(v) for v in lines[k + i].split()] for i in range(n)]))
        k += n
    return vals, xs


def report(name, ms, uwb_vals, uwb_xs, sk_ns, sk_xs):
    su = np.array([stress(r, x) for r, x in zip(ms, uwb_xs)])
    ss = np.array([stress(r, x) for r, x in zip(ms, sk_xs)])
    le = int(np.sum(su <= ss * (1 + 1e-9) + 1e-12))
    print(f"  {name}: uwbkit {uwb_vals['ns_per_solve'] / 1e3:.1f} us/solve "
          f"({uwb_vals['mean_iterations']:.1f} iterations), sklearn {sk_ns / 1e3:.1f} us/solve: "
          f"ratio {sk_ns / uwb_vals['ns_per_solve']:.1f}x; mean stress uwbkit {su.mean():.6g} m^2, "
          f"sklearn {ss.mean():.6g} m^2; uwbkit <= sklearn on {le}/{len(ms)} matrices "
          f"(max excess {np.max(su - ss):.3g} m^2)")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--count6", type=int, default=200, help="6-node matrices")
    ap.add_argument("--count100", type=int, default=10, help="100-node matrices")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--min-seconds", type=float, default=2.0, help="uwbkit timing per method")
    ap.add_argument("--bench", default="build/bench/uwb_mds_rate")
    args = ap.parse_args()
    if not os.path.exists(args.bench):
        sys.exit(f"compare_sklearn_mds: {args.bench} not found (build the target uwb_mds_rate)")
    warnings.filterwarnings("ignore", category=FutureWarning)
    print(f"seed {args.seed}, sigma {SIGMA} m, sklearn {sklearn.__version__}, "
          f"numpy {np.__version__}")
    rng = np.random.default_rng(args.seed)
    with tempfile.TemporaryDirectory() as tmp:
        for n, count in ((6, args.count6), (100, args.count100)):
            ms = make_matrices(n, count, rng)
            inits = [classical(r) for r in ms]
            print(f"{n} nodes, {count} matrices:")
            sk_ns, sk_xs = time_sklearn(ms, args.rounds, args.seed)
            sk1_ns, sk1_xs = time_sklearn(ms, args.rounds, args.seed, inits)
            for method, tol in (("classical", None), ("smacof", None), ("smacof", 1e-4)):
                vals, xs = run_uwb(args.bench, method, ms, tmp, args.min_seconds, args.rounds,
                                   tol)
                if vals.get("status_not_ok", 0):
                    print(f"  note: uwbkit {method}: {int(vals['status_not_ok'])} solves not kOk "
                          "(kMaxIterations or kDegenerateGeometry)")
                name = method if tol is None else f"{method} tol {tol:g}"
                report(f"{name:16s} vs sklearn default (n_init=4)", ms, vals, xs, sk_ns, sk_xs)
                report(f"{name:16s} vs sklearn n_init=1, classical start", ms, vals, xs,
                       sk1_ns, sk1_xs)


if __name__ == "__main__":
    main()
