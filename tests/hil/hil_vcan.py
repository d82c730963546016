#!/usr/bin/env python3
"""Host-in-the-loop tests: the real rov_firmware flies `rov_sim hil` through vcan0 and a pty.

  hil_vcan.py <test> --rov-sim ROV_SIM --firmware ROV_FIRMWARE --scenario FILE
              --can-scenarios DIR --workdir DIR

Tests (exit 0 pass, 1 fail, 77 skip without vcan0; PASS/FAIL lines):
  attitude  the scenario flown through the real interfaces vs `rov_sim scenario` (pure
            simulation, same file): RMS difference of roll, pitch and heading within the
            tolerances below; then SIGTERM while armed: the last RawCommand on the bus is
            all zero (and the second before it was not).
  drills    faults from the scenario file, seen from outside the firmware: an ESC silent
            -> the firmware's `status` says so, and its commands drop that ESC, within
            300 ms (+ margins); MRU silent -> all-zero RawCommands on the bus (candump).
  latency   MRU telegram (the simulator's clock just before its write()) -> first RawCommand
            after it, p50/p99/max over the scenario (both on CLOCK_MONOTONIC), for both
            triggers, default scheduling and SCHED_FIFO 80, plain and loaded; also splits each
            timer latency into the wait for the firmware's next deadline and deadline -> frame.
            Asserts what holds on any machine, in units of the 20 ms period and against the
            timer runs of the same boot (emulation speed differs from machine to machine, so
            the absolute figures are printed as MEASURED, not asserted): see test_latency.
  case_vi   the paper's Case VI (sim_host/scenarios/hil_case_vi.toml) through the real
            interfaces vs `rov_sim scenario` of the same file and vs `rov_sim paper --case 6`:
            heading RMS / worst-second RMS, the firmware's reference and adapted (m^, d^),
            roll/pitch benign. A run the emulator spoiled (the firmware disarmed on
            motion_stale) is repeated once, and reported.
  faults    esc_stuck, mru_frozen, bus_flood, mru_garbage (tests/hil/hil_faults.toml): what
            the firmware does and cannot detect, seen from outside (status, candump, the
            simulator's ESC-side log).
  depth     the Bar30 through the kernel's i2c-stub (tests/hil/hil_depth.toml): rov_sim hil
            --depth-i2c auto writes the sensor's registers, the firmware's unchanged MS5837
            driver reads them ([depth] device = the stub's /dev/i2c-N); its `status` depth
            follows what the simulator wrote, and depth_silent makes it stale within
            [nav] depth_timeout_s (skips, 77, without the stub adapter).
"""
import argparse
import csv
import math
import os
import re
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
import rovtest  # noqa: E402  (shared with hil_pilot.py, so their checks land in one verdict)
from rovtest import SKIP, check, command  # noqa: E402


def controller_text(scenario):
    """The scenario's [controller] tables, verbatim (the firmware reads the same keys)."""
    out, keep = [], False
    for line in open(scenario):
        st = line.strip()
        if st.startswith("["):
            keep = st == "[controller]" or st.startswith("[controller.")
        if keep:
            out.append(line)
    return "".join(out)


def vehicle_of(scenario):
    m = re.search(r'^vehicle\s*=\s*"([^"]+)"', open(scenario).read(), re.M)
    return os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(scenario)), m.group(1)))


def read_csv(path):
    with open(path) as f:
        r = csv.DictReader(f)
        return [{k: float(v) for k, v in row.items()} for row in r]


class Run:
    """rov_sim hil + rov_firmware (+ candump), in a tmpfs run dir for the sockets and the pty link."""

    def __init__(self, a, out, operator=True, extra_s=0.0, dump=True, sim_args=(), fw_cfg="", trigger=None,
                 rt_priority=0):
        """sim_args: more `rov_sim hil` flags (e.g. --mavlink); fw_cfg: TOML appended to the firmware's
        configuration (e.g. [mavlink], [pilot]); tests/hil/hil_pilot.py uses both. rt_priority: the
        firmware's [firmware] realtime_priority (0: the scheduler's default policy, as the other HIL
        tests run; the shipped configuration asks for SCHED_FIFO 80)."""
        self.a, self.out = a, out
        os.makedirs(out, exist_ok=True)
        self.rundir = tempfile.mkdtemp(prefix="rov_hil_")
        self.sock = os.path.join(self.rundir, "cmd.sock")
        self.mru = os.path.join(self.rundir, "mru")
        self.cfg = os.path.join(out, "firmware.toml")
        # The firmware appends to its telemetry log across restarts: start each run with a fresh one.
        for old in ("telemetry.csv", "candump.log"):
            if os.path.exists(os.path.join(out, old)):
                os.remove(os.path.join(out, old))
        with open(self.cfg, "w") as f:
            f.write(f"""[firmware]
vehicle = "{vehicle_of(a.scenario)}"
rate_hz = 50.0
trigger = "{trigger or getattr(a, 'trigger', 'mru')}"
realtime_priority = {rt_priority}
command_socket = "{self.sock}"
telemetry_log = "{out}/telemetry.csv"
state_file = ""  # each test starts from the configuration (no learned estimates)
[can]
interface = "vcan0"
node_id = 10
esc_timeout_ms = 300
[mru]
device = "{self.mru}"
baud = 115200
protocol = "psxn"
rate_frame = "body"
""" + controller_text(a.scenario) + fw_cfg)
        self.lines, self.fw_err = [], []
        self.armed_at = None
        self.armed_wall = None
        sys.path.insert(0, a.can_scenarios)
        import can_scenarios as cs
        self.cs = cs
        self.dump = cs.Candump(os.path.join(out, "candump.log")) if dump else None
        cmd = [a.rov_sim, "hil", "--can", "vcan0", "--mru", self.mru, "--scenario", a.scenario, "--out", out]
        if operator:
            cmd += ["--command-socket", self.sock]
        if extra_s:
            cmd += ["--duration", str(self.duration() + extra_s)]
        cmd += list(sim_args)
        print("$ " + " ".join(cmd), flush=True)
        # As root (the VM), the simulator and the firmware run at nice -10 over candump and this
        # script, so a burst of observer work does not starve the loops under test.
        pre = (lambda: os.nice(-10)) if os.geteuid() == 0 else None
        self.sim = subprocess.Popen(cmd, stdout=subprocess.PIPE, text=True, preexec_fn=pre)
        threading.Thread(target=self._read_sim, daemon=True).start()
        deadline = time.monotonic() + 30
        while not os.path.lexists(self.mru) and time.monotonic() < deadline and self.sim.poll() is None:
            time.sleep(0.05)
        self.fw = subprocess.Popen([a.firmware, "--config", self.cfg], stderr=subprocess.PIPE, text=True,
                                   preexec_fn=pre)
        threading.Thread(target=self._read_fw, daemon=True).start()

    def duration(self):
        m = re.search(r"^duration_s\s*=\s*([0-9.]+)", open(self.a.scenario).read(), re.M)
        return float(m.group(1))

    def _read_sim(self):
        for line in self.sim.stdout:
            self.lines.append(line.rstrip())
            if "armed the firmware" in line:
                self.armed_at = time.monotonic()
                self.armed_wall = time.time()
            print("sim: " + line.rstrip(), flush=True)

    def _read_fw(self):
        for line in self.fw.stderr:
            self.fw_err.append(line.rstrip())
            print("firmware: " + line.rstrip(), flush=True)

    def wait_armed(self, timeout=60):
        deadline = time.monotonic() + timeout
        while self.armed_at is None and time.monotonic() < deadline and self.sim.poll() is None:
            time.sleep(0.05)
        return self.armed_at is not None

    def stop(self, sim_timeout):
        rc_sim = self.sim.wait(timeout=sim_timeout)
        if self.fw.poll() is None:
            self.fw.send_signal(signal.SIGTERM)
        rc_fw = self.fw.wait(timeout=20)
        frames = self.dump.stop() if self.dump is not None else []
        return rc_sim, rc_fw, frames

    def name(self):
        return re.search(r'^name\s*=\s*"([^"]+)"', open(self.a.scenario).read(), re.M).group(1)


def candump_drop_windows(path):
    """Intervals (t_before, t_after) in which candump reported frames lost on its own socket: a
    DROPCOUNT line stands between the last frame before the loss and the first one after it."""
    out, t_prev, pending = [], None, False
    for line in open(path):
        if "DROPCOUNT" in line:
            pending = True
            continue
        m = re.match(r"\((\d+\.\d+)\)", line)
        if m:
            t = float(m.group(1))
            if pending:
                out.append((t_prev if t_prev is not None else 0.0, t))
                pending = False
            t_prev = t
    if pending:
        out.append((t_prev or 0.0, float("inf")))
    return out


def rms_diff(hil, pure, key, t_lo, t_hi):
    """RMS of hil - pure over [t_lo, t_hi], pure linearly interpolated at the HIL rows' times."""
    ts = [r["t"] for r in pure]
    acc, n = 0.0, 0
    j = 0
    for r in hil:
        t = r["t"]
        if t < t_lo or t > t_hi:
            continue
        while j + 1 < len(ts) and ts[j + 1] < t:
            j += 1
        if j + 1 >= len(ts):
            break
        w = (t - ts[j]) / (ts[j + 1] - ts[j])
        v = pure[j][key] * (1 - w) + pure[j + 1][key] * w
        acc += (r[key] - v) ** 2
        n += 1
    return math.sqrt(acc / n) if n else float("inf"), n


