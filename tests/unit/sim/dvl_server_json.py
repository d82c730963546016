#!/usr/bin/env python3
"""The simulated DVL A50 of `rov_sim hil --dvl` read by a real TCP client, its reports parsed by
Python's json module (an implementation independent of our writer).

  dvl_server_json.py [EMULATOR ARGS...] DVL_SERVER_PROBE

Runs the probe (tests/unit/sim/dvl_server_probe.cpp: the endpoint in real time on 127.0.0.1,
a scripted motion, dvl_lost_lock in [0.8, 1.3) s and dvl_disconnect in [1.8, 2.4) s), connects
as a DVL client would, reconnects after the server drops it, and checks:
  - every line ends in CR LF and is one JSON object; velocity reports carry exactly the fields
    of hal/dvl/PROTOCOL.md ("the B2 fields" in the check messages; + tracking_mode) with the
    right JSON types, 4 transducers with ids 0..3, a 3x3 covariance, format json_v3.3;
    position_local reports likewise;
  - the values equal the model's (the probe's own %.17g record of each report) and agree with
    the geometry recomputed here from the state: DVL-head velocity R_bd^T (v + w x r) within
    6 sigma of the noise, altitude and beam ranges over the flat seabed, covariance
    diag(s^2, s^2, (s (1 - 1/sqrt 2))^2) and fom = s;
  - velocity_valid is false exactly in the lost-lock window; during the disconnect window the
    connection is closed, connect() is refused, no report of the window arrives, and the
    client gets reports again after it;
  - `time` is the interval between reports; position_local comes at 5 Hz with the dead-reckoned
    position of the last report and the DVL's attitude.
Exit 0 pass, 1 fail. PASS/FAIL lines.
"""
import json
import math
import os
import socket
import subprocess
import sys
import tempfile
import time

failures = []

VELOCITY_KEYS = {"time", "vx", "vy", "vz", "fom", "covariance", "altitude", "transducers", "velocity_valid",
                 "status", "tracking_mode", "format", "type", "time_of_validity", "time_of_transmission"}
BEAM_KEYS = {"id", "velocity", "distance", "rssi", "nsd", "beam_valid"}
POSITION_KEYS = {"ts", "x", "y", "z", "std", "roll", "pitch", "yaw", "type", "status", "format"}


def check(cond, what):
    print(("PASS: " if cond else "FAIL: ") + what, flush=True)
    if not cond:
        failures.append(what)
    return cond


def is_num(x):
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def rot(roll, pitch, yaw):
    cr, sr, cp, sp, cy, sy = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch), math.cos(yaw), math.sin(yaw)
    return [[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr]]


def mat_mul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def mat_vec(a, v):
    return [sum(a[i][k] * v[k] for k in range(3)) for i in range(3)]


def transpose(a):
    return [[a[j][i] for j in range(3)] for i in range(3)]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def euler(r):
    return math.atan2(r[2][1], r[2][2]), math.asin(max(-1.0, min(1.0, -r[2][0]))), math.atan2(r[1][0], r[0][0])


def eta_at(t):
    return [0.3 * t, -0.1 * t, 3.0 + 0.02 * t, math.radians(4.0), math.radians(-3.0), math.radians(20.0 + 5.0 * t)]


def read_stream(port, deadline, proc):
    """Reads until the probe ends. Returns (lines with receive times, refused attempts, EOF count, connects)."""
    got, refused, eofs, connects = [], 0, 0, 0
    sock, buf = None, b""
    while time.monotonic() < deadline:
        if sock is None:
            if proc.poll() is not None:
                break
            s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
            try:
                s.connect(("127.0.0.1", port))
                s.settimeout(0.05)
                sock, buf = s, b""
                connects += 1
            except ConnectionRefusedError:
                s.close()
                refused += 1
                time.sleep(0.02)
            continue
        try:
            data = sock.recv(65536)
        except socket.timeout:
            continue
        except ConnectionResetError:
            data = b""
        if not data:
            sock.close()
            sock = None
            eofs += 1
            if buf:
                got.append((time.monotonic(), buf + b"<partial>"))
            continue
        buf += data
        while b"\r\n" in buf:
            line, buf = buf.split(b"\r\n", 1)
            got.append((time.monotonic(), line))
    if sock is not None:
        sock.close()
    return got, refused, eofs, connects


