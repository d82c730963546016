#!/usr/bin/env python3
"""Real-SocketCAN scenarios of the DroneCAN thruster bus (hal/linux_can) on vcan0.

  can_scenarios.py <scenario> --driver can_bus_driver --esc-node esc_node.py --python PY --workdir DIR

Scenarios (each asserts; exit 0 pass, 1 fail, 77 skip when vcan0 is absent):
  rawcommand    candump records our RawCommand at 50 Hz (+-10 %); every transfer reassembled and
                decoded by the `dronecan` package (tails, toggles, transfer CRC) carries exactly the
                int14 commands of the known setpoints; 8 thrusters = 3-frame transfers; transfer ids
                increment mod 32; our NodeStatus at 1 Hz with the set health, mode OPERATIONAL.
  telemetry     a dronecan ESC node publishes esc.Status for 8 ESCs (+ one unknown index); the driver
                reports exactly the published rpm/voltage/current/temperature/... per thruster
                through a non-identity esc_index map; unknown index counted; no codec drops.
  silence       one ESC goes silent; the driver reports it not alive within 300 ms + one loop period.
  flood         `tc qdisc replace dev vcan0 root pfifo limit 0` makes every send fail with ENOBUFS
                (vcan itself never does: see README notes in the report); counted, no crash, commands
                resume with the fresh setpoint and no burst; then a pfifo limit 1 + cangen flood phase.
  error_frames  error frames injected with cansend (CAN_ERR_FLAG ids, vcan delivers them): bus-off and
                restarted each force exactly one all-zero RawCommand before normal commands resume;
                controller state and per-class counters.
  write_zero    write_zero() puts one all-zero RawCommand (8 entries, 3 frames) on the bus.
"""
import argparse
import math
import os
import re
import subprocess
import sys
import tempfile
import threading
import time

SKIP = 77
IFACE = "vcan0"
NODE = 10
RAW_DTID, NODESTATUS_DTID, ESCSTATUS_DTID = 1030, 341, 1034

failures = []


def check(cond, what):
    print(("PASS: " if cond else "FAIL: ") + what, flush=True)
    if not cond:
        failures.append(what)
    return cond


def sh(cmd):
    r = subprocess.run(cmd, shell=True, capture_output=True, text=True)
    print(f"$ {cmd} -> {r.returncode} {r.stdout.strip()} {r.stderr.strip()}", flush=True)
    return r


# ---- independent expectation of the setpoint mapping (T200 default curve, thrust_curve.hpp) ----
def expected_cmd(f, db=0.07, fwd=51.4, rev=39.9):
    if not math.isfinite(f) or f == 0:
        return 0
    if f > 0:
        u = db + (1 - db) * (1.0 if f >= fwd else math.sqrt(f / fwd))
    else:
        u = -(db + (1 - db) * (1.0 if -f >= rev else math.sqrt(-f / rev)))
    v = math.floor(abs(u) * 8191 + 0.5)  # round half away from zero, like std::lround
    return int(math.copysign(v, u)) if v else 0


# ---- candump ----
def raw_receivers():
    try:
        with open("/proc/net/can/rcvlist_all") as f:
            return sum(1 for line in f if line.split()[:1] == [IFACE] and line.split()[-1:] == ["raw"])
    except OSError:
        return -1


class Candump:
    def __init__(self, path):
        self.path = path
        before = raw_receivers()
        self.out = open(path, "w")
        # all data frames and all error frames (candump filter syntax, can-utils)
        # -d: candump reports frames the kernel dropped on its own socket (DROPCOUNT lines), so
        # a frame missing from the log is known to be the observer's loss, not the sender's.
        self.p = subprocess.Popen(["candump", "-d", "-L", f"{IFACE},0:0,#FFFFFFFF"], stdout=self.out,
                                  stderr=subprocess.DEVNULL)
        for _ in range(100):
            if before >= 0 and raw_receivers() > before:
                break
            time.sleep(0.1)
        else:
            time.sleep(1.0)

    def stop(self):
        time.sleep(0.3)
        self.p.terminate()
        self.p.wait()
        self.out.close()
        frames = []
        self.dropped = 0
        for line in open(self.path):
            d = re.search(r"DROPCOUNT: dropped (\d+) CAN frame", line)
            if d:
                self.dropped += int(d.group(1))
            m = re.match(r"\((\d+\.\d+)\)\s+(\S+)\s+([0-9A-Fa-f]+)#([0-9A-Fa-f]*)", line)
            if m and m.group(2) == IFACE:
                frames.append((float(m.group(1)), int(m.group(3), 16), bytes.fromhex(m.group(4)), len(m.group(3))))
        return frames


