#!/usr/bin/env python3
"""Plan a hall, then position tags in it (thesis 3.2.3: PDoP (3.7)-(3.9), multilateration
(3.3)-(3.5), covariance (3.13)).

Six anchors around a 20 m x 10 m hall. The PDoP map at 1 m shows where the geometry is good;
then 2,000 tags with range noise N(0, 0.1^2) m are solved in one uwbkit.multilaterate call and
their error compared with the solver's own covariance (the CRLB at the truth). Writes
plan_and_solve.png.

Run: PYTHONPATH=build/python /usr/bin/python3 examples/python/plan_and_solve.py [--out DIR]
"""
import argparse
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import uwbkit  # noqa: E402

ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
ap.add_argument("--out", default=".")
ap.add_argument("--seed", type=int, default=1)
args = ap.parse_args()

anchors = np.array([[0, 0, 3.0], [10, 0, 0.5], [20, 0, 3.0], [20, 10, 0.5], [10, 10, 3.0], [0, 10, 0.5]])
sigma = 0.1

# 1. Planning: PDoP over the floor at tag height 1 m.
m = uwbkit.dop_map(anchors, (-2, 22), (-2, 12), 0.25, z=1.0)

# 2. Solving: tags uniform in the hall, one range per anchor, 5 % of the ranges lost (NaN).
print(f"seed {args.seed}")
rng = np.random.default_rng(args.seed)
n = 2000
truth = np.column_stack([20 * rng.random(n), 10 * rng.random(n), np.full(n, 1.0)])
ranges = np.linalg.norm(truth[:, None, :] - anchors[None], axis=2) + rng.normal(0, sigma, (n, len(anchors)))
ranges[rng.random(ranges.shape) < 0.05] = np.nan
p, cov, status = uwbkit.multilaterate(anchors, ranges, sigma=sigma)
ok = uwbkit.usable(status)
err = np.linalg.norm(p - truth, axis=1)
predicted = np.sqrt(np.trace(cov, axis1=1, axis2=2))
names, counts = np.unique(uwbkit.status_names(status), return_counts=True)
print("status:", dict(zip(names, counts.tolist())))
print(f"3-D error over usable fixes: rms {np.sqrt(np.mean(err[ok] ** 2)):.3f} m, "
      f"predicted rms sqrt(mean trace cov) {np.sqrt(np.mean(predicted[ok] ** 2)):.3f} m; "
      f"median {np.median(err[ok]):.3f} m against {np.median(predicted[ok]):.3f} m predicted; "
      f"{int((err[ok] > 1.0).sum())} fixes off by more than 1 m (a lost range can leave the mirror "
      f"solution in the weak vertical direction)")

fig, ax = plt.subplots(1, 2, figsize=(12, 4.5))
pc = ax[0].pcolormesh(m["x"], m["y"], np.minimum(m["pdop"], 5), shading="auto")
ax[0].plot(anchors[:, 0], anchors[:, 1], "r^", label="anchors")
fig.colorbar(pc, ax=ax[0], label="PDoP (clipped at 5)")
ax[0].set(title="PDoP at z = 1 m", xlabel="x [m]", ylabel="y [m]", aspect="equal")
ax[0].legend(loc="upper right")
ax[1].scatter(predicted[ok], err[ok], s=3, alpha=0.4)
lim = np.percentile(err[ok], 99.5)
ax[1].plot([0, lim], [0, lim], "k--", lw=1, label="error = predicted")
ax[1].set(title="error against sqrt(trace cov)", xlabel="predicted [m]", ylabel="|p - truth| [m]")
ax[1].legend()
out = os.path.join(args.out, "plan_and_solve.png")
fig.tight_layout()
fig.savefig(out, dpi=120)
print(f"figure: {out}")
