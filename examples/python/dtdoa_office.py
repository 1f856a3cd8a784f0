#!/usr/bin/env python3
"""DTDoA in an office (thesis 2.5): the simulator's rx records through the DTDoA engine.

The scenario scenarios/office-dtdoa.yaml is run for 20 s (uwbkit.simulate: records and truth as
columns, and the site of its fixed anchors); every tag's rx records go through uwbkit.dtdoa
(clock sync from the anchors' relays, eq. (2.46), the TDoA solve). The fixes are plotted over
the true tracks and their error against the truth summarised. Writes dtdoa_office.png and the
fixes as dtdoa_office.jsonl (uwbkit.write_records).

Run: PYTHONPATH=build/python /usr/bin/python3 examples/python/dtdoa_office.py [--out DIR]
"""
import argparse
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import uwbkit  # noqa: E402

here = os.path.dirname(os.path.abspath(__file__))
ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
ap.add_argument("--scenario", default=os.path.join(here, "..", "..", "scenarios", "office-dtdoa.yaml"))
ap.add_argument("--seconds", type=float, default=20.0)
ap.add_argument("--out", default=".")
args = ap.parse_args()

recs, site, stats = uwbkit.simulate(args.scenario, duration_s=args.seconds)
print(f"simulated {args.seconds} s: {stats['frames']} frames, {len(recs['rx']['t'])} rx records")
out, counters = uwbkit.dtdoa(site, recs)
pos, truth = out["position"], recs["truth"]
print(f"dtdoa: {counters['fixes']} fixes from {counters['cycles']} cycles")
uwbkit.write_records(os.path.join(args.out, "dtdoa_office.jsonl"), out)

# Error of each fix against its tag's truth, interpolated at the fix's time.
tids = np.asarray(truth["id"])
err = []
fig, ax = plt.subplots(figsize=(7, 6))
for tag in sorted(set(pos["id"])):
    k = np.flatnonzero(np.asarray(pos["id"]) == tag)
    j = np.flatnonzero(tids == tag)
    tx = np.interp(pos["t"][k], truth["t"][j], truth["x"][j])
    ty = np.interp(pos["t"][k], truth["t"][j], truth["y"][j])
    err.extend(np.hypot(pos["x"][k] - tx, pos["y"][k] - ty))
    ax.plot(truth["x"][j], truth["y"][j], "-", lw=1)
    ax.plot(pos["x"][k], pos["y"][k], ".", ms=2, label=tag)
a = site.positions
ax.plot(a[:, 0], a[:, 1], "k^", label="anchors")
ax.set(title="DTDoA fixes (dots) over the true tracks", xlabel="x [m]", ylabel="y [m]", aspect="equal")
ax.legend(fontsize=7, loc="best")
err = np.asarray(err)
print(f"horizontal error: median {np.median(err):.3f} m, p95 {np.quantile(err, 0.95):.3f} m")
png = os.path.join(args.out, "dtdoa_office.png")
fig.tight_layout()
fig.savefig(png, dpi=120)
print(f"figure: {png}")
