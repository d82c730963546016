#!/usr/bin/env python3
"""rov_firmware as a MAVLink 2 vehicle, flown by independent ground stations over UDP on
loopback, with the thrusters seen on vcan0 (a dronecan ESC node, candump) and an MRU on a pty.

  mavlink_gcs.py <test> --firmware ROV_FIRMWARE --vehicle VEHICLE.toml --esc-node esc_node.py
                 --can-scenarios DIR --python PY --workdir DIR [--mavproxy mavproxy.py]
                 [--flood udp_flood]

Tests (exit 0 pass, 1 fail, 77 skip without vcan0; PASS/FAIL and MEASURED lines):
  gcs         pymavlink 2.4.49 as the ground station (system 255, component 190; heartbeats
              1 Hz, MANUAL_CONTROL 25 Hz from a thread): the vehicle's HEARTBEAT (type 12,
              autopilot 3, MANUAL 19, CUSTOM_MODE_ENABLED, armed bit); every configured stream's
              rate over 5 s within 20 %, disarmed and armed (HEARTBEAT 1, ATTITUDE 10, VFR_HUD 10,
              SYS_STATUS 2, SERVO_OUTPUT_RAW 2, ESC_TELEMETRY_1_TO_4 and _5_TO_8 10,
              NAMED_VALUE_FLOAT 2 per name, the names those of the controlled DOFs),
              SET_MESSAGE_INTERVAL ATTITUDE -> 5 Hz measured, the parameter list complete and
              consistent, PARAM_SET round trip and a refused one, a refused arm explained (MRU
              silent: ACK not accepted + STATUSTEXT); the motor test (disarmed), timed on vcan0:
              MAV_CMD_DO_MOTOR_TEST and the command socket's `motor-test N THROTTLE SECONDS` each
              spin one thruster (only its RawCommand entry non-zero, the commanded value, for the
              requested time), refused above MOT_TEST_MAX_PCT (nothing spins) and while armed;
              arm / STABILIZE / ALT_HOLD denied with a STATUSTEXT / SET_MODE MANUAL / disarm;
              then both failsafes: sticks stop -> all-zero RawCommands (disarmed) + STATUSTEXT
              after [pilot] fs_pilot_timeout_s = 1.0 (shortened to save VM time; the default 3 s
              is flown in tests/hil/hil_pilot.py); heartbeats stop (sticks go on, decoy heartbeats
              from system 254 and of a non-GCS type from 255) -> disarm after the shipped
              default fs_gcs_timeout_s = 5.0 (fs_gcs = "disarm"), timed on vcan0 (RawCommands),
              by the STATUSTEXT and by the HEARTBEAT's armed bit.
  mavproxy    MAVProxy 1.8.75, unmodified (modules log, param, arm, mode), as a second ground
              station: connects, downloads the parameters, announces our mode (the one `status`
              reports), `arm throttle` arms, `mode STABILIZE` (or MANUAL if already in
              STABILIZE; MAVProxy sends DO_SET_MODE) switches, `disarm` (target component 0)
              disarms, each confirmed by the firmware's `status` on the command socket. MAVProxy sends no MANUAL_CONTROL, so this run sets
              fs_pilot_input = "warn".
  robustness  armed in STABILIZE, neutral sticks from the real GCS: bad input (wrong CRC, wrong
              sysid, wrong target, unknown message id, cut-off frame, bad length, signed,
              MAVLink 1, 4000-byte datagrams), each carrying full forward stick where the kind
              allows, counted in `status` (link_dropped, link_crc_err) and never commanded (the
              RawCommands on vcan0 stay as they were); a MAVLink 2 payload trimmed of trailing
              zeros (MANUAL_CONTROL, 11 of 30 bytes) with forward stick IS commanded. Then a
              UDP flood from one socket (udp_flood: 11 000 datagrams/s offered for 5 s with
              sendmmsg, pymavlink-made wrong-sysid forward-stick frames; >= 10 000/s achieved by
              the sender's own count and clock, cross-checked against the firmware's udp_rx +
              udp_rx_kernel_dropped) while the real GCS flies: the loop's latency p99 over the
              flood (telemetry log) <= 20 ms (one period) and overruns + missed periods <= 5 % of
              the cycles (the emulated VM alone misses 1-2 %), no flood frame commanded, and a
              stick change of the real GCS changes the RawCommands (forward stick from 2 s into
              the flood to its end, within 1 s). This run keeps the shipped failsafes (disarm
              after 3 s without sticks, 5 s without a GCS heartbeat): the vehicle must stay armed
              through the flood, i.e. the GCS's packets get through it.
"""
import argparse
import os
import re
import signal
import subprocess
import sys
import threading
import time

# pymavlink's mavutil speaks MAVLink 1 unless told otherwise; the vehicle drops MAVLink 1.
os.environ["MAVLINK20"] = "1"
HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "support"))
import rovtest  # noqa: E402
from rovtest import check, kv  # noqa: E402

PORT = 14550  # replaced in main() by a free port (a leftover process on 14550 must not break the tests)
MAV_RESULT = {0: "ACCEPTED", 1: "TEMPORARILY_REJECTED", 2: "DENIED", 3: "UNSUPPORTED", 4: "FAILED",
              5: "IN_PROGRESS", 6: "CANCELLED"}


def mavlink_cfg(extra_pilot=""):
    return f"""[mavlink]
bind = "127.0.0.1"
port = {PORT}
[pilot]
initial_mode = "manual"   # ArduSub's boot mode (the firmware's default is STABILIZE: README "Modes")
{extra_pilot}"""


# ----------------------------------------------------------------------------- ground station
class Gcs:
    """pymavlink ground station on udpout:127.0.0.1:PORT. A thread sends HEARTBEAT (GCS) at 1 Hz
    and MANUAL_CONTROL at 25 Hz on a 40 ms grid (set .sticks to None to stop them, .heartbeats
    False to stop those); another receives everything into .log [(monotonic, msg)]."""

    def __init__(self, sysid=255, compid=190):
        from pymavlink import mavutil
        self.mavutil = mavutil
        self.m = mavutil.mavlink_connection(f"udpout:127.0.0.1:{PORT}", source_system=sysid,
                                            source_component=compid, dialect="ardupilotmega")
        self.mav = self.m.mav
        self.lock = threading.Lock()
        self.cv = threading.Condition()
        self.log = []
        self.sticks = None
        self.heartbeats = True
        self.last_sticks = (0.0, 0.0)  # (monotonic, wall) after the last MANUAL_CONTROL sent
        self.last_hb = (0.0, 0.0)
        self.sent_wall = {"pilot": [], "gcs": []}  # wall stamps of every MANUAL_CONTROL / HEARTBEAT sent
        self.running = True
        self.tx = threading.Thread(target=self._tx, daemon=True)
        self.rx = threading.Thread(target=self._rx, daemon=True)
        self.tx.start()
        self.rx.start()

    def send(self, fn, *args, **kw):
        with self.lock:
            fn(*args, **kw)

    def write(self, raw):
        with self.lock:
            self.m.write(raw)

    def _tx(self):
        k, nxt = 0, time.monotonic()
        while self.running:
            # Stamped before the send: the firmware (real-time priority in the VM) may take the
            # datagram and stamp its arrival before this thread runs again after sendto().
            if k % 25 == 0 and self.heartbeats:
                stamp = (time.monotonic(), time.time())
                self.send(self.mav.heartbeat_send, 6, 8, 192, 0, 4)  # GCS, autopilot invalid, like QGC
                self.last_hb = stamp
                self.sent_wall["gcs"].append(stamp[1])
            s = self.sticks
            if s is not None:
                stamp = (time.monotonic(), time.time())
                self.send(self.mav.manual_control_send, 1, s.get("x", 0), s.get("y", 0), s.get("z", 500),
                          s.get("r", 0), s.get("buttons", 0))
                self.last_sticks = stamp
                self.sent_wall["pilot"].append(stamp[1])
            k += 1
            nxt += 0.04
            d = nxt - time.monotonic()
            if d < -0.04:  # late by a tick: skip, never bunch
                nxt = time.monotonic()
            time.sleep(max(0.0, d))

    def _rx(self):
        while self.running:
            try:
                msg = self.m.recv_match(blocking=True, timeout=0.2)
            except Exception as e:  # noqa: BLE001 - a decode error is printed, the receiver goes on
                print(f"gcs: receive error {e}", flush=True)
                continue
            if msg is None or msg.get_type() == "BAD_DATA":
                continue
            with self.cv:
                self.log.append((time.monotonic(), msg))
                self.cv.notify_all()
            if msg.get_type() == "STATUSTEXT":
                print(f"gcs: STATUSTEXT {msg.severity} {msg.text!r}", flush=True)
            if msg.get_type() == "COMMAND_ACK":
                print(f"gcs: COMMAND_ACK {msg.command} {MAV_RESULT.get(msg.result, msg.result)}", flush=True)

    def wait(self, pred, timeout, since=None):
        """First logged message after `since` (monotonic) with pred(msg) true, or None."""
        since = time.monotonic() if since is None else since
        deadline = time.monotonic() + timeout
        i = 0
        with self.cv:
            while True:
                while i < len(self.log):
                    t, m = self.log[i]
                    i += 1
                    if t >= since and pred(m):
                        return m
                left = deadline - time.monotonic()
                if left <= 0:
                    return None
                self.cv.wait(min(left, 0.1))

    def between(self, t0, t1, mtype=None):
        with self.cv:
            return [(t, m) for t, m in self.log if t0 <= t <= t1 and (mtype is None or m.get_type() == mtype)]

    def vehicle_hb(self, pred, timeout, since=None):
        return self.wait(lambda m: m.get_type() == "HEARTBEAT" and m.get_srcSystem() == 1 and pred(m), timeout, since)

    def command(self, command, *params, timeout=3.0):
        """COMMAND_LONG to 1/1; returns its COMMAND_ACK (or None)."""
        p = list(params) + [0.0] * (7 - len(params))
        t = time.monotonic()
        self.send(self.mav.command_long_send, 1, 1, command, 0, *p)
        return self.wait(lambda m: m.get_type() == "COMMAND_ACK" and m.command == command, timeout, t)

    def statustext(self, since, timeout=1.5, having=""):
        """The first STATUSTEXT after `since` (with `having` in its text)."""
        return self.wait(lambda m: m.get_type() == "STATUSTEXT" and having in m.text, timeout, since)

    def close(self):
        self.running = False
        self.tx.join(timeout=2)
        self.rx.join(timeout=2)
        self.m.close()


