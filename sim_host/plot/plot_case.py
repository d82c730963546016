#!/usr/bin/env python3
"""Plot one paper case the way Figs 8-13 lay it out.

usage: plot_case.py CASE.csv OUT.png [TITLE]

Top: heading psi against the reference model psi_d (and the reference r, dotted).
Middle: commanded torque tau_c (solid) against actual torque tau (dotted).
Bottom: parameter estimates m_hat, d_hat scaled 1:100.
The PNG is written to a temporary name and renamed, so a failed run leaves no file.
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
        print("usage: plot_case.py CASE.csv OUT.png [TITLE]", file=sys.stderr)
        return 2
    src, out = argv[1], argv[2]
    title = argv[3] if len(argv) > 3 else os.path.basename(src)
    cols = {}
    with open(src, newline="") as f:
        reader = csv.DictReader(f)
        for name in reader.fieldnames:
            cols[name] = []
        for row in reader:
            for k, v in row.items():
                cols[k].append(float(v))
    t = cols["t"]
    deg = 180.0 / math.pi
    fig, ax = plt.subplots(3, 1, figsize=(9, 9), sharex=True)
    ax[0].plot(t, [v * deg for v in cols["r"]], ":", color="0.5", lw=1, label="r")
    ax[0].plot(t, [v * deg for v in cols["psi_d"]], ":", color="k", lw=1.2, label=r"$\psi_d$ (reference model)")
    ax[0].plot(t, [v * deg for v in cols["psi"]], "-", color="C0", lw=1, label=r"$\psi$")
    ax[0].set_ylabel("heading [deg]")
    ax[0].legend(loc="upper right", fontsize=8)
    ax[1].plot(t, cols["tau_c"], "-", color="C3", lw=0.8, label=r"$\tau_c$ commanded")
    ax[1].plot(t, cols["tau"], ":", color="k", lw=1, label=r"$\tau$ actual")
    ax[1].set_ylabel("torque [N m]")
    ax[1].legend(loc="upper right", fontsize=8)
    ax[2].plot(t, [v / 100.0 for v in cols["m_hat"]], "-", color="C0", label=r"$\hat m$ / 100")
    ax[2].plot(t, [v / 100.0 for v in cols["d_hat"]], "-", color="C2", label=r"$\hat d$ / 100")
    ax[2].axhline(4.0, color="C0", ls=":", lw=0.8)
    ax[2].axhline(1.0, color="C2", ls=":", lw=0.8)
    ax[2].set_ylabel("estimates (1:100)")
    ax[2].set_xlabel("time [s]")
    ax[2].legend(loc="upper right", fontsize=8)
    for a in ax:
        a.grid(True, lw=0.3)
    fig.suptitle(title)
    fig.tight_layout()
    tmp = out + ".tmp.png"
    fig.savefig(tmp, dpi=90)
    os.replace(tmp, out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
