#!/usr/bin/env python3
"""Side-by-side: the same EKF scalar range updates by uwbkit (bench/ekf_range_rate.cpp, which
also runs the Crazyflie-style C peer) and by numpy, in one run. Prints both rates, their ratio,
and how far the two final states and covariances are apart.

Problem: a 9-state filter (position, velocity, attitude error, as the Crazyflie's), a tag at
rest at (4, 3, 1.2) m, 8 anchors at the corners of a 10 x 8 x 3 m hall, ranges with sigma
0.1 m, seed fixed (printed). numpy does what a numpy user writes for one step: h = unit vector to
the anchor, S = H P H^T + R, K = P H^T / S, x += K y, Joseph form
P = (I - K H) P (I - K H)^T + K R K^T, symmetrised. uwbkit reads the same measurements from a
file and runs ExtendedKalmanFilter<9> (gate off for the agreement check; both gate settings
timed). Use the system python3 (Debian numpy): /usr/bin/python3.

Usage: /usr/bin/python3 bench/compare_numpy_ekf.py [--n 4096] [--numpy-n 20000] [--seed 1]
        [--bench build/bench/uwb_ekf_range_rate]
"""
import argparse
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

N_STATES = 9
SIGMA = 0.1


def make_measurements(n, rng):
    corners = np.array([[x, y, z] for z in (0.2, 2.8) for y in (0, 8) for x in (0, 10)], dtype=float)
    tag = np.array([4.0, 3.0, 1.2])
    anchors = corners[np.arange(n) % 8]
    ranges = np.linalg.norm(anchors - tag, axis=1) + SIGMA * rng.standard_normal(n)
    return anchors, ranges


def start():
    x = np.zeros(N_STATES)
    x[:3] = [4.5, 2.5, 1.0]
    P = np.diag([1, 1, 1, 0.01, 0.01, 0.01, 1e-4, 1e-4, 1e-4]).astype(float)
    return x, P


def numpy_update(x, P, anchor, z, r=SIGMA * SIGMA, eye=np.eye(N_STATES)):
    d = x[:3] - anchor
    pred = np.linalg.norm(d)
    H = np.zeros((1, N_STATES))
    if pred > 0:
        H[0, :3] = d / pred
    PHt = P @ H.T
    S = (H @ PHt)[0, 0] + r
    K = PHt / S
    x = x + K[:, 0] * (z - pred)
    A = eye - K @ H
    P = A @ P @ A.T + (K * r) @ K.T
    P = 0.5 * (P + P.T)
    return x, P


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--n", type=int, default=4096, help="measurements (a fixed sequence, cycled)")
    ap.add_argument("--numpy-n", type=int, default=20000, help="updates numpy times")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--bench", default="build/bench/uwb_ekf_range_rate")
    ap.add_argument("--min-seconds", type=float, default=3.0)
    args = ap.parse_args()
    if not os.path.exists(args.bench):
        sys.exit(f"compare_numpy_ekf: {args.bench} not found (build the target uwb_ekf_range_rate)")
    print(f"seed {args.seed}, {args.n} measurements, 9 states, sigma {SIGMA} m, numpy {np.__version__}")
    rng = np.random.default_rng(args.seed)
    anchors, ranges = make_measurements(args.n, rng)

    # numpy: one pass for the agreement check, then a timed run of numpy-n updates, restarting
    # from the prior every 64 updates like the C++ bench.
    x, P = start()
    for a, z in zip(anchors, ranges):
        x, P = numpy_update(x, P, a, z)
    x_np, P_np = x, P
    x0, P0 = start()
    t0 = time.perf_counter()
    x, P = x0, P0
    for k in range(args.numpy_n):
        if k % 64 == 0:
            x, P = x0, P0
        i = k % args.n
        x, P = numpy_update(x, P, anchors[i], ranges[i])
    dt = time.perf_counter() - t0
    ns_np = dt * 1e9 / args.numpy_n
    print(f"numpy: {args.numpy_n} updates in {dt:.2f} s: {ns_np:.0f} ns/update")

    with tempfile.TemporaryDirectory() as tmp:
        src = os.path.join(tmp, "measurements.txt")
        dst = os.path.join(tmp, "state.txt")
        with open(src, "w") as f:
            f.write(f"{args.n}\n")
            for a, z in zip(anchors, ranges):
                f.write(f"{a[0]!r} {a[1]!r} {a[2]!r} {z!r}\n")
        run = subprocess.run([args.bench, "--input", src, "--output", dst, "--min-seconds", str(args.min_seconds)],
                             check=True, capture_output=True, text=True)
        print(run.stdout.strip())
        out = np.loadtxt(dst)
    x_uwb, P_uwb = out[:N_STATES], out[N_STATES:].reshape(N_STATES, N_STATES)
    ns_gate, ns_nogate = (float(v) for v in run.stdout.split("uwbkit_ns_per_update")[1].split())
    print(f"agreement after {args.n} updates: max |x_uwbkit - x_numpy| = {np.max(np.abs(x_uwb - x_np)):.2e}, "
          f"max |P_uwbkit - P_numpy| = {np.max(np.abs(P_uwb - P_np)):.2e}")
    print(f"rate ratio uwbkit / numpy = {ns_np / ns_gate:.0f}x (gate on, default), {ns_np / ns_nogate:.0f}x (gate off)")


if __name__ == "__main__":
    main()
