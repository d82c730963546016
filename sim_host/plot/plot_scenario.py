#!/usr/bin/env python3
"""Plot a 6-DOF scenario run (rov_sim scenario).

usage: plot_scenario.py RUN.csv OUT.png [TITLE]

Panels: track in the horizontal plane; position against the reference model; attitude;
commanded (solid) against actual (dotted) wrench; thruster forces; selected estimates.
The PNG is written under a temporary name and renamed.
"""
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(argv):
    if len(argv) < 3:
        print("usage: plot_scenario.py RUN.csv OUT.png [TITLE]", file=sys.stderr)
        return 2
    with open(argv[1], newline="") as f:
        reader = csv.DictReader(f)
        cols = {k: [] for k in reader.fieldnames}
        for row in reader:
            for k, v in row.items():
                cols[k].append(float(v))
    t = cols["t"]
    deg = 180.0 / math.pi
    fig, ax = plt.subplots(3, 2, figsize=(13, 11))
    a = ax[0][0]
    a.plot(cols["y"], cols["x"], "-", lw=1, label="vehicle")
    a.plot(cols["y_d"], cols["x_d"], ":", color="k", lw=1, label="reference model")
    a.set_xlabel("east y [m]")
    a.set_ylabel("north x [m]")
    a.set_aspect("equal", adjustable="datalim")
    a.legend(fontsize=8)
    a.set_title("track")
    a = ax[0][1]
    for n, c in (("x", "C0"), ("y", "C1"), ("z", "C2")):
        a.plot(t, cols[n], "-", color=c, lw=1, label=n)
        a.plot(t, cols[n + "_d"], ":", color=c, lw=1)
    a.set_ylabel("position [m] (dotted: reference)")
    a.legend(fontsize=8)
    a = ax[1][0]
    for n, c in (("phi", "C0"), ("theta", "C1"), ("psi", "C2")):
        a.plot(t, [v * deg for v in cols[n]], "-", color=c, lw=1, label=n)
        a.plot(t, [v * deg for v in cols[n + "_d"]], ":", color=c, lw=1)
    a.set_ylabel("attitude [deg] (dotted: reference)")
    a.legend(fontsize=8)
    a = ax[1][1]
    for n, c in (("X", "C0"), ("Y", "C1"), ("Z", "C2"), ("N", "C3")):
        a.plot(t, cols["tau_c_" + n], "-", color=c, lw=0.8, label=n)
        a.plot(t, cols["tau_" + n], ":", color=c, lw=0.8)
    a.set_ylabel("wrench [N, N m] (dotted: actual)")
    a.legend(fontsize=8)
    a = ax[2][0]
    j = 1
    while ("f_c_%d" % j) in cols:
        a.plot(t, cols["f_c_%d" % j], "-", lw=0.7, label="T%d" % j)
        j += 1
    a.set_ylabel("thruster command [N]")
    a.set_xlabel("time [s]")
    a.legend(fontsize=7, ncol=4)
    a = ax[2][1]
    for n in ("th_M11", "th_M22", "th_M33", "th_WmB"):
        a.plot(t, cols[n], lw=1, label=n[3:])
    a.set_ylabel("estimates [kg, N]")
    a.set_xlabel("time [s]")
    a.legend(fontsize=8)
    for row in ax:
        for a in row:
            a.grid(True, lw=0.3)
    fig.suptitle(argv[3] if len(argv) > 3 else os.path.basename(argv[1]))
    fig.tight_layout()
    tmp = argv[2] + ".tmp.png"
    fig.savefig(tmp, dpi=80)
    os.replace(tmp, argv[2])
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
