#!/usr/bin/env python3
"""The installed rov-firmware package under a real systemd (PID 1), in one VM boot.

  service_test.py --deb OLD.deb --deb-new NEW.deb --rov-sim ROV_SIM --can-scenarios DIR --workdir DIR

Runs as root inside `tests/vcan/with_vcan.sh --systemd` (systemd 252 of this machine's Debian 12
on a tmpfs overlay over its root; vcan0 up). What a user does, in order, and what is checked
(PASS:/FAIL: lines; exit 0 pass, 1 fail, 77 skip when not under systemd or without vcan0):

  install   dpkg -i OLD: user rov exists (sysusers), the service neither enabled nor started.
  vehicle   `rov_sim hil` plays the vehicle: the Seatex MRU on a pty linked at /run/rov-hil/mru
            (its node given group dialout, mode 0660, as udev gives a serial port), its eight ESC
            nodes on vcan0. The conffile /etc/rov-firmware/rov_firmware.toml edited the way a user
            edits it (can0 -> vcan0, /dev/ttyUSB0 -> the pty), `rov_firmware --check-config` as
            user rov, and a drop-in `DeviceAllow=char-pts rw` (a pty is not one of the unit's serial
            drivers; README: a port of another driver needs a DeviceAllow= drop-in).
  start     `systemctl enable --now rov-firmware`: active (running) once it returns (Type=notify:
            READY=1 reached), enabled; the journal has the start-up line and no "running without
            real-time guarantees"; the process runs as rov, SCHED_FIFO 80, memory locked (VmLck),
            with only CAP_SYS_NICE and CAP_IPC_LOCK effective.
  bus       RawCommand from node 10 on vcan0 at 50 Hz (python-can, 5 s window, within 10 %).
  socket    `status` on /run/rov-firmware/command.sock answered for a member of group rov
            (user pilot), refused for a user outside it (nobody).
  mavlink   pymavlink ground stations: from 127.0.0.1 and from 192.168.2.1 (the unit's allowed
            tether subnet) our HEARTBEAT comes back; from 10.99.0.1 (IPAddressDeny=any) nothing,
            and the firmware's udp_rx counter does not move.
  watchdog  armed, SIGSTOP: systemd logs the watchdog timeout 1.5-2.0 s after (the last WATCHDOG=1
            was at most 0.5 s earlier) and the new process starts within WatchdogSec + RestartSec
            (2 + 2 s) + 1 s; it comes up disarmed. Measured and printed.
  crash     SIGSEGV: restarted (killed by the signal, NRestarts + 1), within RestartSec + 1 s.
  upgrade   dpkg -i NEW over the running service: same MainPID, NRestarts unchanged, the edited
            conffile kept, the package at the new version, the process still runs the old binary.
  config    an unknown key in the conffile, `systemctl restart`: exit status 2, the one-line error
            in the journal, not restarted (failed, NRestarts unchanged after 2 x RestartSec).
  stop      the configuration restored, started, armed, a heading step; candump: RawCommand at
            50 Hz (within 10 %); `systemctl stop`: the last RawCommand on
            the bus is all zero (and thrust was commanded in the second before), the telemetry rows
            this run appended == the cycles and log records of its stop line, none dropped.
  rotate    (inside stop, while armed) `logrotate -f /etc/logrotate.d/rov-firmware`: the log renamed
            (dateext, not compressed yet), the service not restarted, a new telemetry.csv with its
            header; the rows of the run in the two files together == its cycles.
  remove    `dpkg -r` of the running service: prerm stops it (zero command, stop line), the conffile
            stays; `dpkg --purge`: conffile and enable link gone, user rov and the telemetry kept.
  security  `systemd-analyze security rov-firmware`: the exposure score, printed, <= 2.0 (the
            offline figure of tests/package/test_package.sh).
"""
import argparse
import glob
import json
import os
import re
import shutil
import signal
import socket
import stat
import subprocess
import sys
import threading
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))
import rovtest  # noqa: E402
from rovtest import SKIP, check, command, kv  # noqa: E402

UNIT = "rov-firmware.service"
CONF = "/etc/rov-firmware/rov_firmware.toml"
SOCK = "/run/rov-firmware/command.sock"
TELEMETRY = "/var/log/rov-firmware/telemetry.csv"
MRU_LINK = "/run/rov-hil/mru"
WATCHDOG_S, RESTART_S = 2.0, 2.0