def armed(m):
    return (m.base_mode & 128) != 0


# ----------------------------------------------------------------------------- RawCommands on vcan0
class RawCommands:
    """The firmware's RawCommand transfers (DTID 1030 from node 10) from candump frames, decoded by
    the dronecan package once per distinct payload (a transfer's bytes without the tail's transfer
    id are a function of its commands only)."""

    def __init__(self, cs, frames):
        self.cs = cs
        self.items = []  # (wall time, key, frames)
        cur = []
        for f in frames:
            ts, cid, data, idlen = f
            if idlen != 8 or cid & 0x20000000 or not data or (cid >> 8) & 0xFFFF != 1030 or cid & 0x7F != 10:
                continue
            if data[-1] & 0x80:
                cur = []
            cur.append(f)
            if data[-1] & 0x40:
                key = b"".join(x[2][:-1] + bytes([x[2][-1] & 0xE0]) for x in cur)
                self.items.append((cur[0][0], key, cur))
                cur = []
        self.cache = {}

    def cmd(self, item):
        key = item[1]
        if key not in self.cache:
            x = self.cs.transfers(item[2], 1030, 10)
            self.cache[key] = self.cs.cmd_list(x[0]["msg"]) if x and "msg" in x[0] else None
        return self.cache[key]

    def window(self, t0, t1):
        return [(it[0], self.cmd(it)) for it in self.items if t0 <= it[0] <= t1]


def max_dev(cmds, ref):
    return max((max(abs(a - b) for a, b in zip(c, ref)) for _, c in cmds if c is not None), default=-1)


def first_zero_after(raw, t):
    for ts, c in raw.window(t, t + 30.0):
        if c is not None and not any(c):
            return ts
    return None


def nonzero_before(raw, t0, t1):
    w = raw.window(t0, t1)
    return len(w) > 0 and all(c is not None and any(c) for _, c in w)


def timeline(raw, t0, t1):
    """The RawCommands of [t0, t1] as one character each: N thrust, Z all zero, ? not decodable (a
    frame candump lost), with the times of the first and last: the evidence when a drill fails."""
    w = raw.window(t0, t1)
    marks = "".join("?" if c is None else ("N" if any(c) else "Z") for _, c in w)
    return f"{len(w)} transfers {marks}"


# ----------------------------------------------------------------------------- stream rates
# The firmware's default rate of each stream [Hz] (hal/mavlink/src/streams.cpp; README "What the
# vehicle says"), NAMED_VALUE_FLOAT per name.
STREAMS = (("HEARTBEAT", 1), ("ATTITUDE", 10), ("VFR_HUD", 10), ("SYS_STATUS", 2), ("SERVO_OUTPUT_RAW", 2),
           ("ESC_TELEMETRY_1_TO_4", 10), ("ESC_TELEMETRY_5_TO_8", 10))
NVF_HZ = 2


def nvf_names():
    """NAMED_VALUE_FLOAT names of the DOFs rovtest.CONTROLLER controls: M_<dof> and D_<dof>, and W_B
    when z is controlled (operator_link.cpp named_values())."""
    dofs = re.findall(r'"([a-z]+)"', re.search(r"dofs = \[([^]]*)\]", rovtest.CONTROLLER).group(1))
    short = {"surge": "x", "sway": "y", "heave": "z"}
    names = [f"{k}_{short.get(d, d)}" for d in dofs for k in ("M", "D")]
    return sorted(names + (["W_B"] if any(short.get(d, d) == "z" for d in dofs) else []))


def rate_of(stamps):
    return (len(stamps) - 1) / (stamps[-1] - stamps[0]) if len(stamps) >= 2 and stamps[-1] > stamps[0] else 0.0


def check_stream_rates(gcs, t0, t1, what):
    """Every configured stream's rate over [t0, t1] (receive times of the vehicle's messages) within
    20 % of its configured rate; NAMED_VALUE_FLOAT per name, the names those of the controlled DOFs."""
    rates = {}
    for name, _ in STREAMS:
        rates[name] = rate_of([t for t, m in gcs.between(t0, t1, name) if m.get_srcSystem() == 1])
    nvf = [(t, m) for t, m in gcs.between(t0, t1, "NAMED_VALUE_FLOAT") if m.get_srcSystem() == 1]
    names = sorted({m.name for _, m in nvf})
    nvf_rates = {n: rate_of([t for t, m in nvf if m.name == n]) for n in names}
    print(f"MEASURED stream rates {what} over {t1 - t0:.1f} s [Hz]: " +
          ", ".join(f"{k} {v:.2f}" for k, v in rates.items()) + "; NAMED_VALUE_FLOAT " +
          ", ".join(f"{k} {v:.2f}" for k, v in nvf_rates.items()), flush=True)
    for name, want in STREAMS:
        check(abs(rates[name] - want) <= 0.2 * want, f"{what}: {name} at {rates[name]:.2f} Hz, {want} Hz +-20 %")
    want_names = nvf_names()
    check(names == want_names, f"{what}: NAMED_VALUE_FLOAT names {names} == {want_names}")
    for n in want_names:
        r = nvf_rates.get(n, 0.0)
        check(abs(r - NVF_HZ) <= 0.2 * NVF_HZ, f"{what}: NAMED_VALUE_FLOAT {n} at {r:.2f} Hz, {NVF_HZ} Hz +-20 %")


# ----------------------------------------------------------------------------- motor test on vcan0
PERIOD = 0.02  # the firmware's loop period (rate_hz = 50 in rovtest.FirmwareRig)
# A motor test starts in the cycle that takes the request and ends at the first cycle whose sample
# time is at or past start + seconds; each edge is seen on the bus at a cycle's RawCommand. So the
# requested time lies between the bus's inner span (first to last non-zero RawCommand) and its outer
# span (last zero before to first zero after), each widened by MT_SAMPLE_LAG: a cycle's sample time
# precedes its RawCommand by the sample -> command latency (p99 a few ms in the VM, max ~10 ms).
# With the loop on time the two spans are the requested time -+ one period; the emulated VM (TCG)
# misses periods now and then (up to ~0.1 s seen, at a command-socket request), which widens them:
# the gaps are printed.
MT_SAMPLE_LAG = 0.015


def vehicle_thrusters(path):
    """[(esc_index, reversed)] of the vehicle file's [[thruster]] tables, motor N = entry N - 1."""
    import tomllib
    with open(path, "rb") as f:
        return [(int(t["esc_index"]), bool(t.get("reversed", False))) for t in tomllib.load(f)["thruster"]]