def transfers(frames, dtid, node):
    """Reassembles the transfers of (dtid, node) with dronecan.transport.Transfer.from_frames (checks tail
    bytes, toggles, transfer id and, for multi-frame transfers, the CRC). Returns dicts with t, tid, n_frames,
    msg, prio, or error."""
    import dronecan
    from dronecan import transport
    out, cur = [], []
    for ts, cid, data, idlen in frames:
        if idlen != 8 or cid & 0x20000000 or not data:
            continue
        if (cid >> 8) & 0xFFFF != dtid or cid & 0x80 or cid & 0x7F != node:
            continue
        tail = data[-1]
        if tail & 0x80:
            if cur:
                out.append({"t": cur[0][0], "error": "unfinished transfer", "n_frames": len(cur)})
            cur = []
        cur.append((ts, cid, data))
        if tail & 0x40:
            t = transport.Transfer()
            try:
                t.from_frames([transport.Frame(c, d) for _, c, d in cur])
                out.append({"t": cur[0][0], "tid": tail & 0x1F, "n_frames": len(cur), "msg": t.payload,
                            "prio": cur[0][1] >> 24})
            except Exception as e:  # noqa: BLE001 - any reassembly failure is a test failure
                out.append({"t": cur[0][0], "error": str(e), "n_frames": len(cur)})
            cur = []
    return out


class Driver:
    """can_bus_driver with its stdout collected line by line in a thread."""

    def __init__(self, a, args):
        cmd = [a.driver, "--iface", IFACE, "--node-id", str(NODE)] + args
        print("$ " + " ".join(cmd), flush=True)
        self.p = subprocess.Popen(cmd, stdout=subprocess.PIPE, text=True)
        self.lines = []
        self.cv = threading.Condition()
        self.th = threading.Thread(target=self._read, daemon=True)
        self.th.start()

    def _read(self):
        for line in self.p.stdout:
            with self.cv:
                self.lines.append(line.rstrip("\n"))
                self.cv.notify_all()

    def wait_for(self, prefix, timeout=60.0):
        deadline = time.monotonic() + timeout
        with self.cv:
            while not any(l_.startswith(prefix) for l_ in self.lines):
                left = deadline - time.monotonic()
                if left <= 0 or (self.p.poll() is not None and not self.th.is_alive()):
                    raise RuntimeError(f"driver never printed {prefix!r}: {self.lines[-5:]}")
                self.cv.wait(min(left, 0.1))


def run_driver(a, args):
    return Driver(a, args)


def wait_ready(d):
    d.wait_for("READY")


def finish_driver(d, timeout=120):
    rc = d.p.wait(timeout=timeout)
    d.th.join(timeout=10)
    check(rc == 0, f"driver exit status 0 (got {rc})")
    lines = d.lines
    counters = {}
    for line in lines:
        if line.startswith("COUNTERS "):
            counters = dict(kv.split("=", 1) for kv in line.split()[1:])
    check(bool(counters), "driver printed its COUNTERS line")
    return lines, counters


def kv(line):
    return dict(x.split("=", 1) for x in line.split()[1:] if "=" in x)


def start_esc_node(a, extra):
    cmd = [a.python, a.esc_node, "--iface", IFACE] + extra
    print("$ " + " ".join(cmd), flush=True)
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, text=True)
    line = p.stdout.readline()
    if not line.startswith("ESC_NODE_READY"):
        raise RuntimeError(f"esc node did not start: {line!r}")
    return p


def cmd_list(msg):
    return [int(x) for x in msg.cmd]


