#!/usr/bin/env python3
"""Golden outputs of the pipelines a user runs: the change indicator (PX4 EKF2 style).

Each case runs `uwbkit` on a small seeded scenario (seconds) and compares what it wrote, field by
field, with the reference files in tests/golden/<case>/, within a tolerance stated per field
below with the reason for it. A change of behaviour shows up as a failing test and, after
`scripts/regen-golden` (or `make golden`), as a reviewed diff of the reference files.

    golden.py --uwbkit BIN --src SRC --work DIR [--case NAME ...] [--update] [--list]

The references are taken from the command line's output, so they hold while code moves between
the command line and the library. Every CSV column and every floating-point JSON field must have a
tolerance here (JSON integers, strings and booleans are compared exactly): a new column fails
until someone states how exactly it must repeat.

A failure report names the reference file and line, the field, the expected and got values and
the tolerance, e.g.
    tests/golden/locate/locate.csv:12: field x: expected 9.98289, got 9.98301 (|diff| 1.2e-04),
    tolerance abs 1e-06 + rel 0
"""

from __future__ import annotations

import argparse
import csv
import fnmatch
import io
import json
import math
import os
import shutil
import subprocess
import sys
from dataclasses import dataclass, field


@dataclass(frozen=True)
class Tol:
    """|got - expected| <= abs + rel * |expected| for numbers; strings and booleans exact."""
    abs: float = 0.0
    rel: float = 0.0
    ignore: bool = False

    def ok(self, exp, got) -> bool:
        if self.ignore:
            return True
        if isinstance(exp, (int, float)) and isinstance(got, (int, float)) \
                and not isinstance(exp, bool) and not isinstance(got, bool):
            if math.isnan(exp) or math.isnan(got):
                return math.isnan(exp) and math.isnan(got)
            if math.isinf(exp) or math.isinf(got):
                return exp == got
            return abs(got - exp) <= self.abs + self.rel * abs(exp)
        return exp == got

    def __str__(self) -> str:
        if self.ignore:
            return "ignored"
        if self.abs == 0 and self.rel == 0:
            return "exact"
        return f"abs {self.abs:g} + rel {self.rel:g}"


# ---- the tolerances, and why each is what it is ----
# Rounding differences between compilers, libms and CPUs (FMA contraction, vectorised Eigen
# kernels, sin/cos/log in the last ulp) change a double by ~1e-16 relative per operation; an
# iterative solve or a filter carries that to ~1e-12 of its output. The smallest change of
# behaviour we want to see (an option's default, a gate, a weight, a bias model) moves a position
# by a millimetre or more. The tolerances sit between the two, near the middle in log scale.
EXACT = Tol()
# Statuses, ids, counts, flags and record types: any change is a change of behaviour.
IGNORE = Tol(ignore=True)
# Wall-clock figures (a run's duration): not a property of the output.
POS_M = Tol(abs=1e-6)
# Positions and errors [m] printed at full precision: 1 um is 1e3 below 1 mm and 1e6 above
# rounding.
COV = Tol(abs=1e-12, rel=1e-6)
# Covariances [m^2], variances, DOPs, rates, ratios: relative, as they span decades; 1e-12 m^2
# (a 1 um sd) floors the relative test where an entry is near zero.
TIME_S = Tol(abs=1e-9)
# Times [s] derived from integer clocks (ns, DW1000 ticks): 1 ns, far below any epoch or slot.
TICKS = Tol(abs=1)
# DW1000 stamps [15.65 ps ticks]: the simulator rounds a double time of flight to a tick, so a
# 1-ulp difference can move a stamp by one tick (4.7 mm of light travel); two ticks is a change.
PRINTED_4 = Tol(abs=1.01e-4)
PRINTED_5 = Tol(abs=1.01e-5)
PRINTED_6 = Tol(abs=1.01e-6)
# Values printed with 4 (5, 6) decimals: a rounding difference of the value can flip the last
# printed digit by one unit; more than one unit is a change of behaviour.