def check_motor_test(raw, rec, thrusters, max_pct):
    """One motor test's RawCommands: all zero before; then only the tested thruster's entry non-zero,
    at round(throttle / 100 x 8191) (negated for a reversed thruster, the ESC's command), for the
    requested time +- one period + MT_VM_MARGIN; zero again after. A refused one: all zero."""
    what, t, secs, until = rec["what"], rec["t"], rec["seconds"], rec["until"]
    w = raw.window(t - 0.4, until)
    dec = [(ts, c) for ts, c in w if c is not None]
    if not check(len(w) >= 40 and len(dec) >= 0.9 * len(w), f"{what}: {len(dec)} of {len(w)} RawCommands decoded"):
        return
    if not rec["accepted"]:
        nz = [c for _, c in dec if any(c)]
        check(not nz, f"{what}: nothing spins (RawCommands all zero over the 1 s after the request; "
              f"first non-zero: {nz[0] if nz else None})")
        return
    esc, rev = thrusters[rec["motor"] - 1]
    want = round(rec["pct"] / 100.0 * 8191) * (-1 if rev else 1)
    bound = round(max_pct / 100.0 * 8191)
    before = [c for ts, c in dec if ts < t]
    check(before and not any(any(c) for c in before),
          f"{what}: all zero before the request ({len(before)} RawCommands)")
    on = [(ts, c) for ts, c in dec if ts >= t and any(c)]
    if not check(bool(on), f"{what}: the thruster was commanded"):
        print(f"  RawCommands: {timeline(raw, t - 0.4, until)}", flush=True)
        return
    t_on = on[0][0]
    t_z = max(ts for ts, c in dec if ts < t_on)  # the last zero before (`before` is all zero)
    t_off = next((ts for ts, c in dec if ts > t_on and not any(c)), None)
    if not check(t_off is not None, f"{what}: zero again by {until - t:.2f} s after the request"):
        print(f"  RawCommands: {timeline(raw, t - 0.4, until)}", flush=True)
        return
    t_n = max(ts for ts, c in dec if ts < t_off)  # the last non-zero
    vals = sorted({c[esc] for _, c in on})
    others = sorted({x for _, c in on for i, x in enumerate(c) if i != esc})
    gaps = [c for ts, c in dec if t_on <= ts < t_off and not any(c)]
    late = [c for ts, c in dec if ts >= t_off and any(c)]
    inner, outer = t_n - t_on, t_off - t_z
    print(f"MEASURED {what}: ESC index {esc} at {vals} (want {want}; bound +-{bound} = MOT_TEST_MAX_PCT "
          f"{max_pct:g} %), other entries {others}, first non-zero {1000 * (t_on - t):.0f} ms after the request, "
          f"on for {1000 * (t_off - t_on):.0f} ms (first non-zero to first zero; asked {1000 * secs:.0f} ms; inner "
          f"span {1000 * inner:.0f}, outer {1000 * outer:.0f} ms; bus gaps at the edges {1000 * (t_on - t_z):.0f} / "
          f"{1000 * (t_off - t_n):.0f} ms), {len(on)} RawCommands", flush=True)
    check(others == [0], f"{what}: only ESC index {esc} non-zero (the others {others})")
    check(all(abs(v - want) <= 1 for v in vals) and all(abs(v) <= bound for v in vals),
          f"{what}: ESC index {esc} at {vals}, {want} +-1 and within +-{bound}")
    check(t_on - t <= 0.5, f"{what}: started {1000 * (t_on - t):.0f} ms after the request (<= 500 ms, the request's "
          "own way through the VM included)")
    check(inner - MT_SAMPLE_LAG <= secs <= outer + MT_SAMPLE_LAG,
          f"{what}: on for the requested {1000 * secs:.0f} ms: within [inner span - {1000 * MT_SAMPLE_LAG:.0f}, outer "
          f"span + {1000 * MT_SAMPLE_LAG:.0f}] = [{1000 * (inner - MT_SAMPLE_LAG):.0f}, "
          f"{1000 * (outer + MT_SAMPLE_LAG):.0f}] ms")
    check(t_off - t >= secs, f"{what}: not ended before the requested time after the request "
          f"({1000 * (t_off - t):.0f} >= {1000 * secs:.0f} ms)")
    check(not gaps and not late, f"{what}: on without a break ({len(gaps)} zero RawCommands), all zero after it "
          f"({len(late)} non-zero)")


def motor_test_drill(gcs, rig, max_pct):
    """The disarmed motor tests (DO_MOTOR_TEST and the command socket), each accepted or refused as
    it must be; returns the records check_motor_test() checks on the bus afterwards."""
    recs = []

    def over_link(motor, pct, secs, want_ok):
        what = f"DO_MOTOR_TEST motor {motor} {pct:+g} % {secs:g} s"
        t, tm = time.time(), time.monotonic()
        ack = gcs.command(209, float(motor), 0.0, float(pct), float(secs), 0.0, 0.0)  # MOTOR_TEST_THROTTLE_PERCENT
        res = None if ack is None else MAV_RESULT.get(ack.result, ack.result)
        if want_ok:
            txt = gcs.statustext(tm, having=f"Motor test: motor {motor} ")
            check(ack is not None and ack.result == 0, f"{what}: ACK {res} (ACCEPTED)")
            check(txt is not None, f"{what}: STATUSTEXT {None if txt is None else txt.text!r}")
        else:
            txt = gcs.statustext(tm, having="Motor test refused: throttle > MOT_TEST_MAX_PCT")
            check(ack is not None and ack.result in (1, 2, 4), f"{what}: refused, ACK {res}")
            check(txt is not None, f"{what}: STATUSTEXT says why {None if txt is None else txt.text!r}")
        recs.append({"what": what, "t": t, "motor": motor, "pct": pct, "seconds": secs, "accepted": want_ok})
        return t

    def over_socket(motor, pct, secs, want_ok):
        what = f"socket motor-test {motor} {pct:g} {secs:g}"
        t, tm = time.time(), time.monotonic()
        rep = rig.cmd(f"motor-test {motor} {pct:g} {secs:g}")
        txt = gcs.statustext(tm, having=f"Motor test: motor {motor} " if want_ok else "Motor test refused: throttle")
        if want_ok:
            check(rep == f"ok motor-test {motor} {pct:.1f} {secs:.1f}", f"{what}: reply {rep!r}")
        else:
            check(rep.startswith("error") and "MOT_TEST_MAX_PCT" in rep, f"{what}: refused, reply {rep!r}")
        check(txt is not None, f"{what}: STATUSTEXT to the GCS {None if txt is None else txt.text!r}")
        recs.append({"what": what, "t": t, "motor": motor, "pct": pct, "seconds": secs, "accepted": want_ok})
        return t

    def ride_out(t, secs, running):
        time.sleep(max(0.0, t + secs / 2 - time.time()))
        if running:
            st = kv(rig.status())
            check(st.get("motor_test") == "on", f"`status` motor_test={st.get('motor_test')} halfway through")
        time.sleep(max(0.0, t + secs + 0.6 - time.time()))
        st = kv(rig.status())
        check(st.get("motor_test") == "off" and st.get("state") == "disarmed",
              f"`status` motor_test={st.get('motor_test')} state={st.get('state')} after it")

    ride_out(over_link(3, 20, 1.0, True), 1.0, True)
    ride_out(over_socket(6, -15, 1.5, True), 1.5, True)
    ride_out(over_link(2, max_pct + 10, 1.0, False), 0.4, False)
    ride_out(over_socket(2, -(max_pct + 10), 1.0, False), 0.4, False)
    # Each record's bus window ends before the next request (a refused one 1 s after its own).
    for i, r in enumerate(recs):
        nxt = recs[i + 1]["t"] - 0.05 if i + 1 < len(recs) else float("inf")
        r["until"] = min(r["t"] + (r["seconds"] + 1.0 if r["accepted"] else 1.0), nxt)
    return recs


def motor_test_armed(gcs, rig):
    """Refused while armed, over the link and the socket; nothing runs."""
    tm = time.monotonic()
    ack = gcs.command(209, 1.0, 0.0, 20.0, 1.0, 0.0, 0.0)
    txt = gcs.statustext(tm, having="Motor test refused: vehicle is armed")
    check(ack is not None and ack.result in (1, 2), f"armed: DO_MOTOR_TEST motor 1 +20 % refused, ACK "
          f"{None if ack is None else MAV_RESULT.get(ack.result, ack.result)} (DENIED / TEMPORARILY_REJECTED)")
    check(txt is not None, f"...STATUSTEXT {None if txt is None else txt.text!r}")
    tm = time.monotonic()
    rep = rig.cmd("motor-test 1 20 1")
    txt = gcs.statustext(tm, having="Motor test refused: vehicle is armed")
    check(rep.startswith("error") and "armed" in rep, f"armed: socket motor-test 1 20 1 refused: {rep!r}")
    check(txt is not None, f"...STATUSTEXT {None if txt is None else txt.text!r}")
    st = kv(rig.status())
    check(st.get("motor_test") == "off" and st.get("state") == "armed",
          f"armed: `status` motor_test={st.get('motor_test')} state={st.get('state')}")


def start_rig(a, extra):
    sys.path.insert(0, a.can_scenarios)
    import can_scenarios as cs
    rig = rovtest.FirmwareRig(a.firmware, a.vehicle, a.esc_node, a.python, a.workdir, extra=extra)
    return cs, rig


def link_counters(rig, settle=1.1):
    """The link counters of `status` (refreshed once a second by the firmware)."""
    time.sleep(settle)
    return kv(rig.status())


def delta(c0, c1, key):
    try:
        return int(c1[key]) - int(c0[key])
    except (KeyError, ValueError):
        return None


