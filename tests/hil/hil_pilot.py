#!/usr/bin/env python3
"""Host-in-the-loop pilot flight: the real rov_firmware flies `rov_sim hil` through vcan0 and a
pty while `rov_sim hil --mavlink` plays QGroundControl (MANUAL_CONTROL at 25 Hz, heartbeats,
mode commands from the [[pilot]] rows of tests/hil/hil_pilot.toml).

  hil_pilot.py --rov-sim ROV_SIM --firmware ROV_FIRMWARE --scenario tests/hil/hil_pilot.toml
               --can-scenarios DIR --workdir DIR

One flight (scenario time 0 = the simulator's command-socket arm), to keep the VM time small. The
reference is `rov_sim scenario` of the same file, run first: it flies the [[pilot]] rows through
rov_firmware's own application (sim_host/src/scenario.hpp, "Pilot flights"; what the pure flight
must show is tests/sitl/test_pilot_scenario.cpp).
  STABILIZE  yaw stick 0.8 from 1 to 5 s. The firmware turns its heading target at the commanded
             rate 0.8 x JS_GAIN_DEFAULT 0.5 x PILOT_YAW_RATE 45 deg/s = 18 deg/s, and the heading
             follows it through the controller's reference model (yaw omega0 1 rad/s, zeta 1).
             Checked: RMS(HIL heading - scenario heading) <= 1.0 deg over 0-14.5 s. Why 1.0 deg
             (hil_vcan.py attitude allows 1.5 for heading steps): the two flights differ in when the
             sticks take effect. The scenario delivers each MANUAL_CONTROL to the next cycle, 20 ms
             after the tick, ticks at multiples of 40 ms from the arm; in the HIL the ticks run from
             the simulator's start, so their phase to the arm is anything in 0-40 ms, and the
             firmware reads its socket only after each cycle, so a stick acts 20-40 ms after its
             send. The HIL's stick onset and release so come 0-60 ms after the scenario's; the
             scenario's own heading shifted by 60 ms differs from it by 0.62 deg RMS over 0-14.5 s
             (20 ms: 0.21), which leaves 0.4 deg for the interfaces (the heading's 0.01 deg
             resolution, the MRU sample's delay, the thrust the ESCs deliver: hil_vcan.py attitude
             measures them well under that). Also: the heading at 0 before the
             stick (< 1 deg); the pull's mean rate within 10 % of 18 deg/s; at the release the
             firmware puts the target where the reference model comes to rest, so the heading turns
             on at most rate/omega0 (18 deg) + 3 deg (ArduSub holds the heading where the stick is
             released), settles within 1 deg of the scenario's settled heading and is held within
             1.5 deg of it over 10-11 s. Roll and pitch level: <= 1 deg while the sticks are neutral
             or yaw only, <= 8 deg under forward stick (measured 5.6-5.7 deg: the MRAC's slow
             roll/pitch reference). Forward stick 0.6 over 11-14.5 s: >= 0.3 m along the heading,
             heading within 2 deg.
  MANUAL     at 14.5 s (ACKed, HEARTBEAT custom_mode 19); forward stick 0.6 over 15.5-19.5 s:
             >= 0.3 m forward; no adaptation: the firmware's estimates (telemetry M66_hat,
             DL66_hat, WmB_hat) and the NAMED_VALUE_FLOAT values unchanged while in MANUAL.
  loss       no MANUAL_CONTROL from 19.5 s: the first all-zero RawCommand the ESC side receives
             comes FS_PILOT_TIMEOUT 3 s + one period after the last MANUAL_CONTROL, within
             [3 s, 3 s + 20 ms + 30 ms]. Measured: from the pilot's send log (CLOCK_MONOTONIC just
             before sendto) to the simulator's receive log of RawCommand (the same clock, on
             arrival from vcan0). The firmware reads its UDP socket after each cycle and stamps what
             it reads with that moment (firmware/src/main.cpp), then goes neutral and disarms in
             the first cycle at least 3 s after that stamp: 3 s + at most one period (the decision
             waits for a cycle). The 30 ms margin lies before and after the firmware's own part:
             up to one period (20 ms) from the send to that read, since a datagram that arrives
             while the loop waits for its next MRU sample is read after the next cycle; and 10 ms
             for the emulator, from the cycle's MRU sample to the RawCommand's arrival at the
             simulator (hil_latency's sample -> command p99 is 1.5 ms in TCG) and the MRU
             sample's jitter over the 150 cycles. `rov_sim scenario`, which delivers each message
             to the next cycle, gives 3.02 s (printed). Never before 3 s. Thrust commanded until
             then, armed throughout before it (HEARTBEATs, no disarm STATUSTEXT), a STATUSTEXT and
             a disarmed HEARTBEAT after.
Exit 0 pass, 1 fail, 77 skip without vcan0.
"""
import argparse
import csv
import math
import os
import subprocess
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


