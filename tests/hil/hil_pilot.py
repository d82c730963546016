#!/usr/bin/env python3
"""Host-in-the-loop pilot flight: the real rov_firmware flies `rov_sim hil` through vcan0 and a
pty while `rov_sim hil --mavlink` plays QGroundControl (MANUAL_CONTROL at 25 Hz, heartbeats,
mode commands from the [[pilot]] rows of tests/hil/hil_pilot.toml).

  hil_pilot.py --rov-sim ROV_SIM --firmware ROV_FIRMWARE --scenario tests/hil/hil_pilot.toml
               --can-scenarios DIR --workdir DIR

One flight (scenario time 0 = the simulator's command-socket arm), to keep the VM time small:
  STABILIZE  yaw stick 0.8 from 1 to 5 s. The firmware turns its heading target at the commanded
             rate 0.8 x JS_GAIN_DEFAULT 0.5 x PILOT_YAW_RATE 45 deg/s = 18 deg/s, and the heading
             follows that target through the controller's reference model (critically damped,
             the scenario's yaw omega0 1 rad/s, zeta 1). `rov_sim scenario` cannot fly [[pilot]]
             rows (it has no pilot modes), so the reference is the commanded rate x time: here
             integrated from the MANUAL_CONTROLs the pilot actually sent, led by the model's
             ramp lag 2 zeta/omega0 x rate while the stick is deflected (as the firmware does,
             pilot_modes.hpp), filtered by that model. Checked: RMS(heading - model) <= 1.5 deg over 0-14.5 s (the HIL heading
             tolerance of hil_vcan.py attitude); at the release the firmware puts the target
             where the reference model comes to rest, psi_d + psi_d'/omega0, so the heading
             turns on at most rate/omega0 (18 deg) + 3 deg after the release (ArduSub holds the heading where
             the stick is released), settles on that target +-2 deg and is held within 1.5 deg
             of it over 10-11 s. Printed: the yaw rate reached. Roll and pitch level: <= 1 deg while the sticks are neutral or yaw
             only, <= 8 deg under forward stick (measured 5.6-5.7 deg: the MRAC's slow roll/pitch
             reference). Forward stick 0.6 over 11-14.5 s: >= 0.3 m along the heading, heading
             within 2 deg.
  MANUAL     at 14.5 s (ACKed, HEARTBEAT custom_mode 19); forward stick 0.6 over 15.5-19.5 s:
             >= 0.3 m forward; no adaptation: the firmware's estimates (telemetry M66_hat,
             DL66_hat, WmB_hat) and the NAMED_VALUE_FLOAT values unchanged while in MANUAL.
  loss       no MANUAL_CONTROL from 19.5 s: the first all-zero RawCommand the ESC side receives
             (the simulator's receive log, same clock as its send log) comes FS_PILOT_TIMEOUT 3 s
             after the last MANUAL_CONTROL sent, within [3 s, 3 s + 2 x 20 ms + 100 ms VM margin],
             thrust commanded until then, armed throughout before it (HEARTBEATs, no disarm
             STATUSTEXT), a STATUSTEXT and a disarmed HEARTBEAT after.
Exit 0 pass, 1 fail, 77 skip without vcan0.
"""
import argparse
import csv
import math
import os
import sys
import tomllib

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "support"))
sys.path.insert(0, HERE)
import hil_vcan  # noqa: E402  (Run: rov_sim hil + rov_firmware in the VM)
import rovtest  # noqa: E402
from rovtest import check  # noqa: E402

RATE_DEG_S = 0.8 * 0.5 * 45.0  # r = 800, JS_GAIN_DEFAULT 0.5, PILOT_YAW_RATE 45 deg/s (the firmware's defaults)
FS_PILOT_TIMEOUT = 3.0


def read_rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def fnum(v):
    try:
        return float(v)
    except (TypeError, ValueError):
        return float("nan")


