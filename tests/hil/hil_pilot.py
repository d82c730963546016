#!/usr/bin/env python3
"""Host-in-the-loop pilot flight: the real rov_firmware flies `rov_sim hil` through vcan0 and a
pty while `rov_sim hil --mavlink` plays QGroundControl (MANUAL_CONTROL at 25 Hz, heartbeats,
mode commands from the [[pilot]] rows of tests/hil/hil_pilot.toml).

  hil_pilot.py --rov-sim ROV_SIM --firmware ROV_FIRMWARE --scenario tests/hil/hil_pilot.toml
               --can-scenarios DIR --workdir DIR

One flight (scenario time 0 = the simulator's command-socket arm), to keep the VM time small:
  STABILIZE  yaw stick 0.8 from 1.5 to 6.5 s: the heading turns at the commanded rate
             0.8 x JS_GAIN_DEFAULT 0.5 x PILOT_YAW_RATE 45 deg/s = 18 deg/s (+-10 %, slope fitted
             over 2.5-6.5 s). `rov_sim scenario` cannot fly [[pilot]] rows (it has no pilot
             modes), so the reference is the commanded rate x time, not a pure simulation.
             Released: the heading is held (drift <= 1 deg over 7.5-8.5 s); roll and pitch stay
             level (<= 2 deg) throughout. Forward stick 0.6 over 8.5-13 s: x increases
             (>= 0.3 m), heading held (<= 3 deg).
  MANUAL     at 14.5 s (ACKed, HEARTBEAT custom_mode 19); forward stick 0.6 over 15.5-20.5 s: x
             increases (>= 0.3 m); no adaptation: the firmware's estimates (telemetry M66_hat,
             DL66_hat, WmB_hat) and the NAMED_VALUE_FLOAT values are unchanged while in MANUAL.
  loss       no MANUAL_CONTROL from 20.5 s: the first all-zero RawCommand the ESC side receives
             (the simulator's receive log, same clock as its send log) comes FS_PILOT_TIMEOUT 3 s
             after the last MANUAL_CONTROL sent, within [3 s, 3 s + 2 x 20 ms + 100 ms VM margin],
             thrust commanded until then, a STATUSTEXT and a disarmed HEARTBEAT.
Exit 0 pass, 1 fail, 77 skip without vcan0.
"""
import argparse
import csv
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "support"))
sys.path.insert(0, HERE)
import hil_vcan  # noqa: E402  (Run: rov_sim hil + rov_firmware in the VM)
import rovtest  # noqa: E402
from rovtest import check  # noqa: E402