def test_attitude(a):
    out = os.path.join(a.workdir, "attitude")
    pure_dir = os.path.join(out, "pure")
    subprocess.run([a.rov_sim, "scenario", a.scenario, "--out", pure_dir, "--no-plot"], check=True,
                   stdout=subprocess.DEVNULL)
    run = Run(a, out, operator=True, extra_s=3.0)
    dur = run.duration()
    check(run.wait_armed(), "the simulator armed the firmware through its command socket")
    # SIGTERM while armed, 1 s after the compared window.
    if run.armed_at is not None:
        while time.monotonic() < run.armed_at + dur + 1.0 and run.fw.poll() is None:
            time.sleep(0.05)
    t_term = time.time()
    run.fw.send_signal(signal.SIGTERM)
    rc_sim, rc_fw, frames = run.stop(sim_timeout=dur + 60)
    check(rc_fw == 0, f"firmware exit status 0 after SIGTERM (got {rc_fw})")
    check(rc_sim == 0, f"rov_sim hil exit status 0 (got {rc_sim})")
    check_trigger(a, run)
    name = run.name()
    hil = [r for r in read_csv(os.path.join(out, name + ".csv")) if r["t"] <= dur]
    pure = read_csv(os.path.join(pure_dir, name + ".csv"))
    check(len(hil) >= 0.95 * dur * 50, f"HIL log has {len(hil)} rows over {dur} s (>= 95 % of 50 Hz)")
    deg = 180 / math.pi
    # Tolerances [deg] (README, "Host-in-the-loop"): heading 1.5, roll and pitch 0.5.
    for key, tol in (("psi", 1.5), ("phi", 0.5), ("theta", 0.5)):
        e, n = rms_diff(hil, pure, key, 0.0, dur)
        check(e * deg <= tol, f"RMS {key} difference HIL vs pure simulation {e * deg:.3f} deg <= {tol} deg ({n} rows)")
    big = max(abs(r["psi"] * deg) for r in hil)
    check(big > 40, f"the heading steps were flown (max |psi| {big:.1f} deg)")
    xf = [x for x in run.cs.transfers(frames, 1030, 10) if "msg" in x]
    last = xf[-1] if xf else None
    check(last is not None and all(v == 0 for v in run.cs.cmd_list(last["msg"])),
          "SIGTERM: the last RawCommand on the bus is all zero")
    before = [x for x in xf if t_term - 1.0 <= x["t"] < t_term - 0.05]
    check(any(any(run.cs.cmd_list(x["msg"])) for x in before),
          f"...and the firmware was commanding thrust in the second before ({len(before)} commands)")


def test_drills(a):
    out = os.path.join(a.workdir, "drills")
    for attempt in (1, 2):
        run = Run(a, out, operator=True)
        dur = run.duration()
        armed = run.wait_armed()
        # Poll `status` for the silent ESC (fault esc_silent on index 2 at scenario time 4 s).
        t_seen = None
        if run.armed_at is not None:
            while time.monotonic() < run.armed_at + 3.5:
                time.sleep(0.02)
            while time.monotonic() < run.armed_at + 6.0:
                try:
                    st = command(run.sock, "status")
                except OSError:
                    st = ""
                if "esc3=silent" in st:
                    t_seen = time.time()
                    break
                time.sleep(0.01)
        rc_sim, rc_fw, frames = run.stop(sim_timeout=dur + 60)
        # An emulator stall (>= 3 MRU periods) before the drill's own MRU silence at 8 s disarms the
        # firmware on motion_stale, as it must, and leaves nothing to drill: once more, never twice.
        stall = stall_time(os.path.join(out, "telemetry.csv"), 7.9)
        if stall is None or attempt == 2:
            break
        print(f"VM STALL: the firmware disarmed on motion_stale at scenario time {stall:.2f} s "
              f"({next((l for l in run.lines if 'periods missed' in l), '')}); the drills once more", flush=True)
    check(armed, "the simulator armed the firmware")
    check(stall is None, "no motion_stale disarm from an emulator stall before the MRU drill")
    check(rc_sim == 0, f"rov_sim hil exit status 0 (got {rc_sim})")
    cs = run.cs
    # ESC index 2 = node 32: its last esc.Status on the bus before the fault.
    st32 = [x for x in cs.transfers(frames, 1034, 32) if "msg" in x]
    xf = [x for x in cs.transfers(frames, 1030, 10) if "msg" in x]
    # The fault's gap is the longest (3 s). candump itself may drop frames under the emulated VM's load
    # (its DROPCOUNT lines), which can only make the last status seen earlier: the bounds stay honest.
    gaps = sorted((st32[i + 1]["t"] - st32[i]["t"], st32[i]["t"]) for i in range(len(st32) - 1))
    last_status = gaps[-1][1] if gaps and gaps[-1][0] > 2.5 else None
    print(f"candump dropped {run.dump.dropped} frames of its own", flush=True)
    check(last_status is not None, "candump shows ESC node 32 going silent (a gap of > 2.5 s in its esc.Status)")
    if last_status is not None and t_seen is not None:
        d = (t_seen - last_status) * 1000
        # 300 ms timeout + one loop period + the status round trip from an emulated Python (<= 100 ms).
        check(d <= 300 + 20 + 100, f"`status` reported esc3=silent {d:.0f} ms after its last esc.Status "
              "(bound 300 ms timeout + 20 ms loop period + 100 ms status round trip)")
    else:
        check(False, "`status` reported esc3=silent during the fault")
    if last_status is not None:
        # From the bus alone: the firmware rebuilds its allocation without the failed thruster, so
        # its command for ESC index 2 becomes zero and stays zero.
        after = [x for x in xf if x["t"] > last_status]
        t_drop = None
        for i, x in enumerate(after):
            if all(cs.cmd_list(y["msg"])[2] == 0 for y in after[i:i + 25]):
                t_drop = x["t"]
                break
        if check(t_drop is not None, "the firmware's commands drop ESC index 2"):
            d = (t_drop - last_status) * 1000
            check(d <= 300 + 2 * 20 + 20, f"...{d:.0f} ms after its last esc.Status (bound 300 ms + 2 loop periods "
                  "+ 20 ms margin)")
    # MRU silent (scenario time 8 s): last telegram before the silence, from the simulator's log.
    mru = read_csv(os.path.join(out, run.name() + "_mru.csv"))
    idx = next((i for i, r in enumerate(mru) if r["state"] == 1), None)
    if check(idx is not None and idx > 0, "the simulator's MRU went silent"):
        t_last = mru[idx - 1]["real_ns"] * 1e-9
        # A commanding firmware before it (else the zero check proves nothing).
        pre = [x for x in xf if t_last - 1.0 <= x["t"] <= t_last]
        check(any(any(cs.cmd_list(x["msg"])) for x in pre), "nonzero commands in the second before the silence")
        z = next((x for x in xf if x["t"] > t_last and not any(cs.cmd_list(x["msg"]))), None)
        if check(z is not None, "candump sees an all-zero RawCommand after the MRU went silent"):
            d = (z["t"] - t_last) * 1000
            lost = [w for w in candump_drop_windows(os.path.join(out, "candump.log"))
                    if w[1] > t_last and w[0] < z["t"]]
            if d > 80 + 10 and lost:
                # candump lost frames of its own between the last telegram and the first zero it kept
                # (its DROPCOUNT lines), so its first zero may not be the bus's. The ESC side (the
                # simulator, also outside the firmware) receives every frame: take its stamps.
                cmd = read_csv(os.path.join(out, run.name() + "_cmd.csv"))
                zc = next((r for r in cmd if r["real_ns"] * 1e-9 > t_last and r["all_zero"] == 1), None)
                print(f"candump dropped frames between the last telegram and its first zero ({d:.1f} ms); "
                      "timing from the simulator's ESC-side receive log instead", flush=True)
                d = (zc["real_ns"] * 1e-9 - t_last) * 1000 if zc else float("inf")
            print(f"MRU silent: first all-zero RawCommand {d:.1f} ms after the last telegram, {d - 20:.1f} ms after "
                  "the first missing one", flush=True)
            # The firmware zeroes on its 3rd cycle without a sample: 3 periods after the cycle that read the
            # last telegram, which comes up to one period after it: <= 80 ms from the last telegram = 60 ms
            # from the first missing one. Margin 10 ms for the emulated VM's wake-up jitter.
            check(d <= 80 + 10, f"zero {d:.1f} ms after the last telegram <= 80 ms (3 periods + phase) + 10 ms, "
                  f"i.e. {d - 20:.1f} ms <= 60 ms + 10 after the first missing telegram")
            later = [x for x in xf if z["t"] <= x["t"] <= z["t"] + 0.5]
            check(all(not any(cs.cmd_list(x["msg"])) for x in later), "and the commands stay zero (disarmed)")


def check_trigger(a, run):
    """The firmware's stop line: in mru mode nearly every cycle ran on a sample (the fallback timer
    only before the simulator's first telegram and after its last one)."""
    stop = next((l for l in run.fw_err if "stopped" in l), "")
    m = re.search(r"(\d+) cycles \((\d+) on a sample, (\d+) on the fallback timer\)", stop)
    check(m is not None, f"the firmware's stop line reports its cycles ({stop.strip()!r})")
    if m is None:
        return
    n, on_sample, fallback = (int(g) for g in m.groups())
    print(f"MEASURED trigger {a.trigger}: {n} cycles, {on_sample} on a sample, {fallback} on the fallback timer",
          flush=True)
    if a.trigger == "mru":
        check(on_sample >= 0.97 * n, f"...trigger mru: >= 97 % of the cycles ran on a sample ({on_sample} of {n})")
    else:
        check(on_sample == 0 and fallback == 0, "...trigger timer: every cycle on the timer")


