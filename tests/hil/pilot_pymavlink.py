#!/usr/bin/env python3
"""The HIL pilot's datagrams decoded by an independent MAVLink implementation, pymavlink.

  pilot_pymavlink.py SCENARIO.toml [EMULATOR ARGS...] HIL_PILOT_DUMP

Runs the helper (tests/hil/hil_pilot_dump.cpp: the exact datagrams `rov_sim hil --mavlink`
sends for the scenario's [[pilot]] tables, on a virtual 25 Hz clock with scenario time 0 at
tick 5) and checks each with pymavlink 2.4.49 (dialect ardupilotmega, strict parsing: a bad
CRC raises):
  - one MAVLink 2 message per datagram, magic 0xFD, no incompat flags (unsigned), from system
    255 component 190, sequence numbers consecutive mod 256;
  - every datagram byte for byte what pymavlink itself packs for the same fields and sequence
    number (payload trimmed of trailing zeros the same way, same CRC_EXTRA);
  - MANUAL_CONTROL to target 1 on every tick with the sticks of the row in effect (computed
    here from the TOML with tomllib), buttons split into buttons (0-15) / buttons2 (16-31);
    none while stop_sticks is in effect;
  - HEARTBEAT every 25th tick (1 Hz): MAV_TYPE_GCS, MAV_AUTOPILOT_INVALID, base_mode 192,
    MAV_STATE_ACTIVE; none while stop_heartbeat is in effect;
  - COMMAND_LONG to 1/1 once per row: DO_SET_MODE (176, param1 1, param2 ArduSub mode) then
    COMPONENT_ARM_DISARM (400, param1 1/0) at the first tick at or after the row's t_s.
Exit 0 pass, 1 fail, 77 skip (pymavlink missing). PASS/FAIL lines.
"""
import os
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
import rovtest  # noqa: E402
from rovtest import check  # noqa: E402

try:
    import tomllib
    from pymavlink.dialects.v20 import ardupilotmega as mav2
except ImportError as e:
    print(f"SKIP: {e} (needs Python >= 3.11 and pymavlink: tests/install_deps.sh)")
    sys.exit(77)

MODES = {"STABILIZE": 0, "ACRO": 1, "ALT_HOLD": 2, "AUTO": 3, "GUIDED": 4, "CIRCLE": 7, "SURFACE": 9,
         "POSHOLD": 16, "MANUAL": 19, "MOTOR_DETECT": 20, "SURFTRAK": 21}
T0_TICK = 5


def expected_rows(path):
    rows, stop_s, stop_h = [], False, False
    with open(path, "rb") as f:
        doc = tomllib.load(f)
    for r in doc.get("pilot", []):
        stop_s = r.get("stop_sticks", stop_s)
        stop_h = r.get("stop_heartbeat", stop_h)
        rows.append(dict(t=r["t_s"], x=r.get("x", 0), y=r.get("y", 0), z=r.get("z", 500), r=r.get("r", 0),
                         buttons=r.get("buttons", 0), mode=r.get("mode"), arm=r.get("arm"),
                         stop_sticks=stop_s, stop_heartbeat=stop_h))
    return rows


def row_at(rows, t):
    cur = None
    for r in rows:
        if r["t"] > t:
            break
        cur = r
    return cur