# ---- scenarios ----
def sc_rawcommand(a):
    thrust = [51.4, 12.85, -9.975, -39.9, 0.0, 5.0, -5.0, 100.0]
    want = [expected_cmd(f) for f in thrust]
    print("expected int14 commands:", want)
    cd = Candump(os.path.join(a.workdir, "candump.log"))
    p = run_driver(a, ["--seconds", "4", "--rate", "50", "--health", "warning",
                       "--thrust", ",".join(str(x) for x in thrust)])
    wait_ready(p)
    lines, counters = finish_driver(p)
    frames = cd.stop()
    tr = transfers(frames, RAW_DTID, NODE)
    bad = [t for t in tr if "error" in t]
    check(len(tr) > 100 and not bad, f"{len(tr)} RawCommand transfers, all reassembled by dronecan (bad: {bad[:3]})")
    good = [t for t in tr if "error" not in t]
    check(all(cmd_list(t["msg"]) == want for t in good),
          f"every RawCommand decodes to {want} (first: {cmd_list(good[0]['msg']) if good else None})")
    check(all(t["n_frames"] == 3 for t in good), "8 thrusters => 3-frame transfers")
    check(all(t["prio"] == 7 for t in good), "RawCommand priority 7")
    tids = [t["tid"] for t in good]
    check(all((b - a_) % 32 == 1 for a_, b in zip(tids, tids[1:])), f"transfer ids increment mod 32 ({tids[:5]}...)")
    check(any(b < a_ for a_, b in zip(tids, tids[1:])), "transfer ids wrapped 31 -> 0 at least once")
    ts = [t["t"] for t in good]
    span = ts[-1] - ts[0]
    rate = (len(ts) - 1) / span if span > 0 else 0
    w0 = ts[0] + 0.5
    n3 = sum(1 for t in ts if w0 <= t < w0 + 3.0)
    print(f"MEASURED rawcommand_rate_hz={rate:.2f} transfers_in_3s={n3} span_s={span:.3f}")
    check(135 <= n3 <= 165, f"{n3} RawCommand transfers in 3.0 s (50 Hz +-10 %: 135..165)")
    gaps = [b - a_ for a_, b in zip(ts, ts[1:])]
    print(f"MEASURED rawcommand_gap_ms min={min(gaps) * 1e3:.2f} max={max(gaps) * 1e3:.2f}")
    ns = [t for t in transfers(frames, NODESTATUS_DTID, NODE)]
    check(len(ns) >= 4 and all("error" not in t for t in ns), f"{len(ns)} NodeStatus from node {NODE} (>= 4 in 4 s)")
    ok = [t for t in ns if "error" not in t]
    check(all(t["msg"].mode == 0 and t["msg"].health == 1 for t in ok), "NodeStatus mode OPERATIONAL, health WARNING")
    check([t["msg"].uptime_sec for t in ok] == list(range(len(ok))), f"uptime 0,1,2,... ({[t['msg'].uptime_sec for t in ok]})")
    ngaps = [b["t"] - a_["t"] for a_, b in zip(ok, ok[1:])]
    print("MEASURED nodestatus_period_s " + " ".join(f"{g:.3f}" for g in ngaps))
    check(all(0.9 <= g <= 1.1 for g in ngaps), "NodeStatus every 1.0 s +-10 %")
    check(int(counters.get("tx_enobufs", -1)) == 0 and int(counters.get("tx_errors", -1)) == 0, "no send errors")