PORT = 14550
RATE_DEG_S = 0.8 * 0.5 * 45.0  # r = 800, JS_GAIN_DEFAULT 0.5, PILOT_YAW_RATE 45 deg/s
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
    out = os.path.join(a.workdir, "pilot")
    for old in ("hil_pilot_pilot.csv", "hil_pilot_pilot_rx.csv"):
        if os.path.exists(os.path.join(out, old)):
            os.remove(os.path.join(out, old))
    run = hil_vcan.Run(a, out, operator=True, dump=False, sim_args=["--mavlink", f"127.0.0.1:{PORT}"],
                       fw_cfg=f'[mavlink]\nbind = "127.0.0.1"\nport = {PORT}\n')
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
    gaps = [b - a_ for a_, b in zip(t_mc, t_mc[1:]) if b < 20.4]
    check(len(t_mc) > 20 * 25 * 0.95, f"the pilot sent {len(t_mc)} MANUAL_CONTROL over the flight (25 Hz)")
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
    check(any(b == 19 and 15.5 <= t <= 20.5 and base & 128 for t, base, b in hbs), "HEARTBEAT armed in MANUAL (19)")

    # STABILIZE: yaw rate.
    h0 = at(hil, "hdg", 1.4)
    check(all(abs(r["hdg"]) < 1.0 for r in hil if 0.3 <= r["t"] <= 1.5),
          "heading held at 0 before the yaw stick (|psi| < 1 deg over 0.3-1.5 s)")
    rate = slope(hil, "hdg", 2.5, 6.5)
    print(f"MEASURED STABILIZE yaw rate {rate:.2f} deg/s over 2.5-6.5 s (commanded {RATE_DEG_S:.1f}); heading "
          f"{h0:.1f} -> {at(hil, 'hdg', 6.5):.1f} deg at release -> {at(hil, 'hdg', 8.5):.1f} deg at 8.5 s; "
          f"commanded turn {RATE_DEG_S * 5.0:.0f} deg", flush=True)
    check(abs(rate - RATE_DEG_S) <= 0.10 * RATE_DEG_S,
          f"yaw stick 0.8 turns the heading at {rate:.2f} deg/s = commanded {RATE_DEG_S:.1f} deg/s +-10 %")
    drift = at(hil, "hdg", 8.5) - at(hil, "hdg", 7.5)
    check(abs(drift) <= 1.0, f"released: heading held ({drift:+.2f} deg over 7.5-8.5 s, <= 1 deg)")
    tilt = max(max(abs(r["phi"]), abs(r["theta"])) * deg for r in hil if 0.0 <= r["t"] <= 20.5)
    check(tilt <= 2.0, f"roll and pitch level throughout ({tilt:.2f} deg max, <= 2 deg)")

    # STABILIZE: forward stick.
    dx = at(hil, "x", 13.0) - at(hil, "x", 8.5)
    dy = at(hil, "y", 13.0) - at(hil, "y", 8.5)
    dpsi = at(hil, "hdg", 13.0) - at(hil, "hdg", 8.5)
    # x, y are earth-frame (NED); the vehicle points at the held heading: forward along it.
    h = math.radians(at(hil, "hdg", 8.5))
    fwd = dx * math.cos(h) + dy * math.sin(h)
    side = -dx * math.sin(h) + dy * math.cos(h)
    print(f"MEASURED STABILIZE forward stick 0.6 over 8.5-13 s: {fwd:.2f} m forward, {side:+.2f} m sideways, heading "
          f"{dpsi:+.2f} deg", flush=True)
    check(fwd >= 0.3, f"forward stick moves the vehicle forward ({fwd:.2f} m along its heading, >= 0.3 m)")
    check(abs(dpsi) <= 3.0, f"...holding its heading ({dpsi:+.2f} deg, <= 3 deg)")
    xs = [r["x"] for r in hil if 15.5 <= r["t"] <= 20.5]
    h = math.radians(at(hil, "hdg", 15.5))
    fwd_m = (at(hil, "x", 20.5) - at(hil, "x", 15.5)) * math.cos(h) + \
            (at(hil, "y", 20.5) - at(hil, "y", 15.5)) * math.sin(h)
    print(f"MEASURED MANUAL forward stick 0.6 over 15.5-20.5 s: {fwd_m:.2f} m forward", flush=True)
    check(len(xs) > 100 and fwd_m >= 0.3, f"MANUAL: forward stick moves the vehicle forward ({fwd_m:.2f} m, >= 0.3 m)")

    # MANUAL: no adaptation.
    if check(len(tel) > 0, "firmware telemetry log with armed rows"):
        keys = [k for k in ("M66_hat", "DL66_hat", "WmB_hat") if k in tel[0]]
        man = [r for r in tel if 14.7 <= r["t"] <= 23.0 and r["state"] == 1]
        stab = [r for r in tel if 0.5 <= r["t"] <= 14.3]
        spread = {k: max(r[k] for r in man) - min(r[k] for r in man) for k in keys} if man else {}
        moved = {k: max(r[k] for r in stab) - min(r[k] for r in stab) for k in keys} if stab else {}
        print(f"MEASURED estimates: change during STABILIZE {moved}, during MANUAL {spread}", flush=True)
        check(len(man) > 300 and keys and all(v <= 1e-6 * max(1.0, abs(man[0][k])) for k, v in spread.items()),
              f"MANUAL: the firmware's estimates {keys} unchanged over {len(man)} cycles (spread {spread})")
    nvf = {}
    for r in rx:
        if r["msg"] == "NAMED_VALUE_FLOAT" and 14.7 <= r["t"] <= 20.5:
            nvf.setdefault(r["text"], set()).add(r["a"])
    print(f"NAMED_VALUE_FLOAT during MANUAL: { {k: sorted(v) for k, v in nvf.items()} }", flush=True)
    check(len(nvf) > 0 and all(len(v) == 1 for v in nvf.values()),
          "MANUAL: every NAMED_VALUE_FLOAT value constant while in MANUAL")

    # Pilot input lost.
    last = max((r for r in mc), key=lambda r: int(r["mono_ns"]), default=None)
    if check(last is not None and fnum(last["t"]) < 20.6, "the pilot's last MANUAL_CONTROL at ~20.5 s"):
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
        t_arm_ns = next((int(r["mono_ns"]) for r in tx if fnum(r["t"]) >= 0.5), None)
        early = [r for r in cmd if t_arm_ns is not None and t_arm_ns <= r["mono_ns"] < t_last and r["all_zero"] == 1]
        check(not early, f"never disarmed before the loss ({len(early)} all-zero RawCommands from 0.5 s until it)")
        t_s_last = fnum(last["t"])
        txt = [t for t in texts if t_s_last + 2.5 <= t[0] <= t_s_last + 4.0]
        check(bool(txt), f"...a STATUSTEXT about it: {txt}")
        dis = [t for t, base, _ in hbs if t > t_s_last + FS_PILOT_TIMEOUT and not base & 128]
        check(bool(dis), "...and the vehicle's HEARTBEAT shows it disarmed")
    return rovtest.finish()


if __name__ == "__main__":
    sys.exit(main())