def latency_run(a, trigger, load=False, rt=0):
    """One latency run; returns (p50, p99, max, n) of telegram write -> its RawCommand [ms].
    rt: the firmware's realtime_priority (SCHED_FIFO; 0 = the default policy)."""
    out = os.path.join(a.workdir, "latency_" + trigger + ("_load" if load else "") + (f"_rt{rt}" if rt else ""))
    run = Run(a, out, operator=True, trigger=trigger, rt_priority=rt)
    check(run.wait_armed(), f"[{trigger}] the simulator armed the firmware")
    stop_load = threading.Event()
    loaders = []
    if load:
        # Everything else the loop services, busy at once: MAVLink datagrams from the GCS sysid
        # (heartbeats and PARAM_REQUEST_LISTs, far beyond the per-cycle budget) and `status` on
        # the command socket at 50 Hz. They are serviced after the cycle's command.
        def mavlink_flood():
            from pymavlink.dialects.v20 import ardupilotmega as mav
            m = mav.MAVLink(None, srcSystem=255, srcComponent=190)
            pkts = [m.heartbeat_encode(6, 8, 0, 0, 4).pack(m), m.param_request_list_encode(1, 1).pack(m)]
            s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            k = 0
            while not stop_load.is_set():
                for _ in range(200):
                    s.sendto(pkts[k % 2], ("127.0.0.1", 14550))
                    k += 1
                time.sleep(0.002)
            s.close()

        def status_poll():
            while not stop_load.is_set():
                try:
                    command(run.sock, "status", timeout=1.0)
                except OSError:
                    pass
                time.sleep(0.02)
        loaders = [threading.Thread(target=f, daemon=True) for f in (mavlink_flood, status_poll)]
        for t in loaders:
            t.start()
    rc_sim, rc_fw, frames = run.stop(sim_timeout=run.duration() + 60)
    stop_load.set()
    for t in loaders:
        t.join(timeout=5)
    line = next((l for l in run.lines if "latency" in l), "")
    label = trigger + (" + load" if load else "")
    print(f"LATENCY [{label}]: " + line, flush=True)
    m = re.search(r"p50 ([0-9.]+) ms p99 ([0-9.]+) ms max ([0-9.]+) ms over (\d+)", line)
    check(m is not None and int(m.group(4)) > 0, f"[{label}] telegrams answered by RawCommands")
    stops = [l for l in run.fw_err if "stopped" in l]
    print(f"firmware [{label}]: " + (stops[0].strip() if stops else "(no stop line)"), flush=True)
    if not m:
        return None
    r = {"p50": float(m.group(1)), "p99": float(m.group(2)), "max": float(m.group(3)), "n": int(m.group(4))}
    # The firmware's own figures from its stop line: with the mru trigger the sample's stamp (read
    # from the pty) -> its command written, in us (firmware/src/main.cpp).
    f = re.search(r"sample->command latency p50 (-?\d+) us p99 (-?\d+) us", stops[0]) if stops else None
    if f:
        r["fw_p50"], r["fw_p99"] = int(f.group(1)) * 1e-3, int(f.group(2)) * 1e-3
    if trigger == "timer":
        r.update(timer_split(run, out) or {})
    return r


PERIOD_MS = 20.0  # the firmware's control period (50 Hz, rov_firmware.toml)


def test_latency(a):
    """Both triggers in one VM boot, then mru with the loop's other services loaded.

    Asserted, for every mru run, in units of the period and against the same boot's timer runs
    (qemu TCG's speed differs from machine to machine by a factor of several: the absolute
    figures are printed as MEASURED with the CPU the VM reports, never asserted):
      - the firmware's own sample -> command p50 within a quarter period (the cycle a telegram
        wakes ends well inside its period);
      - telegram -> RawCommand p50 at most half what the timer trigger costs on average in the
        same boot (half a period of phase + its deadline -> frame p50): the telegram is answered
        by the cycle it starts, not by a later deadline;
      - no phase: the four mru runs' p50s agree within a quarter period, where the timer runs'
        p50 is the phase between two free-running clocks (0-20 ms, different every run; four
        such phases spread less than that with probability 4 (1/4)^3 - 3 (1/4)^4 = 5 %).
    The p99s are printed, not asserted: they measure the host's scheduling of the emulator (a
    run beside a compile on the same two cores gave mru p99 8-22 ms, a quiet one 1-1.5 ms).
    """
    rows = {}
    # The first three with the scheduler's default policy (as the other HIL tests), the last two as
    # the firmware ships: SCHED_FIFO 80 (rov_firmware.toml), which the VM's root may take.
    for trigger, load, rt in (("timer", False, 0), ("mru", False, 0), ("mru", True, 0), ("timer", False, 80),
                              ("mru", False, 80), ("mru", True, 80)):
        rows[(trigger, load, rt)] = latency_run(a, trigger, load, rt)
    cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
    print(f"MEASURED on: {os.uname().machine}, {os.cpu_count()} CPUs ({cpu}), "
          f"{'KVM' if os.path.exists('/dev/kvm') else 'no /dev/kvm'} (inside the VM when run under with_vcan.sh)",
          flush=True)
    for (trigger, load, rt), r in rows.items():
        if r:
            fw = f"; firmware sample->command p50 {r['fw_p50']:.2f} ms p99 {r['fw_p99']:.2f} ms" if "fw_p50" in r else ""
            print(f"MEASURED latency {trigger}{' + load' if load else ''}{' SCHED_FIFO ' + str(rt) if rt else ''}: "
                  f"p50 {r['p50']:.2f} ms p99 {r['p99']:.2f} ms max {r['max']:.2f} ms over {r['n']} telegrams{fw}",
                  flush=True)
    # Latency counts from just before the simulator's write(): the firmware, woken by the pty, can
    # answer before the simulator is scheduled again to stamp "written" (10-21 telegrams a run in
    # this emulator); stamped after, those were matched to the next cycle's command and made the
    # 5-22 ms "p99" of earlier runs.
    timers = [rows[("timer", False, rt)] for rt in (0, 80)]
    deltas = [t["delta_p50"] for t in timers if t and "delta_p50" in t]
    check(len(deltas) == 2, f"both timer runs split into wait and deadline -> frame ({deltas})")
    timer_mean = PERIOD_MS / 2 + (min(deltas) if deltas else 0.0)
    mru_p50 = []
    for load, rt in ((False, 0), (True, 0), (False, 80), (True, 80)):
        r = rows[("mru", load, rt)]
        label = "trigger mru" + (" with MAVLink flood + status polling" if load else "") + \
            (f", SCHED_FIFO {rt}" if rt else "")
        check(r is not None and "fw_p50" in r, f"{label}: latency and the firmware's stop line measured ({r})")
        if not r or "fw_p50" not in r:
            continue
        mru_p50.append(r["p50"])
        check(r["fw_p50"] <= PERIOD_MS / 4, f"{label}: firmware sample -> command p50 {r['fw_p50']:.2f} ms <= period/4")
        check(r["p50"] <= 0.5 * timer_mean,
              f"{label}: telegram -> RawCommand p50 {r['p50']:.2f} ms <= 0.5 x the timer trigger's mean "
              f"{timer_mean:.2f} ms (ratio {r['p50'] / timer_mean:.3f})")
    if len(mru_p50) == 4:
        spread = max(mru_p50) - min(mru_p50)
        tp = [t["p50"] for t in timers if t]
        print(f"MEASURED p50 spread: mru runs {spread:.2f} ms; timer runs {tp} ms (their phase)", flush=True)
        check(spread <= PERIOD_MS / 4, f"no phase in the mru runs: their p50s within {spread:.2f} ms <= period/4")


def timer_split(run, out):
    # Without the phase. The firmware wakes on its own CLOCK_MONOTONIC grid of 20 ms deadlines (a
    # late cycle is skipped, the grid never shifts), so its RawCommands arrive at grid + delta, delta
    # = wake-up latency + cycle + the way through vcan0 (>= 0, mostly small). The grid's phase: the
    # most common arrival time modulo 20 ms (0.1 ms bins), then the 2nd percentile of the arrivals
    # within 3 ms of it. Each latency splits into delta (deadline -> frame, of the cycle that sent
    # it) and wait = latency - delta (telegram -> that deadline: the phase between the two
    # free-running loops, 0-20 ms; negative when a late wake-up still caught the telegram).
    mru = read_csv(os.path.join(out, run.name() + "_mru.csv"))
    cmd = read_csv(os.path.join(out, run.name() + "_cmd.csv"))
    P = 20e6
    ph = [c["mono_ns"] % P for c in cmd]
    if ph:
        bins = [0] * 200
        for x in ph:
            bins[int(x / 1e5) % 200] += 1
        mode = (bins.index(max(bins)) + 0.5) * 1e5
        near = sorted((x - mode + P / 2) % P - P / 2 for x in ph if abs((x - mode + P / 2) % P - P / 2) <= 3e6)
        grid = (mode + near[int(0.02 * (len(near) - 1))]) % P
        waits, deltas, j = [], [], 0
        for r in mru:
            if r["state"] != 0:
                continue
            while j < len(cmd) and cmd[j]["mono_ns"] <= r["mono_ns"]:
                j += 1
            if j < len(cmd) and cmd[j]["mono_ns"] - r["mono_ns"] < 60e6:
                lat_ns = cmd[j]["mono_ns"] - r["mono_ns"]
                dl = (cmd[j]["mono_ns"] - grid) % P
                deltas.append(dl * 1e-6)
                waits.append((lat_ns - dl) * 1e-6)
        q = lambda v, f: sorted(v)[int(f * (len(v) - 1))]
        if waits:
            print(f"MEASURED latency split: wait (telegram -> the deadline of the cycle that answered) p50 "
                  f"{q(waits, 0.5):.2f} ms p99 {q(waits, 0.99):.2f} ms; deadline -> RawCommand p50 {q(deltas, 0.5):.2f} "
                  f"ms p99 {q(deltas, 0.99):.2f} ms max {max(deltas):.2f} ms over {len(waits)} telegrams", flush=True)
            return {"delta_p50": q(deltas, 0.5)}
    return None