def main():
    scenario, cmd = sys.argv[1], sys.argv[2:]
    rows = expected_rows(scenario)
    check(len(rows) >= 3, f"{scenario} has [[pilot]] rows ({len(rows)})")
    out = subprocess.run(cmd + [scenario], capture_output=True, text=True)
    if not check(out.returncode == 0, f"hil_pilot_dump exit 0 ({out.returncode}: {out.stderr.strip()})"):
        return rovtest.finish()
    dgrams = []
    for line in out.stdout.splitlines():
        _, k, t, hexbytes = line.split()
        dgrams.append((int(k), bytes.fromhex(hexbytes)))
    parser = mav2.MAVLink(None)
    parser.robust_parsing = False
    packer = mav2.MAVLink(None, srcSystem=255, srcComponent=190)
    bad, seqs, not_exact = [], [], []
    per_tick = {}
    for k, raw in dgrams:
        try:
            msgs = parser.parse_buffer(raw) or []
        except mav2.MAVError as e:
            bad.append(f"tick {k}: {e}")
            continue
        if len(msgs) != 1 or raw[0] != 0xFD or raw[2] != 0:
            bad.append(f"tick {k}: {len(msgs)} messages, magic {raw[0]:#x}, incompat {raw[2]:#x}")
            continue
        m = msgs[0]
        h = m.get_header()
        if (h.srcSystem, h.srcComponent) != (255, 190):
            bad.append(f"tick {k}: from {h.srcSystem}/{h.srcComponent}")
        seqs.append(h.seq)
        packer.seq = h.seq
        again = m.pack(packer)
        if again != raw:
            not_exact.append(f"tick {k} {m.get_type()}: ours {raw.hex()} pymavlink {again.hex()}")
        per_tick.setdefault(k, []).append(m)
    check(not bad, f"{len(dgrams)} datagrams, each one unsigned MAVLink 2 message from 255/190 with a valid CRC "
          f"(bad: {bad[:3]})")
    check(all((b - a) % 256 == 1 for a, b in zip(seqs, seqs[1:])), "sequence numbers consecutive mod 256")
    check(not not_exact, f"every datagram byte for byte as pymavlink packs it (first differences: {not_exact[:2]})")

    last_tick = max(per_tick) if per_tick else 0
    stick_err, hb_err, cmds = [], [], []
    trimmed = set()
    for k in range(0, last_tick + 1):
        t = -1.0 if k < T0_TICK else (k - T0_TICK) * 0.04
        r = row_at(rows, t) if t >= 0 else None
        want_sticks = r is None or not r["stop_sticks"]
        want_hb = k % 25 == 0 and (r is None or not r["stop_heartbeat"])
        msgs = per_tick.get(k, [])
        mc = [m for m in msgs if m.get_type() == "MANUAL_CONTROL"]
        hb = [m for m in msgs if m.get_type() == "HEARTBEAT"]
        cl = [m for m in msgs if m.get_type() == "COMMAND_LONG"]
        cmds += [(k, t, m) for m in cl]
        if len(mc) != (1 if want_sticks else 0):
            stick_err.append(f"tick {k} t={t:.2f}: {len(mc)} MANUAL_CONTROL, want {int(want_sticks)}")
        for m in mc:
            w = r or dict(x=0, y=0, z=500, r=0, buttons=0)
            got = (m.target, m.x, m.y, m.z, m.r, m.buttons, m.buttons2)
            exp = (1, w["x"], w["y"], w["z"], w["r"], w["buttons"] & 0xFFFF, w["buttons"] >> 16)
            if got != exp:
                stick_err.append(f"tick {k} t={t:.2f}: got {got} want {exp}")
            trimmed.add(len(m.get_msgbuf()) - 12)
        if len(hb) != (1 if want_hb else 0):
            hb_err.append(f"tick {k}: {len(hb)} HEARTBEAT, want {int(want_hb)}")
        for m in hb:
            if (m.type, m.autopilot, m.base_mode, m.custom_mode, m.system_status, m.mavlink_version) != \
                    (6, 8, 192, 0, 4, 3):
                hb_err.append(f"tick {k}: {m}")
        if msgs and msgs[-1].get_type() != "MANUAL_CONTROL" and want_sticks:
            stick_err.append(f"tick {k}: MANUAL_CONTROL is not the tick's last datagram")
    check(not stick_err, f"MANUAL_CONTROL on every tick with the row's sticks, none under stop_sticks "
          f"({stick_err[:3]})")
    check(max(trimmed, default=99) < 30, f"MANUAL_CONTROL payloads trimmed of trailing zeros (lengths "
          f"{sorted(trimmed)} of at most 30)")
    check(not hb_err, f"HEARTBEAT (GCS, autopilot invalid, base_mode 192, active) every 25th tick, none under "
          f"stop_heartbeat ({hb_err[:3]})")
    exp_cmds = []
    for r in rows:
        k = next(k for k in range(T0_TICK, last_tick + 1) if (k - T0_TICK) * 0.04 >= r["t"])
        if r["mode"] is not None:
            exp_cmds.append((k, 176, 1.0, float(MODES[r["mode"]])))
        if r["arm"] is not None:
            exp_cmds.append((k, 400, 1.0 if r["arm"] else 0.0, 0.0))
    got_cmds = [(k, m.command, m.param1, m.param2) for k, _, m in cmds]
    check(got_cmds == exp_cmds, f"COMMAND_LONGs once per row, mode before arm, at the row's first tick: {got_cmds}")
    check(all((m.target_system, m.target_component, m.confirmation) == (1, 1, 0) for _, _, m in cmds),
          "COMMAND_LONG addressed to system 1 component 1")
    return rovtest.finish()


if __name__ == "__main__":
    sys.exit(main())
