#!/usr/bin/env python3
"""README "In a current" tables from campaign output directories (runs.csv of rov_sim campaign).

    python3 sim_host/campaigns/tables.py out/one_hour_station out/one_hour_lawnmower

One markdown table per directory, one row per variant, in the campaign file's order:
done, late RMS (after split_s) per DOF as mean (max) over the completed runs, the largest
|roll| and |pitch| error over the whole mission (before and after the split, every run),
drift (mean over runs of the largest |theta(end) - theta(split)| as a share of its range),
end@b (adapted parameters and biases ending at a bound their simulated value is not on,
mean per run), sat (saturated share after the split, mean), and why runs ended early.
With --winner A,B it also prints, per DOF, the ratio of B's mean late RMS to A's.
"""
import argparse
import csv
import math
import os
import re
import sys

DOFS = ["x", "y", "z", "roll", "pitch", "yaw"]
DEG = 180.0 / math.pi


def load(d):
    with open(os.path.join(d, "runs.csv")) as f:
        rows = list(csv.DictReader(f))
    order = []
    for r in rows:
        if r["variant"] not in order:
            order.append(r["variant"])
    return rows, order


def stats(rows, v):
    rs = [r for r in rows if r["variant"] == v]
    done = [r for r in rs if r["completed"] == "1"]
    out = {"runs": len(rs), "done": len(done)}
    for d in DOFS:
        k = DEG if d in ("roll", "pitch", "yaw") else 1.0
        xs = [float(r["late_rms_" + d]) * k for r in done]
        out[d] = (sum(xs) / len(xs), max(xs)) if xs else (float("nan"), float("nan"))
    for d in ("roll", "pitch"):
        xs = [max(float(r["early_max_" + d]), float(r["late_max_" + d])) * DEG for r in done]
        out["max_" + d] = max(xs) if xs else float("nan")
    n = max(1, len(done))
    out["drift"] = sum(float(r["drift_range_max"]) for r in done) / n
    out["end_at_bound"] = sum(float(r["end_at_bound"]) for r in done) / n
    out["sat"] = sum(float(r["late_sat_share"]) for r in done) / n
    # "the controller refused a step at t = T s (fault bits B)": grouped by the bits, the times
    # in order (bits 32 = kKinematicsSingular, core/faults.hpp).
    by_bits, other = {}, set()
    for r in rs:
        if r["completed"] == "1" or not r["failure"]:
            continue
        m = re.search(r"t = ([0-9.]+) s \(fault bits (\d+)\)", r["failure"])
        if m:
            by_bits.setdefault(int(m.group(2)), []).append(float(m.group(1)))
        else:
            other.add(r["failure"])
    names = {32: "Euler singularity"}
    parts = [f"{names.get(b, f'fault bits {b}')} at " + ", ".join(f"{t:.0f}" for t in sorted(ts)) + " s"
             for b, ts in sorted(by_bits.items())]
    out["fail"] = "; ".join(parts + sorted(other))
    return out


def fmt(x, nd):
    return f"{x:.{nd}f}"


def table(d):
    rows, order = load(d)
    print(f"\n{os.path.basename(os.path.normpath(d))}\n")
    print("| variant | done | x [m] | y [m] | z [m] | roll [°] | pitch [°] | yaw [°] | max roll/pitch [°] "
          "| drift | end@b | sat | lost on |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    res = {}
    for v in order:
        s = stats(rows, v)
        res[v] = s
        cells = [v, f"{s['done']}/{s['runs']}"]
        for dd, nd in zip(DOFS, [3, 3, 3, 2, 2, 2]):
            cells.append(f"{fmt(s[dd][0], nd)} ({fmt(s[dd][1], nd)})")
        cells.append(f"{s['max_roll']:.1f} / {s['max_pitch']:.1f}")
        cells.append(f"{100 * s['drift']:.1f} %")
        cells.append(f"{s['end_at_bound']:.1f}")
        cells.append(f"{100 * s['sat']:.1f} %")
        cells.append(s["fail"] or "–")
        print("| " + " | ".join(cells) + " |")
    return res


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dirs", nargs="+")
    ap.add_argument("--winner", help="A,B: print B's mean late RMS over A's per DOF")
    args = ap.parse_args()
    for d in args.dirs:
        res = table(d)
        if args.winner:
            a, b = args.winner.split(",")
            if a in res and b in res:
                ratios = ", ".join(f"{dd} {res[b][dd][0] / res[a][dd][0]:.1f}x" for dd in DOFS if res[a][dd][0] > 0)
                print(f"\n{b} / {a} (mean late RMS): {ratios}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