def run(cmd, **kw):
    """Runs cmd, returns (rc, stdout+stderr); prints the command and a short output."""
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, **kw)
    out = p.stdout.strip()
    print(f"$ {' '.join(cmd)}  -> {p.returncode}" + (("\n  " + out.replace("\n", "\n  ")) if out else ""), flush=True)
    return p.returncode, out


def show(*props):
    out = subprocess.run(["systemctl", "show", UNIT, "-p", ",".join(props)], stdout=subprocess.PIPE,
                         text=True).stdout
    return dict(line.split("=", 1) for line in out.splitlines() if "=" in line)


def cursor():
    """A mark in the journal: CLOCK_MONOTONIC now (journald stamps entries on that clock too)."""
    return time.monotonic()


def journal(since, unit=UNIT):
    """Entries of the unit (its processes' and systemd's about it) stamped at or after `since`
    (CLOCK_MONOTONIC s): (monotonic s, pid, text)."""
    out = subprocess.run(["journalctl", "-u", unit, "-o", "json", "-q", "--no-pager"], stdout=subprocess.PIPE,
                         text=True).stdout
    rows = []
    for line in out.splitlines():
        try:
            e = json.loads(line)
        except ValueError:
            continue
        msg = e.get("MESSAGE", "")
        if isinstance(msg, list):  # journald stores non-UTF-8 messages as byte arrays
            msg = bytes(msg).decode(errors="replace")
        t = int(e.get("__MONOTONIC_TIMESTAMP", "0")) * 1e-6
        if since is None or t >= since:
            rows.append((t, int(e.get("_PID", "0")), msg))
    return rows


def wait_journal(since, pattern, timeout=15.0):
    """First entry since the mark whose text matches; None after the timeout (journald may lag)."""
    deadline = time.monotonic() + timeout
    while True:
        for r in journal(since):
            if re.search(pattern, r[2]):
                return r
        if time.monotonic() > deadline:
            return None
        time.sleep(0.2)


def main_pid():
    return int(show("MainPID").get("MainPID", "0") or 0)


