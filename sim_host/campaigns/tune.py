#!/usr/bin/env python3
"""One tuning procedure for both laws of README "In a current" (issue 21).

    python3 sim_host/campaigns/tune.py --rov-sim build/sim_host/rov_sim --law pid --out out/tune_pid --jobs 1
    python3 sim_host/campaigns/tune.py --rov-sim build/sim_host/rov_sim --law disturbance --out out/tune_dist --jobs 1

(the two at once on a 2-core machine, about 5 minutes; the results do not depend on --jobs).

Both laws get the same search on the same tuning seas, which are not the evaluation seas:
  - tuning campaigns: the lawn-mower (lawnmower_current.toml, the 200 s pattern) and station
    keeping (station_keeping_current.toml), 4 runs of 200 s each (late RMS after 60 s), seed
    101 (the one-hour campaigns use seed 1), a current drawn over [0, 0.3] m/s (0 included: the nominal,
    current-free sea is part of the set), MRU noise and thrusters +-5 % as the scenarios have;
  - parameters: one bandwidth per DOF group (x/y, z, roll/pitch, yaw) [rad/s] and, for the
    adaptive law, the bias gain scale; every other gain follows from them by a stated rule
    (pid_gains / dist_gains below);
  - cost: sum over both campaigns of the mean late RMS per DOF, normalized by the issue's
    goals (x, y 0.05 m, z 0.02 m, roll/pitch 0.5 deg, yaw 1 deg), plus 100 per run not completed;
  - a bandwidth cap, the same for both laws: no loop faster than 1 / (4 T_a) = 5 rad/s, T_a =
    0.05 s the thrusters' lag (the vehicle file): a lag T_a costs omega T_a of phase, 14 deg at
    the cap, and at 50 Hz the cap is a tenth of the sample rate's 314 rad/s. Without it the
    search drives the PID's inner loops to 10-20 rad/s, where position and rate noise become
    thruster chatter the cost does not see;
  - search: coarse passes, each parameter in turn over 0.1, 0.3, 1, 2, 5 rad/s (the bias scale
    over 0.1, 0.3, 1, 3) with the others at their best so far, repeated until a pass improves
    nothing (at most --sweeps); then coordinate descent,
    each parameter over the factors 0.71 and 1.41 of its value, until a sweep improves nothing
    (at most --sweeps); then pairs: every pair of parameters over the factors 0.5, 1, 2 of
    their values (3 x 3), one pass (--pair-sweeps). The best file is
    written as OUT/best.toml and every evaluation to OUT/log.csv. Start: the scenarios' bandwidths (x/y 0.3, z 0.4, roll/pitch 2, yaw 1);
  - the nav cap after the search (nav_cap below): the x/y bandwidth lowered by 0.71 until POSHOLD
    on the navigation estimate in a current holds the station goal; best.toml is the capped file.

    python3 sim_host/campaigns/tune.py --rov-sim build/sim_host/rov_sim --law pid --params "{'xy': 5.0, 'z': 5.0, 'rp': 5.0, 'yaw': 5.0}" --out out/cap_pid
    python3 sim_host/campaigns/tune.py --rov-sim build/sim_host/rov_sim --law firmware [--controller FILE] --out out/cap_fw

(--params: the search skipped, only the nav cap; --law firmware: the nav cap on rov_firmware.toml's
[controller], or FILE's, instead of tune.py's gain rules.) Both laws' files carry REF_LIMITS.
"""
import argparse
import csv
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
SCEN = os.path.join(HERE, "..", "scenarios")

# Nominal total masses M_ii = rigid body + added mass of the vehicle file
# (sim_host/vehicles/bluerov2_heavy.toml: 13.5 kg, I = 0.26/0.23/0.37, added mass [VB]).
M = [13.5 + 6.36, 13.5 + 7.12, 13.5 + 18.68, 0.26 + 0.189, 0.23 + 0.135, 0.37 + 0.222]
GOAL = [0.05, 0.05, 0.02, 0.5, 0.5, 1.0]  # x, y, z [m]; roll, pitch, yaw [deg]
GROUPS = {"xy": (0, 1), "z": (2,), "rp": (3, 4), "yaw": (5,)}

MRAC_COMMON = """dofs = ["x", "y", "z", "roll", "pitch", "yaw"]
zeta = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]
rmd = true
rmd_t_m_s = 0.05
rmd_t_n_s = 0.05
rma = true
normalize = true
projection = true
[controller.gamma_inv]
mass = [5.0, 5.0, 5.0, 0.1, 0.1, 0.1]
linear_damping = [300.0, 300.0, 300.0, 2.0, 2.0, 2.0]
quadratic_damping = [2000.0, 2000.0, 2000.0, 2.0, 2.0, 2.0]
net_weight = 1000.0
restoring_moment = [0.5, 0.5, 0.5]
"""