class StatusPoller:
    """Polls the firmware's `status` every `period` s in a thread: (scenario time, wall time, reply)."""

    def __init__(self, run, period=0.1):
        self.run, self.period, self.replies = run, period, []
        self._stop = False
        self.t = threading.Thread(target=self._loop, daemon=True)
        self.t.start()

    def _loop(self):
        while not self._stop and self.run.fw.poll() is None:
            if self.run.armed_at is not None:
                try:
                    st = command(self.run.sock, "status", timeout=2.0)
                except OSError:
                    st = ""
                self.replies.append((time.monotonic() - self.run.armed_at, time.time(), st))
            time.sleep(self.period)

    def stop(self):
        self._stop = True
        self.t.join(timeout=5)

    def between(self, t_lo, t_hi):
        return [r for r in self.replies if t_lo <= r[0] <= t_hi and r[2].startswith("status")]


def status_field(reply, key):
    m = re.search(r"(?:^| )" + re.escape(key) + r"=([^ ]+)", reply)
    return m.group(1) if m else None


def read_telemetry(path):
    """The firmware's telemetry CSV (firmware/src/telemetry.hpp): rows of floats, time shifted so that
    0 is the first armed row (within one cycle of the simulator's scenario time 0)."""
    rows = []
    for line in open(path):
        f = line.strip().split(",")
        if len(f) < 45:
            continue
        try:
            rows.append([float(x) for x in f])
        except ValueError:
            continue
    t_arm = next((r[0] for r in rows if r[1] == 1), None)
    if t_arm is None:
        return []
    for r in rows:
        r[0] -= t_arm
    return rows


def stall_time(telemetry_path, dur):
    """Scenario time at which the firmware's telemetry shows a motion_stale disarm (state 0 with
    alarm bit 0 after the arm), or None."""
    tel = read_telemetry(telemetry_path) if os.path.exists(telemetry_path) else []
    return next((r[0] for r in tel if 0.0 < r[0] < dur and r[1] == 0 and int(r[2]) & 1), None)


class CpuSampler:
    """CPU seconds of the simulator and the firmware, sampled every second from /proc (the VM is
    emulated: when the loops miss periods, this says who took the CPUs)."""

    def __init__(self, pids):
        self.pids, self.last, self.stop_ = pids, {}, False
        self.t0 = time.monotonic()
        self.th = threading.Thread(target=self._loop, daemon=True)
        self.th.start()

    def _loop(self):
        tck = os.sysconf("SC_CLK_TCK")
        while not self.stop_:
            for name, pid in self.pids.items():
                try:
                    f = open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()
                    self.last[name] = (int(f[11]) + int(f[12])) / tck
                except (OSError, IndexError, ValueError):
                    pass
            try:
                self.last["load"] = open("/proc/loadavg").read().split()[0]
            except OSError:
                pass
            time.sleep(1.0)

    def stop(self):
        self.stop_ = True
        self.th.join(timeout=3)
        return self.last, time.monotonic() - self.t0


TM_PSI, TM_PSI_D, TM_M66, TM_DL66 = 8, 14, 41, 42


def sleep_until_scen(run, t_s):
    while run.armed_at is not None and time.monotonic() < run.armed_at + t_s and run.fw.poll() is None:
        time.sleep(0.01)


def test_case_vi(a):
    """The paper's Case VI through the real interfaces vs the same file in pure simulation."""
    out = os.path.join(a.workdir, "case_vi" + ("" if a.trigger == "mru" else "_" + a.trigger))
    pure_dir = os.path.join(out, "pure")
    paper_dir = os.path.join(out, "paper")
    subprocess.run([a.rov_sim, "scenario", a.scenario, "--out", pure_dir, "--no-plot"], check=True,
                   stdout=subprocess.DEVNULL)
    dur = None
    for attempt in (1, 2):
        run = Run(a, out, operator=True, extra_s=1.0, dump=False)
        dur = run.duration()
        if attempt == 1:
            subprocess.run([a.rov_sim, "paper", "--case", "6", "--duration", str(dur), "--out", paper_dir,
                            "--no-plot"], check=True, stdout=subprocess.DEVNULL)
        armed = run.wait_armed()
        refs = {}
        for t_s in (25.0, 55.0):  # the firmware's reference r, well after each square-wave edge
            sleep_until_scen(run, t_s)
            try:
                refs[t_s] = float(status_field(command(run.sock, "status"), "heading_ref_deg") or "nan")
            except OSError:
                refs[t_s] = float("nan")
        rc_sim, rc_fw, frames = run.stop(sim_timeout=dur + 60)
        # The emulated VM can stall the simulator for >= 3 MRU periods while the firmware runs: the
        # firmware then disarms on motion_stale, as it must, and the run says nothing about Case VI.
        # Detected from the firmware's own telemetry; the run is repeated once, never more.
        tel = read_telemetry(os.path.join(out, "telemetry.csv"))
        stall = next((r[0] for r in tel if 0.0 < r[0] < dur and r[1] == 0 and int(r[2]) & 1), None)
        if stall is None or attempt == 2:
            break
        missed = next((l for l in run.lines if "periods missed" in l), "")
        print(f"VM STALL: the firmware disarmed on motion_stale at scenario time {stall:.2f} s ({missed}); "
              "running Case VI once more", flush=True)
    check(armed, "the simulator armed the firmware through its command socket")
    check(stall is None, "the firmware stayed armed over the whole run (no motion_stale from an emulator stall)")
    check(rc_fw == 0, f"firmware exit status 0 (got {rc_fw})")
    check(rc_sim == 0, f"rov_sim hil exit status 0 (got {rc_sim})")
    deg = 180 / math.pi
    a4 = 4.0 * deg
    r25, r55 = refs.get(25.0, float("nan")), refs.get(55.0, float("nan"))
    check(abs(r25 - a4) < 0.01 and abs(r55 + a4) < 0.01,
          f"the firmware's reference r followed the square wave: {r25:.3f} deg, then {r55:.3f} deg "
          f"(+-{a4:.3f} = +-4 rad; a jump of {r25 - r55:.3f} deg = {(r25 - r55) / deg:.4f} rad)")
    name = run.name()
    hil = [r for r in read_csv(os.path.join(out, name + ".csv")) if r["t"] <= dur]
    pure = read_csv(os.path.join(pure_dir, name + ".csv"))
    paper = read_csv(os.path.join(paper_dir, "case6.csv"))
    check(len(hil) >= 0.95 * dur * 50, f"HIL log has {len(hil)} rows over {dur} s (>= 95 % of 50 Hz)")
    # Pure 6-DOF simulation = the paper's N = 1 case (same constants, regressor restricted to yaw).
    pp = max(abs(x["psi"] - y["psi"]) for x, y in zip(pure, paper))
    check(pp * deg <= 1e-3, f"pure 6-DOF simulation of this file vs `rov_sim paper --case 6`: max |psi difference| "
          f"{pp * deg:.2e} deg <= 1e-3 deg")
    # Tolerance (README, "Host-in-the-loop"): RMS 1.5 deg, max 3 deg.
    e, n = rms_diff(hil, pure, "psi", 0.0, dur)
    check(e * deg <= 1.5, f"RMS heading difference HIL vs pure simulation {e * deg:.3f} deg <= 1.5 deg ({n} rows)")
    em = 0.0
    for t_lo in range(0, int(dur)):
        x, _ = rms_diff(hil, pure, "psi", t_lo, t_lo + 1.0)
        em = max(em, x if x != float("inf") else 0.0)
    check(em * deg <= 3.0, f"worst 1 s RMS heading difference {em * deg:.3f} deg <= 3 deg")
    ep, _ = rms_diff(hil, paper, "psi", 0.0, dur)
    print(f"MEASURED case_vi: RMS psi HIL vs paper case VI {ep * deg:.3f} deg", flush=True)
    hi = max(r["psi"] for r in hil)
    lo = min(r["psi"] for r in hil if r["t"] > 30.0)
    check(hi > 3.9 and lo < -3.85, f"the vehicle flew the square wave: psi up to {hi:.3f} rad, then down to {lo:.3f} rad")
    rp = max(max(abs(r["phi"]), abs(r["theta"])) for r in hil) * deg
    check(rp <= 0.5, f"roll and pitch passive and benign: max |phi|, |theta| {rp:.3f} deg <= 0.5 deg")
    end = [r for r in tel if dur - 0.1 <= r[0] <= dur]
    if check(len(end) > 0, "the firmware's telemetry covers the end of the run"):
        m_fw, d_fw = end[-1][TM_M66], end[-1][TM_DL66]
        m_pu, d_pu = pure[-1]["th_M66"], pure[-1]["th_DL66"]
        print(f"MEASURED case_vi: final estimates firmware m^ {m_fw:.2f} d^ {d_fw:.2f}, pure m^ {m_pu:.2f} "
              f"d^ {d_pu:.2f}, paper m^ {paper[-1]['m_hat']:.2f} d^ {paper[-1]['d_hat']:.2f}", flush=True)
        check(abs(m_fw - m_pu) <= 0.05 * m_pu and abs(d_fw - d_pu) <= 0.05 * d_pu,
              "the firmware's adapted (m^, d^) within 5 % of the pure simulation's")
        ed = 0.0
        nd = 0
        for r in tel:
            if 0.0 <= r[0] <= dur:
                j = min(int(round(r[0] / 0.02)), len(pure) - 1)
                ed += (r[TM_PSI_D] - pure[j]["psi_d"]) ** 2
                nd += 1
        ed = math.sqrt(ed / nd) if nd else float("inf")
        check(ed * deg <= 1.5, f"RMS difference of the firmware's reference model psi_d vs pure {ed * deg:.3f} deg "
              "<= 1.5 deg")