def wait_status(rig, pred, timeout):
    deadline = time.monotonic() + timeout
    st = ""
    while time.monotonic() < deadline:
        st = rig.status()
        if pred(st):
            return st
        time.sleep(0.05)
    return None


def arm_over_link(gcs, rig, what):
    ack = gcs.command(400, 1.0)
    if ack is not None and ack.result != 0:
        # A start-up or fault alarm latched from before: the maintenance `clear`, then once more.
        print(f"{what}: arm refused ({MAV_RESULT.get(ack.result)}); `clear` -> {rig.cmd('clear')!r}", flush=True)
        ack = gcs.command(400, 1.0)
    ok = check(ack is not None and ack.result == 0,
               f"{what}: ARM_DISARM arm ACK {None if ack is None else MAV_RESULT.get(ack.result)}")
    hb = gcs.vehicle_hb(armed, 2.5)
    return ok and check(hb is not None, f"{what}: HEARTBEAT shows SAFETY_ARMED")


GCS_TIMEOUT = 5.0  # the shipped fs_gcs_timeout_s (fs_gcs = "disarm"): README "Failsafes"
FS_EARLY = 0.005  # see the failsafe bounds in test_gcs
# A cycle of the emulated VM (TCG) can start tens of ms late (1-2 % of the periods are missed, a
# few by more than one period): 100 ms on the bus (candump's kernel stamps).
FS_VM_MARGIN = 0.100
# The ground station's receive stamps are taken by a Python thread (sharing the GIL with the
# sender thread, decoding ~40 messages/s in the VM): 300 ms more for what it stamps.
GCS_RX_MARGIN = 0.300


def gcs_failsafe_seen_by_gcs(gcs, hb_mono, t_fs):
    """The GCS-heartbeat failsafe as the ground station sees it, from the last heartbeat it sent:
    STATUSTEXT 'GCS heartbeat lost' and 'Disarmed: GCS failsafe' after GCS_TIMEOUT (+ two periods +
    the margins), the HEARTBEAT's armed bit cleared within one more HEARTBEAT period, and no pilot-
    input failsafe (the sticks kept coming)."""
    now = time.monotonic()
    txts = gcs.between(t_fs, now, "STATUSTEXT")
    print("GCS failsafe drill STATUSTEXTs: " + "; ".join(f"{1000 * (t - hb_mono):.0f} ms {m.text!r}" for t, m in txts),
          flush=True)
    hi = GCS_TIMEOUT + 2 * PERIOD + FS_VM_MARGIN + GCS_RX_MARGIN
    for pat in ("GCS heartbeat lost", "Disarmed: GCS failsafe"):
        t = next((t for t, m in txts if pat in m.text), None)
        d = (t - hb_mono) if t is not None else float("inf")
        print(f"MEASURED GCS failsafe: STATUSTEXT {pat!r} received {1000 * d:.0f} ms after the last GCS heartbeat",
              flush=True)
        check(GCS_TIMEOUT - FS_EARLY <= d <= hi, f"GCS failsafe: STATUSTEXT {pat!r} {1000 * d:.0f} ms after the last "
              f"heartbeat, within [{1000 * (GCS_TIMEOUT - FS_EARLY):.0f}, {1000 * hi:.0f}] ms")
    check(not [m for _, m in txts if "manual control" in m.text.lower()],
          "GCS failsafe: no pilot-input failsafe (sticks kept coming)")
    hbs = [(t, m) for t, m in gcs.between(hb_mono, now, "HEARTBEAT") if m.get_srcSystem() == 1]
    t_dis = next((t for t, m in hbs if not armed(m)), None)
    t_arm = max((t for t, m in hbs if armed(m)), default=None)
    d = (t_dis - hb_mono) if t_dis is not None else float("inf")
    d_arm = (t_arm - hb_mono) if t_arm is not None else float("nan")
    print(f"MEASURED GCS failsafe: last armed HEARTBEAT {1000 * d_arm:.0f} ms, first disarmed one {1000 * d:.0f} ms "
          "after the last GCS heartbeat", flush=True)
    hi_hb = hi + 1.0  # HEARTBEAT goes out at 1 Hz
    check(GCS_TIMEOUT - FS_EARLY <= d <= hi_hb and (t_arm is None or t_arm < t_dis),
          f"GCS failsafe: HEARTBEAT armed bit cleared {1000 * d:.0f} ms after the last heartbeat, within "
          f"[{1000 * (GCS_TIMEOUT - FS_EARLY):.0f}, {1000 * hi_hb:.0f}] ms, armed before")