def vec(v):
    return "[" + ", ".join(f"{x:.6g}" for x in v) + "]"


def per_dof(p):
    w = [0.0] * 6
    for g, idx in GROUPS.items():
        for i in idx:
            w[i] = p[g]
    return w


# The reference input's rate limits (core/reference_model.hpp shape()): part of the reference
# both laws fly, like omega_0, and not tuned; rov_firmware.toml's.
REF_LIMITS = """reference_speed_max_m_s = [0.25, 0.25, 0.25]
reference_rate_max_deg_s = [45.0, 45.0, 45.0]
"""


def reference_omega(w):
    # The reference model (34) is the same for both laws and not tuned: the scenarios'.
    return [0.3, 0.3, 0.4, 2.0, 2.0, 1.0]


def pid_gains(p):
    """Inner loop bandwidth w per DOF on the nominal mass: kp = M w, ki = M w^2 / 4 (PI zero a
    quarter of the bandwidth below it), kd = 0.05 M (a little rate damping, as ArduSub's small
    rate D), outer P = w / 4 (a cascade with the outer loop four times slower), outer limit
    1 m/s and 1 rad/s (ArduSub's WPNAV speed and ATC rate limits' order), imax = half the
    vehicle's deliverable force (~ 40 N, 4 N m)."""
    w = per_dof(p)
    kp = [M[i] * w[i] for i in range(6)]
    ki = [M[i] * w[i] ** 2 / 4.0 for i in range(6)]
    kd = [0.05 * M[i] for i in range(6)]
    outer = [w[i] / 4.0 for i in range(6)]
    return f"""[controller]
law = "pid"
dofs = ["x", "y", "z", "roll", "pitch", "yaw"]
omega0_rad_s = {vec(reference_omega(w))}
zeta = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]
{REF_LIMITS}lambda_rad_s = {vec(reference_omega(w))}
[controller.pid]
kp_outer = {vec(outer)}
outer_limit = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]
kp = {vec(kp)}
ki = {vec(ki)}
kd = {vec(kd)}
imax = [40.0, 40.0, 40.0, 4.0, 4.0, 4.0]
d_filter_hz = 5.0
"""


def dist_gains(p):
    """The adaptive law: lambda = the group's bandwidth (the pole of (22)-(23)); the reference
    model stays the scenarios' (both laws fly the same x_d, against which the errors are
    measured), so lambda may exceed omega_0: (36)'s SPR condition lambda <= omega_0 is the RMD
    proof's sufficient condition, not a stability limit (the paper, Sec. 3.2: a W_m that is not SPR "will not
    necessarily cause instability"), and the campaigns
    are the check; bias gains 3000 x scale (earth force, north and east; the
    vertical is W - B's column) and 20, 20, 50 x scale (body moments)."""
    w = per_dof(p)
    b = p["bias"]
    # RMD off: with lambda > omega_0 its error model (36) is not SPR, and its filter of s adds
    # the lag T_n the paper introduced for the thrusters' lag (here 0.05 s, within the caps).
    return f"""[controller]
law = "disturbance"
omega0_rad_s = {vec(reference_omega(w))}
{REF_LIMITS}lambda_rad_s = {vec(w)}
{MRAC_COMMON.replace("rmd = true", "rmd = false")}[controller.bias]
gamma_force = {vec([3000.0 * b, 3000.0 * b, 0.0])}
gamma_moment = {vec([20.0 * b, 20.0 * b, 50.0 * b])}
"""


def campaign_text(scenario, name, ctl):
    rep = "repeat_setpoints_s = 200.0\n" if "lawnmower" in scenario else ""
    return f"""[campaign]
name = "{name}"
scenario = "{os.path.join(SCEN, scenario)}"
runs = 4
seed = 101
duration_s = 200.0
split_s = 60.0
{rep}[draw]
current_speed_m_s = [0.0, 0.3]
current_direction_deg = [0.0, 360.0]
plant_mass_scale = {{mean = 1.0, std = 0.05}}
estimate_added_mass_scale = [0.5, 1.5]
estimate_damping_scale = [0.5, 1.5]
[[variant]]
name = "t"
controller = "{ctl}"
"""