def gaps_ok(ts, lo):
    return all(b - a_ >= lo for a_, b in zip(ts, ts[1:]))


def test_faults(a):
    """mru_garbage, mru_frozen, esc_stuck and bus_flood from the scenario file, seen from outside."""
    out = os.path.join(a.workdir, "faults")
    run = Run(a, out, operator=True)
    dur = run.duration()
    check(run.wait_armed(), "the simulator armed the firmware")
    poll = StatusPoller(run, 0.1)
    sh_log = []

    rearm = {}
    # One tc process started ahead (an exec in the loaded VM can take ~0.5 s), fed line by line; each
    # change is confirmed by reading back `qdisc show`.
    tc = subprocess.Popen(["stdbuf", "-oL", "tc", "-force", "-batch", "-"], stdin=subprocess.PIPE,
                          stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, bufsize=1)

    def tc_do(line, want):
        tc.stdin.write(line + "\nqdisc show dev vcan0\n")
        tc.stdin.flush()
        while True:
            got = tc.stdout.readline()
            sh_log.append((line, 0, got.strip()))
            if not got or want in got:
                return bool(got)

    def arm_retry(key, until_s):
        while True:
            for what in ("clear", "arm"):
                try:
                    rearm[key + what] = command(run.sock, what)
                except OSError as e:
                    rearm[key + what] = str(e)
            if rearm[key + "arm"].startswith("ok armed") or time.monotonic() > run.armed_at + until_s:
                return
            time.sleep(0.05)

    tc_ok = tc_do("qdisc del dev vcan0 root", "noqueue")  # warm-up; vcan's default is noqueue
    if run.armed_at is not None:
        # vcan has no arbitration: the flood's priority-0 frames alone never hold back the firmware's
        # priority-7 RawCommands, as they would on a real bus. What a saturated bus does to the sender,
        # a device queue that refuses every frame (ENOBUFS), is made for 200 ms inside the flood.
        sleep_until_scen(run, 8.3)
        tc_ok = tc_do("qdisc replace dev vcan0 root pfifo limit 0", "limit 0")
        t_block = time.time()  # the queue refuses from before this
        sleep_until_scen(run, 8.5)
        t_unblock = time.time()  # ...until after this
        tc_ok = tc_do("qdisc del dev vcan0 root", "noqueue") and tc_ok
        t_unblock_done = time.time()
        sleep_until_scen(run, 9.2)  # after the mru_frozen disarm (and if the flood silenced the ESCs): clear, re-arm
        arm_retry("flood_", 9.8)
        sleep_until_scen(run, 11.0)
        arm_retry("", 11.8)
    else:
        tc_ok, t_block, t_unblock, t_unblock_done = False, 0.0, 0.0, 0.0
    tc.stdin.close()
    tc.wait(timeout=10)
    rc_sim, rc_fw, frames = run.stop(sim_timeout=dur + 60)
    poll.stop()
    for c, rc, err in sh_log:
        print(f"tc> {c} -> {err}", flush=True)
    check(rc_sim == 0, f"rov_sim hil exit status 0 (got {rc_sim})")
    check(rc_fw == 0, f"firmware exit status 0 (got {rc_fw})")
    cs = run.cs
    t0w = run.armed_wall or 0.0
    xf = [x for x in cs.transfers(frames, 1030, 10) if "msg" in x]
    print(f"candump dropped {run.dump.dropped} frames of its own; {len(poll.replies)} status replies", flush=True)

    # --- esc_stuck (1-3.5 s): ESC index 0 produces 15 N whatever the command.
    exp_rpm = round(3800.0 * math.sqrt(15.0 / 51.4))  # the simulated ESC's rpm model at 15 N forward
    st = poll.between(1.6, 3.4)
    rpms = [status_field(r[2], "esc1") for r in st]
    rpms = [int(re.search(r"rpm=(-?\d+)", x).group(1)) for x in rpms if x]
    check(len(rpms) >= 5 and all(v == exp_rpm for v in rpms),
          f"esc_stuck: the firmware's status reports esc1 rpm {sorted(set(rpms))} = the stuck value {exp_rpm} "
          f"({len(rpms)} replies)")
    pre = [status_field(r[2], "esc1") for r in poll.between(0.3, 0.9)]
    pre = [int(re.search(r"rpm=(-?\d+)", x).group(1)) for x in pre if x]
    check(len(pre) > 0 and all(v != exp_rpm for v in pre), f"...and did not before the fault ({sorted(set(pre))})")
    bus_rpm = [x["msg"].rpm for x in cs.transfers(frames, 1034, 30)
               if "msg" in x and t0w + 1.6 <= x["t"] <= t0w + 3.4]
    check(len(bus_rpm) >= 10 and all(v == exp_rpm for v in bus_rpm),
          f"...as ESC node 30's esc.Status on the bus does ({len(bus_rpm)} transfers, {sorted(set(bus_rpm))})")
    # The follow check ([can] follow_*, firmware/src/esc_follow_monitor.hpp): the rpm is outside the
    # band of the rpm predicted for the command for follow_window_s (0.5 s) net, so ESC 1 is marked
    # failed no earlier than 1.5 s; allowed up to 2.6 s (cycles where the command happened to predict
    # ~2053 rpm do not count, plus the status poll's 0.1 s and the emulated VM's delays).
    pre_win = [r for r in poll.between(1.0, 1.45) if status_field(r[2], "failed") is not None]
    check(pre_win and all(status_field(r[2], "failed") == "0x00" for r in pre_win),
          f"esc_stuck: no ESC failed before the 0.5 s window has passed ({len(pre_win)} replies)")
    failed_at = next((r[0] for r in poll.between(1.0, 3.4) if status_field(r[2], "failed") == "0x01"), None)
    check(failed_at is not None and failed_at <= 2.6,
          f"...ESC 1 marked failed (failed=0x01) {failed_at - 1.0 if failed_at else float('nan'):.2f} s after the "
          f"fault began (<= 1.6 s)")
    after = [r for r in poll.between(2.7, 3.4)]
    check(after and all(status_field(r[2], "failed") == "0x01" and "esc_not_following" in (status_field(r[2], "alarms") or "")
                        and status_field(r[2], "state") == "armed" for r in after),
          f"...with alarm esc_not_following, armed on the other seven ({len(after)} replies)")
    check(any("esc1=not_following" in r[2] for r in after), "...and status says esc1=not_following")
    c0 = [cs.cmd_list(x["msg"])[0] for x in xf if t0w + 2.7 <= x["t"] <= t0w + 3.4]
    check(len(c0) >= 20 and all(v == 0 for v in c0),
          f"...and the firmware commands ESC 0 nothing once it is failed ({len(c0)} commands, {sorted(set(c0))[:5]})")
    if failed_at is not None:
        print(f"MEASURED esc_stuck: ESC 1 failed {failed_at - 1.0:.2f} s after the fault began (window 0.5 s)",
              flush=True)

    # --- mru_frozen (6-7 s): telegrams keep coming with the values of 6 s, during the 120 deg turn.
    # The firmware's FreezeMonitor (hal/mru/freeze_monitor.hpp) sees the attitude stop while the
    # $PSXN,24 rates say the vehicle turns: alarm mru_frozen and disarm within its stated time
    # ((1 deg + 25 % of the integral) / rate: 0.3 s at 20 deg/s, 0.75 s at 2 deg/s), zero thrust.
    hil = read_csv(os.path.join(out, run.name() + ".csv"))
    ph = [r for r in hil if 5.9 <= r["t"] <= 6.1]
    rate = abs(ph[-1]["psi"] - ph[0]["psi"]) / max(1e-9, ph[-1]["t"] - ph[0]["t"]) * 180 / math.pi if len(ph) > 1 else 0.0
    check(rate > 2.0, f"mru_frozen: the vehicle turned at {rate:.1f} deg/s when the MRU froze (> 2 deg/s, detectable)")
    stated = (1.0 + 0.25 * rate) / rate if rate > 0 else float("inf")
    fs = poll.between(6.0, 7.5)
    hit = next((r for r in fs if "mru_frozen" in (status_field(r[2], "alarms") or "")), None)
    t_alarm = hit[0] - 6.0 if hit else float("inf")
    print(f"MEASURED mru_frozen: turn rate {rate:.1f} deg/s, alarm in the status {t_alarm:.2f} s after the freeze "
          f"(stated {stated:.2f} s; status polled every 0.1 s)", flush=True)
    check(hit is not None and t_alarm <= stated + 0.25,
          f"mru_frozen: the status shows alarm mru_frozen {t_alarm:.2f} s after the freeze (<= stated {stated:.2f} s "
          f"+ 0.25 s of polling and VM latency)")
    check(hit is not None and status_field(hit[2], "state") == "disarmed", "...and the firmware disarmed")
    zero_from = t0w + 6.0 + min(stated + 0.1, 0.9)
    frozen_cmds = [cs.cmd_list(x["msg"]) for x in xf if zero_from <= x["t"] <= t0w + 7.0]
    check(len(frozen_cmds) >= 5 and not any(any(c) for c in frozen_cmds),
          f"...the RawCommands from {zero_from - t0w:.2f} s to 7 s are all zero ({len(frozen_cmds)} frames)")
    # The status line's counters refresh once a second: read them after the freeze.
    fz_counts = [int(v) for v in (status_field(r[2], "mru_frozen_samples") for r in poll.between(7.5, 9.9))
                 if v is not None]
    n_frozen = fz_counts[-1] if fz_counts else -1
    check(n_frozen >= 10, f"...and counted {n_frozen} refused frozen samples (status mru_frozen_samples)")

    # --- bus_flood (8-9 s), the device queue refusing everything 8.3-8.5 s.
    sim_sum = next((l for l in run.lines if "flood frames" in l), "")
    m = re.search(r"(\d+) flood frames, (\d+) CAN tx refused", sim_sum)
    flood_n, refused = (int(m.group(1)), int(m.group(2))) if m else (0, 0)
    on_bus = sum(1 for f in frames if (f[1] >> 8) & 0xFFFF == 20000)
    check(flood_n >= 1500 and on_bus > 0, f"the simulator flooded: {flood_n} frames sent, {on_bus} seen by candump")
    check(tc_ok and refused > 0, f"vcan0's queue refused frames for {1000 * (t_unblock - t_block):.0f} ms (tc pfifo "
          f"limit 0): {refused} of the simulator's frames refused")
    stop_line = next((l for l in run.fw_err if "stopped" in l), "")
    m = re.search(r"(\d+) ENOBUFS", stop_line)
    enobufs = int(m.group(1)) if m else -1
    n_cyc = int((t_unblock - t_block) / 0.02)
    check(enobufs >= n_cyc // 2, f"the firmware counted {enobufs} ENOBUFS (its stop line; ~{n_cyc} cycles blocked, "
          f"bound >= {n_cyc // 2})")
    blocked = [x for x in xf if t_block + 0.005 <= x["t"] <= t_unblock - 0.005]
    check(not blocked, f"no RawCommand on the bus while the queue refused ({len(blocked)})")
    nxt = next((x for x in xf if x["t"] > t_unblock), None)
    d = (nxt["t"] - t_unblock_done) * 1000 if nxt else float("inf")
    check(d <= 2 * 20 + 20, f"the firmware commands again {d:.1f} ms after `tc` reopened the queue (<= 2 periods + "
          f"20 ms; the reopening itself took {1000 * (t_unblock_done - t_unblock):.0f} ms)")
    fl = [x["t"] for x in xf if t0w + 8.0 <= x["t"] <= t0w + 9.5]
    mg = min((b - a_ for a_, b in zip(fl, fl[1:])), default=float("nan"))
    check(len(fl) >= 5 and gaps_ok(fl, 0.0005),
          f"no burst of stale commands on the bus: of the {len(fl)} RawCommands candump kept in 8-9.5 s (it drops "
          f"frames under the flood), the closest two are {mg * 1000:.1f} ms apart (>= 0.5 ms; a backlog drained into vcan comes out microseconds apart)")
    # Every RawCommand the ESC side received (the simulator's log, no codec drops): at most one per
    # cycle over the window, fewer by the cycles refused -- a backlog sent after the queue reopened
    # would exceed this.
    cmd = read_csv(os.path.join(out, run.name() + "_cmd.csv"))
    n_win = sum(1 for r in cmd if t0w + 8.0 <= r["real_ns"] * 1e-9 <= t0w + 9.5)
    cap = int(1.5 / 0.02) + 2 - max(0, n_cyc - 2)
    check(0 < n_win <= cap, f"...and the ESC side received {n_win} RawCommands in 8-9.5 s <= 75 cycles + 2 - "
          f"{max(0, n_cyc - 2)} refused = {cap}")
    print(f"MEASURED flood: re-arm replies {rearm.get('flood_clear')!r} {rearm.get('flood_arm')!r}", flush=True)
    after = [x for x in xf if t0w + 9.6 <= x["t"] <= t0w + 9.95]
    check(len(after) >= 5 and any(any(cs.cmd_list(x["msg"])) for x in after),
          f"the firmware commands thrust after the flood ({len(after)} RawCommands in 9.6-9.95 s, nonzero)")

    # --- mru_garbage (10-10.5 s): bad checksums and noise; never used, so the samples go stale.
    mru = read_csv(os.path.join(out, run.name() + "_mru.csv"))
    idx = next((i for i, r in enumerate(mru) if r["state"] == 2), None)
    if check(idx is not None and idx > 0, "the simulator's MRU sent garbage"):
        t_last = mru[idx - 1]["real_ns"] * 1e-9
        pre = [x for x in xf if t_last - 0.4 <= x["t"] <= t_last]
        check(any(any(cs.cmd_list(x["msg"])) for x in pre), "nonzero commands just before the garbage")
        t_end = t_last + 0.5
        z = next((x for x in xf if t_last < x["t"] <= t_end and not any(cs.cmd_list(x["msg"]))), None)
        check(z is not None, "mru_garbage: candump sees an all-zero RawCommand during the garbage (a bad-checksum "
              "sentence never becomes a sample, so the samples go stale)")
        # Timing from the simulator's own receive stamps (outside the firmware, and not subject to
        # candump's drops under the flood's load): 3 periods + up to one period of phase = 80 ms,
        # + 20 ms for one late firmware cycle in the emulated VM.
        mono_last = mru[idx - 1]["mono_ns"]
        zc = next((r for r in cmd if r["mono_ns"] > mono_last and r["all_zero"] == 1), None)
        dz = (zc["mono_ns"] - mono_last) * 1e-6 if zc else float("inf")
        check(dz <= 80 + 20, f"...the first all-zero RawCommand {dz:.1f} ms after the last good telegram <= 80 + 20 ms")
    gs = poll.between(10.2, 10.45)
    check(len(gs) >= 1 and all("motion_stale" in (status_field(r[2], "alarms") or "")
                               and status_field(r[2], "state") == "disarmed" for r in gs),
          f"...status shows alarm motion_stale and disarmed during the garbage ({len(gs)} replies)")
    # The parser counts what it dropped (the firmware's status line refreshes its counters once a
    # second): checksum errors and skipped garbage bytes rise over the garbage and not before it.
    def counter(replies, key):
        vals = [int(v) for v in (status_field(r[2], key) for r in replies) if v is not None]
        return vals[-1] if vals else None

    before, after_g = poll.between(8.5, 9.9), poll.between(11.7, dur)
    cs_b, cs_a = counter(before, "mru_checksum_errors"), counter(after_g, "mru_checksum_errors")
    gb_b, gb_a = counter(before, "mru_garbage_bytes"), counter(after_g, "mru_garbage_bytes")
    print(f"MEASURED garbage counters: checksum errors {cs_b} -> {cs_a}, garbage bytes {gb_b} -> {gb_a}", flush=True)
    check(cs_b == 0 and cs_a is not None and cs_a >= 10,
          f"...the firmware's status counts the bad checksums: 0 before the garbage ({cs_b}), >= 10 after it "
          f"({cs_a}; 25 periods of a bad pair were sent)")
    check(gb_b is not None and gb_a is not None and gb_a > gb_b,
          f"...and the noise bytes it skipped ({gb_b} -> {gb_a})")
    check(rearm.get("arm", "").startswith("ok armed"),
          f"after the garbage the firmware re-arms on good telegrams (clear: {rearm.get('clear')!r}, arm: "
          f"{rearm.get('arm')!r})")
    late = [x for x in xf if t0w + 11.2 <= x["t"] <= t0w + 12.0]
    check(any(any(cs.cmd_list(x["msg"])) for x in late), "...and commands thrust again")