@dataclass
class Case:
    """Commands run in the work folder, and the files they write compared with references."""
    name: str
    what: str
    commands: list[list[str]]
    outputs: list[str]                       # paths relative to the work folder
    fields: list[tuple[str, Tol]] = field(default_factory=list)  # glob on "type/field" or "field"

    def tol(self, rtype: str, name: str) -> Tol | None:
        for pat, t in self.fields:
            if fnmatch.fnmatchcase(f"{rtype}/{name}", pat) or fnmatch.fnmatchcase(name, pat):
                return t
        return None


def cases() -> list[Case]:
    ex = "{src}/data/examples"
    sc = "{src}/scenarios"
    g = "{src}/tests/golden"
    cov_fields = [("cov_*", COV), ("cov.*", COV), ("pdop", COV)]
    position_fields = [("t", TIME_S), ("id", EXACT), ("x", POS_M), ("y", POS_M), ("z", POS_M),
                       ("status", EXACT), ("n_used", EXACT), ("type", EXACT)] + cov_fields
    return [
        Case("locate", "uwbkit locate, Gauss-Newton, on the shipped example's ranges (100 epochs)",
             [["{uwbkit}", "locate", "--site", f"{ex}/site.json", "--in", f"{ex}/ranges.jsonl",
               "--solver", "gn", "-o", "locate.csv"]],
             ["locate.csv"], position_fields),
        Case("locate-robust", "uwbkit locate, the robust solver, same ranges (A3's NLoS bias)",
             [["{uwbkit}", "locate", "--site", f"{ex}/site.json", "--in", f"{ex}/ranges.jsonl",
               "--solver", "robust", "-o", "locate.csv"]],
             ["locate.csv"], position_fields),
        Case("locate-tdoa", "uwbkit locate on the shipped example's TDoA records, JSON lines out",
             [["{uwbkit}", "locate", "--site", f"{ex}/site.json", "--in", f"{ex}/tdoa.jsonl",
               "--solver", "gn", "-o", "locate.jsonl"]],
             ["locate.jsonl"], position_fields),
        Case("dtdoa", "uwbkit dtdoa on 2 s of the simulated thesis lab (lab-2.5, seed 1), "
             "raw fixes and --track",
             [["{uwbkit}", "simulate", f"{g}/dtdoa_lab.yaml", "-o", "lab", "-q"],
              ["{uwbkit}", "dtdoa", "--site", "lab/site.json", "--in", "lab/records.jsonl",
               "-o", "dtdoa.csv", "--tdoa", "tdoa.csv"],
              ["{uwbkit}", "dtdoa", "--site", "lab/site.json", "--in", "lab/records.jsonl",
               "-o", "track.csv", "--track"]],
             ["dtdoa.csv", "tdoa.csv", "track.csv"],
             position_fields + [("tag", EXACT), ("anchor_a", EXACT), ("anchor_b", EXACT),
                                ("seq", EXACT), ("*diff*_m", POS_M), ("sigma_m", COV)]),
        Case("way", "uwbkit way on the thesis-2.2 scenario, 12 s, seed 3",
             [["{uwbkit}", "way", f"{sc}/way-2.2.yaml", "-o", "w", "--duration", "12",
               "--seed", "3", "--quiet"]],
             ["w/way.csv", "w/path.csv", "w/summary.json"],
             [("epoch", EXACT), ("t_s", PRINTED_4), ("status", EXACT), ("heading_fixed", EXACT),
              ("flip_resolved", EXACT), ("node", EXACT), ("located", EXACT), ("id", EXACT),
              ("turn", EXACT), ("*x_m", PRINTED_4), ("*y_m", PRINTED_4), ("error_m", PRINTED_4),
              # summary.json, full precision
              ("error.*_m", POS_M), ("*.epochs", EXACT), ("*.node", EXACT),
              ("evaluation_fit_rms_m", POS_M), ("path_error.*_m", POS_M),
              ("range_error.*_m", POS_M), ("update_rate.*_hz", COV),
              # the run's settings, echoed: exact as parsed
              ("duration_s", EXACT), ("epoch.*", EXACT), ("slot_s", EXACT),
              ("turn_min_deg", EXACT)]),
        Case("follow", "uwbkit follow, the closed loop of leader-follower.yaml, 20 s, seed 2",
             [["{uwbkit}", "follow", f"{sc}/leader-follower.yaml", "-o", "f", "--duration", "20",
               "--seed", "2", "-q"]],
             ["f/follow.csv", "f/summary.json"],
             [("t", PRINTED_6), ("*yaw*", PRINTED_5), ("kf_var_*", PRINTED_6),
              ("fix_status", EXACT), ("update", EXACT), ("stopped", EXACT), ("ranges", EXACT),
              ("*_x*", PRINTED_4), ("*_y*", PRINTED_4), ("*_z", PRINTED_4),
              ("distance_m", PRINTED_4), ("leader_v*", PRINTED_4),
              # summary.json, full precision
              ("counters.*", EXACT), ("distance_m.*", POS_M), ("fix_cov_m2.*", COV),
              ("fix_rmse_m", POS_M), ("tracking.*", POS_M), ("*rmse*", POS_M),
              ("*_m", POS_M), ("*_m2", COV), ("stopped_fraction", COV),
              # the run's settings, echoed: exact as parsed
              ("duration_s", EXACT), ("command_latency_s", EXACT), ("scored_from_s", EXACT),
              ("retreat_gain_per_s", EXACT)]),
        Case("swarm", "uwbkit swarm, the figure-8 of thesis Figs 3.23-3.24, 2 runs x 30 epochs, "
             "seed 7, one thread",
             [["{uwbkit}", "swarm", "--runs", "2", "--epochs", "30", "--seed", "7",
               "--threads", "1", "-q", "-o", "s"]],
             ["s/swarm_tracks.csv", "s/swarm_hist.csv"],
             [("run", EXACT), ("epoch", EXACT), ("t_s", TIME_S), ("status", EXACT),
              ("swaps", EXACT), ("hovering_group", EXACT), ("axis", EXACT), ("count", EXACT),
              ("bin_*_m", POS_M), ("density_per_m", COV), ("*_m", POS_M)]),
        Case("simulate", "uwbkit simulate on a small DTDoA scenario (a wall, packet loss, "
             "random clocks; 0.08 s, seed 42)",
             [["{uwbkit}", "simulate", f"{g}/sim_small.yaml", "-o", "sim", "-q"]],
             ["sim/records.jsonl", "sim/site.json", "sim/summary.json"],
             [("type", EXACT), ("id", EXACT), ("rx", EXACT), ("tx", EXACT), ("seq", EXACT),
              ("m_seq", EXACT), ("t", TIME_S), ("*_ticks", TICKS), ("m_rx*", TICKS),
              ("m_tx*", TICKS), ("truth/x", POS_M), ("truth/y", POS_M), ("truth/z", POS_M),
              ("yaw_rad", Tol(abs=1e-9)), ("wall_s", IGNORE),
              ("anchors.*", EXACT), ("duration_s", EXACT)]),
    ]
    # The yaw tolerance, 1 nrad, is 1 um at 1 km of lever arm: as POS_M for any site we simulate.


