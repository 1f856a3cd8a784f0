#!/usr/bin/env python3
"""Writes the small example shipped in data/examples/ (used by `make demo` and CLI tests).

A 12 m x 8 m room with six anchors, one tag walking an ellipse at 1.2 m height for 20 s,
ranges to every anchor at 5 Hz with sigma 0.08 m, and a +1.5 m NLoS bias on anchor A3 for
t in [8, 11) s, so the robust solver has something to do. Deterministic: seed 20261214.
Usage: python3 scripts/make_example.py [OUT_DIR]
"""
import json
import math
import random
import sys
from pathlib import Path

SEED = 20261214
out = Path(sys.argv[1] if len(sys.argv) > 1 else Path(__file__).resolve().parent.parent / "data" / "examples")
out.mkdir(parents=True, exist_ok=True)
rng = random.Random(SEED)

anchors = [  # corners at alternating heights, so z is well determined
    {"id": "A0", "x": 0.0, "y": 0.0, "z": 2.6},
    {"id": "A1", "x": 12.0, "y": 0.0, "z": 0.4},
    {"id": "A2", "x": 12.0, "y": 8.0, "z": 2.6},
    {"id": "A3", "x": 0.0, "y": 8.0, "z": 0.5},
    {"id": "A4", "x": 6.0, "y": 4.0, "z": 2.9},
    {"id": "A5", "x": 6.0, "y": -1.0, "z": 1.5},
]
for a in anchors:
    a["sigma_m"] = 0.08  # the site declares its ranging noise; locate uses it as the sigma
(out / "site.json").write_text(json.dumps({"anchors": anchors}, indent=2) + "\n")

sigma = 0.08
lines, truth = [], []
for k in range(100):  # 20 s at 5 Hz
    t0 = 0.2 * k
    for j, a in enumerate(anchors):
        t = round(t0 + 0.004 * j, 6)  # anchors polled in turn, 4 ms apart
        w = 2 * math.pi * t / 20.0
        p = (6.0 + 4.0 * math.cos(w), 4.0 + 2.5 * math.sin(w), 1.2)
        d = math.dist(p, (a["x"], a["y"], a["z"]))
        r = d + rng.gauss(0.0, sigma)
        if a["id"] == "A3" and 8.0 <= t < 11.0:
            r += 1.5
        lines.append({"type": "range", "t": t, "tag": "T1", "anchor": a["id"], "range_m": round(r, 4)})
    tm = t0 + 0.002 * (len(anchors) - 1)  # the epoch mean time of the polls above
    w = 2 * math.pi * tm / 20.0
    truth.append({"type": "truth", "t": round(tm, 6), "id": "T1",
                  "x": round(6.0 + 4.0 * math.cos(w), 6), "y": round(4.0 + 2.5 * math.sin(w), 6), "z": 1.2})

with open(out / "ranges.jsonl", "w") as f:
    for rec in lines + truth:
        f.write(json.dumps(rec) + "\n")
# Range differences for the same walk (as a TDoA system reports them), against A0, with
# independent time-of-arrival noise of 0.05 m per anchor.
toa_sigma = 0.05
with open(out / "tdoa.jsonl", "w") as f:
    for k in range(100):
        t = round(0.2 * k, 6)
        w = 2 * math.pi * t / 20.0
        p = (6.0 + 4.0 * math.cos(w), 4.0 + 2.5 * math.sin(w), 1.2)
        toa = [math.dist(p, (a["x"], a["y"], a["z"])) + rng.gauss(0.0, toa_sigma) for a in anchors]
        for j in range(1, len(anchors)):
            f.write(json.dumps({"type": "tdoa", "t": t, "tag": "T1", "anchor_a": "A0",
                                "anchor_b": anchors[j]["id"], "ddiff_m": round(toa[j] - toa[0], 4)}) + "\n")
        f.write(json.dumps({"type": "truth", "t": t, "id": "T1", "x": round(p[0], 6),
                            "y": round(p[1], 6), "z": 1.2}) + "\n")

print(f"wrote {out}/site.json and {out}/ranges.jsonl ({len(lines)} ranges, {len(truth)} truth)")