def unwrap_heading(rows):
    """rows[i]["hdg"]: the heading psi [rad] as a continuous angle [deg]."""
    prev, off = None, 0.0
    for r in rows:
        p = math.degrees(r["psi"])
        if prev is not None and p + off - prev > 180:
            off -= 360
        elif prev is not None and p + off - prev < -180:
            off += 360
        r["hdg"] = p + off
        prev = r["hdg"]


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
    # The same file in pure simulation: the firmware's application flown by the [[pilot]] rows.
    pure_dir = os.path.join(out, "pure")
    subprocess.run([a.rov_sim, "scenario", a.scenario, "--out", pure_dir, "--no-plot"], check=True,
                   stdout=subprocess.DEVNULL)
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
    try:
        pure = hil_vcan.read_csv(os.path.join(pure_dir, name + ".csv"))
    except OSError as e:
        check(False, f"rov_sim scenario's log: {e}")
        return rovtest.finish()
    tel = telemetry(os.path.join(out, "telemetry.csv"))
    for r in tx + rx:
        r["t"] = fnum(r["t"])
    deg = 180.0 / math.pi
    unwrap_heading(hil)
    unwrap_heading(pure)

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

    # STABILIZE: yaw, against the scenario.
    with open(a.scenario, "rb") as f:
        w = tomllib.load(f)["controller"]["omega0_rad_s"][5]
    rms, n_rms = hil_vcan.rms_diff(hil, pure, "hdg", 0.0, 14.5)
    err = [r["hdg"] - at(pure, "hdg", r["t"]) for r in hil if 0.0 <= r["t"] <= 14.5]
    mean_rate = (at(hil, "hdg", 5.0) - at(hil, "hdg", 1.0)) / 4.0
    rate = max(slope(hil, "hdg", t0, t0 + 0.5) for t0 in [1.0 + 0.25 * k for k in range(20)])
    h_rel, h_set = at(hil, "hdg", 5.0), at(hil, "hdg", 10.0)
    target = at(pure, "hdg", 10.0)
    print(f"MEASURED STABILIZE yaw: heading at the release {h_rel:.1f} deg (scenario {at(pure, 'hdg', 5.0):.1f}), "
          f"settled {h_set:.2f} deg (scenario {target:.2f}; turned on {h_set - h_rel:.1f} deg after the release); "
          f"mean rate over the pull {mean_rate:.2f} deg/s (commanded {RATE_DEG_S:.1f}), peak {rate:.2f} deg/s; "
          f"RMS(HIL - scenario) {rms:.3f} deg over {n_rms} rows, max {max(map(abs, err)) if err else float('nan'):.2f} "
          "deg", flush=True)
    check(all(abs(r["hdg"]) < 1.0 for r in hil if 0.3 <= r["t"] <= 1.0),
          "heading held at 0 before the yaw stick (|psi| < 1 deg over 0.3-1 s)")
    check(rms <= 1.0, f"the heading flies as `rov_sim scenario` of the same file: RMS difference {rms:.3f} deg "
          "<= 1.0 deg over 0-14.5 s")
    check(abs(mean_rate - RATE_DEG_S) <= 0.1 * RATE_DEG_S, f"...turning at the commanded rate: {mean_rate:.2f} deg/s "
          f"over the 4 s pull, {RATE_DEG_S:.0f} deg/s +-10 %")
    check(abs(h_set - target) <= 1.0, f"settled heading {h_set:.2f} deg = the scenario's {target:.2f} deg +-1 deg")
    check(h_set - h_rel <= RATE_DEG_S / w + 3.0, f"...the turn stops: {h_set - h_rel:.1f} deg after the release "
          f"<= rate / omega0 = {RATE_DEG_S / w:.0f} deg + 3 deg (the reference model's stopping distance from the "
          "commanded rate)")
    off = max((abs(r["hdg"] - target) for r in hil if 10.0 <= r["t"] <= 11.0), default=99)
    check(off <= 1.5, f"released: the heading settled on the scenario's and is held ({off:.2f} deg from it at most "
          "over 10-11 s, <= 1.5 deg)")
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
        t_s_last = fnum(last["t"])
        pure_dis = next((r["t"] for r in pure if r["t"] > t_s_last and r["armed"] == 0), float("nan"))
        # The scenario's last tick before the stop row (ticks every 40 ms from scenario time 0).
        with open(a.scenario, "rb") as f:
            t_stop = next(r["t_s"] for r in tomllib.load(f)["pilot"] if r.get("stop_sticks"))
        pure_last = (math.ceil(t_stop / 0.04 - 1e-9) - 1) * 0.04
        print(f"MEASURED pilot-input loss: first all-zero RawCommand {d * 1000:.1f} ms after the last MANUAL_CONTROL "
              f"(FS_PILOT_TIMEOUT {FS_PILOT_TIMEOUT * 1000:.0f} ms; rov_sim scenario: disarmed "
              f"{(pure_dis - pure_last) * 1000:.0f} ms after its last)", flush=True)
        check(FS_PILOT_TIMEOUT <= d <= FS_PILOT_TIMEOUT + 0.020 + 0.030,
              f"disarmed {d * 1000:.1f} ms after the last MANUAL_CONTROL, within [3000, 3000 + 20 + 30] ms")
        before = [r for r in cmd if t_last <= r["mono_ns"] <= t_last + (FS_PILOT_TIMEOUT - 0.1) * 1e9]
        check(len(before) > 100 and all(r["all_zero"] == 0 for r in before),
              f"...thrust commanded until then ({len(before)} RawCommands, none all zero)")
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
