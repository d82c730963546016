#!/usr/bin/env python3
"""The mechanism of a lost run (README "In a current", issue 21), from the scenario CSV that
`rov_sim campaign FILE --out DIR --run K` writes as DIR/run-K-VARIANT.csv:

    python3 sim_host/plot/plot_lost_run.py DIR/run-9-paper.csv [DIR/run-9-firmware.csv ...] --out lost.png

Per file: roll and pitch; the water-relative speed U_r = |(u, v, w) - R^T v_c| (the current
v_c = (vc_n, vc_e, 0) is earth-fixed, R body-to-NED, Fossen 2011 Sec. 8.3) and the ground
speed; the commanded and delivered pitch moment (tau_c_M, tau_M); the pitch loop's stiffness
M^_55 lambda^2 plus the restoring stiffness against the Munk moment's destabilizing stiffness
(M_33 - M_11) U_r^2 of the simulated vehicle (sim_host/vehicles/bluerov2_heavy.toml: rigid body
13.5 kg plus added mass 6.36 and 18.68 kg, so 12.32 kg); the allocation's saturation
(desat < 1). It prints those figures at a few instants before the departure, so the issue's
estimates can be checked against the run.
"""
import argparse
import csv
import math
import os
import sys

M11, M33 = 13.5 + 6.36, 13.5 + 18.68  # total surge and heave mass of the simulated vehicle [kg]
RESTORING = 1.3  # pitch restoring stiffness z_gb W [N m/rad] (the vehicle file's BG = 1 cm, README)


def load(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    out = {k: [float(r[k]) for r in rows] for k in rows[0]}
    return out


def rotate_to_body(phi, th, psi, vn, ve):
    """R^T (vn, ve, 0): R = Rz(psi) Ry(th) Rx(phi)."""
    cf, sf, ct, st, cp, sp = math.cos(phi), math.sin(phi), math.cos(th), math.sin(th), math.cos(psi), math.sin(psi)
    r = [[cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf],
         [sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf],
         [-st, ct * sf, ct * cf]]
    return [r[0][i] * vn + r[1][i] * ve for i in range(3)]


def derived(d, lam_pitch):
    n = len(d["t"])
    ur, ug = [], []
    for k in range(n):
        vc = rotate_to_body(d["phi"][k], d["theta"][k], d["psi"][k], d.get("vc_n", [0] * n)[k], d.get("vc_e", [0] * n)[k])
        ur.append(math.sqrt(sum((d[c][k] - vc[i]) ** 2 for i, c in enumerate("uvw"))))
        ug.append(math.sqrt(sum(d[c][k] ** 2 for c in "uvw")))
    stiff = [d["th_M55"][k] * lam_pitch ** 2 + RESTORING for k in range(n)]
    munk = [(M33 - M11) * u * u for u in ur]
    return ur, ug, stiff, munk


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("csv", nargs="+")
    ap.add_argument("--out", required=True)
    ap.add_argument("--lambda-pitch", type=float, nargs="*", help="pitch lambda per file [rad/s] (default 2)")
    ap.add_argument("--until", type=float, default=60.0, help="plot up to this time [s]")
    args = ap.parse_args()
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(5, 1, figsize=(10, 13), sharex=True)
    for j, path in enumerate(args.csv):
        d = load(path)
        lam = (args.lambda_pitch or [])[j] if args.lambda_pitch and j < len(args.lambda_pitch) else 2.0
        ur, ug, stiff, munk = derived(d, lam)
        t = d["t"]
        keep = [k for k in range(len(t)) if t[k] <= args.until]
        tt = [t[k] for k in keep]
        name = os.path.basename(path).replace(".csv", "")
        deg = 180.0 / math.pi
        ax[0].plot(tt, [d["theta"][k] * deg for k in keep], label=f"{name} pitch")
        ax[0].plot(tt, [d["phi"][k] * deg for k in keep], "--", label=f"{name} roll")
        ax[1].plot(tt, [ur[k] for k in keep], label=f"{name} U_r (water)")
        ax[1].plot(tt, [ug[k] for k in keep], ":", label=f"{name} ground")
        ax[2].plot(tt, [d["tau_c_M"][k] for k in keep], label=f"{name} commanded M")
        ax[2].plot(tt, [d["tau_M"][k] for k in keep], ":", label=f"{name} delivered M")
        ax[3].plot(tt, [stiff[k] for k in keep], label=f"{name} M^55 lambda^2 + restoring")
        ax[3].plot(tt, [munk[k] for k in keep], "--", label=f"{name} Munk (M33-M11) U_r^2")
        ax[4].plot(tt, [d["desat"][k] for k in keep], label=f"{name} allocation scale")
        last = t[-1]
        print(f"{name}: ends at {last:.2f} s (lambda_pitch {lam})")
        for q in (5.0, 10.0, 20.0, 23.5, last - 3.0, last - 1.0):
            if q < 0 or q > last:
                continue
            k = min(range(len(t)), key=lambda i: abs(t[i] - q))
            print(f"  t {t[k]:6.2f} s: pitch {d['theta'][k] * deg:6.1f} deg, roll {d['phi'][k] * deg:6.1f} deg, "
                  f"x err {d['x'][k] - d['x_d'][k]:5.2f} m, U_r {ur[k]:.2f} m/s (ground {ug[k]:.2f}), "
                  f"stiffness {stiff[k]:.2f} vs Munk {munk[k]:.2f} N m/rad, M^55 {d['th_M55'][k]:.3f}, "
                  f"M^11 {d['th_M11'][k]:.1f}, tau_c_M {d['tau_c_M'][k]:.2f} N m, desat {d['desat'][k]:.2f}")
    ax[0].set_ylabel("[deg]")
    ax[1].set_ylabel("speed [m/s]")
    ax[2].set_ylabel("pitch moment [N m]")
    ax[3].set_ylabel("[N m/rad]")
    ax[4].set_ylabel("desat")
    ax[4].set_xlabel("t [s]")
    for a in ax:
        a.grid(True)
        a.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(args.out, dpi=90)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
