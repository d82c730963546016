#!/usr/bin/env python3
"""Host-in-the-loop depth hold and position hold, flown by a pilot: the real rov_firmware flies
`rov_sim hil` (vcan0, the MRU on a pty) on its navigation estimate, fed by its own Bar30 driver on
the kernel's i2c-stub (`--depth-i2c auto`) and its DVL client on the simulated A50's TCP server
(`--dvl`), while `rov_sim hil --mavlink` plays QGroundControl with the [[pilot]] rows of
tests/hil/hil_modes.toml (timeline there).

  hil_modes.py --rov-sim ROV_SIM --firmware ROV_FIRMWARE --scenario tests/hil/hil_modes.toml
               --can-scenarios DIR --workdir DIR

Checked, from the simulator's true state (NAME.csv), what the pilot received (NAME_pilot_rx.csv:
HEARTBEAT custom_mode, STATUSTEXT), the ESC side's RawCommands (NAME_cmd.csv) and the firmware's
`status` polled every 0.2 s:
  ALT_HOLD   vertical stick full down 2-5 s: the vehicle descends at the commanded 0.25 m/s (slope
             of the true depth over 4-5 s within 20 %); released at 5 s, the depth reference stops
             where the reference model (omega0 0.4 rad/s) comes to rest without overshoot; the
             depth held over 15-17 s (within 3 cm) is where the model puts it (stick_travel(): x_d
             driven by the lead-compensated ramp, then the release stop) +-8 cm, and the vehicle
             never comes back up by more than 5 cm (the issue's overshoot bound; ArduSub users
             report 0.5-1 m); the horizontal sticks are open loop in ALT_HOLD: drift <= 0.3 m.
  POSHOLD    at 17 s; forward stick 0.6 over 18-22 s (0.15 m/s commanded): forward, and in all
             the reference model's travel +-8 cm (as for depth, x omega0 0.3 rad/s), then held:
             true x, y within 5 cm over 35-38 s, depth within 5 cm of the ALT_HOLD hold.
  dvl_lost_lock 38-48 s  "Position lost: POSHOLD -> ALT_HOLD" and HEARTBEAT ALT_HOLD when the
             estimate stops offering position control: first the horizontal velocity's std passes
             0.2 m/s (CV model, sqrt(q t) with q = 0.02 m^2/s^3: 2 s), before the position's passes
             nav.xy_std_max_m 1 m (sqrt(s0^2 + q t^3 / 3): 5.3 s); the text comes within -0.5/+0.7
             s of the earlier (a report period, the VM); never zero thrust, depth held within 5 cm.
  POSHOLD at 50 s  accepted after the DVL is back: "Position estimate restarted", HEARTBEAT
             POSHOLD, nav_position_restarts 1, and held: true x, y move <= 5 cm over 50.5-52 s
             (no jump to the origin or to the dead-reckoned drift).
  dvl_disconnect 52-56 s  "Position lost" again, within the same model of the time; the firmware's
             DVL client reconnects after the A50 is back (its back-off 0.5, 1, 2, 4 s: a valid report
             to a client by 60.5 s) and fuses reports again.
  depth_silent 61-64 s  "Depth sensor error: ALT_HOLD -> STABILIZE" within [depth_timeout_s
             0.5 - 0.1, 0.5 + 0.5] s of the first ADC 0; HEARTBEAT STABILIZE after it.
  Through it all: armed, and no all-zero RawCommand from 0.5 s after the arm to the end.
Exit 0 pass, 1 fail, 77 skip without vcan0 or the i2c-stub.
"""
import argparse
import math
import os
import re
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "support"))
sys.path.insert(0, HERE)
import hil_pilot as hp  # noqa: E402  (read_rows, fnum, at, slope)
import hil_vcan  # noqa: E402  (Run, StatusPoller, stub_node)
import rovtest  # noqa: E402
from rovtest import check  # noqa: E402