def evaluate(args, p, k, log):
    d = os.path.join(args.out, f"e{k}")
    os.makedirs(d, exist_ok=True)
    ctl = os.path.join(d, "controller.toml")
    with open(ctl, "w") as f:
        f.write(pid_gains(p) if args.law == "pid" else dist_gains(p))
    cost = 0.0
    parts = []
    for scen in ("lawnmower_current.toml", "station_keeping_current.toml"):
        cf = os.path.join(d, "c_" + scen)
        with open(cf, "w") as f:
            f.write(campaign_text(scen, "tune", ctl))
        od = os.path.join(d, scen.split("_")[0])
        subprocess.run([args.rov_sim, "campaign", cf, "--out", od, "--no-plot", "--jobs", str(args.jobs)],
                       check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        row = next(csv.DictReader(open(os.path.join(od, "summary.csv"))))
        runs, done = int(row["runs"]), int(row["completed"])
        c = 100.0 * (runs - done)
        for i, n in enumerate(["x", "y", "z", "roll", "pitch", "yaw"]):
            v = float(row[f"mean_late_rms_{n}"]) if done else 1e3
            if i >= 3:
                v *= 57.29577951308232
            c += v / GOAL[i]
        parts.append(c)
        cost += c
    log.writerow([k, args.law] + [f"{p[g]:.6g}" for g in sorted(p)] + [f"{x:.4f}" for x in parts] + [f"{cost:.4f}"])
    return cost, ctl


NAV_GOAL_M = 0.05  # the station-keeping goal, x and y RMS


FIRMWARE_FILE = os.path.join(HERE, "..", "..", "firmware", "rov_firmware.toml")


def firmware_controller(xy, path=FIRMWARE_FILE):
    """A file's [controller] tables (rov_firmware.toml's by default) with all six DOFs and
    lambda_x = lambda_y = xy."""
    import re
    text = open(path).read()
    start = re.search(r"^\[controller\]\n", text, flags=re.M).start()
    nxt = re.search(r"\n\[(?!controller)", text[start:])
    end = start + nxt.start() + 1 if nxt else len(text)
    ctl = text[start:end]
    ctl = re.sub(r"^dofs = .*$", 'dofs = ["x", "y", "z", "roll", "pitch", "yaw"]', ctl, flags=re.M)
    m = re.search(r"^lambda_rad_s = \[([^\]]*)\]", ctl, flags=re.M)
    lam = [float(v) for v in m.group(1).split(",")]
    lam[0] = lam[1] = xy
    return ctl[:m.start()] + "lambda_rad_s = " + vec(lam) + ctl[m.end():]


def nav_check(args, ctl_text, tag):
    """Flies poshold_nav_current.toml (POSHOLD on the navigation estimate: Bar30 and DVL models,
    the DVL's 5-6 Hz reports 0.19 s old, in a 0.3 m/s current) with ctl_text as its
    [controller]; returns (x RMS, y RMS) [m] from rov_sim's summary."""
    scen = open(os.path.join(SCEN, "poshold_nav_current.toml")).read()
    start, end = scen.index("[controller]\n"), scen.index("[environment]\n")
    scen = scen[:start] + ctl_text + "\n" + scen[end:]
    scen = scen.replace('"../vehicles/', '"' + os.path.join(SCEN, "..", "vehicles") + "/")
    d = os.path.join(args.out, "nav_" + tag)
    os.makedirs(d, exist_ok=True)
    f = os.path.join(d, "scenario.toml")
    with open(f, "w") as g:
        g.write(scen)
    out = subprocess.run([args.rov_sim, "scenario", f, "--out", d, "--no-plot"], check=True,
                         capture_output=True, text=True).stdout
    rms = {}
    for line in out.splitlines():
        parts = line.split()
        if len(parts) >= 3 and parts[0] in ("x", "y") and parts[1] == "[m]":
            rms[parts[0]] = float(parts[2])
    return rms["x"], rms["y"]


def nav_cap(args, p):
    """The step after the search, the same for both laws: the x/y bandwidth comes down by the
    coordinate passes' factor 0.71 until POSHOLD on the navigation estimate (nav_check) meets
    the station goal (x and y RMS <= 0.05 m). The search flies an ideal 50 Hz position
    reference; the vehicle flies the DVL's, whose delay limits the loop (README "In a current").
    --law firmware applies it to rov_firmware.toml's [controller] (or --controller FILE's) instead
    of tune.py's rules."""
    xy = p["xy"]
    while xy > 0.1:
        if args.law == "firmware":
            text = firmware_controller(xy, args.controller)
        else:
            text = pid_gains(dict(p, xy=xy)) if args.law == "pid" else dist_gains(dict(p, xy=xy))
        ex, ey = nav_check(args, text, f"{xy:.3g}")
        ok = ex <= NAV_GOAL_M and ey <= NAV_GOAL_M
        print(f"tune: nav check xy {xy:.3g} rad/s: x {ex:.4f} m, y {ey:.4f} m RMS, {'holds' if ok else 'fails'}",
              file=sys.stderr)
        if ok:
            return xy, text
        xy = round(xy * 0.71, 3)
    return None, None


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rov-sim", required=True)
    ap.add_argument("--law", choices=["pid", "disturbance", "firmware"], required=True,
                    help="firmware: only the nav cap, on rov_firmware.toml's [controller]")
    ap.add_argument("--out", required=True)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--sweeps", type=int, default=2)
    ap.add_argument("--pair-sweeps", type=int, default=1)
    ap.add_argument("--max-bandwidth", type=float, default=5.0, help="cap of every group's bandwidth [rad/s]")
    ap.add_argument("--controller", default=FIRMWARE_FILE,
                    help="--law firmware: the file whose [controller] the nav cap is applied to")
    ap.add_argument("--params", help="skip the search: these parameters, as a Python dict literal "
                    "(the first line of a best.toml), go straight to the nav cap")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    if args.params or args.law == "firmware":
        import ast
        p = ast.literal_eval(args.params) if args.params else {"xy": args.max_bandwidth}
        finish(args, p, None, None)
        return
    # Start: the bandwidths the scenarios' reference models use (x/y 0.3, z 0.4, roll/pitch 2, yaw 1).
    p = {"xy": 0.3, "z": 0.4, "rp": 2.0, "yaw": 1.0}
    if args.law == "disturbance":
        p["bias"] = 1.0
    logf = open(os.path.join(args.out, "log.csv"), "w", newline="")
    log = csv.writer(logf)
    log.writerow(["eval", "law"] + sorted(p) + ["cost_lawnmower", "cost_station", "cost"])
    st = {"k": 0, "p": p}
    st["best"], st["ctl"] = evaluate(args, p, 0, log)

    def clamp(name, value):
        return value if name == "bias" else min(args.max_bandwidth, value)

    def try_point(q, what):
        """Evaluates q unless it is the best point itself; keeps it when it is better."""
        if q == st["p"]:
            return False
        st["k"] += 1
        c, ctl = evaluate(args, q, st["k"], log)
        logf.flush()
        if c >= st["best"]:
            return False
        st["best"], st["ctl"], st["p"] = c, ctl, q
        print(f"tune: {what} eval {st['k']}: " + ", ".join(f"{n} = {q[n]:.4g}" for n in q) + f", cost {c:.3f}",
              file=sys.stderr)
        return True

    for coarse in range(args.sweeps):
        improved = False
        for g in list(p):
            for val in ((0.1, 0.3, 1.0, 3.0) if g == "bias" else (0.1, 0.3, 1.0, 2.0, 5.0)):
                improved = try_point(dict(st["p"], **{g: clamp(g, val)}), f"coarse {coarse}") or improved
        if not improved:
            break
    for sweep in range(args.sweeps):
        improved = False
        for g in list(p):
            for f in (0.71, 1.41):
                improved = try_point(dict(st["p"], **{g: clamp(g, st["p"][g] * f)}), f"sweep {sweep}") or improved
        if not improved:
            break
    # Pairs: the coordinate passes miss minima along a diagonal (a stiffer position loop wants a
    # slower bias); every pair of parameters over the 3 x 3 factors 0.5, 1, 2 around the best,
    # once (--pair-sweeps).
    names = list(p)
    for sweep in range(args.pair_sweeps):
        improved = False
        for i, g in enumerate(names):
            for h in names[i + 1:]:
                base = dict(st["p"])
                for fg in (0.5, 1.0, 2.0):
                    for fh in (0.5, 1.0, 2.0):
                        if fg == 1.0 and fh == 1.0:
                            continue
                        q = dict(base, **{g: clamp(g, base[g] * fg), h: clamp(h, base[h] * fh)})
                        if q == base:
                            continue
                        improved = try_point(q, f"pairs {sweep}") or improved
        if not improved:
            break
    finish(args, st["p"], st["best"], st["k"] + 1)


def finish(args, p, cost, evaluations):
    """The nav cap, then OUT/best.toml: the searched parameters and the capped x/y bandwidth."""
    xy, text = nav_cap(args, p)
    if xy is None:
        sys.exit(f"tune: no x/y bandwidth above 0.1 rad/s holds the navigation check with {p}")
    what = f"{evaluations} evaluations, cost {cost:.3f}, " if evaluations else "search skipped, "
    with open(os.path.join(args.out, "best.toml"), "w") as g:
        g.write(f"# tune.py --law {args.law}: {what}parameters {p}, nav cap xy {xy:g}\n" + text)
    print(f"tune: {p}, nav cap xy {xy:g}; {os.path.join(args.out, 'best.toml')}")


if __name__ == "__main__":
    main()