# ----------------------------------------------------------------------------- test: gcs
def test_gcs(a):
    # The pilot-input timeout shortened to save VM time; the GCS failsafe as shipped (disarm, 5 s).
    cs, rig = start_rig(a, mavlink_cfg("fs_pilot_timeout_s = 1.0\n"))
    if not check(rig.wait_ready(), "firmware up, 8 ESCs alive"):
        rig.stop()
        return
    dump = cs.Candump(os.path.join(a.workdir, "candump.log"))
    gcs = Gcs()
    mtests, max_pct = [], 30.0
    try:
        hb = gcs.vehicle_hb(lambda m: True, 5.0)
        if not check(hb is not None, "the vehicle's HEARTBEAT arrives after our GCS heartbeat"):
            return
        print(f"vehicle heartbeat: {hb}", flush=True)
        check(hb.get_srcComponent() == 1 and hb.type == 12 and hb.autopilot == 3,
              f"HEARTBEAT from 1/1, type SUBMARINE (12), autopilot ARDUPILOTMEGA (3): {hb.get_srcComponent()}, "
              f"{hb.type}, {hb.autopilot}")
        check(hb.custom_mode == 19 and hb.base_mode & 1 and not armed(hb),
              f"MANUAL (19) at boot (initial_mode), CUSTOM_MODE_ENABLED, disarmed: custom_mode {hb.custom_mode} base_mode "
              f"{hb.base_mode}")

        # Stream rates (disarmed, heartbeats only).
        t0 = time.monotonic() + 0.5
        time.sleep(5.5)
        check_stream_rates(gcs, t0, time.monotonic(), "disarmed")

        # SET_MESSAGE_INTERVAL: ATTITUDE (30) every 200 000 us.
        ack = gcs.command(511, 30.0, 200000.0)
        check(ack is not None and ack.result == 0, f"SET_MESSAGE_INTERVAL ATTITUDE 200 ms ACK "
              f"{None if ack is None else MAV_RESULT.get(ack.result)}")
        t0 = time.monotonic() + 0.3
        time.sleep(3.3)
        ms = [t for t, _ in gcs.between(t0, time.monotonic(), "ATTITUDE")]
        r5 = (len(ms) - 1) / (ms[-1] - ms[0]) if len(ms) >= 2 else 0.0
        print(f"MEASURED ATTITUDE after SET_MESSAGE_INTERVAL 200000 us: {r5:.2f} Hz", flush=True)
        check(abs(r5 - 5.0) <= 1.0, f"ATTITUDE at {r5:.2f} Hz, 5 Hz +-20 %")
        ack = gcs.command(511, 30.0, 0.0)  # 0: back to the default
        check(ack is not None and ack.result == 0, "SET_MESSAGE_INTERVAL ATTITUDE 0 (default) ACK accepted")

        # Parameters: the whole list, then a set that round-trips and one that is refused.
        t = time.monotonic()
        gcs.send(gcs.mav.param_request_list_send, 1, 1)
        got, n_prev, t_prev = [], -1, time.monotonic()
        while time.monotonic() - t < 20.0:
            time.sleep(0.2)
            got = [m for _, m in gcs.between(t, time.monotonic(), "PARAM_VALUE")]
            if got and len({m.param_index for m in got}) >= got[-1].param_count:
                break
            if len(got) != n_prev:
                n_prev, t_prev = len(got), time.monotonic()
            elif time.monotonic() - t_prev > 2.0:
                break  # nothing new for 2 s
        params = {m.param_id: m.param_value for m in got}
        counts = {m.param_count for m in got}
        idx_seen = [m.param_index for m in got]
        n = next(iter(counts)) if len(counts) == 1 else -1
        print(f"MEASURED parameter list: {len(idx_seen)} PARAM_VALUE in {time.monotonic() - t:.2f} s, count "
              f"{sorted(counts)}: {params}", flush=True)
        check(len(counts) == 1 and n > 0, f"param_count consistent ({sorted(counts)})")
        check(len(idx_seen) == len(set(idx_seen)) and sorted(idx_seen) == list(range(n)),
              f"indices 0..{n - 1} each received once ({len(idx_seen)} received, {len(set(idx_seen))} distinct)")
        want = ("JS_GAIN_DEFAULT", "FS_PILOT_INPUT", "FS_PILOT_TIMEOUT", "FS_GCS_ENABLE", "FS_GCS_TIMEOUT")
        check(all(w in params for w in want), f"ArduSub names present: {[w for w in want if w not in params]} missing")
        check(abs(params.get("FS_PILOT_TIMEOUT", 0) - 1.0) < 1e-6 and abs(params.get("FS_GCS_TIMEOUT", 0) - 5.0) < 1e-6
              and params.get("FS_GCS_ENABLE") == 2.0,
              f"FS_PILOT_TIMEOUT {params.get('FS_PILOT_TIMEOUT')} (the configuration's 1.0) / FS_GCS_TIMEOUT "
              f"{params.get('FS_GCS_TIMEOUT')}, FS_GCS_ENABLE {params.get('FS_GCS_ENABLE')} "
              "(the defaults 5.0, 2 = disarm)")
        g0 = params.get("JS_GAIN_DEFAULT", 0.5)
        t = time.monotonic()
        gcs.send(gcs.mav.param_set_send, 1, 1, b"JS_GAIN_DEFAULT", 0.75, 9)
        echo = gcs.wait(lambda m: m.get_type() == "PARAM_VALUE" and m.param_id == "JS_GAIN_DEFAULT", 2.0, t)
        check(echo is not None and abs(echo.param_value - 0.75) < 1e-6,
              f"PARAM_SET JS_GAIN_DEFAULT 0.75 echoed by PARAM_VALUE {None if echo is None else echo.param_value}")
        t = time.monotonic()
        gcs.send(gcs.mav.param_request_read_send, 1, 1, b"JS_GAIN_DEFAULT", -1)
        rd = gcs.wait(lambda m: m.get_type() == "PARAM_VALUE" and m.param_id == "JS_GAIN_DEFAULT", 2.0, t)
        check(rd is not None and abs(rd.param_value - 0.75) < 1e-6,
              f"PARAM_REQUEST_READ gives the new value {None if rd is None else rd.param_value}")
        t = time.monotonic()
        gcs.send(gcs.mav.param_set_send, 1, 1, b"FS_PILOT_TIMEOUT", 10.0, 9)  # range 0.1..3.0
        echo = gcs.wait(lambda m: m.get_type() == "PARAM_VALUE" and m.param_id == "FS_PILOT_TIMEOUT", 2.0, t)
        txt = gcs.statustext(t)
        check(echo is not None and abs(echo.param_value - 1.0) < 1e-6 and txt is not None,
              f"PARAM_SET FS_PILOT_TIMEOUT 10 refused: echo {None if echo is None else echo.param_value}, "
              f"STATUSTEXT {None if txt is None else txt.text!r}")
        gcs.send(gcs.mav.param_set_send, 1, 1, b"JS_GAIN_DEFAULT", g0, 9)

        # A refused arm, explained: the MRU goes silent (motion data stale).
        rig.mru.silent = True
        time.sleep(0.4)
        t = time.monotonic()
        ack = gcs.command(400, 1.0)
        txt = gcs.statustext(t)
        check(ack is not None and ack.result in (1, 2, 4),
              f"arm with the MRU silent refused: ACK {None if ack is None else MAV_RESULT.get(ack.result)}")
        check(txt is not None, f"...explained by a STATUSTEXT: {None if txt is None else txt.text!r}")
        check(gcs.vehicle_hb(lambda m: not armed(m), 2.0) is not None, "...and the vehicle stays disarmed")
        rig.mru.silent = False
        time.sleep(0.5)

        # Motor tests (disarmed, no sticks), timed on vcan0 after the run.
        max_pct = params.get("MOT_TEST_MAX_PCT", 30.0)
        mtests = motor_test_drill(gcs, rig, max_pct)

        # Arm, modes, disarm (sticks flowing, neutral).
        gcs.sticks = {}
        time.sleep(0.3)
        arm_over_link(gcs, rig, "arm")
        st = wait_status(rig, lambda s: "state=armed" in s, 2.0)
        check(st is not None, "`status` says armed")
        ack = gcs.command(176, 1.0, 0.0)
        check(ack is not None and ack.result == 0, f"DO_SET_MODE STABILIZE ACK "
              f"{None if ack is None else MAV_RESULT.get(ack.result)}")
        check(gcs.vehicle_hb(lambda m: m.custom_mode == 0, 2.5) is not None, "HEARTBEAT custom_mode STABILIZE (0)")
        st = wait_status(rig, lambda s: "mode=STABILIZE" in s, 2.0)
        check(st is not None, "`status` shows mode=STABILIZE")
        t0 = time.monotonic() + 0.3
        time.sleep(5.3)
        check_stream_rates(gcs, t0, time.monotonic(), "armed (STABILIZE, neutral sticks)")
        motor_test_armed(gcs, rig)
        t = time.monotonic()
        ack = gcs.command(176, 1.0, 2.0)
        txt = gcs.statustext(t)
        check(ack is not None and ack.result == 2, f"DO_SET_MODE ALT_HOLD (no depth source) DENIED: "
              f"{None if ack is None else MAV_RESULT.get(ack.result)}")
        check(txt is not None, f"...with a STATUSTEXT: {None if txt is None else txt.text!r}")
        hb = gcs.vehicle_hb(lambda m: True, 2.0, time.monotonic())
        check(hb is not None and hb.custom_mode == 0, "...mode stays STABILIZE")
        t = time.monotonic()
        gcs.send(gcs.mav.set_mode_send, 1, 1, 19)  # SET_MODE (11): base_mode CUSTOM_MODE_ENABLED, MANUAL
        ack = gcs.wait(lambda m: m.get_type() == "COMMAND_ACK" and m.command == 11, 2.0, t)
        check(ack is not None and ack.result == 0, f"SET_MODE MANUAL ACK (command 11) "
              f"{None if ack is None else MAV_RESULT.get(ack.result)}")
        check(gcs.vehicle_hb(lambda m: m.custom_mode == 19, 2.5) is not None, "HEARTBEAT custom_mode MANUAL (19)")
        ack = gcs.command(400, 0.0)
        check(ack is not None and ack.result == 0, "ARM_DISARM disarm ACK accepted")
        check(gcs.vehicle_hb(lambda m: not armed(m), 2.5) is not None, "HEARTBEAT without SAFETY_ARMED")

        # Pilot-input failsafe: armed in MANUAL with forward stick, then the sticks stop.
        fs = {}
        thrust_from = {}  # wall time the drill's forward stick went out
        if arm_over_link(gcs, rig, "pilot failsafe drill"):
            gcs.sticks = {"x": 400}
            thrust_from["pilot"] = time.time()
            time.sleep(1.0)
            t_fs = time.monotonic()
            gcs.sticks = None
            time.sleep(0.05)
            fs["pilot"] = gcs.last_sticks
            txt = gcs.statustext(t_fs, timeout=3.0)
            check(txt is not None, f"pilot failsafe STATUSTEXT: {None if txt is None else txt.text!r}")
            check(gcs.vehicle_hb(lambda m: not armed(m), 3.0, t_fs) is not None, "...vehicle disarmed (HEARTBEAT)")
            time.sleep(0.5)
        # GCS failsafe: sticks go on, our heartbeats stop; decoys that must not feed it.
        gcs.sticks = {}
        time.sleep(0.3)
        if arm_over_link(gcs, rig, "GCS failsafe drill"):
            gcs.sticks = {"x": 400}
            thrust_from["gcs"] = time.time()
            time.sleep(1.0)
            decoy = Gcs(sysid=254, compid=190)  # a second GCS with another sysid: not ours
            gcs.heartbeats = False
            t_fs = time.monotonic()
            time.sleep(0.05)
            fs["gcs"] = gcs.last_hb
            hb_mono = gcs.last_hb[0]
            end = hb_mono + GCS_TIMEOUT + 1.5  # the default timeout, then a HEARTBEAT period and some
            while time.monotonic() < end:
                gcs.send(gcs.mav.heartbeat_send, 18, 8, 0, 0, 4)  # ONBOARD_CONTROLLER from sysid 255
                time.sleep(0.5)
            decoy.close()
            gcs_failsafe_seen_by_gcs(gcs, hb_mono, t_fs)
            gcs.heartbeats = True
        gcs.sticks = None
        print("final status: " + rig.status(), flush=True)
    finally:
        gcs.close()
        rc = rig.stop()
        frames = dump.stop()
    check(rc == 0, f"firmware exit status 0 after SIGTERM (got {rc})")
    raw = RawCommands(cs, frames)
    print(f"candump: {len(raw.items)} RawCommand transfers, {dump.dropped} frames dropped by candump", flush=True)
    thrusters = vehicle_thrusters(a.vehicle)
    for key, timeout, what in (("pilot", 1.0, "no MANUAL_CONTROL"), ("gcs", GCS_TIMEOUT, "no GCS HEARTBEAT")):
        if key not in fs:
            check(False, f"{what}: drill not run")
            continue
        _, wall = fs[key]
        sent = [t for t in gcs.sent_wall[key] if wall - 1.5 <= t <= wall]
        gaps = [b - a_ for a_, b in zip(sent, sent[1:])]
        # From 0.5 s before the last message, but not before the drill's forward stick had reached the
        # thrusters (the last heartbeat, at 1 Hz, can come just after the arm, before any stick).
        t_from = max(wall - 0.5, thrust_from.get(key, wall) + 0.3)
        ok_before = nonzero_before(raw, t_from, wall + timeout - 0.1)
        check(ok_before, f"{what}: thrust commanded (forward stick) from before the loss until shortly before the timeout")
        # The first all-zero one after that thrust (before it, armed with neutral sticks, they are zero).
        tz = first_zero_after(raw, max(wall, t_from))
        d = (tz - wall) if tz is not None else float("inf")
        print(f"MEASURED failsafe {what}: first all-zero RawCommand {d * 1000:.0f} ms after the last message "
              f"(timeout {timeout * 1000:.0f} ms); the test's own sends over the 1.5 s before it: {len(sent)}, "
              f"largest gap {1000 * max(gaps, default=float('nan')):.0f} ms", flush=True)
        if not ok_before or not timeout - 0.005 <= d <= timeout + 0.140:
            print(f"  RawCommands over [last - 0.5 s, last + 0.3 s]: {timeline(raw, wall - 0.5, wall + 0.3)}; "
                  f"over [last + timeout - 0.2 s, + 0.2 s]: {timeline(raw, wall + timeout - 0.2, wall + timeout + 0.2)}",
                  flush=True)
        # Lower bound: the timeout, less FS_EARLY: the firmware stamps a datagram with the time its
        # cycle took after the command write, before the bus poll and the command socket; one sent in
        # that gap is read by the same cycle and stamped up to that gap before our send (stamped
        # before the send). Upper bound: + one period (read at the next cycle) + one period (the
        # timeout seen at a cycle) + FS_VM_MARGIN.
        check(timeout - FS_EARLY <= d <= timeout + 2 * PERIOD + FS_VM_MARGIN,
              f"{what}: disarmed {d * 1000:.0f} ms after it, within [{timeout * 1000:.0f} - {FS_EARLY * 1000:.0f}, "
              f"{timeout * 1000:.0f} + 2 x {PERIOD * 1000:.0f} + {FS_VM_MARGIN * 1000:.0f}] ms")
    check(len(mtests) == 4, f"motor test drill ran ({len(mtests)} of 4 requests)")
    for m in mtests:
        check_motor_test(raw, m, thrusters, max_pct)