def sc_telemetry(a):
    from esc_node import expected_status
    esc = start_esc_node(a, ["--node-id", "30", "--indices", "0,1,2,3,4,5,6,7,9", "--rate", "20",
                             "--duration", "7"])
    esc_map = [7, 6, 5, 4, 3, 2, 1, 0]
    p = run_driver(a, ["--seconds", "4", "--esc-map", ",".join(map(str, esc_map)), "--thrust", "1,1,1,1,1,1,1,1"])
    wait_ready(p)
    lines, counters = finish_driver(p)
    esc.terminate()
    esc.wait()
    reports = [kv(l_) for l_ in lines if l_.startswith("ESC ")]
    for th in range(8):
        idx = esc_map[th]
        e = expected_status(idx)
        mine = [r for r in reports if int(r["thruster"]) == th]
        okv = all(int(r["esc_index"]) == idx and int(r["node"]) == 30 and int(r["rpm"]) == e["rpm"] and
                  math.isclose(float(r["voltage"]), e["voltage"], abs_tol=1e-6) and
                  math.isclose(float(r["current"]), e["current"], abs_tol=1e-6) and
                  math.isclose(float(r["temperature"]), e["temperature"], abs_tol=1e-6) and
                  int(r["power"]) == e["power_rating_pct"] and int(r["error_count"]) == e["error_count"]
                  for r in mine)
        check(len(mine) >= 20 and okv,
              f"thruster {th} (esc_index {idx}): {len(mine)} reports, all == {e} (first: {mine[:1]})")
    nodes = [kv(l_) for l_ in lines if l_.startswith("NODE ")]
    check(any(int(n["node"]) == 30 and int(n["mode"]) == 0 for n in nodes), f"NodeStatus of ESC node 30 seen: {nodes}")
    check(int(counters["rx_unknown_esc_index"]) > 0, f"esc_index 9 counted as unknown ({counters['rx_unknown_esc_index']})")
    # The ESC node is already publishing when the driver opens its socket, so the first 1-2 frames can be
    # the tail of a transfer whose start we missed (kMissingStart); nothing else may be dropped.
    codec, missing = int(counters["rx_codec"]), int(counters["rx_codec_missing_start"])
    check(codec == missing and missing <= 2 and int(counters["rx_bad_payload"]) == 0,
          f"no frame of the dronecan node dropped except a joined-mid-transfer start (codec {codec}, missing start "
          f"{missing}, bad CRC {counters['rx_codec_bad_crc']}, payload {counters['rx_bad_payload']})")
    print(f"MEASURED esc_status_received={counters['rx_esc_status']} rx_frames={counters['rx_frames']}")


def sc_silence(a):
    esc = start_esc_node(a, ["--node-id", "31", "--rate", "20", "--duration", "8",
                             "--silent-index", "3", "--silent-after", "2.5"])
    p = run_driver(a, ["--seconds", "5", "--thrust", "1,1,1,1,1,1,1,1"])
    wait_ready(p)
    lines, counters = finish_driver(p)
    esc.terminate()
    esc.wait()
    # Every not-alive declaration, for any thruster, must come 300 ms + at most one loop period (+ VM
    # jitter) after that thruster's previous report: no false alarm, no late one. On a loaded TCG VM the
    # Python publisher itself can stall > 300 ms; those gaps are real silences and are judged the same way.
    rep = {th: sorted(float(kv(l_)["t"]) for l_ in lines if l_.startswith("ESC ") and kv(l_)["thruster"] == str(th))
           for th in range(8)}
    alive = [kv(l_) for l_ in lines if l_.startswith("ALIVE ")]
    delays = []
    for ev in (x for x in alive if x["alive"] == "0"):
        th, td = int(ev["thruster"]), float(ev["t"])
        prev = max((r for r in rep[th] if r < td), default=None)
        if not check(prev is not None, f"thruster {th} declared dead at {td} after a report"):
            continue
        delays.append((th, td - prev))
        # exact: the previous cycle still saw it within 300 ms, this one is the first beyond
        check(float(ev["prev_t"]) - prev <= 0.300 < td - prev,
              f"thruster {th}: declared at the first cycle past 300 ms (prev cycle {float(ev['prev_t']) - prev:.4f} s,"
              f" this {td - prev:.4f} s after the last report)")
    # 300 ms + one 20 ms loop period; +40 ms for the driver's own wake-up lateness on a loaded TCG VM
    bad = [(th, round(d * 1e3, 1)) for th, d in delays if not 0.300 < d <= 0.300 + 0.020 + 0.040]
    check(not bad, f"every not-alive declaration 300 < delay <= 360 ms after the last report (bad: {bad})")
    check(len(rep[3]) >= 5, f"thruster 3 reported {len(rep[3])} times before going silent")
    last3 = [x for x in alive if x["thruster"] == "3"][-1:]
    check(bool(last3) and last3[0]["alive"] == "0" and not [r for r in rep[3] if r > float(last3[0]["t"])],
          "thruster 3 ends not alive, with no report after the declaration")
    if last3 and rep[3]:
        print(f"MEASURED silence_detect_delay_ms={(float(last3[0]['t']) - rep[3][-1]) * 1e3:.1f} "
              "(timeout 300 ms, loop period 20 ms)")
    for th in (0, 1, 2, 4, 5, 6, 7):
        ev = [x for x in alive if x["thruster"] == str(th)]
        check(bool(ev) and ev[-1]["alive"] == "1", f"thruster {th} ends alive")
    stalls = [(th, round(d * 1e3, 1)) for th, d in delays if th != 3]
    print(f"MEASURED publisher_stalls_over_300ms_on_other_escs={len(stalls)} {stalls[:8]}")