STUB_NAME = "SMBus stub driver"  # drivers/i2c/i2c-stub.c's adapter name


def stub_node():
    """/dev/i2c-N of the i2c-stub adapter, or None."""
    base = "/sys/bus/i2c/devices"
    for d in sorted(os.listdir(base)) if os.path.isdir(base) else []:
        try:
            if d.startswith("i2c-") and open(os.path.join(base, d, "name")).read().strip() == STUB_NAME:
                return "/dev/" + d
        except OSError:
            pass
    return None


def stub_node_or_say():
    """stub_node(), or None after saying why the test skips."""
    node = stub_node()
    if node is None or not os.path.exists(node):
        print("SKIP: no i2c-stub adapter with /dev node (tests/vcan/prepare_vm.sh loads i2c-dev and i2c-stub "
              "chip_addr=0x76 in the VM)")
        return None
    return node


def nav_fw_cfg(port, node, dvl_port):
    """The firmware's TOML for a flight on its navigation estimate: MAVLink on 127.0.0.1:port, its
    Bar30 driver on the i2c-stub node (the simulator's surface pressure and fresh water), its DVL
    client on the simulated A50's TCP server at dvl_port."""
    return f"""[mavlink]
bind = "127.0.0.1"
port = {port}
[depth]
device = "{node}"
surface_pressure_pa = 101325.0
fluid_density_kg_m3 = 997.0
[dvl]
transport = "tcp"
address = "127.0.0.1"
port = {dvl_port}
"""


