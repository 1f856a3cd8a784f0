#!/usr/bin/env python3
"""A relative map from inter-node ranges (thesis 2.2): classical MDS (2.3)-(2.7) of a noisy
range matrix, SMACOF refinement with two links missing, and the Procrustes alignment (2.11)
onto the truth to score it. Writes relative_map.png.

Run: PYTHONPATH=build/python /usr/bin/python3 examples/python/relative_map.py [--out DIR]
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
ap.add_argument("--seed", type=int, default=3)
args = ap.parse_args()
print(f"seed {args.seed}")
rng = np.random.default_rng(args.seed)

truth = rng.random((12, 2)) * [15, 8]
d = np.linalg.norm(truth[:, None] - truth[None], axis=2)
noise = rng.normal(0, 0.1, d.shape)
ranges = np.abs(d + (noise + noise.T) / np.sqrt(2))
np.fill_diagonal(ranges, 0)
w = 1 - np.eye(12)
for i, j in [(0, 11), (3, 7)]:  # two links never measured
    w[i, j] = w[j, i] = 0
    ranges[i, j] = ranges[j, i] = np.nan

mds, stress0, st0 = uwbkit.classical_mds(ranges, dim=2, weights=w)
sm, stress, iters, st = uwbkit.smacof(ranges, dim=2, weights=w, init=mds)
print(f"classical MDS ({uwbkit.status_names(st0)}): stress {stress0:.3f} m^2; "
      f"SMACOF ({uwbkit.status_names(st)}, {iters} iterations): stress {stress:.3f} m^2")
R, t, rms, sa = uwbkit.procrustes(sm, truth, allow_reflection=True)
aligned = sm @ R.T + t
print(f"aligned onto the truth: rms {rms:.3f} m, reflection {np.linalg.det(R) < 0}")

fig, ax = plt.subplots(figsize=(8, 4.5))
ax.plot(truth[:, 0], truth[:, 1], "ko", mfc="none", ms=9, label="truth")
ax.plot(aligned[:, 0], aligned[:, 1], "r+", ms=9, label="SMACOF, aligned")
ax.set(title=f"relative map: rms {rms:.3f} m after alignment", xlabel="x [m]", ylabel="y [m]", aspect="equal")
ax.legend()
png = os.path.join(args.out, "relative_map.png")
fig.tight_layout()
fig.savefig(png, dpi=120)
print(f"figure: {png}")