def sc_flood(a):
    A, B = [10.0] * 8, [-10.0] * 8
    # In /tmp (tmpfs in the VM): a file created on the 9p build share may stay invisible to another
    # process's stat() for seconds (dentry caching).
    tmpdir = tempfile.mkdtemp(prefix="can_flood.")
    trigger = os.path.join(tmpdir, "switch_to_B")
    cd = Candump(os.path.join(a.workdir, "candump.log"))
    p = run_driver(a, ["--seconds", "7", "--thrust", ",".join(map(str, A)),
                       "--thrust2", "1000:" + ",".join(map(str, B)), "--thrust2-file", trigger])
    wait_ready(p)
    time.sleep(1.0)
    # Phase 1: a device queue that takes nothing (pfifo limit 0, no bypass): every send -> ENOBUFS.
    sh(f"tc qdisc replace dev {IFACE} root pfifo limit 0")
    p.wait_for("WRITE t=", timeout=30)  # the driver saw busy
    time.sleep(0.5)
    open(trigger, "w").close()  # the setpoint changes while the queue is full
    p.wait_for("SWITCH", timeout=30)
    time.sleep(0.5)
    sh(f"tc -s qdisc show dev {IFACE}")
    sh(f"tc qdisc del dev {IFACE} root")
    time.sleep(1.0)
    # Phase 2: a real flood through a one-packet queue: two cangen at full speed and us.
    sh(f"tc qdisc replace dev {IFACE} root pfifo limit 1")
    flood_t0 = time.time()  # candump -L stamps are CLOCK_REALTIME
    flood = [subprocess.Popen(["cangen", IFACE, "-g", "0", "-e", "-i"], stderr=subprocess.DEVNULL) for _ in range(2)]
    time.sleep(1.0)
    for f in flood:
        f.kill()
        f.wait()
    flood_t1 = time.time()
    sh(f"tc -s qdisc show dev {IFACE}")
    sh(f"tc qdisc del dev {IFACE} root")
    lines, counters = finish_driver(p)
    frames = cd.stop()
    tr = [t for t in transfers(frames, RAW_DTID, NODE) if "error" not in t]
    ts = [t["t"] for t in tr]
    gaps = [(b - a_, i + 1) for i, (a_, b) in enumerate(zip(ts, ts[1:]))]
    gap, after = max(gaps)
    print(f"MEASURED outage_gap_s={gap:.3f} enobufs={counters['tx_enobufs']} eagain={counters['tx_eagain']} "
          f"dropped_transfers={counters['tx_dropped_transfers']} partial={counters['tx_partial']}")
    print(f"MEASURED write_status_changes={[l_ for l_ in lines if l_.startswith(('WRITE', 'SWITCH'))]}")
    check(gap >= 1.0, f"commands stopped while the queue refused them (gap {gap:.3f} s)")
    check(int(counters["tx_enobufs"]) >= 50, f"ENOBUFS counted ({counters['tx_enobufs']} >= 50)")
    check(cmd_list(tr[after - 1]["msg"]) == [expected_cmd(x) for x in A], "last command before the outage: setpoint A")
    first_after = cmd_list(tr[after]["msg"])
    check(first_after == [expected_cmd(x) for x in B], f"first command after the outage is the fresh setpoint B ({first_after})")
    check(all(cmd_list(t["msg"]) == [expected_cmd(x) for x in B] for t in tr[after:]), "no stale setpoint A after the outage")
    t_back = ts[after]
    burst = sum(1 for t in ts if t_back <= t < t_back + 0.5)
    check(burst <= 27, f"no burst after the outage: {burst} transfers in the first 500 ms (50 Hz => 25)")
    busy = [kv(l_) for l_ in lines if l_.startswith("WRITE ")]
    check(len(busy) >= 2 and busy[0]["status"] == "busy" and busy[1]["status"] == "ok",
          f"write() returned busy during the outage and ok after it ({busy[:4]})")
    # One refused transfer per 20 ms cycle of the gap: every dropped command was counted.
    cycles_in_gap = round(gap / 0.020) - 1
    check(int(counters["tx_enobufs"]) >= cycles_in_gap - 2,
          f"ENOBUFS count {counters['tx_enobufs']} covers the ~{cycles_in_gap} cycles of the gap")
    # Every refused transfer took its transfer id: across the gap the 5-bit id advances by the
    # missing cycles + 1 (mod 32), +-1 for a cycle the observer's gap edges misplace. (The old
    # check, "advanced by more than 1", failed whenever the gap held a multiple of 32 cycles.)
    tids = [t["tid"] for t in tr]
    adv = (tids[after] - tids[after - 1]) % 32
    want = (cycles_in_gap + 1) % 32
    check(min((adv - want) % 32, (want - adv) % 32) <= 1,
          f"transfer id advanced across the dropped transfers by {adv} (mod 32; {cycles_in_gap} missing cycles "
          f"-> {want} +- 1)")
    in_flood = [t for t in ts if flood_t0 <= t < flood_t1]
    print(f"MEASURED cangen_flood_phase: {len(in_flood)} RawCommand transfers in {flood_t1 - flood_t0:.2f} s "
          f"({len(in_flood) / max(1e-9, flood_t1 - flood_t0):.1f} Hz), rx_codec_drops={counters['rx_codec']} "
          f"(random cangen ids that hit our filter)")


