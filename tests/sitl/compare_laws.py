#!/usr/bin/env python3
"""Asserts the winner of a campaign's laws (README "In a current"): for each DOF:FACTOR,
FACTOR x A's mean late RMS <= B's, from rov_sim campaign's summary.csv; every run of both
variants completed. Prints every ratio B / A, also of the DOFs not asserted.

    compare_laws.py SUMMARY.csv A B x:2 y:2 yaw:2
Exit 0 when every assertion holds, 1 otherwise."""
import csv
import sys

DOFS = ["x", "y", "z", "roll", "pitch", "yaw"]


def main():
    path, a, b = sys.argv[1:4]
    want = {}
    for arg in sys.argv[4:]:
        d, f = arg.split(":")
        want[d] = float(f)
    rows = {r["variant"]: r for r in csv.DictReader(open(path))}
    ok = True
    for v in (a, b):
        if v not in rows:
            print(f"compare_laws: no variant {v} in {path}")
            return 1
        if rows[v]["completed"] != rows[v]["runs"]:
            print(f"compare_laws: {v} completed {rows[v]['completed']} of {rows[v]['runs']} runs")
            ok = False
    parts = []
    for d in DOFS:
        ra, rb = float(rows[a]["mean_late_rms_" + d]), float(rows[b]["mean_late_rms_" + d])
        ratio = rb / ra if ra > 0 else float("inf")
        parts.append(f"{d} {ratio:.2f}")
        if d in want and not want[d] * ra <= rb:
            print(f"compare_laws: {d}: {want[d]} x {a} {ra:.4g} > {b} {rb:.4g}")
            ok = False
    print(f"compare_laws: {b} / {a} mean late RMS: " + ", ".join(parts))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
