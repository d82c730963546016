#!/usr/bin/env python3
"""The simulated MRU's telegrams parsed by an independent implementation, pynmea2.

  psxn_pynmea2.py [EMULATOR ARGS...] HIL_PSXN_DUMP

Runs the helper (tests/hil/hil_psxn_dump.cpp: the exact bytes rov_sim hil writes to the pty
for a few plant states) and checks each $PSXN,24 / $PSXN,23 pair with pynmea2: the
checksum verifies (pynmea2.parse raises on a mismatch), the order is 24 then 23, the line
ends are CR LF, every field has two decimals, and the values are the plant state in the
sensor's conventions, computed here independently: roll = phi, pitch = theta, heading =
psi mod 360, heave = z - z0, rates = p, q, r [deg/s], vertical velocity = z-dot (positive
down). One flipped checksum digit must make pynmea2 refuse the sentence.
Exit 0 pass, 1 fail, 77 skip (pynmea2 missing). PASS/FAIL lines.
"""
import math
import re
import subprocess
import sys

try:
    import pynmea2
except ImportError:
    print("SKIP: pynmea2 is not importable by this python")
    sys.exit(77)

failures = []


def check(cond, what):
    print(("PASS: " if cond else "FAIL: ") + what, flush=True)
    if not cond:
        failures.append(what)
    return cond


def expected(st):
    x, y, z, phi, th, psi, u, v, w, p, q, r, z0 = st
    zdot = -math.sin(th) * u + math.cos(th) * math.sin(phi) * v + math.cos(th) * math.cos(phi) * w
    d = math.degrees
    return {"roll": d(phi), "pitch": d(th), "head": d(psi) % 360.0, "heave": z - z0,
            "roll_rate": d(p), "pitch_rate": d(q), "yaw_rate": d(r), "vertical_vel": zdot}


def main():
    raw = subprocess.run(sys.argv[1:], check=True, stdout=subprocess.PIPE).stdout.decode("ascii")
    blocks = raw.split("STATE ")[1:]
    check(len(blocks) == 5, f"{len(blocks)} plant states from the helper")
    for b in blocks:
        head, rest = b.split("\n", 1)
        st = [float(t) for t in head.split()]
        exp = expected(st)
        check(rest.endswith("\r\n") and rest.count("\r\n") == 2, "two sentences, each ending in CR LF")
        lines = rest.split("\r\n")[:2]
        msgs = []
        for ln in lines:
            try:
                msgs.append(pynmea2.parse(ln))
            except pynmea2.ParseError as e:
                check(False, f"pynmea2 parses {ln!r} ({e})")
                msgs.append(None)
        if None in msgs:
            continue
        m24, m23 = msgs
        check(type(m24).__name__ == "SXN24" and type(m23).__name__ == "SXN23",
              f"pynmea2 reads $PSXN,24 then $PSXN,23 ({type(m24).__name__}, {type(m23).__name__}), checksums valid")
        check(all(re.fullmatch(r"-?\d+\.\d\d", f) for m in msgs for f in m.data[2:]),
              f"two decimals in every field: {lines}")
        got = {k: float(getattr(m23, k)) for k in ("roll", "pitch", "head", "heave")}
        got.update({k: float(getattr(m24, k)) for k in ("roll_rate", "pitch_rate", "yaw_rate", "vertical_vel")})
        bad = {k: (got[k], round(exp[k], 4)) for k in exp
               if abs(got[k] - exp[k]) > 0.005 + 1e-9 and not (k == "head" and abs(abs(got[k] - exp[k]) - 360) < 0.006)}
        check(not bad and 0.0 <= got["head"] < 360.0,
              f"fields = the plant state in Seatex conventions within 0.005 (rounding) {got}" + (f" BAD {bad}" if bad else ""))
    # A corrupted checksum must be refused by pynmea2 (so the checks above can fail).
    first = raw.split("STATE ")[1].split("\n", 1)[1].split("\r\n")[1]
    star = first.rindex("*")
    digit = first[star + 1]
    corrupt = first[:star + 1] + ("0" if digit != "0" else "1") + first[star + 2:]
    try:
        pynmea2.parse(corrupt)
        refused = False
    except pynmea2.ChecksumError:
        refused = True
    check(refused, f"pynmea2 refuses a flipped checksum digit ({corrupt!r})")
    print(f"{'FAILED: ' + '; '.join(failures) if failures else 'all checks passed'}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
