#!/usr/bin/env python3
"""An independent A50 JSON server for test_a50_python_peer.cpp.

Plays the Water Linked DVL A50's TCP server (hal/dvl/PROTOCOL.md, "Network", [WLJ]): listens
on 127.0.0.1 (ephemeral port, printed as "PORT <n>"), accepts one client and writes reports
with Python's own json and socket modules, one per line ending "\\r\\n", each in random
pieces. Lock step with the C++ test over stdin/stdout: before sending message k the script
prints what the backend must make of it, then waits for one byte on stdin.

  EXPECT velocity <valid 0|1> <vx> <vy> <vz> <fom> <altitude> <status> <tov> <tot> <c0..c8>
  EXPECT position <x> <y> <z> <std> <roll> <pitch> <yaw> <status>
  EXPECT rejected <reason>        (NaN literal -> syntax; |v| too large -> velocity_range)
  EXPECT ignored                  (a command response)
  END
Numbers are printed with repr() (round-trip exact) after rounding to 6 decimals, as the
DVL writes them.
"""
import argparse
import json
import random
import socket
import sys


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--count", type=int, default=200)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    rng = random.Random(args.seed)

    srv = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    srv.bind(("127.0.0.1", 0))
    srv.listen(1)
    print("PORT %d" % srv.getsockname()[1], flush=True)
    srv.settimeout(30)
    conn, _ = srv.accept()

    tov = 1_700_000_000_000_000  # Unix us
    for k in range(args.count):
        tov += rng.randint(60_000, 500_000)  # 2..15 Hz
        tot = tov + rng.randint(1_000, 200_000)
        r6 = lambda x: round(x, 6)
        choice = rng.random()
        expect = None
        if choice < 0.6 or choice >= 0.9:
            valid = choice < 0.55 or choice >= 0.95
            v = [r6(rng.uniform(-2.0, 2.0)) for _ in range(3)]
            cov = [[r6(rng.uniform(-1e-4, 1e-4)) for _ in range(3)] for _ in range(3)]
            for i in range(3):
                cov[i][i] = r6(rng.uniform(0.0, 1e-3))
            alt = r6(rng.uniform(0.05, 50.0)) if valid else -1
            fom = r6(rng.uniform(0.0, 0.5))
            status = rng.randint(0, 1)
            msg = {
                "time": r6(rng.uniform(60.0, 500.0)), "vx": v[0], "vy": v[1], "vz": v[2], "fom": fom,
                "covariance": cov, "altitude": alt,
                "transducers": [{"id": i, "velocity": r6(rng.uniform(-1, 1)), "distance": r6(rng.uniform(0, 50)),
                                 "rssi": r6(rng.uniform(-120, -30)), "nsd": r6(rng.uniform(-100, -90)),
                                 "beam_valid": valid} for i in range(4)],
                "velocity_valid": valid, "status": status, "time_of_validity": tov,
                "time_of_transmission": tot, "format": "json_v3.3", "type": "velocity",
            }
            if choice >= 0.97:  # NaN: Python writes the non-standard literal
                msg["vy"] = float("nan")
                expect = "rejected syntax"
            elif valid and choice < 0.05:
                msg["vx"] = 7.5
                expect = "rejected velocity_range"
            else:
                flat = [c for row in cov for c in row]
                expect = "velocity %d %s %s %s %s %s %d %d %d %s" % (
                    1 if valid else 0, repr(v[0]), repr(v[1]), repr(v[2]), repr(fom), repr(float(alt)),
                    status, tov, tot, " ".join(repr(c) for c in flat))
        elif choice < 0.85:
            p = [r6(rng.uniform(-100, 100)) for _ in range(3)]
            std = r6(rng.uniform(0, 2))
            rpy = [r6(rng.uniform(-180, 180)) for _ in range(3)]
            status = rng.randint(0, 1)
            msg = {"ts": tov / 1e6, "x": p[0], "y": p[1], "z": p[2], "std": std, "roll": rpy[0],
                   "pitch": rpy[1], "yaw": rpy[2], "type": "position_local", "status": status,
                   "format": "json_v3.3"}
            expect = "position %s %s %s %s %s %s %s %d" % (
                repr(p[0]), repr(p[1]), repr(p[2]), repr(std), repr(rpy[0]), repr(rpy[1]), repr(rpy[2]), status)
        else:
            msg = {"response_to": "get_config", "success": True, "error_message": "",
                   "result": {"speed_of_sound": 1475, "mounting_rotation_offset": 0},
                   "format": "json_v3.3", "type": "response"}
            expect = "ignored"
        data = (json.dumps(msg) + "\r\n").encode()
        print("EXPECT %d %s" % (len(data), expect), flush=True)
        if sys.stdin.read(1) == "":
            return 1
        i = 0
        while i < len(data):
            n = rng.randint(1, 300)
            conn.sendall(data[i:i + n])
            i += n
    print("END", flush=True)
    sys.stdin.read(1)
    conn.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