def sc_error_frames(a):
    cd = Candump(os.path.join(a.workdir, "candump.log"))
    p = run_driver(a, ["--seconds", "8", "--thrust", "20,20,20,20,20,20,20,20"])  # margin for a slow VM
    wait_ready(p)
    time.sleep(1.0)
    sh(f"cansend {IFACE} 20000040#0000000000000000")  # CAN_ERR_FLAG | CAN_ERR_BUSOFF
    time.sleep(1.0)
    sh(f"cansend {IFACE} 20000100#0000000000000000")  # CAN_ERR_RESTARTED
    time.sleep(0.5)
    sh(f"cansend {IFACE} 20000004#0020000000000000")  # CAN_ERR_CRTL, data[1] = TX_PASSIVE
    sh(f"cansend {IFACE} 20000020#0000000000000000")  # CAN_ERR_ACK
    sh(f"cansend {IFACE} 20000001#0000000000000000")  # CAN_ERR_TX_TIMEOUT
    lines, counters = finish_driver(p)
    frames = cd.stop()
    errs = [(ts, cid) for ts, cid, _, idlen in frames if cid & 0x20000000]
    check(len(errs) == 5, f"candump saw the 5 injected error frames ({[hex(c) for _, c in errs]})")
    tr = [t for t in transfers(frames, RAW_DTID, NODE) if "error" not in t]
    want = [expected_cmd(20.0)] * 8
    zero = [0] * 8
    zeros = [t for t in tr if cmd_list(t["msg"]) == zero]
    check(len(zeros) == 2, f"exactly two all-zero RawCommands (one per bus-off / restarted), got {len(zeros)}")
    for ts_e, cid in errs:
        if cid not in (0x20000040, 0x20000100):
            continue
        after = [t for t in tr if t["t"] > ts_e][:4]
        pattern = ["Z" if cmd_list(t["msg"]) == zero else ("N" if cmd_list(t["msg"]) == want else "?") for t in after]
        # the driver sees the error frame at its next poll (<= 20 ms), so the zero is the first or second
        check("".join(pattern) in ("ZNNN", "NZNN"),
              f"after error frame {cid:08X}: one zero command, then normal ({''.join(pattern)})")
        if zeros:
            z = min((t["t"] for t in zeros if t["t"] > ts_e), default=None)
            if z is not None:
                print(f"MEASURED error_{cid:08X}_to_zero_ms={(z - ts_e) * 1e3:.1f}")
    states = [kv(l_) for l_ in lines if l_.startswith("STATE ")]
    seq = [(s["controller"], s["zero_pending"]) for s in states]
    print("driver states:", seq)
    check(seq == [("bus_off", "1"), ("bus_off", "0"), ("error_active", "1"), ("error_active", "0"),
                  ("error_passive", "0")],
          "state: bus_off+zero pending -> zero sent -> restarted (active)+zero pending -> zero sent")
    check(seq[-1:] == [("error_passive", "0")], "CAN_ERR_CRTL TX_PASSIVE -> error_passive")
    for k, v in [("err_frames", 5), ("err_bus_off", 1), ("err_restarted", 1), ("err_controller", 1), ("err_ack", 1),
                 ("err_tx_timeout", 1), ("tx_forced_zero", 2)]:
        check(int(counters[k]) == v, f"{k} == {v} (got {counters[k]})")