# ----------------------------------------------------------------------------- test: mavproxy
def test_mavproxy(a):
    if not a.mavproxy or not os.path.exists(a.mavproxy):
        print(f"SKIP: no mavproxy.py ({a.mavproxy}); tests/install_deps.sh installs MAVProxy 1.8.75")
        sys.exit(rovtest.SKIP)
    cs, rig = start_rig(a, mavlink_cfg('fs_pilot_input = "warn"\n'))
    if not check(rig.wait_ready(), "firmware up, 8 ESCs alive"):
        rig.stop()
        return
    # -u: MAVProxy writes its console lines with print() and no flush, so into a pipe they come
    # only when a block fills or a command is typed; unbuffered, each line comes when printed
    # (a machine whose environment sets PYTHONUNBUFFERED hid this: the fresh-machine check found it).
    cmd = [a.python, "-u", a.mavproxy, f"--master=udpout:127.0.0.1:{PORT}", "--source-system=255",
           "--default-modules=log,param,arm,mode", "--dialect=ardupilotmega", f"--state-basedir={a.workdir}",
           f"--logfile={os.path.join(a.workdir, 'mav.tlog')}"]
    print("$ " + " ".join(cmd), flush=True)
    mp = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                          bufsize=1, cwd=a.workdir, preexec_fn=rovtest.die_with_parent)
    lines = []
    cv = threading.Condition()

    def reader():
        for line in mp.stdout:
            with cv:
                lines.append(line.rstrip())
                cv.notify_all()
            print("mavproxy: " + line.rstrip(), flush=True)

    threading.Thread(target=reader, daemon=True).start()

    def wait_line(pattern, timeout, start=0):
        deadline = time.monotonic() + timeout
        with cv:
            while True:
                for i in range(start, len(lines)):
                    if re.search(pattern, lines[i]):
                        return i
                left = deadline - time.monotonic()
                if left <= 0 or mp.poll() is not None:
                    return None
                cv.wait(min(left, 0.2))

    def send(line):
        print(f"mavproxy< {line}", flush=True)
        mp.stdin.write(line + "\n")
        mp.stdin.flush()

    try:
        t0 = time.monotonic()
        i = wait_line(r"online system 1|Detected vehicle 1:1", 90)
        check(i is not None, f"MAVProxy connected to system 1 ({time.monotonic() - t0:.1f} s after its start)")
        mode = kv(rig.status()).get("mode", "?")
        i = wait_line(rf"Mode {mode}|{mode}>", 20)
        check(i is not None, f"MAVProxy shows our mode ({mode}, as `status` says)")
        j = wait_line(r"Received \d+ parameters", 30)
        if j is not None:
            print(f"MEASURED MAVProxy parameter download: {lines[j]}", flush=True)
        check(j is not None, "MAVProxy downloaded the parameter list")
        st = rig.status()
        check("state=disarmed" in st, "`status`: disarmed before MAVProxy's arm")
        n0 = len(lines)
        send("arm throttle")
        # MAVProxy (Python, all our streams decoded) runs seconds behind in the emulated VM: its
        # console lines are waited for up to 20 s; the firmware's own state is checked on `status`.
        check(wait_line(r"\bARMED\b", 20, n0) is not None, "MAVProxy says ARMED")
        check(wait_status(rig, lambda s: "state=armed" in s, 3.0) is not None, "`status`: armed by `arm throttle`")
        n0 = len(lines)
        other = "STABILIZE" if mode != "STABILIZE" else "MANUAL"
        send(f"mode {other}")
        check(wait_status(rig, lambda s: f"mode={other}" in s, 4.0) is not None,
              f"`status`: mode={other} after MAVProxy's `mode {other}`")
        check(wait_line(rf"Mode {other}|{other}>", 20, n0) is not None, f"MAVProxy shows {other}")
        n0 = len(lines)
        send("disarm")
        check(wait_line(r"DISARMED", 20, n0) is not None, "MAVProxy says DISARMED")
        check(wait_status(rig, lambda s: "state=disarmed" in s, 3.0) is not None, "`status`: disarmed by `disarm`")
        st = rig.status()
        print("final status: " + st, flush=True)
        f = kv(st)
        check(f.get("link") == "gcs_seen", f"`status` link={f.get('link')} (MAVProxy's heartbeats seen)")
    finally:
        if mp.poll() is None:
            mp.send_signal(signal.SIGTERM)
            try:
                mp.wait(timeout=10)
            except subprocess.TimeoutExpired:
                mp.kill()
                mp.wait()
        rc = rig.stop()
    check(rc == 0, f"firmware exit status 0 after SIGTERM (got {rc})")


# ----------------------------------------------------------------------------- test: robustness
# Offered by udp_flood; the issue asks >= FLOOD_MIN from one sender, asserted on what it achieved.
FLOOD_RATE = 11000
FLOOD_MIN = 10000


def fwd_frame(m, target=1):
    """A MANUAL_CONTROL with full forward stick from encoder m (its sequence advanced)."""
    raw = m.manual_control_encode(target, 1000, 0, 500, 0, 0).pack(m)
    m.seq = (m.seq + 1) % 256
    return raw


def softnet_dropped():
    """Packets the kernel's per-CPU input backlogs dropped (/proc/net/softnet_stat, 2nd column): a
    loopback datagram lost there never reaches the socket's own drop count (SO_RXQ_OVFL)."""
    try:
        return sum(int(line.split()[1], 16) for line in open("/proc/net/softnet_stat"))
    except (OSError, IndexError, ValueError):
        return None