def at(rows, key, t):
    """Value of `key` at the first row with t >= t."""
    return next((r[key] for r in rows if r["t"] >= t), float("nan"))


def slope(rows, key, t0, t1):
    pts = [(r["t"], r[key]) for r in rows if t0 <= r["t"] <= t1]
    n = len(pts)
    if n < 2:
        return float("nan")
    mt = sum(p[0] for p in pts) / n
    mv = sum(p[1] for p in pts) / n
    den = sum((p[0] - mt) ** 2 for p in pts)
    return sum((p[0] - mt) * (p[1] - mv) for p in pts) / den if den > 0 else float("nan")


def telemetry(path):
    """The firmware's telemetry log by column name, t shifted to 0 at the first armed row."""
    rows = []
    hdr = None
    for line in open(path):
        f = line.strip().split(",")
        if f and f[0] == "t_s":
            hdr = f
            continue
        if hdr is None or len(f) != len(hdr):
            continue
        try:
            rows.append({k: float(v) for k, v in zip(hdr, f)})
        except ValueError:
            continue
    t_arm = next((r["t_s"] for r in rows if r["state"] == 1), None)
    if t_arm is None:
        return []
    for r in rows:
        r["t"] = r["t_s"] - t_arm
    return rows


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--rov-sim", required=True)
    ap.add_argument("--firmware", required=True)
    ap.add_argument("--scenario", required=True)
    ap.add_argument("--can-scenarios", required=True)
    ap.add_argument("--workdir", required=True)
    a = ap.parse_args()
    rovtest.skip_without_vcan()
    port = rovtest.free_udp_port()  # not the default 14550: a leftover process there must not break this
    out = os.path.join(a.workdir, "pilot")
    for old in ("hil_pilot_pilot.csv", "hil_pilot_pilot_rx.csv"):
        if os.path.exists(os.path.join(out, old)):
            os.remove(os.path.join(out, old))
    run = hil_vcan.Run(a, out, operator=True, dump=False, sim_args=["--mavlink", f"127.0.0.1:{port}"],
                       fw_cfg=f'[mavlink]\nbind = "127.0.0.1"\nport = {port}\n')
    dur = run.duration()
    check(run.wait_armed(), "the simulator armed the firmware through its command socket")
    rc_sim, rc_fw, _ = run.stop(sim_timeout=dur + 60)
    check(rc_sim == 0, f"rov_sim hil exit status 0 (got {rc_sim})")
    check(rc_fw == 0, f"firmware exit status 0 after SIGTERM (got {rc_fw})")
    summary = next((l for l in run.lines if "pilot to" in l), "")
    print("PILOT: " + summary, flush=True)
    name = run.name()
    try:
        hil = hil_vcan.read_csv(os.path.join(out, name + ".csv"))
        tx = read_rows(os.path.join(out, name + "_pilot.csv"))
        rx = read_rows(os.path.join(out, name + "_pilot_rx.csv"))
        cmd = hil_vcan.read_csv(os.path.join(out, name + "_cmd.csv"))
    except OSError as e:
        check(False, f"the simulator's logs: {e}")
        return rovtest.finish()
    tel = telemetry(os.path.join(out, "telemetry.csv"))
    for r in tx + rx:
        r["t"] = fnum(r["t"])
    deg = 180.0 / math.pi
    # Unwrapped heading [deg].
    prev, off = None, 0.0
    for r in hil:
        p = r["psi"] * deg
        if prev is not None and p + off - prev > 180:
            off -= 360
        elif prev is not None and p + off - prev < -180:
            off += 360
        r["hdg"] = p + off
        prev = r["hdg"]

    mc = [r for r in tx if r["msg"] == "MANUAL_CONTROL"]
    t_mc = [r["t"] for r in mc if not math.isnan(r["t"])]
    gaps = [b - a_ for a_, b in zip(t_mc, t_mc[1:]) if b < 19.4]
    check(len(t_mc) > 19 * 25 * 0.95, f"the pilot sent {len(t_mc)} MANUAL_CONTROL over the flight (25 Hz)")
    if gaps:
        print(f"MEASURED pilot MANUAL_CONTROL interval: mean {1000 * sum(gaps) / len(gaps):.1f} ms, max "
              f"{1000 * max(gaps):.1f} ms", flush=True)
    acks = [(r["t"], int(fnum(r["a"])), int(fnum(r["b"]))) for r in rx if r["msg"] == "COMMAND_ACK"]
    hbs = [(r["t"], int(fnum(r["a"])), int(fnum(r["b"]))) for r in rx if r["msg"] == "HEARTBEAT"]
    texts = [(r["t"], r["text"]) for r in rx if r["msg"] == "STATUSTEXT"]
    print(f"vehicle replies: acks {acks}; texts {texts}", flush=True)
    check(any(c == 176 and res == 0 and t < 1.0 for t, c, res in acks), "DO_SET_MODE STABILIZE at 0 s ACCEPTED")
    check(any(b == 0 and 1.0 <= t <= 14.0 and base & 128 for t, base, b in hbs),
          "HEARTBEAT armed in STABILIZE (custom_mode 0) during the STABILIZE part")
    check(any(c == 176 and res == 0 and 14.4 <= t < 15.5 for t, c, res in acks), "DO_SET_MODE MANUAL at 14.5 s ACCEPTED")
    check(any(b == 19 and 15.5 <= t <= 19.5 and base & 128 for t, base, b in hbs), "HEARTBEAT armed in MANUAL (19)")

    # STABILIZE: yaw. The model: the heading target integrates the commanded rate of the sticks sent,
    # filtered by x'' = w^2 (target - x) - 2 zeta w x' (the controller's reference model for yaw).
    with open(a.scenario, "rb") as f:
        ctl = tomllib.load(f)["controller"]
    w, zeta = ctl["omega0_rad_s"][5], ctl.get("zeta", [1.0] * 6)[5]
    sent = [(r["t"], int(r["r"])) for r in mc if not math.isnan(r["t"])]
    dt, x, v, tgt, j, rr, t, model = 0.001, 0.0, 0.0, 0.0, 0, 0, 0.0, []
    while t < 14.6:
        while j < len(sent) and sent[j][0] <= t:
            if rr != 0 and sent[j][1] == 0:
                # Stick released: the firmware puts the target where the reference model comes to
                # rest without overshoot, psi_d + psi_d' / omega0 (pilot_modes.hpp).
                tgt = x + v / w
            rr = sent[j][1]
            j += 1
        rate_cmd = rr / 1000.0 * 0.5 * 45.0
        tgt += rate_cmd * dt
        # While the stick is deflected the firmware leads the integrated target by the reference
        # model's ramp lag, 2 zeta / omega0 x rate (pilot_modes.hpp, "Rate sticks").
        lead = 2.0 * zeta / w * rate_cmd if rr != 0 else 0.0
        acc = w * w * (tgt + lead - x) - 2.0 * zeta * w * v
        v += acc * dt
        x += v * dt
        t += dt
        model.append(x)
    target = tgt
    err = [r["hdg"] - model[min(len(model) - 1, int(round(r["t"] / dt)))] for r in hil if 0.0 <= r["t"] <= 14.5]
    rms = math.sqrt(sum(e * e for e in err) / len(err)) if err else float("inf")
    rate = max(slope(hil, "hdg", t0, t0 + 0.5) for t0 in [1.0 + 0.25 * k for k in range(20)])
    h_rel, h_set = at(hil, "hdg", 5.0), at(hil, "hdg", 10.0)
    print(f"MEASURED STABILIZE yaw: heading target {target:.2f} deg (commanded {RATE_DEG_S:.1f} deg/s x 4 s = "
          f"{RATE_DEG_S * 4:.0f} deg); heading at the release {h_rel:.1f} deg, settled {h_set:.2f} deg (turned on "
          f"{h_set - h_rel:.1f} deg after the release); peak yaw rate {rate:.2f} deg/s; RMS(heading - model "
          f"omega0 {w} zeta {zeta}) {rms:.2f} deg, max {max(map(abs, err)) if err else float('nan'):.2f} deg",
          flush=True)
    check(all(abs(r["hdg"]) < 1.0 for r in hil if 0.3 <= r["t"] <= 1.0),
          "heading held at 0 before the yaw stick (|psi| < 1 deg over 0.3-1 s)")
    check(rms <= 1.5, f"the heading follows the commanded rate through the reference model: RMS {rms:.2f} deg "
          "<= 1.5 deg over 0-14.5 s")
    check(abs(h_set - target) <= 2.0, f"settled heading {h_set:.2f} deg = the model's stop at the release "
          f"{target:.2f} deg +-2 deg")
    check(h_set - h_rel <= RATE_DEG_S / w + 3.0, f"...the turn stops: {h_set - h_rel:.1f} deg after the release "
          f"<= rate / omega0 = {RATE_DEG_S / w:.0f} deg + 3 deg (the reference model's stopping distance from the "
          "commanded rate)")
    off = max((abs(r["hdg"] - target) for r in hil if 10.0 <= r["t"] <= 11.0), default=99)
    check(off <= 1.5, f"released: the heading settled on the target and is held ({off:.2f} deg from it at most over "
          "10-11 s, <= 1.5 deg)")
    quiet = max((max(abs(r["phi"]), abs(r["theta"])) * deg for r in hil if 0.0 <= r["t"] <= 11.0), default=99)
    fwd_tilt = max((max(abs(r["phi"]), abs(r["theta"])) * deg for r in hil if 11.0 <= r["t"] <= 14.5), default=99)
    print(f"MEASURED STABILIZE roll/pitch: max {quiet:.2f} deg with neutral / yaw sticks, {fwd_tilt:.2f} deg under "
          "forward stick", flush=True)
    check(quiet <= 1.0, f"roll and pitch level with neutral or yaw-only sticks ({quiet:.2f} deg max, <= 1 deg)")
    check(fwd_tilt <= 8.0, f"...and under forward stick ({fwd_tilt:.2f} deg max, <= 8 deg)")

    # STABILIZE: forward stick.
    dx = at(hil, "x", 14.5) - at(hil, "x", 11.0)
    dy = at(hil, "y", 14.5) - at(hil, "y", 11.0)
    dpsi = at(hil, "hdg", 14.5) - at(hil, "hdg", 11.0)
    # x, y are earth-frame (NED); the vehicle points at the held heading: forward along it.
    h = math.radians(at(hil, "hdg", 11.0))
    fwd = dx * math.cos(h) + dy * math.sin(h)
    side = -dx * math.sin(h) + dy * math.cos(h)
    print(f"MEASURED STABILIZE forward stick 0.6 over 11-14.5 s: {fwd:.2f} m forward, {side:+.2f} m sideways, "
          f"heading {dpsi:+.2f} deg", flush=True)
    check(fwd >= 0.3, f"forward stick moves the vehicle forward ({fwd:.2f} m along its heading, >= 0.3 m)")
    check(abs(dpsi) <= 2.0, f"...holding its heading ({dpsi:+.2f} deg, <= 2 deg)")
    xs = [r["x"] for r in hil if 15.5 <= r["t"] <= 19.5]
    h = math.radians(at(hil, "hdg", 15.5))
    fwd_m = (at(hil, "x", 19.5) - at(hil, "x", 15.5)) * math.cos(h) + \
            (at(hil, "y", 19.5) - at(hil, "y", 15.5)) * math.sin(h)
    print(f"MEASURED MANUAL forward stick 0.6 over 15.5-19.5 s: {fwd_m:.2f} m forward", flush=True)
    check(len(xs) > 100 and fwd_m >= 0.3, f"MANUAL: forward stick moves the vehicle forward ({fwd_m:.2f} m, >= 0.3 m)")

    # MANUAL: no adaptation.
    if check(len(tel) > 0, "firmware telemetry log with armed rows"):
        keys = [k for k in ("M66_hat", "DL66_hat", "WmB_hat") if k in tel[0]]
        man = [r for r in tel if 14.7 <= r["t"] <= 22.0 and r["state"] == 1]
        stab = [r for r in tel if 0.5 <= r["t"] <= 14.3]
        spread = {k: max(r[k] for r in man) - min(r[k] for r in man) for k in keys} if man else {}
        moved = {k: max(r[k] for r in stab) - min(r[k] for r in stab) for k in keys} if stab else {}
        print(f"MEASURED estimates: change during STABILIZE {moved}, during MANUAL {spread}", flush=True)
        check(len(man) > 300 and keys and all(v <= 1e-6 * max(1.0, abs(man[0][k])) for k, v in spread.items()),
              f"MANUAL: the firmware's estimates {keys} unchanged over {len(man)} cycles (spread {spread})")
    nvf = {}
    for r in rx:
        if r["msg"] == "NAMED_VALUE_FLOAT" and 14.7 <= r["t"] <= 19.5:
            nvf.setdefault(r["text"], set()).add(r["a"])
    print(f"NAMED_VALUE_FLOAT during MANUAL: { {k: sorted(v) for k, v in nvf.items()} }", flush=True)
    check(len(nvf) > 0 and all(len(v) == 1 for v in nvf.values()),
          "MANUAL: every NAMED_VALUE_FLOAT value constant while in MANUAL")

    # Pilot input lost.
    last = max((r for r in mc), key=lambda r: int(r["mono_ns"]), default=None)
    if check(last is not None and fnum(last["t"]) < 19.6, "the pilot's last MANUAL_CONTROL at ~19.5 s"):
        t_last = int(last["mono_ns"])
        z = next((r for r in cmd if r["mono_ns"] > t_last and r["all_zero"] == 1), None)
        d = (z["mono_ns"] - t_last) * 1e-9 if z else float("inf")
        print(f"MEASURED pilot-input loss: first all-zero RawCommand {d * 1000:.0f} ms after the last MANUAL_CONTROL "
              f"(FS_PILOT_TIMEOUT {FS_PILOT_TIMEOUT * 1000:.0f} ms)", flush=True)
        check(FS_PILOT_TIMEOUT <= d <= FS_PILOT_TIMEOUT + 0.040 + 0.100,
              f"disarmed {d * 1000:.0f} ms after the last MANUAL_CONTROL, within [3000, 3000 + 2 x 20 + 100] ms")
        before = [r for r in cmd if t_last <= r["mono_ns"] <= t_last + (FS_PILOT_TIMEOUT - 0.1) * 1e9]
        check(len(before) > 100 and all(r["all_zero"] == 0 for r in before),
              f"...thrust commanded until then ({len(before)} RawCommands, none all zero)")
        t_s_last = fnum(last["t"])
        hb_before = [base for t, base, _ in hbs if 1.0 <= t <= t_s_last + FS_PILOT_TIMEOUT - 0.1]
        dis_txt = [t for t in texts if "isarm" in t[1] and t[0] < t_s_last + FS_PILOT_TIMEOUT - 0.1]
        check(len(hb_before) >= 15 and all(b & 128 for b in hb_before) and not dis_txt,
              f"armed throughout until the loss ({len(hb_before)} HEARTBEATs all armed; disarm texts before: {dis_txt})")
        txt = [t for t in texts if t_s_last + 2.5 <= t[0] <= t_s_last + 4.0]
        check(bool(txt), f"...a STATUSTEXT about it: {txt}")
        dis = [t for t, base, _ in hbs if t > t_s_last + FS_PILOT_TIMEOUT and not base & 128]
        check(bool(dis), "...and the vehicle's HEARTBEAT shows it disarmed")
    return rovtest.finish()


if __name__ == "__main__":
    sys.exit(main())