ALT_HOLD, POSHOLD, STABILIZE = 2, 16, 0
Q_XY = 0.02  # [nav] q_xy_m2_s3 (the default)
XY_STD_MAX = 1.0  # [nav] xy_std_max_m (the default)
V_STD_MAX = 0.2  # the filter's v_std_max_m_s (nav_filter.hpp default)
DEPTH_TIMEOUT = 0.5  # [nav] depth_timeout_s (the default)


def stick_travel(v, w, t_stick):
    """Where a rate stick held t_stick at rate v leaves the hold, from the stick's start: the
    controller's critically damped reference model (omega0 w) driven by the firmware's lead-
    compensated ramp moves x_d' = v (1 - e^{-w t} (1 - w t)), so x_d has gone v T (1 - e^{-w T})
    at the release, and the release stop adds x_d'(T) / w (pilot_modes.hpp)."""
    e = math.exp(-w * t_stick)
    return v * t_stick * (1.0 - e) + v * (1.0 - e * (1.0 - w * t_stick)) / w


def lost_after(s0):
    """Seconds of dead reckoning until the CV model stops offering position: the velocity's std
    sqrt(q t) reaches V_STD_MAX (from ~0 after a report) or the position's sqrt(s0^2 + q t^3 / 3)
    reaches XY_STD_MAX, whichever comes first."""
    t_v = V_STD_MAX ** 2 / Q_XY
    t_p = (3.0 * max(0.0, XY_STD_MAX ** 2 - s0 ** 2) / Q_XY) ** (1.0 / 3.0)
    return min(t_v, t_p)