def bad_inputs():
    """(name, [datagrams], expected count in link_dropped, crc errors, carries forward stick)"""
    from pymavlink.dialects.v10 import ardupilotmega as mav1
    from pymavlink.dialects.v20 import ardupilotmega as mav2
    from pymavlink.generator.mavcrc import x25crc

    def enc(sysid=255):
        return mav2.MAVLink(None, srcSystem=sysid, srcComponent=190)

    fwd = fwd_frame

    def frame(msgid, payload, crc_extra, sysid=255, seq=0):
        hdr = bytes([0xFD, len(payload), 0, 0, seq, sysid, 190, msgid & 0xFF, (msgid >> 8) & 0xFF, msgid >> 16])
        crc = x25crc(hdr[1:] + payload)
        crc.accumulate(bytes([crc_extra]))
        return hdr + payload + bytes([crc.crc & 0xFF, crc.crc >> 8])

    m255 = enc()
    m255.seq = 100  # apart from the real GCS's own sequence (same system id)
    kinds = []
    good = fwd(m255)
    crc = []
    for _ in range(10):
        f = fwd(m255)
        crc.append(f[:-1] + bytes([f[-1] ^ 0xFF]))
    kinds.append(("wrong CRC", crc, 10, 10, True))
    m254 = enc(254)
    kinds.append(("wrong sysid (254)", [fwd(m254) for _ in range(10)], 10, 0, True))
    kinds.append(("wrong target (2)", [fwd(m255, target=2) for _ in range(10)], 10, 0, True))
    kinds.append(("unknown message id 42424", [frame(42424, bytes(range(1, 9)), 0x5A, seq=i) for i in range(10)],
                  10, 0, False))
    kinds.append(("frame cut off (datagram ends 4 bytes early)", [fwd(m255)[:-4] for _ in range(10)], 10, 0, True))
    # MANUAL_CONTROL with a 31-byte payload (max 30), valid CRC: a length no sender may use.
    pl = good[10:-2] + bytes(31 - len(good[10:-2]))
    pl = bytes([0xE8, 0x03]) + pl[2:]
    kinds.append(("bad length (MANUAL_CONTROL 31 bytes)", [frame(69, pl, 243, seq=i) for i in range(10)], 10, 0, True))
    ms = enc()
    ms.signing.secret_key = bytes(range(32))
    ms.signing.sign_outgoing = True
    ms.signing.link_id = 1
    ms.signing.timestamp = 1
    signed = [fwd(ms) for _ in range(10)]
    assert all(s[2] & 1 for s in signed)
    kinds.append(("signed (incompat_flags 0x01)", signed, 10, 0, True))
    m1 = mav1.MAVLink(None, srcSystem=255, srcComponent=190)
    v1 = []
    for _ in range(10):
        v1.append(m1.manual_control_encode(1, 1000, 0, 500, 0, 0).pack(m1))
        m1.seq = (m1.seq + 1) % 256
    assert all(x[0] == 0xFE for x in v1)
    kinds.append(("MAVLink 1", v1, 10, 0, True))
    big = []
    for _ in range(5):
        d = b""
        while len(d) < 4000:
            d += fwd(m255)
        big.append(d[:4000])
    kinds.append(("4000-byte datagrams of forward-stick frames", big, 5, 0, True))
    return kinds


def test_robustness(a):
    # The default failsafes (disarm after 3 s without sticks, 5 s without a GCS heartbeat): the
    # flood must not starve the real ground station's packets.
    cs, rig = start_rig(a, mavlink_cfg())
    if not check(rig.wait_ready(), "firmware up, 8 ESCs alive"):
        rig.stop()
        return
    dump = cs.Candump(os.path.join(a.workdir, "candump.log"))
    gcs = Gcs()
    windows, flood = {}, {}
    try:
        check(gcs.vehicle_hb(lambda m: True, 5.0) is not None, "vehicle HEARTBEAT")
        gcs.sticks = {}
        time.sleep(0.3)
        arm_over_link(gcs, rig, "arm")
        ack = gcs.command(176, 1.0, 0.0)
        check(ack is not None and ack.result == 0, "STABILIZE")
        time.sleep(1.5)
        windows["baseline"] = (time.time() - 1.0, time.time())
        c0 = link_counters(rig, settle=0.0)
        kinds = bad_inputs()
        for name, dgrams, _, _, _ in kinds:
            gcs.sticks = None  # the real GCS pauses: an accepted bad frame would hold its sticks
            time.sleep(0.05)
            tw0 = time.time()
            for d in dgrams:
                gcs.write(d)
                time.sleep(0.03)
            time.sleep(0.2)
            windows[name] = (tw0, time.time())
            gcs.sticks = {}
            time.sleep(0.3)
        # A MAVLink 2 MANUAL_CONTROL trimmed of trailing zeros (x = 1000, target 1: 11 of 30 bytes), from
        # the GCS's own encoder (its sequence goes on): it is a valid frame and must be commanded.
        gcs.sticks = None
        time.sleep(0.05)
        tw0 = time.time()
        lens = []
        for _ in range(8):
            msg = gcs.mav.manual_control_encode(1, 1000, 0, 500, 0, 0)
            with gcs.lock:
                raw = msg.pack(gcs.mav)
                gcs.mav.seq = (gcs.mav.seq + 1) % 256
                gcs.m.write(raw)
            lens.append(raw[1])
            time.sleep(0.04)
        windows["trimmed forward stick"] = (tw0 + 0.15, time.time())
        gcs.sticks = {}
        time.sleep(0.5)
        print(f"trimmed MANUAL_CONTROL payload lengths sent: {sorted(set(lens))} (max 30)", flush=True)
        check(all(n < 30 for n in lens), "the forward-stick MANUAL_CONTROL went out trimmed")
        c1 = link_counters(rig)
        print("counters before: " + " ".join(f"{k}={c0.get(k)}" for k in sorted(c0) if k.startswith(("link", "udp"))),
              flush=True)
        print("counters after:  " + " ".join(f"{k}={c1.get(k)}" for k in sorted(c1) if k.startswith(("link", "udp"))),
              flush=True)
        want_drop = sum(k[2] for k in kinds)
        want_crc = sum(k[3] for k in kinds)
        dd, dc = delta(c0, c1, "link_dropped"), delta(c0, c1, "link_crc_err")
        print(f"MEASURED bad input: link_dropped +{dd} (sent {want_drop} bad frames/datagrams), link_crc_err +{dc} "
              f"(sent {want_crc})", flush=True)
        check(dd == want_drop, f"every bad frame / datagram counted once in link_dropped: +{dd} == {want_drop}")
        check(dc == want_crc, f"the wrong-CRC frames counted in link_crc_err: +{dc} == {want_crc}")
        check(c1.get("state") == "armed" and c1.get("mode") == "STABILIZE",
              f"still armed in STABILIZE ({c1.get('state')}, {c1.get('mode')})")

        # Flood: FLOOD_RATE datagrams/s offered from one socket for 5 s, wrong-sysid forward sticks (256
        # valid MAVLink 2 frames, sequence 0..255, made here by pymavlink); the real GCS (another socket)
        # keeps flying; from 2.0 s into the flood to its end its sticks are full forward.
        from pymavlink.dialects.v20 import ardupilotmega as mav2
        m254 = mav2.MAVLink(None, srcSystem=254, srcComponent=190)
        frames_path = os.path.join(a.workdir, "flood_frames.bin")
        with open(frames_path, "wb") as f:
            for _ in range(256):
                f.write(fwd_frame(m254))
        t_s0 = time.time()
        s0 = kv(rig.status())
        sn0 = softnet_dropped()
        fl = subprocess.Popen([a.flood, "127.0.0.1", str(PORT), str(FLOOD_RATE), "5", frames_path],
                              stdout=subprocess.PIPE, text=True, preexec_fn=rovtest.high_priority_preexec)
        t_f0 = time.time()
        polls = []
        t_fwd = t_neutral = None
        while fl.poll() is None:
            el = time.time() - t_f0
            if t_fwd is None and el >= 2.0:
                gcs.sticks = {"x": 1000}
                t_fwd = time.time()
            polls.append((time.time(), kv(rig.status())))
            time.sleep(0.2)
        out = fl.stdout.read()
        t_f1 = t_neutral = time.time()
        gcs.sticks = {}
        print("flood: " + out.strip(), flush=True)
        m = re.search(r"sent=(\d+) refused=(\d+) seconds=([0-9.]+) rate=(\d+) calls=(\d+)", out)
        flood = {"sent": int(m.group(1)), "refused": int(m.group(2)), "rate": int(m.group(4)),
                 "seconds": float(m.group(3)), "calls": int(m.group(5))} if m else {}
        # The status line is refreshed once a second: 1.2 s after the flood it has counted all of it
        # (the queue it left drains in a few cycles; a kernel drop is counted at the next datagram
        # taken, the GCS's sticks come every 40 ms).
        time.sleep(1.2)
        s1 = kv(rig.status())
        t_s1 = time.time()
        sn1 = softnet_dropped()
        # What the real GCS sent over the counters' span (s0's line may be up to 1 s old).
        n_gcs = sum(1 for k in ("pilot", "gcs") for t in gcs.sent_wall[k] if t_s0 - 1.05 <= t <= t_s1)
        flood.update(t0=t_f0, t1=t_f1, fwd=t_fwd, neutral=t_neutral, s0=s0, s1=s1, polls=polls, n_gcs=n_gcs,
                     softnet=None if sn0 is None or sn1 is None else sn1 - sn0)
        print("after the flood: " + " ".join(f"{k}={s1.get(k)}" for k in sorted(s1)
                                               if k.startswith(("link", "udp", "wake", "overruns", "missed",
                                                                "cycles", "state", "mode"))), flush=True)
    finally:
        gcs.close()
        rc = rig.stop()
        frames = dump.stop()
    check(rc == 0, f"firmware exit status 0 after SIGTERM (got {rc})")
    raw = RawCommands(cs, frames)
    print(f"candump: {len(raw.items)} RawCommand transfers, {dump.dropped} frames dropped by candump", flush=True)
    base = raw.window(*windows["baseline"])
    if not check(len(base) >= 20 and all(c is not None for _, c in base), f"baseline: {len(base)} RawCommands"):
        return
    ref = base[-1][1]
    spread = max_dev(base, ref)
    tol = max(50, 2 * spread)
    print(f"baseline RawCommand {ref} (spread {spread} counts; tolerance {tol})", flush=True)
    for name, (t0, t1) in windows.items():
        if name == "baseline":
            continue
        w = raw.window(t0, t1)
        dev = max_dev(w, ref)
        if name == "trimmed forward stick":
            print(f"MEASURED trimmed forward stick: RawCommands deviate up to {dev} counts", flush=True)
            check(len(w) >= 5 and dev > 500, f"{name}: commanded ({len(w)} RawCommands, up to {dev} counts from "
                  "the neutral ones)")
        else:
            check(len(w) >= 5 and 0 <= dev <= tol, f"{name}: never commanded ({len(w)} RawCommands within {dev} "
                  f"<= {tol} counts of the neutral ones)")
    if not flood or "sent" not in flood:
        check(False, "the flood ran")
        return
    # The rate the sender achieved, by its own count (datagrams sendmmsg() took) and clock, then the
    # same datagrams counted by the firmware's socket: taken (udp_rx) or dropped by the kernel with
    # the queue full (udp_rx_kernel_dropped), together with what the real GCS sent over the counters'
    # span; a datagram the kernel's input backlog dropped (softnet) reaches neither.
    s0, s1 = flood["s0"], flood["s1"]
    rx, kdrop = delta(s0, s1, "udp_rx"), delta(s0, s1, "udp_rx_kernel_dropped")
    seen = (rx or 0) + (kdrop or 0)
    sent, secs, sn = flood["sent"], flood["seconds"], flood["softnet"] or 0
    print(f"MEASURED flood sender: {sent} datagrams in {secs:.3f} s = {flood['rate']} /s from one socket "
          f"({flood['calls']} sendmmsg calls, {flood['refused']} refused; {FLOOD_RATE} /s offered)", flush=True)
    print(f"MEASURED flood at the firmware's socket: udp_rx +{rx}, udp_rx_kernel_dropped +{kdrop}: {seen} datagrams "
          f"= the flood's {sent} + {seen - sent} (the real GCS sent {flood['n_gcs']} over the counters' span); "
          f"softnet backlog drops +{flood['softnet']}; {(seen - flood['n_gcs']) / secs:.0f} /s of flood seen",
          flush=True)
    check(flood["rate"] >= FLOOD_MIN and flood["refused"] == 0,
          f"flood: {flood['rate']} datagrams/s achieved from one socket (>= {FLOOD_MIN}), none refused")
    check(sent - sn <= seen <= sent + flood["n_gcs"],
          f"flood: the firmware's socket counted {seen} datagrams, the flood's {sent} (less {sn} backlog drops) "
          f"plus at most the GCS's {flood['n_gcs']}")
    # A flood is load beyond what the loop takes in a cycle: every cycle of the flood must have found at
    # least one full receive batch waiting.
    full = delta(s0, s1, "udp_rx_budget_full")
    n_cyc = int(secs * 50)
    check(full is not None and full >= n_cyc,
          f"flood: {full} full receive batches over its ~{n_cyc} cycles (>= one per cycle)")
    print(f"MEASURED flood: kernel queue drops +{delta(s0, s1, 'udp_rx_kernel_dropped')}, datagrams taken "
          f"+{delta(s0, s1, 'udp_rx')}, budget-full cycles +{delta(s0, s1, 'udp_rx_budget_full')}, link_dropped "
          f"+{delta(s0, s1, 'link_dropped')}, GCS packets lost (sequence gaps) +{delta(s0, s1, 'link_lost')}; "
          f"max gcs_hb_age_ms {max((int(p[1].get('gcs_hb_age_ms', -1)) for p in flood['polls']), default=-1)}, "
          f"max sticks_age_ms {max((int(p[1].get('sticks_age_ms', -1)) for p in flood['polls']), default=-1)} "
          "(status refreshed once a second)", flush=True)
    states = [p[1].get("state") for p in flood["polls"]]
    check(bool(states) and all(st == "armed" for st in states) and s1.get("state") == "armed",
          f"flood: armed throughout with the default failsafes ({len(states)} status polls: {sorted(set(states))})")
    cyc = delta(s0, s1, "cycles") or 0
    bad_cycles = (delta(s0, s1, "overruns") or 0) + (delta(s0, s1, "missed") or 0)
    # The emulated VM alone misses 1-2 % of the periods (e.g. 37 of 2366 cycles in the gcs test's run).
    check(cyc > 0 and bad_cycles <= 0.05 * cyc, f"flood: overruns + missed periods +{bad_cycles} over {cyc} cycles "
          "(<= 5 %; the VM alone misses 1-2 %)")
    # The loop's latency during the flood, per cycle from the telemetry log; its time base is
    # aligned to the wall clock at the last row (written at the firmware's stop).
    lat = flood_latency(os.path.join(a.workdir, "telemetry.csv"), rig, flood)
    if lat:
        lat.sort()
        p99 = lat[int(0.99 * (len(lat) - 1))]
        print(f"MEASURED flood loop latency over {len(lat)} cycles: p50 {lat[len(lat) // 2]:.0f} us, p99 "
              f"{p99:.0f} us, max {lat[-1]:.0f} us; firmware's cumulative sample_cmd_p99_us "
              f"{s1.get('sample_cmd_p99_us')} wake_p99_us {s1.get('wake_p99_us')}", flush=True)
        # The column is the wake-up latency (trigger timer) or the sample -> command latency
        # (trigger mru, the default; telemetry.hpp): either way the loop answers within a period.
        check(p99 <= 20000, f"flood: loop latency p99 {p99:.0f} us <= 20 000 us (one period)")
    else:
        check(False, "telemetry rows over the flood")
    pre = raw.window(flood["t0"] + 0.3, flood["fwd"] - 0.05)
    dev = max_dev(pre, ref)
    check(len(pre) >= 40 and 0 <= dev <= tol, f"flood of wrong-sysid forward sticks never commanded ({len(pre)} "
          f"RawCommands within {dev} <= {tol} counts)")
    moved = next((ts for ts, c in raw.window(flood["fwd"], flood["neutral"])
                  if c is not None and max(abs(x - y) for x, y in zip(c, ref)) > 500), None)
    d = (moved - flood["fwd"]) * 1000 if moved else float("inf")
    print(f"MEASURED flood: the real GCS's forward stick reached the thrusters {d:.0f} ms after the change", flush=True)
    check(moved is not None and d <= 1000, f"flood: the real GCS's stick change changes the RawCommands "
          f"({d:.0f} ms after it, <= 1000 ms)")