def nav_run(a, out, port, node, dvl_port):
    """A Run on the navigation estimate: rov_sim hil with --mavlink, --depth-i2c and --dvl, the
    firmware with nav_fw_cfg(), the simulator's operator arming it."""
    return Run(a, out, operator=True, dump=False,
               sim_args=["--mavlink", f"127.0.0.1:{port}", "--depth-i2c", node, "--dvl", f"127.0.0.1:{dvl_port}"],
               fw_cfg=nav_fw_cfg(port, node, dvl_port))


def fly_retrying(make_run, what, poll_period=None):
    """make_run() -> Run, flown to the end (with a StatusPoller every poll_period s if given) and
    flown once more, never twice, when an emulator stall of >= 3 MRU periods made the firmware
    disarm on motion_stale (as it must; such a run says nothing about what is tested). Returns
    (run, armed, rc_sim, rc_fw, poller, stall time or None)."""
    for attempt in (1, 2):
        run = make_run()
        cpu = CpuSampler({"rov_sim": run.sim.pid, "rov_firmware": run.fw.pid})
        armed = run.wait_armed()
        poll = StatusPoller(run, poll_period) if poll_period else None
        rc_sim, rc_fw, _ = run.stop(sim_timeout=run.duration() + 60)
        if poll is not None:
            poll.stop()
        used, wall = cpu.stop()
        print(f"MEASURED CPU over {wall:.0f} s (to the simulator's end): {used}", flush=True)
        stall = stall_time(os.path.join(run.out, "telemetry.csv"), run.duration())
        if stall is None or attempt == 2:
            break
        print(f"VM STALL: the firmware disarmed on motion_stale at scenario time {stall:.2f} s "
              f"({next((l for l in run.lines if 'periods missed' in l), '')}); {what} once more", flush=True)
    check(stall is None, "no motion_stale disarm from an emulator stall")
    return run, armed, rc_sim, rc_fw, poll, stall


def test_depth(a):
    """The firmware's own Bar30 driver on the i2c-stub registers rov_sim hil --depth-i2c writes."""
    node = stub_node_or_say()
    if node is None:
        return SKIP
    out = os.path.join(a.workdir, "depth")
    rho_g = 997.0 * 9.80665
    p_surface = 101325.0
    timeout_s = 0.5  # [nav] depth_timeout_s below
    fw_cfg = f"""[depth]
device = "{node}"
surface_pressure_pa = {p_surface}
fluid_density_kg_m3 = 997.0
[nav]
depth_timeout_s = {timeout_s}
"""
    run = Run(a, out, operator=True, sim_args=["--depth-i2c", "auto"], fw_cfg=fw_cfg)
    armed = run.wait_armed()
    check(armed, "the simulator armed the firmware")
    poll = StatusPoller(run, 0.1)
    rc_sim, rc_fw, _ = run.stop(sim_timeout=run.duration() + 60)
    poll.stop()
    check(rc_sim == 0, f"rov_sim hil exit status 0 (got {rc_sim})")
    check(rc_fw == 0, f"firmware exit status 0 (got {rc_fw})")
    line = next((l for l in run.lines if "Bar30" in l), "")
    check(f"on {node} address 0x76" in line, f"rov_sim hil --depth-i2c auto found the stub adapter {node}: {line!r}")
    summary = next((l for l in run.lines if "ADC writes" in l), "")
    m = re.search(r"(\d+) write errors", summary)
    check(m is not None and int(m.group(1)) == 0, f"no failed ADC write: {summary!r}")
    if not armed:
        return

    # What the simulator wrote (NAME_depth_i2c.csv), on the wall clock of the status replies.
    log = read_csv(os.path.join(out, run.name() + "_depth_i2c.csv"))
    wt = [r["real_ns"] * 1e-9 for r in log]
    written = [(r["pressure_pa"] - p_surface) / rho_g for r in log]  # the depth the ADC carried (noise in)
    silent = [r for r in log if r["state"] == 1]
    lsb_m = 10.0 / rho_g  # the driver's 0.1 mbar LSB: 1.02 mm
    # A reply reports a sample at most L old: the driver reads one ADC result per 20 ms cycle (a D1
    # read returns the conversion started a cycle before; one cycle in 11 is a D2), the simulator
    # refreshes the ADC every 10 ms, the reply is stamped after it arrived. About 70 ms on an idle
    # machine; L = 0.5 s covers a loaded, emulated VM (a late firmware cycle, a slow reply).
    L = 0.5

    def near_written(t_wall, depth_m):
        """Smallest |depth_m - written depth| over the writes in [t_wall - L, t_wall]."""
        import bisect
        i0, i1 = bisect.bisect_left(wt, t_wall - L), bisect.bisect_right(wt, t_wall)
        errs = [abs(depth_m - written[i]) for i in range(i0, i1) if log[i]["state"] in (0, 2)]
        return min(errs) if errs else float("inf")

    def near_true(t_wall, depth_m):
        """Smallest |depth_m - true sensor depth| over [t_wall - L, t_wall]."""
        import bisect
        i0, i1 = bisect.bisect_left(wt, t_wall - L), bisect.bisect_right(wt, t_wall)
        return min((abs(depth_m - log[i]["true_depth_m"]) for i in range(i0, i1)), default=float("inf"))

    def fld(r, k):
        return status_field(r[2], k)

    t_fault = wt[log.index(silent[0])] if silent else None
    t_back = wt[log.index(silent[-1])] if silent else None
    check(len(silent) > 0, f"the simulator wrote ADC 0 during depth_silent ({len(silent)} writes)")
    # --- following: 0.5 s after arm up to the fault, and 1 s after it ended to the end.
    follow = [r for r in poll.replies if r[2].startswith("status") and
              (0.5 <= r[0] <= 7.9 or (t_back is not None and r[1] >= t_back + 1.0 and r[0] <= run.duration() - 0.2))]
    have = [r for r in follow if fld(r, "nav_depth") is not None]
    check(len(follow) >= 60 and len(have) == len(follow),
          f"{len(follow)} status replies outside the fault, all with the firmware's nav depth ({len(have)})")
    ok = [r for r in have if fld(r, "nav_depth") == "ok"]
    check(len(ok) == len(have), f"...nav_depth=ok in all of them ({len(ok)}/{len(have)})")
    errs = [near_written(r[1], float(fld(r, "depth_raw_m"))) for r in ok]
    worst = max(errs) if errs else float("inf")
    # status prints depth_raw_m with 3 decimals: +0.5 mm on top of the LSB.
    check(errs and worst <= lsb_m + 0.0005 + 1e-6,
          f"...the firmware's depth_raw_m is a depth the simulator wrote within the last {L} s, to one 0.1 mbar "
          f"LSB ({lsb_m * 1000:.2f} mm) + 0.5 mm print rounding: worst {worst * 1000:.2f} mm over {len(errs)} replies")
    tru = [near_true(r[1], float(fld(r, "depth_raw_m"))) for r in ok]
    est = [near_true(r[1], float(fld(r, "nav_z_m"))) for r in ok]
    print(f"MEASURED depth: depth_raw_m from the true z (nearest in the last {L} s) max {max(tru, default=-1) * 1000:.1f}"
          f" mm, nav_z_m max {max(est, default=-1) * 1000:.1f} mm (noise 2 mm 1 sigma)", flush=True)
    # The filter's estimate (nav_z_m) follows too: within the noise's 5 sigma (10 mm) plus the Kalman
    # filter's lag on a ~0.2 m/s climb (q_z default; a lag of 0.1 s is 20 mm) of a true depth of the last L s.
    check(est and max(est) <= 0.03, f"...and its filtered nav_z_m is within 30 mm of a true z of the last {L} s "
          f"(worst {max(est, default=-1) * 1000:.1f} mm)")
    # The depth moved: the stuck vertical thrusters lifted the vehicle, the firmware saw it.
    def fw_depth(t_lo, t_hi):
        v = [float(fld(r, "depth_raw_m")) for r in ok if t_lo <= r[0] <= t_hi]
        return sum(v) / len(v) if v else float("nan")
    d3, d6 = fw_depth(2.5, 3.0), fw_depth(6.0, 6.5)
    z3 = [r["true_depth_m"] for r in log if 2.5 <= r["t"] <= 3.0]
    z6 = [r["true_depth_m"] for r in log if 6.0 <= r["t"] <= 6.5]
    dz_true = (sum(z6) / len(z6) - sum(z3) / len(z3)) if z3 and z6 else float("nan")
    check(dz_true < -0.3 and abs((d6 - d3) - dz_true) <= 0.03,
          f"the vehicle rose {-dz_true:.3f} m (> 0.3 m) while ESCs 4-7 were stuck; the firmware's depth rose "
          f"{d3 - d6:.3f} m (within 30 mm; the means' timing differs by up to a reply period)")

    # --- depth_silent (8-10 s): stale within depth_timeout_s.
    if t_fault is not None:
        during = [r for r in poll.replies if r[2].startswith("status") and t_fault <= r[1] <= t_back]
        none = [r for r in during if fld(r, "nav_depth") == "none"]
        first = none[0][1] - t_fault if none else float("inf")
        # The last sample before the fault is up to ~60 ms old; a reply is stamped when it arrived.
        early = [r for r in during if fld(r, "nav_depth") == "none" and r[1] < t_fault + timeout_s - 0.1]
        bound = timeout_s + 0.2 + 0.3  # timeout + two poll periods + 0.3 s for the loaded VM
        check(first <= bound, f"depth_silent: the firmware reports nav_depth=none {first:.2f} s after the first "
              f"ADC 0 (<= depth_timeout_s {timeout_s} + 0.2 s polling + 0.3 s load = {bound:.1f} s)")
        check(not early, f"...not before depth_timeout_s - 0.1 s ({len(early)} replies too early)")
        late = [r for r in during if r[1] >= t_fault + bound]
        check(len(late) >= 5 and all(fld(r, "nav_depth") == "none" for r in late),
              f"...and stays none while the sensor is silent ({len(late)} replies)")
        m = re.search(r"(\d+) silent", summary)
        print(f"MEASURED depth_silent: stale after {first:.2f} s; simulator {m.group(0) if m else '?'}", flush=True)
        back = [r for r in poll.replies if r[2].startswith("status") and r[1] > t_back]
        ok_back = next((r for r in back if fld(r, "nav_depth") == "ok"), None)
        dt_back = ok_back[1] - t_back if ok_back else float("inf")
        check(dt_back <= 1.0, f"...and ok again {dt_back:.2f} s after the sensor answers (<= 1 s: reset, PROM, "
              f"conversions, no back-off after zero reads)")
    errs_fw = [l for l in run.fw_err if "epth" in l]
    print("firmware depth lines: " + " | ".join(errs_fw[:6]), flush=True)