# ---- reading files into records: (line, type, {field: value}) ----
def _num(s: str):
    try:
        return int(s)
    except ValueError:
        pass
    try:
        return float(s)
    except ValueError:
        return s


def _flatten(prefix: str, v, out: dict) -> None:
    if isinstance(v, dict):
        for k, x in v.items():
            _flatten(f"{prefix}.{k}" if prefix else k, x, out)
    elif isinstance(v, list):
        for i, x in enumerate(v):
            _flatten(f"{prefix}.{i}", x, out)
        if not v:
            out[prefix] = "[]"
    else:
        out[prefix] = v


def read_records(path: str, text: str):
    if path.endswith(".csv"):
        rows = list(csv.reader(io.StringIO(text)))
        if not rows:
            return [], []
        header = rows[0]
        recs = []
        for i, r in enumerate(rows[1:], start=2):
            recs.append((i, "", {h: _num(v) for h, v in zip(header, r)}, len(r) != len(header)))
        return header, recs
    if path.endswith(".jsonl"):
        recs = []
        for i, line in enumerate(text.splitlines(), start=1):
            obj = json.loads(line)
            flat: dict = {}
            _flatten("", obj, flat)
            recs.append((i, str(obj.get("type", "")), flat, False))
        return None, recs
    if path.endswith(".json"):
        flat = {}
        _flatten("", json.loads(text), flat)
        return None, [(1, "", flat, False)]
    raise SystemExit(f"golden: cannot compare {path} (not .csv, .jsonl or .json)")


