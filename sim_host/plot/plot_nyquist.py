#!/usr/bin/env python3
"""Plot Fig. 7: Nyquist curves of the output-error transfer function.

usage: plot_nyquist.py nyquist.csv OUT.png
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(argv):
    if len(argv) < 3:
        print("usage: plot_nyquist.py nyquist.csv OUT.png", file=sys.stderr)
        return 2
    curves = {}
    with open(argv[1], newline="") as f:
        for row in csv.DictReader(f):
            curves.setdefault(row["t_n"], ([], []))
            curves[row["t_n"]][0].append(float(row["re"]))
            curves[row["t_n"]][1].append(float(row["im"]))
    fig, ax = plt.subplots(figsize=(7, 6))
    labels = {"1": "(a) $T_n = T_m = 1$ s", "0.5": "(b) $T_n = 0.5$ s", "0.05": "(c) $T_n = 0.05$ s"}
    for key, (re, im) in curves.items():
        ax.plot(re, im, label=labels.get(key, "T_n = " + key))
    ax.axhline(0, color="k", lw=0.5)
    ax.axvline(0, color="k", lw=0.5)
    ax.set_xlabel(r"Re $m H_{oe}(j\omega)$")
    ax.set_ylabel(r"Im $m H_{oe}(j\omega)$")
    ax.set_title("Output-error transfer function, $T_m = T_a = 1$ s (discrete RMD filter, h = 0.02 s)")
    ax.grid(True, lw=0.3)
    ax.legend()
    fig.tight_layout()
    tmp = argv[2] + ".tmp.png"
    fig.savefig(tmp, dpi=90)
    os.replace(tmp, argv[2])
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