def main():
    with tempfile.TemporaryDirectory() as tmp:
        exp_path = os.path.join(tmp, "expected.jsonl")
        proc = subprocess.Popen(sys.argv[1:] + [exp_path], stdout=subprocess.PIPE)
        first = proc.stdout.readline().decode()
        if not check(first.startswith("port "), f"probe printed its port ({first.strip()!r})"):
            proc.kill()
            return 1
        port = int(first.split()[1])
        got, refused, eofs, connects = read_stream(port, time.monotonic() + 30.0, proc)
        rc = proc.wait(timeout=30)
        check(rc == 0, f"probe exit code {rc}")
        with open(exp_path) as f:
            head = json.loads(f.readline())
            expected = [json.loads(ln) for ln in f]
    cfg = head["config"]
    start_us = cfg["start_real_us"]
    sigma = cfg["noise_m_s"]
    sigma_z = sigma * (1.0 - 1.0 / math.sqrt(2.0))
    by_tov = {e["tov_us"]: e for e in expected}
    check(len(by_tov) == len(expected) == head["pings"], f"{len(expected)} distinct pings recorded by the probe")

    r_bd = rot(*cfg["mounting_rpy_rad"])
    lever = cfg["lever_arm_m"]
    nu = cfg["nu"]
    v_head_body = [nu[i] + c for i, c in enumerate(cross(nu[3:], lever))]
    v_true = mat_vec(transpose(r_bd), v_head_body)
    b = math.radians(cfg["beam_angle_deg"])
    beams_dvl = [[math.sin(b) * math.cos(math.radians(45 + 90 * i)), math.sin(b) * math.sin(math.radians(45 + 90 * i)),
                  math.cos(b)] for i in range(4)]
    lost = cfg["lost_lock"]
    disc = cfg["disconnect"]

    velocity, position, bad = [], [], 0
    for _, raw in got:
        try:
            obj = json.loads(raw.decode("ascii"))
        except (UnicodeDecodeError, json.JSONDecodeError) as e:
            bad += 1
            check(False, f"line parses as JSON: {raw[:80]!r} ({e})")
            continue
        if not isinstance(obj, dict):
            bad += 1
        elif obj.get("type") == "velocity":
            velocity.append(obj)
        elif obj.get("type") == "position_local":
            position.append(obj)
        else:
            bad += 1
    check(bad == 0, f"{len(got)} lines, each a JSON object of type velocity or position_local")
    check(len(velocity) >= 8, f"{len(velocity)} velocity reports received")
    check(len(position) >= 8, f"{len(position)} position_local reports received")

    ok_types = ok_model = ok_geom = ok_valid = True
    worst_sigma = 0.0
    times = []
    for r in velocity:
        t_types = (set(r) == VELOCITY_KEYS and all(is_num(r[k]) for k in ("time", "vx", "vy", "vz", "fom", "altitude"))
                   and isinstance(r["covariance"], list) and len(r["covariance"]) == 3
                   and all(isinstance(row, list) and len(row) == 3 and all(is_num(x) for x in row)
                           for row in r["covariance"])
                   and isinstance(r["transducers"], list) and len(r["transducers"]) == 4
                   and all(isinstance(d, dict) and set(d) == BEAM_KEYS and d["id"] == i and type(d["id"]) is int
                           and all(is_num(d[k]) for k in ("velocity", "distance", "rssi", "nsd"))
                           and isinstance(d["beam_valid"], bool) for i, d in enumerate(r["transducers"]))
                   and isinstance(r["velocity_valid"], bool) and type(r["status"]) is int and r["status"] == 0
                   and r["format"] == "json_v3.3" and r["tracking_mode"] == "bottom"
                   and type(r["time_of_validity"]) is int and type(r["time_of_transmission"]) is int
                   and r["time_of_transmission"] >= r["time_of_validity"])
        if not t_types and ok_types:
            print(f"  bad report: {r}")
        ok_types = ok_types and t_types
        e = by_tov.get(r["time_of_validity"])
        if e is None:
            ok_model = False
            print(f"  no probe record for time_of_validity {r['time_of_validity']}")
            continue
        same = (r["vx"] == e["v"][0] and r["vy"] == e["v"][1] and r["vz"] == e["v"][2] and r["fom"] == e["fom"]
                and r["altitude"] == e["altitude"] and r["time"] == e["time"] and r["velocity_valid"] == e["valid"]
                and [x for row in r["covariance"] for x in row] == e["cov"]
                and all(d["velocity"] == eb["velocity"] and d["distance"] == eb["distance"] and d["rssi"] == eb["rssi"]
                        and d["nsd"] == eb["nsd"] and d["beam_valid"] == eb["valid"]
                        for d, eb in zip(r["transducers"], e["beams"]))
                and e["clients"] >= 1)
        if not same and ok_model:
            print(f"  differs from the model: {r} vs {e}")
        ok_model = ok_model and same
        t = e["t"]  # the scenario time the endpoint used for this ping
        times.append((t, r))
        in_lost = lost[0] <= e["t"] < lost[1]
        ok_valid = ok_valid and (r["velocity_valid"] == (not in_lost))
        # Geometry from the state, independently.
        eta = eta_at(e["t"])
        check_eta = all(abs(a - b_) < 1e-12 for a, b_ in zip(eta, e["eta"]))
        r_nb = rot(*eta[3:])
        r_nd = mat_mul(r_nb, r_bd)
        h = cfg["seabed_depth_m"] - (eta[2] + mat_vec(r_nb, lever)[2])
        alt = h / r_nd[2][2]
        ranges = [h / mat_vec(r_nd, d)[2] for d in beams_dvl]
        if r["velocity_valid"]:
            errs = [abs(r["vx"] - v_true[0]) / sigma, abs(r["vy"] - v_true[1]) / sigma, abs(r["vz"] - v_true[2]) / sigma_z]
            worst_sigma = max(worst_sigma, *errs)
            cov = r["covariance"]
            g = (check_eta and max(errs) < 6.0 and abs(r["altitude"] - alt) < 1e-9
                 and abs(r["fom"] - sigma) < 1e-12 * sigma
                 and abs(cov[0][0] - sigma ** 2) < 1e-9 * sigma ** 2 and abs(cov[1][1] - sigma ** 2) < 1e-9 * sigma ** 2
                 and abs(cov[2][2] - sigma_z ** 2) < 1e-9 * sigma_z ** 2
                 and all(cov[i][j] == 0 for i in range(3) for j in range(3) if i != j)
                 and all(abs(d["distance"] - rg) < 1e-9 and d["beam_valid"] for d, rg in zip(r["transducers"], ranges))
                 and all(abs(d["velocity"] - sum(a * v for a, v in zip(bd, v_true))) < 6.0 * sigma for d, bd in
                         zip(r["transducers"], beams_dvl)))
        else:
            g = (check_eta and r["vx"] == 0 and r["vy"] == 0 and r["vz"] == 0 and r["altitude"] == -1
                 and all(not d["beam_valid"] and d["distance"] == -1 for d in r["transducers"]))
        if not g and ok_geom:
            print(f"  geometry differs at t = {e['t']:.3f}: {r} (altitude here {alt}, v here {v_true})")
        ok_geom = ok_geom and g
    check(ok_types, "velocity reports: the B2 fields (+ tracking_mode), JSON types, 4 transducers, 3x3 covariance")
    check(ok_model, "velocity reports: every value equals the model's record of that ping (exact round trip)")
    check(ok_geom, f"velocity reports: geometry recomputed here (head velocity within 6 sigma, worst "
                   f"{worst_sigma:.2f}; altitude, beam ranges, covariance, fom)")
    check(ok_valid, "velocity_valid false exactly in the dvl_lost_lock window [0.8, 1.3) s")
    check(any(not r["velocity_valid"] for _, r in times) and any(r["velocity_valid"] for _, r in times),
          "both valid and lost-lock reports were received")
    # Disconnect.
    check(eofs >= 1 and refused >= 1 and connects >= 2,
          f"dvl_disconnect: connection closed ({eofs} EOF), connect() refused {refused} times, reconnected "
          f"({connects} connections)")
    check(not any(disc[0] <= t < disc[1] for t, _ in times), "no velocity report from inside the disconnect window")
    check(any(t >= disc[1] for t, _ in times), "velocity reports again after the disconnect window")
    # `time` = interval between consecutive reports; the rate law's interval (altitude ~4.7 m:
    # range mode 2, 5.73 Hz) while locked, 2 Hz while searching.
    ok_time, late = True, []
    for (t0, r0), (t1, r1) in zip(times, times[1:]):
        e1 = by_tov[r1["time_of_validity"]]
        if e1["time"] == 0 or t1 - t0 > 0.6:
            continue  # first report, or reports missed while disconnected
        ok_time = ok_time and abs(r1["time"] - (r1["time_of_validity"] - r0["time_of_validity"]) / 1000.0) < 0.002
        alt0 = by_tov[r0["time_of_validity"]]["altitude"]
        want = 1000.0 / (6.0 - (alt0 - 1.5) / 12.5) if r0["velocity_valid"] else 500.0
        ok_time = ok_time and r1["time"] >= want - 0.01  # never early; late by the probe's scheduling
        late.append(r1["time"] - want)
    late.sort()
    check(ok_time and late and late[len(late) // 2] < 20.0,
          f"`time` is the interval to the previous report, as the rate law sets it (median lateness "
          f"{late[len(late) // 2] if late else float('nan'):.2f} ms)")
    # position_local.
    ok_pos = all(set(p) == POSITION_KEYS and all(is_num(p[k]) for k in ("ts", "x", "y", "z", "std", "roll", "pitch", "yaw"))
                 and p["status"] == 0 and type(p["status"]) is int and p["format"] == "json_v3.3" for p in position)
    check(ok_pos, "position_local reports: the B2 fields, JSON types")
    drs = [(e["tov_us"], e["dr"], e["dr_std"]) for e in expected]
    yaw0 = euler(mat_mul(rot(*eta_at(expected[0]["t"])[3:]), r_bd))[2]
    ok_dr = True
    for p in position:
        before = [d for d in drs if d[0] <= p["ts"] * 1e6 + 1.0]
        if not before:
            continue
        tov, dr, dr_std = before[-1]  # the latest ping at or before this report
        ts = p["ts"] - start_us * 1e-6
        rr, pp, yy = euler(mat_mul(rot(*eta_at(ts)[3:]), r_bd))
        yaw_rel = math.degrees((yy - yaw0 + math.pi) % (2 * math.pi) - math.pi)
        ok = ([p["x"], p["y"], p["z"]] == dr and p["std"] == dr_std and abs(p["roll"] - math.degrees(rr)) < 1e-4
              and abs(p["pitch"] - math.degrees(pp)) < 1e-4 and abs(p["yaw"] - yaw_rel) < 1e-4)
        if not ok and ok_dr:
            print(f"  position_local {p} (last ping dr {dr}, attitude here {math.degrees(rr)}, {math.degrees(pp)}, "
                  f"{yaw_rel})")
        ok_dr = ok_dr and ok
    check(ok_dr, "position_local: the dead-reckoned position of the latest report, the DVL's attitude (yaw from reset)")
    # On the 5 Hz grid from the start (absolute deadlines), late only by the probe's scheduling.
    lat = []
    for p in position:
        rel = p["ts"] - start_us * 1e-6
        lat.append(rel - 0.2 * math.floor((rel + 1e-4) / 0.2))
    lat.sort()
    check(lat and all(-1e-4 <= x < 0.1 for x in lat) and lat[len(lat) // 2] < 0.02,
          f"position_local on a 5 Hz grid (median lateness {lat[len(lat) // 2] * 1e3 if lat else float('nan'):.2f} ms)")
    print(f"{len(failures)} failed" if failures else "all passed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