def compare(case: Case, ref_path: str, got_path: str, max_report: int = 20) -> list[str]:
    with open(ref_path) as f:
        ref_text = f.read()
    with open(got_path) as f:
        got_text = f.read()
    h_ref, ref = read_records(ref_path, ref_text)
    h_got, got = read_records(got_path, got_text)
    problems: list[str] = []
    if h_ref is not None and h_ref != h_got:
        problems.append(f"{ref_path}:1: header: expected {h_ref}, got {h_got}")
        return problems
    if len(ref) != len(got):
        problems.append(f"{ref_path}: {len(ref)} records expected, got {len(got)} "
                        f"(the first differing lines follow)")
    json_like = h_ref is None
    n_bad = 0
    untold: set[str] = set()
    for (line, rtype, e, e_ragged), (_, gtype, g, g_ragged) in zip(ref, got):
        if e_ragged or g_ragged:
            problems.append(f"{ref_path}:{line}: row length differs from the header")
            n_bad += 1
            continue
        if rtype != gtype:
            problems.append(f"{ref_path}:{line}: record type: expected {rtype}, got {gtype}")
            n_bad += 1
            continue
        if set(e) != set(g):
            problems.append(f"{ref_path}:{line}: fields: missing {sorted(set(e) - set(g))}, "
                            f"new {sorted(set(g) - set(e))}")
            n_bad += 1
            continue
        for k, ev in e.items():
            t = case.tol(rtype, k)
            if t is None and json_like and not isinstance(ev, float):
                t = EXACT  # JSON keeps integers, strings and booleans apart from floats
            if t is None:
                if k in untold:
                    continue
                untold.add(k)
                problems.append(f"{ref_path}:{line}: field {k}: no tolerance stated for it in "
                                f"tests/golden/golden.py (case {case.name})")
                n_bad += 1
                continue
            gv = g[k]
            if not t.ok(ev, gv):
                d = ""
                if isinstance(ev, (int, float)) and isinstance(gv, (int, float)):
                    d = f" (|diff| {abs(gv - ev):.3g})"
                problems.append(f"{ref_path}:{line}: field {k}: expected {ev!r}, got {gv!r}{d}, "
                                f"tolerance {t}")
                n_bad += 1
        if n_bad >= max_report:
            problems.append(f"{ref_path}: stopped after {max_report} differences")
            break
    return problems


def run_case(case: Case, uwbkit: str, src: str, work: str, update: bool) -> list[str]:
    wdir = os.path.join(work, case.name)
    shutil.rmtree(wdir, ignore_errors=True)
    os.makedirs(wdir)
    for cmd in case.commands:
        argv = [a.format(uwbkit=uwbkit, src=src) for a in cmd]
        p = subprocess.run(argv, cwd=wdir, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                           text=True)
        if p.returncode != 0:
            return [f"{case.name}: `{' '.join(argv)}` exit {p.returncode}: {p.stderr.strip()}"]
    ref_dir = os.path.join(src, "tests", "golden", case.name)
    problems: list[str] = []
    for out in case.outputs:
        got = os.path.join(wdir, out)
        ref = os.path.join(ref_dir, os.path.basename(out))
        if not os.path.exists(got):
            problems.append(f"{case.name}: the run wrote no {out}")
            continue
        if update:
            os.makedirs(ref_dir, exist_ok=True)
            shutil.copyfile(got, ref)
            # Every field must have a tolerance, also when writing a new reference.
            problems += [p for p in compare(case, ref, got) if "no tolerance" in p]
            continue
        if not os.path.exists(ref):
            problems.append(f"{ref} missing: run scripts/regen-golden")
            continue
        problems += [p.replace(src + os.sep, "") for p in compare(case, ref, got)]
    return problems