def sc_write_zero(a):
    cd = Candump(os.path.join(a.workdir, "candump.log"))
    p = run_driver(a, ["--zero-only"])
    wait_ready(p)
    lines, counters = finish_driver(p)
    frames = cd.stop()
    tr = transfers(frames, RAW_DTID, NODE)
    check(len(tr) == 1 and "error" not in tr[0], f"exactly one RawCommand transfer on the bus ({len(tr)})")
    if tr and "error" not in tr[0]:
        check(cmd_list(tr[0]["msg"]) == [0] * 8, f"decoded by dronecan: all zero, 8 entries ({cmd_list(tr[0]['msg'])})")
        check(tr[0]["n_frames"] == 3, "3 frames")
    check(any(l_ == "WRITE_ZERO status=ok" for l_ in lines), "write_zero() returned ok")


class Tee:
    """stdout to the console and to <workdir>/scenario.log (ctest shows output only on failure)."""

    def __init__(self, *streams):
        self.streams = streams

    def write(self, s):
        for st in self.streams:
            st.write(s)
            st.flush()

    def flush(self):
        for st in self.streams:
            st.flush()


SCENARIOS = {"rawcommand": sc_rawcommand, "telemetry": sc_telemetry, "silence": sc_silence, "flood": sc_flood,
             "error_frames": sc_error_frames, "write_zero": sc_write_zero}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("scenario", choices=sorted(SCENARIOS))
    ap.add_argument("--driver", required=True)
    ap.add_argument("--esc-node", required=True)
    ap.add_argument("--python", default=sys.executable)
    ap.add_argument("--workdir", required=True)
    a = ap.parse_args()
    if not os.path.exists(f"/sys/class/net/{IFACE}"):
        print(f"SKIP: no {IFACE} (run inside tests/vcan/with_vcan.sh)")
        return SKIP
    try:
        import dronecan  # noqa: F401
    except Exception as e:  # noqa: BLE001
        print(f"FAIL: the dronecan package is not importable with {sys.executable} ({e})")
        return 1
    sys.path.insert(0, os.path.dirname(os.path.abspath(a.esc_node)))
    os.makedirs(a.workdir, exist_ok=True)
    sys.stdout = Tee(sys.stdout, open(os.path.join(a.workdir, "scenario.log"), "w"))
    t0 = time.monotonic()
    subprocess.run(["tc", "qdisc", "del", "dev", IFACE, "root"], capture_output=True)  # a clean queue
    try:
        SCENARIOS[a.scenario](a)
    except Exception as e:  # noqa: BLE001
        import traceback
        traceback.print_exc()
        failures.append(f"exception {e!r}")
    finally:
        subprocess.run(["tc", "qdisc", "del", "dev", IFACE, "root"], capture_output=True)
    print(f"{a.scenario}: {len(failures)} failure(s), {time.monotonic() - t0:.1f} s")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