def step_figures(rows, t_step, z0, z1):
    """Figures of a z0 -> z1 depth step at t_step from the true z: overshoot past z1, time to 95 %,
    the z range once within 2 cm of z1, and the bounce (how far z comes back up from its deepest)."""
    after = [r for r in rows if r["t"] >= t_step]
    if not after:
        return None
    span = z1 - z0
    t95 = next((r["t"] - t_step for r in after if r["z"] >= z0 + 0.95 * span), float("inf"))
    t98 = next((r["t"] for r in after if r["z"] >= z1 - 0.02), None)
    late = [r["z"] for r in after if t98 is not None and r["t"] >= t98]
    zmax = max(r["z"] for r in after)
    i_max = max(range(len(after)), key=lambda i: after[i]["z"])
    return {"overshoot": zmax - z1, "t95": t95, "lo": min(late, default=float("nan")),
            "hi": max(late, default=float("nan")),
            "bounce": zmax - min((r["z"] for r in after[i_max:]), default=zmax)}


def test_depth_step(a):
    """The 1 m depth step in ALT_HOLD on the firmware's own Bar30 driver (i2c-stub), against the same
    file in `rov_sim scenario` (flown on the same navigation filter with the modelled Bar30)."""
    node = stub_node_or_say()
    if node is None:
        return SKIP
    out = os.path.join(a.workdir, "depth_step")
    pure_dir = os.path.join(out, "pure")
    subprocess.run([a.rov_sim, "scenario", a.scenario, "--out", pure_dir, "--no-plot"], check=True,
                   stdout=subprocess.DEVNULL)
    fw_cfg = f"""[depth]
device = "{node}"
surface_pressure_pa = 101325.0
fluid_density_kg_m3 = 997.0
"""
    run, armed, rc_sim, rc_fw, _, _ = fly_retrying(
        lambda: Run(a, out, operator=True, sim_args=["--depth-i2c", "auto"], fw_cfg=fw_cfg), "the step")
    check(armed, "the simulator armed the firmware")
    check(rc_sim == 0, f"rov_sim hil exit status 0 (got {rc_sim})")
    check(rc_fw == 0, f"firmware exit status 0 (got {rc_fw})")
    ops = [l for l in run.lines if "operator:" in l]
    print("operator: " + " | ".join(ops), flush=True)
    check(any("mode ALT_HOLD: ok" in l for l in ops), "the operator's `mode ALT_HOLD` accepted")
    check(any("depth 2.0000: ok depth 2.00" in l for l in ops), "...its `depth 2` at 0 s (the first set-point)")
    check(any("depth 3.0000: ok depth 3.00" in l for l in ops), "...and its `depth 3` at the step")
    if not armed:
        return
    name = run.name()
    dur = run.duration()
    hil = [r for r in read_csv(os.path.join(out, name + ".csv")) if 0.0 <= r["t"] <= dur]
    pure = [r for r in read_csv(os.path.join(pure_dir, name + ".csv")) if 0.0 <= r["t"] <= dur]
    check(len(hil) >= 0.95 * dur * 50, f"HIL log has {len(hil)} rows over {dur} s (>= 95 % of 50 Hz)")
    t_step = 10.0
    fh, fp = step_figures(hil, t_step, 2.0, 3.0), step_figures(pure, t_step, 2.0, 3.0)
    hold = max((abs(r["z"] - 2.0) for r in hil if t_step - 2.0 <= r["t"] < t_step), default=float("inf"))
    arm_dev = max((abs(r["z"] - 2.0) for r in hil if 0.0 <= r["t"] < t_step), default=float("inf"))
    # Compared from 1 s before the step: before it the HIL vehicle still answers its state at the arm.
    e, n = rms_diff(hil, pure, "z", t_step - 1.0, dur)
    em = 0.0
    for t_lo in range(int(t_step) - 1, int(dur)):
        x, _ = rms_diff(hil, pure, "z", t_lo, t_lo + 1.0)
        em = max(em, x if x != float("inf") else 0.0)
    print(f"MEASURED depth step HIL: overshoot {1000 * fh['overshoot']:.1f} mm, 95 % after {fh['t95']:.2f} s, "
          f"bounce {1000 * fh['bounce']:.1f} mm, within [{fh['lo']:.3f}, {fh['hi']:.3f}] m once at 98 %; "
          f"before the step {1000 * hold:.1f} mm from 2 m over the 2 s before it ({1000 * arm_dev:.1f} mm at most "
          "after the arm)", flush=True)
    print(f"MEASURED depth step pure: overshoot {1000 * fp['overshoot']:.1f} mm, 95 % after {fp['t95']:.2f} s, "
          f"bounce {1000 * fp['bounce']:.1f} mm; HIL vs pure from {t_step - 1:.0f} s: RMS z {100 * e:.2f} cm "
          f"({n} rows), worst 1 s {100 * em:.2f} cm", flush=True)
    # The goal: overshoot <= 5 cm and no bounce, in HIL as in simulation.
    check(fh["overshoot"] <= 0.05, f"HIL: overshoot {1000 * fh['overshoot']:.1f} mm <= 50 mm")
    check(fh["bounce"] <= 0.02, f"HIL: no bounce ({1000 * fh['bounce']:.1f} mm back up from the deepest, <= 20 mm)")
    check(fh["t95"] <= 12.0, f"HIL: 95 % of the step after {fh['t95']:.2f} s (<= 12 s)")
    # Before the step the vehicle is still coming back from its state at the arm (measured 15 mm at 8-10 s).
    check(hold <= 0.03, f"HIL: depth within {1000 * hold:.1f} mm of 2 m over the 2 s before the step (<= 30 mm)")
    # HIL vs the pure simulation of the same file (README "Host-in-the-loop"; measured RMS 0.31 cm, worst
    # 1 s 0.66 cm): RMS 1.5 cm, worst 1 s 3 cm.
    check(e <= 0.015, f"HIL vs rov_sim scenario of the same file: RMS z difference {100 * e:.2f} cm <= 1.5 cm")
    check(em <= 0.03, f"...worst 1 s RMS {100 * em:.2f} cm <= 3 cm")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("test", choices=["attitude", "drills", "latency", "case_vi", "faults", "depth", "depth_step"])
    ap.add_argument("--rov-sim", required=True)
    ap.add_argument("--firmware", required=True)
    ap.add_argument("--scenario", required=True)
    ap.add_argument("--can-scenarios", required=True)
    ap.add_argument("--workdir", required=True)
    ap.add_argument("--trigger", choices=["mru", "timer"], default="mru",
                    help="the firmware's [firmware] trigger (latency runs both)")
    a = ap.parse_args()
    if not os.path.exists("/sys/class/net/vcan0"):
        print("SKIP: no vcan0 here (run through tests/vcan/with_vcan.sh)")
        return SKIP
    r = {"attitude": test_attitude, "drills": test_drills, "latency": test_latency, "case_vi": test_case_vi,
         "faults": test_faults, "depth": test_depth, "depth_step": test_depth_step}[a.test](a)
    if r == SKIP:
        return SKIP
    return rovtest.finish()


if __name__ == "__main__":
    sys.exit(main())