def self_test(work: str) -> int:
    """The comparison can fail: perturbations of a small CSV and JSONL against the locate case's
    tolerances, each expected to pass or to be reported naming file, line and field."""
    case = next(c for c in cases() if c.name == "locate")
    os.makedirs(work, exist_ok=True)
    ref = os.path.join(work, "ref.csv")
    head = "t,id,x,y,z,cov_xx,cov_xy,cov_xz,cov_yy,cov_yz,cov_zz,status,n_used,pdop\n"
    row = "0.01,T1,9.9,4.0,0.9,0.0026,-0.0009,0.0039,0.0032,-0.0034,0.0248,ok,6,2.19\n"
    with open(ref, "w") as f:
        f.write(head + row + row.replace("0.01,", "0.21,"))
    checks = [  # (name, got text, expected substring of the report or None for a pass)
        ("identical", head + row + row.replace("0.01,", "0.21,"), None),
        ("x within 1 um", head + row.replace("9.9,", "9.9000005,") + row.replace("0.01,", "0.21,"),
         None),
        ("x off by 1 mm", head + row + row.replace("0.01,", "0.21,").replace("9.9,", "9.901,"),
         "ref.csv:3: field x: expected 9.9, got 9.901"),
        ("status changed", head + row.replace(",ok,", ",inconsistent,") + row, "field status"),
        ("cov off by 1e-7 relative", head + row.replace("0.0248", "0.0248000025")
         + row.replace("0.01,", "0.21,"), None),
        ("cov off by 1e-5 relative", head + row.replace("0.0248", "0.02480025")
         + row.replace("0.01,", "0.21,"),
         "field cov_zz"),
        ("a row missing", head + row, "2 records expected, got 1"),
        ("a new column", head.replace("pdop", "pdop,hdop") + row.replace("2.19", "2.19,1"),
         "header"),
    ]
    failed = 0
    for name, text, want in checks:
        got = os.path.join(work, "got.csv")
        with open(got, "w") as f:
            f.write(text)
        report = compare(case, ref, got)
        ok = (not report) if want is None else any(want in p for p in report)
        print(f"self-test {name}: {'ok' if ok else 'FAIL'}" + ("" if ok else f": {report}"))
        failed += not ok
    # A float column with no stated tolerance is itself a failure.
    bare = Case("bare", "", [], [], [("t", TIME_S)])
    with open(ref, "w") as f:
        f.write("t,x\n0,1.5\n")
    report = compare(bare, ref, ref)
    ok = any("field x: no tolerance stated" in p for p in report)
    print(f"self-test untold column: {'ok' if ok else 'FAIL'}")
    failed += not ok
    return 1 if failed else 0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--uwbkit", help="the uwbkit binary")
    ap.add_argument("--src", help="the source tree (holds tests/golden)")
    ap.add_argument("--work", help="scratch folder for the runs")
    ap.add_argument("--case", action="append", help="run only this case (repeatable)")
    ap.add_argument("--update", action="store_true", help="rewrite the reference files")
    ap.add_argument("--list", action="store_true", help="print the case names and exit")
    ap.add_argument("--self-test", action="store_true",
                    help="check that the comparison reports perturbations (needs --work)")
    a = ap.parse_args()
    if a.self_test:
        if not a.work:
            ap.error("--self-test needs --work")
        return self_test(os.path.abspath(a.work))
    all_cases = cases()
    if a.list:
        print(";".join(c.name for c in all_cases), end="")
        return 0
    if not (a.uwbkit and a.src and a.work):
        ap.error("--uwbkit, --src and --work are required")
    src = os.path.abspath(a.src)
    uwbkit = os.path.abspath(a.uwbkit)
    names = {c.name for c in all_cases}
    for n in a.case or []:
        if n not in names:
            ap.error(f"no case {n!r} (cases: {', '.join(sorted(names))})")
    todo = [c for c in all_cases if not a.case or c.name in a.case]
    failed = 0
    for c in todo:
        problems = run_case(c, uwbkit, src, os.path.abspath(a.work), a.update)
        if problems:
            failed += 1
            print(f"golden {c.name}: FAIL ({c.what})")
            for p in problems:
                print("  " + p)
        else:
            print(f"golden {c.name}: {'rewritten' if a.update else 'ok'} ({c.what})")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
