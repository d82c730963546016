#!/usr/bin/env python3
"""Host-in-the-loop position hold in a current (issue 21): the real rov_firmware, with the law and
gains its rov_firmware.toml ships (the [controller] of tests/hil/hil_poshold_current.toml, a copy
checked against it below), holds station in POSHOLD on its navigation estimate (its own Bar30
driver on the kernel's i2c-stub, its DVL client on the simulated A50) while `rov_sim hil` flies the
sea of sim_host/scenarios/station_keeping_current.toml: a 0.3 m/s current, MRU 5 noise, thrusters
+-5 % off their curves. `rov_sim hil --mavlink` plays QGroundControl: ALT_HOLD at the arm, POSHOLD
at 2 s, neutral sticks to the end (155 s).

  hil_poshold_current.py --rov-sim ROV_SIM --firmware ROV_FIRMWARE --scenario tests/hil/hil_poshold_current.toml
                         --can-scenarios DIR --workdir DIR

Checked, from the simulator's true state: HEARTBEAT POSHOLD from 3 s to the end and armed
throughout; the horizontal RMS of the true position about the point held (where the vehicle was
when POSHOLD engaged, 2 s) over the 120 s after the first 30 s of the hold (32-152 s) <= 0.1 m
(the issue's goal); the largest deviation is printed. The firmware's [controller] equals
firmware/rov_firmware.toml's but for dofs (the file's are STABILIZE's; here all six, as POSHOLD).
Label hil_sea, not in CI's hil suite (155 s more of an emulated VM); run it by hand:
  VCAN_RW_DIRS=$PWD tests/vcan/with_vcan.sh --vm -- ctest --test-dir build -L ^hil_sea$ -V
Exit 0 pass, 1 fail, 77 skip without vcan0 or the i2c-stub.
"""
import argparse
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "support"))
sys.path.insert(0, HERE)
import hil_pilot as hp  # noqa: E402
import hil_vcan  # noqa: E402
import rovtest  # noqa: E402
from rovtest import check  # noqa: E402

POSHOLD = 16
T_HOLD, T_SETTLE, T_WINDOW = 2.0, 30.0, 120.0


def controller_tables(path, skip_keys=("dofs",)):
    """The [controller] tables of a TOML file as {table: {key: value text}}, without skip_keys."""
    out, cur = {}, None
    for line in open(path):
        s = line.split("#", 1)[0].strip()
        if s.startswith("["):
            cur = s if (s == "[controller]" or s.startswith("[controller.")) else None
            if cur:
                out.setdefault(cur, {})
            continue
        if cur and "=" in s:
            k, v = (x.strip() for x in s.split("=", 1))
            if k not in skip_keys:
                out[cur][k] = v.replace(" ", "")
    return out


def main():
    ap = argparse.ArgumentParser()
    for k in ("--rov-sim", "--firmware", "--scenario", "--can-scenarios", "--workdir"):
        ap.add_argument(k, required=True)
    a = ap.parse_args()
    shipped = controller_tables(os.path.join(HERE, "..", "..", "firmware", "rov_firmware.toml"))
    mine = controller_tables(a.scenario)
    check(shipped == mine, "the scenario's [controller] is rov_firmware.toml's (but dofs): "
          + ", ".join(f"{t}.{k}" for t in set(shipped) | set(mine) for k in set(shipped.get(t, {})) | set(mine.get(t, {}))
                      if shipped.get(t, {}).get(k) != mine.get(t, {}).get(k)))
    rovtest.skip_without_vcan()
    node = hil_vcan.stub_node_or_say()
    if node is None:
        return rovtest.SKIP
    port = rovtest.free_udp_port()
    dvl_port = rovtest.free_tcp_port()
    out = os.path.join(a.workdir, "poshold_current")

    def make_run():
        return hil_vcan.nav_run(a, out, port, node, dvl_port)
    run, armed, rc_sim, rc_fw, _, _ = hil_vcan.fly_retrying(make_run, "the hold")
    dur = run.duration()
    check(armed, "the simulator armed the firmware through its command socket")
    check(rc_sim == 0, f"rov_sim hil exit status 0 (got {rc_sim})")
    check(rc_fw == 0, f"firmware exit status 0 after SIGTERM (got {rc_fw})")
    if not armed:
        return rovtest.finish()
    name = run.name()
    try:
        hil = hil_vcan.read_csv(os.path.join(out, name + ".csv"))
        rx = hp.read_rows(os.path.join(out, name + "_pilot_rx.csv"))
    except OSError as e:
        check(False, f"the simulator's logs: {e}")
        return rovtest.finish()
    for r in rx:
        r["t"] = hp.fnum(r["t"])
    hbs = [(r["t"], int(hp.fnum(r["a"])), int(hp.fnum(r["b"]))) for r in rx if r["msg"] == "HEARTBEAT"]
    modes = sorted({b for t, _, b in hbs if 3.0 <= t <= dur - 0.5})
    check(modes == [POSHOLD], f"HEARTBEAT POSHOLD from 3 s to the end: {modes}")
    check(all(base & 128 for t, base, _ in hbs if 0.5 <= t <= dur - 0.5), "armed throughout")
    x0, y0 = hp.at(hil, "x", T_HOLD), hp.at(hil, "y", T_HOLD)
    t0, t1 = T_HOLD + T_SETTLE, T_HOLD + T_SETTLE + T_WINDOW
    win = [(r["x"] - x0, r["y"] - y0) for r in hil if t0 <= r["t"] <= t1]
    check(len(win) >= T_WINDOW, f"the simulator logged the window ({len(win)} rows)")
    rms = math.sqrt(sum(dx * dx + dy * dy for dx, dy in win) / max(1, len(win)))
    worst = max((math.hypot(dx, dy) for dx, dy in win), default=float("inf"))
    early = max((math.hypot(r["x"] - x0, r["y"] - y0) for r in hil if T_HOLD <= r["t"] < t0), default=float("nan"))
    print(f"MEASURED POSHOLD in the current of {os.path.basename(a.scenario)}: horizontal RMS {100 * rms:.1f} cm about the point "
          f"held, largest {100 * worst:.1f} cm over {t0:.0f}-{t1:.0f} s; largest in the first {T_SETTLE:.0f} s "
          f"{100 * early:.1f} cm", flush=True)
    check(rms <= 0.1, f"horizontal RMS {100 * rms:.1f} cm <= 10 cm over the 120 s after the first 30 s")
    return rovtest.finish()


if __name__ == "__main__":
    sys.exit(main())