def flood_latency(path, rig, flood):
    """wake_latency_us of the telemetry rows in the flood window. The log's t_s is the firmware's
    monotonic time since its start: aligned to the wall clock by the first armed row and our arm."""
    try:
        rows = [l.strip().split(",") for l in open(path)]
    except OSError:
        return []
    hdr = rows[0]
    if "wake_latency_us" not in hdr:
        return []
    it, iw = hdr.index("t_s"), hdr.index("wake_latency_us")
    data = []
    for r in rows[1:]:
        try:
            data.append((float(r[it]), float(r[iw])))
        except (ValueError, IndexError):
            continue
    if not data:
        return []
    # The last row is the firmware's last cycle before SIGTERM; its wall time is close to the stop.
    # Simpler and robust: the window is the flood's share of the run, counted back from the end.
    t_end = data[-1][0]
    t_stop_wall = rig.stop_wall if hasattr(rig, "stop_wall") else None
    if t_stop_wall is None:
        return []
    lo = t_end - (t_stop_wall - flood["t0"]) + 0.2
    hi = t_end - (t_stop_wall - flood["t1"])
    return [w for t, w in data if lo <= t <= hi]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("test", choices=["gcs", "mavproxy", "robustness"])
    ap.add_argument("--firmware", required=True)
    ap.add_argument("--vehicle", required=True)
    ap.add_argument("--esc-node", required=True)
    ap.add_argument("--can-scenarios", required=True)
    ap.add_argument("--python", default=sys.executable)
    ap.add_argument("--workdir", required=True)
    ap.add_argument("--mavproxy", default="")
    ap.add_argument("--flood", default="")
    a = ap.parse_args()
    rovtest.skip_without_vcan()
    global PORT
    PORT = rovtest.free_udp_port()
    print(f"MAVLink port of this run: 127.0.0.1:{PORT}", flush=True)
    try:
        import pymavlink  # noqa: F401
    except ImportError:
        print("SKIP: pymavlink is not importable by this python (tests/install_deps.sh)")
        return rovtest.SKIP
    os.makedirs(a.workdir, exist_ok=True)
    {"gcs": test_gcs, "mavproxy": test_mavproxy, "robustness": test_robustness}[a.test](a)
    return rovtest.finish()


if __name__ == "__main__":
    sys.exit(main())