def wait_new_main(old_pid, timeout):
    """Waits for a main process other than old_pid that is active (running): (pid, monotonic exec start s)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        s = show("MainPID", "ActiveState", "SubState", "ExecMainStartTimestampMonotonic")
        pid = int(s.get("MainPID", "0") or 0)
        if pid and pid != old_pid and s.get("ActiveState") == "active" and s.get("SubState") == "running":
            return pid, int(s["ExecMainStartTimestampMonotonic"]) * 1e-6
        time.sleep(0.05)
    return None, None


def signal_main(sig):
    """Sends sig to the main process; waits for systemd's next one to run. Returns (journal mark,
    monotonic s of the signal, new pid or None, its exec start)."""
    pid = main_pid()
    cur = cursor()
    os.kill(pid, sig)
    t_sig = time.monotonic()
    new_pid, t_exec = wait_new_main(pid, timeout=30)
    return cur, t_sig, new_pid, t_exec


def status():
    try:
        return command(SOCK, "status")
    except OSError:
        return ""


def wait_escs(timeout=30.0):
    """All eight ESCs alive in `status` (the simulator's nodes heard), then `clear`."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        st = status()
        escs = re.findall(r"\besc\d=([a-z_]+)", st)
        if len(escs) == 8 and all(e == "alive" for e in escs):
            command(SOCK, "clear")
            return True
        time.sleep(0.2)
    return False


def arm():
    for _ in range(3):
        if wait_escs() and command(SOCK, "arm").startswith("ok armed"):
            return True
        time.sleep(1.0)
    return False


def raw_command_rate(window_s=5.0):
    """RawCommand transfers (start-of-transfer frames) from node 10 per second, and the last transfers' bytes."""
    bus = rovtest.python_can_raw_commands("vcan0")
    try:
        n, t0 = 0, time.monotonic()
        while time.monotonic() - t0 < window_s:
            m = bus.recv(timeout=0.2)
            if m is not None and m.data and m.data[-1] & 0x80:
                n += 1
        return n / (time.monotonic() - t0)
    finally:
        bus.shutdown()


def as_user(user, code):
    """Runs python code as `user` (runuser: the user's groups from /etc/group); (rc, output)."""
    return run(["runuser", "-u", user, "--", "/usr/bin/python3", "-c", code])


SOCKET_CLIENT = f"""
import socket, sys
s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
s.settimeout(5)
try:
    s.connect({SOCK!r})
except OSError as e:
    print("connect:", e.strerror); sys.exit(3)
s.sendall(b"status\\n")
print(s.recv(4096).decode(errors="replace").split("\\n")[0][:160])
"""


def gcs_heartbeat_answered(src_ip, dst_ip, seconds=6.0):
    """A ground station (pymavlink's MAVLink 2 codec, sysid 255) on a UDP socket bound to src_ip sends
    HEARTBEATs to dst_ip:14550 at 1 Hz; returns the number of HEARTBEATs from sysid 1 it received."""
    from pymavlink.dialects.v20 import ardupilotmega as mavlink2
    mav = mavlink2.MAVLink(None, srcSystem=255, srcComponent=190)
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.bind((src_ip, 0))
    sock.settimeout(0.1)
    got, t_end, t_hb = 0, time.monotonic() + seconds, 0.0
    try:
        while time.monotonic() < t_end:
            if time.monotonic() >= t_hb:
                hb = mav.heartbeat_encode(mavlink2.MAV_TYPE_GCS, mavlink2.MAV_AUTOPILOT_INVALID, 0, 0,
                                          mavlink2.MAV_STATE_ACTIVE)
                sock.sendto(hb.pack(mav), (dst_ip, 14550))
                t_hb = time.monotonic() + 1.0
            try:
                data = sock.recv(2048)
            except socket.timeout:
                continue
            try:
                msgs = mav.parse_buffer(data) or []
            except mavlink2.MAVError:
                continue
            got += sum(1 for m in msgs if m.get_type() == "HEARTBEAT" and m.get_srcSystem() == 1)
    finally:
        sock.close()
    return got


def telemetry_lines(path=TELEMETRY):
    """(lines, ends with a whole line) of a telemetry file; (0, True) when there is none."""
    try:
        with open(path, "rb") as f:
            data = f.read()
    except FileNotFoundError:
        return 0, True
    return data.count(b"\n"), data.endswith(b"\n") or not data


def first_line(path):
    with open(path, "rb") as f:
        return f.readline()


def edit_conf(text):
    with open(CONF, "w") as f:
        f.write(text)


def test(a):
    out = os.path.abspath(a.workdir)
    os.makedirs(out, exist_ok=True)
    cs = None
    sys.path.insert(0, a.can_scenarios)
    import can_scenarios
    cs = can_scenarios

    # ---------------------------------------------------------------- install
    rc, txt = run(["dpkg", "-i", a.deb])
    check(rc == 0, "dpkg -i of the package")
    check("systemctl enable --now rov-firmware" in txt, "postinst tells the user to edit the configuration, then enable")
    check(subprocess.run(["getent", "passwd", "rov"], stdout=subprocess.DEVNULL).returncode == 0,
          "user rov created by the package (sysusers)")
    s = show("UnitFileState", "ActiveState")
    check(s.get("UnitFileState") == "disabled" and s.get("ActiveState") == "inactive",
          f"installed neither enabled nor started (UnitFileState={s.get('UnitFileState')}, "
          f"ActiveState={s.get('ActiveState')})")

    # ---------------------------------------------------------------- vehicle
    os.makedirs(os.path.dirname(MRU_LINK), exist_ok=True)
    sim = subprocess.Popen([a.rov_sim, "hil", "--can", "vcan0", "--mru", MRU_LINK, "--out", os.path.join(out, "sim")],
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                           preexec_fn=lambda: os.nice(-10))
    threading.Thread(target=lambda: [print("sim: " + ln.rstrip(), flush=True) for ln in sim.stdout],
                     daemon=True).start()
    deadline = time.monotonic() + 30
    while not os.path.lexists(MRU_LINK) and time.monotonic() < deadline and sim.poll() is None:
        time.sleep(0.05)
    if not check(os.path.lexists(MRU_LINK), f"rov_sim hil's MRU pty linked at {MRU_LINK}"):
        return
    pts = os.path.realpath(MRU_LINK)
    shutil.chown(pts, group="dialout")
    os.chmod(pts, 0o660)
    print(f"MRU pty {pts}: {stat.filemode(os.stat(pts).st_mode)} group dialout", flush=True)

    shipped = open(CONF).read()
    edited = re.sub(r'(?m)^interface = "can0"', 'interface = "vcan0"', shipped)
    edited = re.sub(r'(?m)^device = "/dev/ttyUSB0"', f'device = "{MRU_LINK}"', edited)
    check(edited.count("vcan0") == 1 and MRU_LINK in edited, "the shipped configuration has can0 and /dev/ttyUSB0 to edit")
    edit_conf(edited)
    rc, txt = run(["runuser", "-u", "rov", "--", "rov_firmware", "--check-config", CONF])
    check(rc == 0 and ": ok" in txt, "rov_firmware --check-config as user rov passes on the edited configuration")
    os.makedirs(f"/etc/systemd/system/{UNIT}.d", exist_ok=True)
    with open(f"/etc/systemd/system/{UNIT}.d/pty.conf", "w") as f:
        f.write("# The simulated MRU is a pseudo-terminal (driver pts), not a serial port.\n"
                "[Service]\nDeviceAllow=char-pts rw\n")
    run(["systemctl", "daemon-reload"])

    # ---------------------------------------------------------------- start
    cur = cursor()
    t0 = time.monotonic()
    rc, _ = run(["systemctl", "enable", "--now", "rov-firmware"])
    t_start = time.monotonic() - t0
    s = show("ActiveState", "SubState", "UnitFileState", "MainPID", "NRestarts", "ExecMainStartTimestampMonotonic",
             "ActiveEnterTimestampMonotonic")
    check(rc == 0 and s.get("ActiveState") == "active" and s.get("SubState") == "running",
          f"systemctl enable --now: active (running) (took {t_start:.1f} s; READY=1 ends a Type=notify start)")
    check(s.get("UnitFileState") == "enabled", "enabled")
    if s.get("ActiveEnterTimestampMonotonic", "0") != "0":
        print(f"exec -> READY=1: {(int(s['ActiveEnterTimestampMonotonic']) - int(s['ExecMainStartTimestampMonotonic'])) / 1e6:.2f} s",
              flush=True)
    pid = main_pid()
    line = wait_journal(cur, r"rov_firmware: running at 50 Hz \(trigger mru\) on vcan0 and " + re.escape(MRU_LINK))
    check(line is not None, "the journal has the start-up line" + (f": {line[2]}" if line else ""))
    warn = [r[2] for r in journal(cur) if "without real-time guarantees" in r[2]]
    check(not warn, "no 'running without real-time guarantees' in the journal" + (f": {warn[0]}" if warn else ""))
    try:
        st = open(f"/proc/{pid}/status").read()
        uid = int(re.search(r"^Uid:\s+(\d+)", st, re.M).group(1))
        lck = int(re.search(r"^VmLck:\s+(\d+)", st, re.M).group(1))
        cap = int(re.search(r"^CapEff:\s+([0-9a-f]+)", st, re.M).group(1), 16)
        import pwd
        check(pwd.getpwuid(uid).pw_name == "rov", f"the process runs as user rov (uid {uid})")
        pol, prio = os.sched_getscheduler(pid), os.sched_getparam(pid).sched_priority
        check(pol == os.SCHED_FIFO and prio == 80, f"its loop runs SCHED_FIFO 80 (policy {pol}, priority {prio})")
        check(lck > 0, f"its memory is locked (VmLck {lck} kB)")
        check(cap == (1 << 23) | (1 << 14), f"effective capabilities CAP_SYS_NICE + CAP_IPC_LOCK only (CapEff {cap:#x})")
    except (OSError, AttributeError) as e:
        check(False, f"/proc/{pid}/status of the main process: {e}")

    # ---------------------------------------------------------------- bus
    check(wait_escs(), "the firmware hears the simulator's eight ESCs (status esc0..7=alive)")
    rate = raw_command_rate()
    check(45.0 <= rate <= 55.0, f"RawCommand from node 10 on vcan0 at {rate:.1f} Hz (50 Hz +- 10 %)")

    # ---------------------------------------------------------------- socket
    run(["useradd", "--no-create-home", "--shell", "/usr/sbin/nologin", "--groups", "rov", "pilot"])
    rc, txt = as_user("pilot", SOCKET_CLIENT)
    check(rc == 0 and "status state=" in txt, "`status` answered for user pilot (group rov)")
    rc, txt = as_user("nobody", SOCKET_CLIENT)
    check(rc == 3 and "Permission denied" in txt, f"`status` refused for user nobody ({txt.strip()})")

    # ---------------------------------------------------------------- watchdog (GCS never seen: no link failsafe)
    check(arm(), "armed through the command socket")
    st = kv(status())
    check(st.get("state") == "armed", f"status state={st.get('state')}")
    cur, t_sig, new_pid, t_exec = signal_main(signal.SIGSTOP)
    wd = wait_journal(cur, r"[Ww]atchdog timeout")
    if check(wd is not None, "systemd logs the watchdog timeout" + (f": {wd[2]}" if wd else "")):
        d = wd[0] - t_sig
        check(WATCHDOG_S - 0.5 - 0.1 <= d <= WATCHDOG_S + 0.5,
              f"...{d:.2f} s after SIGSTOP (WatchdogSec 2 s; the last WATCHDOG=1 <= 0.5 s before; bound 1.4-2.5 s)")
    for r in journal(cur):
        if r[1] == 1:
            print(f"  systemd +{r[0] - t_sig:6.2f} s: {r[2]}", flush=True)
    if check(new_pid is not None, f"restarted after the watchdog (new MainPID {new_pid})"):
        d = t_exec - t_sig
        check(d <= WATCHDOG_S + RESTART_S + 1.0,
              f"...new process started {d:.2f} s after SIGSTOP (bound WatchdogSec + RestartSec + 1 s = 5 s)")
        ready = wait_journal(cur, r"rov_firmware: running at")
        if ready:
            print(f"...and running (start-up line) {ready[0] - t_sig:.2f} s after SIGSTOP", flush=True)
        st = kv(status())
        check(st.get("state") == "disarmed", f"the restarted firmware is disarmed (state={st.get('state')})")

    # ---------------------------------------------------------------- crash
    n0 = int(show("NRestarts")["NRestarts"])
    cur, t_sig, new_pid, t_exec = signal_main(signal.SIGSEGV)
    ex = wait_journal(cur, r"Main process exited, code=(dumped|killed), status=11/SEGV")
    check(ex is not None, "SIGSEGV: systemd logs the crash" + (f": {ex[2]}" if ex else ""))
    if check(new_pid is not None, f"restarted after SIGSEGV (new MainPID {new_pid})"):
        d = t_exec - t_sig
        check(d <= RESTART_S + 1.0, f"...new process started {d:.2f} s after SIGSEGV (bound RestartSec + 1 s)")
        check(int(show("NRestarts")["NRestarts"]) == n0 + 1, "NRestarts counted it")
    wait_escs()

    # ---------------------------------------------------------------- mavlink (allowed and denied addresses)
    for ip in ("192.168.2.1", "10.99.0.1"):
        run(["ip", "addr", "add", f"{ip}/32", "dev", "lo"])
    for ip in ("127.0.0.1", "192.168.2.1"):
        n = gcs_heartbeat_answered(ip, ip)
        check(n >= 3, f"MAVLink: a GCS at {ip} (allowed) gets our HEARTBEATs ({n} in 6 s)")
    # `status` refreshes its loop counters once a second: read them 1.5 s after the traffic.
    time.sleep(1.5)
    rx0 = kv(status()).get("udp_rx")
    n = gcs_heartbeat_answered("10.99.0.1", "10.99.0.1")
    time.sleep(1.5)
    rx1 = kv(status()).get("udp_rx")
    check(n == 0, f"MAVLink: a GCS at 10.99.0.1 (IPAddressDeny=any) gets nothing ({n} HEARTBEATs)")
    check(rx0 is not None and rx0 == rx1, f"...and its datagrams never reach the firmware (udp_rx {rx0} -> {rx1})")

    # ---------------------------------------------------------------- upgrade over the running service
    s0 = show("MainPID", "NRestarts")
    rc, txt = run(["dpkg", "-i", a.deb_new])
    check(rc == 0, "dpkg -i of the newer package over the running service")
    check("still runs the previous version" in txt, "postinst says the running service keeps the previous version")
    s1 = show("MainPID", "NRestarts", "ActiveState")
    check(s1["MainPID"] == s0["MainPID"] and s1["NRestarts"] == s0["NRestarts"] and s1["ActiveState"] == "active",
          f"not restarted by the upgrade (MainPID {s0['MainPID']} -> {s1['MainPID']}, NRestarts {s0['NRestarts']} -> "
          f"{s1['NRestarts']})")
    check(open(CONF).read() == edited, "the edited conffile is kept")
    ver = subprocess.run(["dpkg-query", "-W", "-f=${Version}", "rov-firmware"], stdout=subprocess.PIPE,
                         text=True).stdout
    want = subprocess.run(["dpkg-deb", "-f", a.deb_new, "Version"], stdout=subprocess.PIPE, text=True).stdout.strip()
    check(ver == want, f"installed version is the new package's ({ver})")
    exe = os.readlink(f"/proc/{s1['MainPID']}/exe")
    check(exe.endswith("(deleted)"), f"the running process still runs the replaced binary ({exe})")

    # ---------------------------------------------------------------- configuration error
    bad = edited.replace("[firmware]\n", "[firmware]\nrate_hertz = 50.0\n", 1)
    edit_conf(bad)
    cur = cursor()
    run(["systemctl", "restart", "rov-firmware"])  # a start by hand resets NRestarts to 0
    s = show("ActiveState", "Result", "ExecMainStatus", "NRestarts")
    check(s.get("ActiveState") == "failed" and s.get("ExecMainStatus") == "2",
          f"a configuration error: exit status 2, unit failed (ActiveState={s.get('ActiveState')}, "
          f"ExecMainStatus={s.get('ExecMainStatus')}, Result={s.get('Result')})")
    time.sleep(2 * RESTART_S + 1.0)
    s2 = show("ActiveState", "NRestarts")
    again = [r for r in journal(cur) if "Scheduled restart job" in r[2] or "Starting rov-firmware" in r[2]]
    check(s2.get("ActiveState") == "failed" and s2.get("NRestarts") == s.get("NRestarts") and len(again) == 1,
          f"...not restarted: still failed {2 * RESTART_S + 1.0:.0f} s later, NRestarts {s.get('NRestarts')} -> "
          f"{s2.get('NRestarts')}, {len(again)} start (the restart by hand) and no scheduled restart")
    errs = [r[2] for r in journal(cur) if r[1] != 1 and r[2].startswith("rov_firmware:") and "rate_hertz" in r[2]]
    check(len(errs) == 1, "...the one-line error in the journal" + (f": {errs[0]}" if errs else ""))

    # ---------------------------------------------------------------- stop
    edit_conf(edited)
    run(["systemctl", "reset-failed", "rov-firmware"])
    lines0, nl = telemetry_lines()
    check(nl, "the telemetry log ends with a whole row before the last start (the killed runs left none torn)")
    cur = cursor()
    rc, _ = run(["systemctl", "start", "rov-firmware"])
    check(rc == 0, "started again with the configuration restored")
    dump = cs.Candump(os.path.join(out, "candump.log"))
    check(arm(), "armed")
    time.sleep(3.0)
    # logrotate's daily job, forced, while armed: the file renamed, SIGHUP (its postrotate), the
    # firmware reopens telemetry.csv with a header; rows before in the renamed file, none lost.
    pid = main_pid()
    rc, _ = run(["logrotate", "-f", "/etc/logrotate.d/rov-firmware"])
    rotated = sorted(glob.glob(TELEMETRY + "-*"))
    check(rc == 0 and len(rotated) == 1 and not rotated[0].endswith(".gz"),
          f"logrotate -f: the log renamed to {rotated} (delaycompress: not compressed yet)")
    time.sleep(2.0)
    check(main_pid() == pid and show("ActiveState")["ActiveState"] == "active", "...the service not restarted by it")
    n_new, _ = telemetry_lines()
    if check(rotated and os.path.exists(TELEMETRY) and n_new > 10 and first_line(TELEMETRY) == first_line(rotated[0]),
             f"...a new telemetry.csv, its CSV header and {n_new - 1} rows 2 s later (SIGHUP reopened it)"):
        print(f"rotated file {rotated[0]}: {telemetry_lines(rotated[0])[0]} lines", flush=True)
    # A heading step, so that the second before the stop has thrust on the bus for certain.
    hdg = float(kv(status()).get("heading_deg", "0"))
    check(command(SOCK, f"heading {(hdg + 30.0) % 360.0:.1f}").startswith("ok heading"), "heading +30 deg")
    time.sleep(2.0)
    t_term = time.time()
    rc, _ = run(["systemctl", "stop", "rov-firmware"])
    check(rc == 0 and show("ActiveState")["ActiveState"] == "inactive", "systemctl stop: inactive")
    frames = dump.stop()
    xf = [x for x in cs.transfers(frames, 1030, 10) if "msg" in x]
    last = xf[-1] if xf else None
    check(last is not None and not any(cs.cmd_list(last["msg"])), "the last RawCommand on the bus is all zero")
    armed_span = [x["t"] for x in xf if x["t"] < t_term]
    if check(len(armed_span) > 50, f"candump: {len(armed_span)} RawCommands before the stop"):
        rate = (len(armed_span) - 1) / (armed_span[-1] - armed_span[0])
        check(45.0 <= rate <= 55.0, f"candump: RawCommand at {rate:.1f} Hz (50 Hz +- 10 %)")
    before = [x for x in xf if t_term - 1.0 <= x["t"] < t_term]
    check(any(any(cs.cmd_list(x["msg"])) for x in before),
          f"...and thrust was commanded in the second before the stop ({len(before)} commands)")
    stop = wait_journal(cur, r"rov_firmware: stopped")
    if check(stop is not None, "the stop line in the journal" + (f": {stop[2][:160]}..." if stop else "")):
        m = re.search(r"; (\d+) cycles .*; log (\d+) records, (\d+) dropped", stop[2])
        # The rows of this run: appended to the old file up to the rotation, then the new file's
        # rows after its header.
        old_lines, nl_old = telemetry_lines(rotated[0]) if rotated else (lines0, True)
        new_lines, nl = telemetry_lines()
        rows = (old_lines - lines0) + (new_lines - 1 if rotated else new_lines - lines0)
        if check(m is not None, "stop line has cycles and log records"):
            cycles, records, dropped = (int(g) for g in m.groups())
            check(rows == cycles == records and dropped == 0 and nl and nl_old,
                  f"telemetry complete across the rotation: {old_lines - lines0} + {new_lines - 1} rows, "
                  f"{cycles} cycles, {records} records, {dropped} dropped")

    # ---------------------------------------------------------------- security
    rc, txt = run(["systemd-analyze", "security", "--no-pager", UNIT])
    m = re.search(r"Overall exposure level for \S+: ([0-9.]+)", txt)
    if check(m is not None, "systemd-analyze security rated the unit"):
        check(float(m.group(1)) <= 2.0, f"systemd-analyze security rov-firmware: exposure {m.group(1)} (<= 2.0)")

    # ---------------------------------------------------------------- remove and purge
    rc, _ = run(["systemctl", "start", "rov-firmware"])
    check(rc == 0, "started once more, for the removal")
    cur = cursor()
    rc, txt = run(["dpkg", "-r", "rov-firmware"])
    s = show("ActiveState", "LoadState")
    check(rc == 0 and s.get("ActiveState") == "inactive",
          f"dpkg -r: the running service stopped by prerm (ActiveState={s.get('ActiveState')}, "
          f"LoadState={s.get('LoadState')})")
    check(wait_journal(cur, r"rov_firmware: stopped \(zero command sent\)") is not None,
          "...with its zero command (the stop line in the journal)")
    check(not os.path.exists("/usr/bin/rov_firmware") and os.path.exists(CONF),
          "...the binary removed, the conffile kept until purge")
    rc, _ = run(["dpkg", "--purge", "rov-firmware"])
    kept_user = subprocess.run(["getent", "passwd", "rov"], stdout=subprocess.DEVNULL).returncode == 0
    check(rc == 0 and not os.path.exists(CONF) and kept_user and os.path.exists(TELEMETRY)
          and not os.path.lexists("/etc/systemd/system/multi-user.target.wants/" + UNIT),
          "dpkg --purge: the conffile and the enable link gone; user rov and the telemetry kept (README)")

    sim.terminate()
    sim.wait(timeout=20)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--deb", required=True)
    ap.add_argument("--deb-new", required=True)
    ap.add_argument("--rov-sim", required=True)
    ap.add_argument("--can-scenarios", required=True)
    ap.add_argument("--workdir", required=True)
    a = ap.parse_args()
    if not os.path.isdir("/run/systemd/system") or open("/proc/1/comm").read().strip() != "systemd":
        print("SKIP: not under systemd as PID 1 (run through tests/vcan/with_vcan.sh --systemd)")
        return SKIP
    if not rovtest.vcan_present():
        print("SKIP: no vcan0")
        return SKIP
    try:
        test(a)
    finally:
        run(["systemctl", "stop", "rov-firmware"])
        run(["journalctl", "-u", UNIT, "--no-pager", "-o", "short-monotonic", "-n", "60"])
    return rovtest.finish()


if __name__ == "__main__":
    sys.exit(main())