def main():
    ap = argparse.ArgumentParser()
    for k in ("--rov-sim", "--firmware", "--scenario", "--can-scenarios", "--workdir"):
        ap.add_argument(k, required=True)
    a = ap.parse_args()
    rovtest.skip_without_vcan()
    node = hil_vcan.stub_node_or_say()
    if node is None:
        return rovtest.SKIP
    port = rovtest.free_udp_port()
    dvl_port = rovtest.free_tcp_port()
    out = os.path.join(a.workdir, "modes")
    def make_run():
        for old in ("hil_modes_pilot.csv", "hil_modes_pilot_rx.csv"):
            if os.path.exists(os.path.join(out, old)):
                os.remove(os.path.join(out, old))
        return hil_vcan.nav_run(a, out, port, node, dvl_port)
    run, armed, rc_sim, rc_fw, poll, _ = hil_vcan.fly_retrying(make_run, "the modes", poll_period=0.2)
    dur = run.duration()
    check(armed, "the simulator armed the firmware through its command socket")
    check(rc_sim == 0, f"rov_sim hil exit status 0 (got {rc_sim})")
    check(rc_fw == 0, f"firmware exit status 0 after SIGTERM (got {rc_fw})")
    for key in ("pilot to", "DVL", "Bar30", "ADC writes"):
        print(f"SIM {key}: " + next((l for l in run.lines if key in l), "-"), flush=True)
    if not armed:
        return rovtest.finish()
    name = run.name()
    try:
        hil = hil_vcan.read_csv(os.path.join(out, name + ".csv"))
        rx = hp.read_rows(os.path.join(out, name + "_pilot_rx.csv"))
        cmd = hil_vcan.read_csv(os.path.join(out, name + "_cmd.csv"))
    except OSError as e:
        check(False, f"the simulator's logs: {e}")
        return rovtest.finish()
    for r in rx:
        r["t"] = hp.fnum(r["t"])
    hbs = [(r["t"], int(hp.fnum(r["a"])), int(hp.fnum(r["b"]))) for r in rx if r["msg"] == "HEARTBEAT"]
    texts = [(r["t"], r["text"]) for r in rx if r["msg"] == "STATUSTEXT"]
    acks = [(r["t"], int(hp.fnum(r["a"])), int(hp.fnum(r["b"]))) for r in rx if r["msg"] == "COMMAND_ACK"]
    print(f"vehicle replies: acks {acks}; texts {texts}", flush=True)

    def text_at(sub, t_lo, t_hi):
        return next((t for t, s in texts if sub in s and t_lo <= t <= t_hi), None)

    def mode_between(t_lo, t_hi):
        return sorted({b for t, base, b in hbs if t_lo <= t <= t_hi})

    def st(t_lo, t_hi, key):
        v = [hil_vcan.status_field(r[2], key) for r in poll.between(t_lo, t_hi)]
        return [x for x in v if x is not None]

    check(all(base & 128 for t, base, _ in hbs if 0.5 <= t <= dur - 0.5) and len(hbs) >= dur - 3,
          f"armed throughout ({len(hbs)} HEARTBEATs)")
    # scenario time of the ESC side's receive log: from the pilot log's (mono_ns, t) pairs.
    pairs = [(int(r["mono_ns"]), r["t"]) for r in rx if not math.isnan(r["t"])]
    off = sum(m * 1e-9 - t for m, t in pairs) / len(pairs) if pairs else 0.0
    for c in cmd:
        c["t"] = c["mono_ns"] * 1e-9 - off
    zeros = [c["t"] for c in cmd if 0.5 <= c["t"] <= dur - 0.5 and c["all_zero"] == 1]
    n_cmd = len([c for c in cmd if 0.5 <= c["t"] <= dur - 0.5])
    check(n_cmd >= 45 * (dur - 1) and not zeros,
          f"thrust commanded through every mode change and fallback: {n_cmd} RawCommands, all-zero ones "
          f"{len(zeros)} (first {zeros[:3]})")

    # --- ALT_HOLD
    W_Z, W_X = 0.4, 0.3  # the scenario's omega0 for z and x [rad/s]
    check(any(c == 176 and res == 0 and t < 1.0 for t, c, res in acks), "DO_SET_MODE ALT_HOLD at 0 s ACCEPTED")
    check(mode_between(1.0, 16.5) == [ALT_HOLD], f"HEARTBEAT ALT_HOLD over 1-16.5 s: {mode_between(1.0, 16.5)}")
    rate = hp.slope(hil, "z", 4.0, 5.0)
    z_rel = hp.at(hil, "z", 5.0)
    after = [r for r in hil if 5.0 <= r["t"] <= 17.0]
    z_end = [r["z"] for r in hil if 15.0 <= r["t"] <= 17.0]
    z_hold = sum(z_end) / len(z_end) if z_end else float("nan")
    z_max = max((r["z"] for r in after), default=float("nan"))
    bounce = z_max - (z_end[-1] if z_end else float("nan"))
    spread = max(z_end) - min(z_end) if z_end else float("inf")
    xy0 = [(r["x"], r["y"]) for r in hil if 0.0 <= r["t"] <= 17.0]
    drift = max(math.hypot(x - xy0[0][0], y - xy0[0][1]) for x, y in xy0) if xy0 else float("inf")
    z_start = hp.at(hil, "z", 2.0)
    want = stick_travel(0.25, W_Z, 3.0)
    print(f"MEASURED ALT_HOLD: descent {rate:.3f} m/s over 4-5 s (commanded 0.25); depth {z_start:.3f} m at the stick, "
          f"{z_rel:.3f} m at the release, held {z_hold:.3f} m +-{100 * spread / 2:.1f} cm over 15-17 s: "
          f"{z_hold - z_start:.3f} m in all (the reference model's {want:.3f} m, of it {z_hold - z_rel:.3f} m after the "
          f"release); deepest {z_max:.3f} m (overshoot {100 * bounce:.1f} cm); horizontal drift {drift:.2f} m "
          "(open loop)", flush=True)
    check(abs(rate - 0.25) <= 0.05, f"the vertical stick commands the descent rate: {rate:.3f} m/s = 0.25 +-20 %")
    check(abs((z_hold - z_start) - want) <= 0.08, f"stick and release: {z_hold - z_start:.3f} m deeper = the "
          f"reference model's {want:.3f} m +-8 cm")
    check(bounce <= 0.05, f"...no bounce-back ({100 * bounce:.1f} cm up from the deepest point, <= 5 cm: the "
          "issue's overshoot bound for a depth step)")
    check(spread <= 0.03, f"...held over 15-17 s (spread {100 * spread:.1f} cm, <= 3 cm)")
    check(drift <= 0.3, f"horizontal drift in ALT_HOLD (open loop, neutral sticks) {drift:.2f} m <= 0.3 m")

    # --- POSHOLD
    check(any(c == 176 and res == 0 and 16.9 <= t < 18.0 for t, c, res in acks), "DO_SET_MODE POSHOLD at 17 s ACCEPTED")
    check(mode_between(17.5, 38.0) == [POSHOLD], f"HEARTBEAT POSHOLD over 17.5-38 s: {mode_between(17.5, 38.0)}")
    h = hp.at(hil, "psi", 18.0)

    def along(t0, t1):
        return (hp.at(hil, "x", t1) - hp.at(hil, "x", t0)) * math.cos(h) + \
            (hp.at(hil, "y", t1) - hp.at(hil, "y", t0)) * math.sin(h)
    fwd, on = along(18.0, 22.0), along(22.0, 35.0)
    want_x = stick_travel(0.15, W_X, 4.0)
    hold = [(r["x"], r["y"], r["z"]) for r in hil if 35.0 <= r["t"] <= 38.0]
    hx = max(math.hypot(x - hold[0][0], y - hold[0][1]) for x, y, _ in hold) if hold else float("inf")
    hz = max(abs(z - z_hold) for _, _, z in hold) if hold else float("inf")
    print(f"MEASURED POSHOLD: forward stick 18-22 s moved {fwd:.3f} m along the heading, then {on:.3f} m on after "
          f"the release: {fwd + on:.3f} m in all (the reference model's {want_x:.3f} m); held within {100 * hx:.1f} cm "
          f"over 35-38 s, depth within {100 * hz:.1f} cm of the ALT_HOLD hold", flush=True)
    check(fwd >= 0.3, f"forward stick moves the vehicle forward: {fwd:.2f} m >= 0.3 m")
    check(abs(fwd + on - want_x) <= 0.08, f"stick and release: {fwd + on:.3f} m forward = the reference model's "
          f"{want_x:.3f} m +-8 cm")
    check(hx <= 0.05, f"...then holds the position within {100 * hx:.1f} cm over 35-38 s (<= 5 cm)")
    check(hz <= 0.05, f"...and the depth ({100 * hz:.1f} cm, <= 5 cm)")

    # --- dvl_lost_lock, dvl_disconnect
    # t_mode: the mode stays ALT_HOLD until the next event (POSHOLD at 50 s; depth_silent at 61 s).
    # The HEARTBEAT window must span well over its 1 s period: ending at the fault's end (56 s),
    # dvl_disconnect's was 0.96 s and held no HEARTBEAT in one CI run.
    for t_f, t_end, t_mode, what in ((38.0, 48.0, 48.0, "dvl_lost_lock"), (52.0, 56.0, 60.5, "dvl_disconnect")):
        s0v = [float(x) for x in st(t_f - 1.0, t_f, "nav_xy_std_m")]
        s0 = s0v[-1] if s0v else float("nan")
        pred = lost_after(s0) if s0v else float("nan")
        t_txt = text_at("Position lost: POSHOLD -> ALT_HOLD", t_f, t_end)
        d = (t_txt - t_f) if t_txt is not None else float("inf")
        print(f"MEASURED {what}: 'Position lost' {d:.2f} s after the fault; position std at the fault {s0:.3f} m, "
              f"the model's loss after {pred:.2f} s", flush=True)
        check(pred - 0.5 <= d <= pred + 0.7, f"{what}: POSHOLD -> ALT_HOLD 'Position lost' {d:.2f} s after the fault, "
              f"the model's {pred:.2f} s -0.5/+0.7 s")
        check(mode_between(t_f + d + 1.1, t_mode) == [ALT_HOLD],
              f"...HEARTBEAT ALT_HOLD over {t_f + d + 1.1:.1f}-{t_mode:.1f} s: {mode_between(t_f + d + 1.1, t_mode)}")
        zz = [abs(r["z"] - z_hold) for r in hil if t_f <= r["t"] <= t_end]
        check(zz and max(zz) <= 0.05, f"...depth held through it (within {100 * max(zz, default=9):.1f} cm of the "
              "ALT_HOLD hold, <= 5 cm)")
    # --- POSHOLD again at 50 s
    check(any(c == 176 and res == 0 and 49.9 <= t < 51.0 for t, c, res in acks), "DO_SET_MODE POSHOLD at 50 s ACCEPTED")
    check(text_at("Position estimate restarted", 49.9, 51.0) is not None, "...'Position estimate restarted'")
    check(mode_between(50.6, 52.0) == [POSHOLD], f"...HEARTBEAT POSHOLD over 50.6-52 s: {mode_between(50.6, 52.0)}")
    rs = st(50.5, 52.0, "nav_position_restarts")
    check(rs and all(x == "1" for x in rs), f"...nav_position_restarts=1 ({rs[:3]})")
    held = [(r["x"], r["y"]) for r in hil if 50.5 <= r["t"] <= 52.0]
    mv = max(math.hypot(x - held[0][0], y - held[0][1]) for x, y in held) if held else float("inf")
    print(f"MEASURED POSHOLD after the restart: moved {100 * mv:.1f} cm over 50.5-52 s", flush=True)
    check(mv <= 0.05, f"...held where it was (moved {100 * mv:.1f} cm over 50.5-52 s, <= 5 cm)")
    conn = next((l for l in run.lines if "DVL:" in l and "connections" in l), "")
    m = re.search(r"(\d+) connections", conn)
    check(m is not None and int(m.group(1)) >= 2, f"the firmware reconnected to the A50 after the disconnect: {conn!r}")
    try:
        dv = hil_vcan.read_csv(os.path.join(out, name + "_dvl.csv"))
    except OSError:
        dv = []
    back = next((r["t"] for r in dv if r["t"] >= 56.0 and r["clients"] >= 1 and r["valid"] == 1), None)
    print(f"MEASURED dvl_disconnect: the first valid report to a client after the A50 is back at "
          f"{back if back is None else round(back, 2)} s (fault ended at 56 s)", flush=True)
    check(back is not None and back <= 60.5, f"...reconnected and reporting by 60.5 s ({back})")
    before, after = st(55.0, 56.0, "dvl_reports"), st(dur - 1.5, dur, "dvl_reports")
    n_new = int(after[-1]) - int(before[-1]) if before and after else -1
    check(n_new >= 5, f"...and the firmware fuses its reports again ({n_new} more dvl_reports by the end)")

    # --- depth_silent 61-64 s
    t_txt = text_at("Depth sensor error: ALT_HOLD -> STABILIZE", 61.0, 64.0)
    d = (t_txt - 61.0) if t_txt is not None else float("inf")
    print(f"MEASURED depth_silent: 'Depth sensor error' {d:.2f} s after the first ADC 0", flush=True)
    check(DEPTH_TIMEOUT - 0.1 <= d <= DEPTH_TIMEOUT + 0.5,
          f"depth_silent: ALT_HOLD -> STABILIZE {d:.2f} s after it, within [{DEPTH_TIMEOUT - 0.1}, "
          f"{DEPTH_TIMEOUT + 0.5}] s")
    check(mode_between(61.0 + d + 1.1, dur - 0.5) == [STABILIZE],
          f"...HEARTBEAT STABILIZE after it: {mode_between(61.0 + d + 1.1, dur - 0.5)}")
    return rovtest.finish()


if __name__ == "__main__":
    sys.exit(main())
