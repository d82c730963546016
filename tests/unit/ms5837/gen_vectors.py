#!/usr/bin/env python3
"""Expected values for the MS5837-30BA tests, from an independent implementation.

Written from the formulas in hal/ms5837/DATASHEET.md (the datasheet's [DS]
first- and second-order compensation of the 30BA and its CRC-4), not from the C++ code:

  - CRC-4: polynomial long division over Python integers, CRC = W(x) * x^12 mod (x^4 + x + 1),
    W = the 112 PROM bits with C0[15:12] cleared; cross-checked below against a transcription
    of the datasheet's 16-bit-register routine (7 words + a zero word, feedback 0x3000).
  - Compensation: Python's unbounded integers, so nothing can overflow, and `//` (floor
    division), which is what the datasheet's worked example uses (TEMP 1981, not the 1982 of
    C truncation; DATASHEET.md, "Compensation (30BA)").

Usage:
  gen_vectors.py                 print the generated C++ block
  gen_vectors.py --check FILE    exit 1 unless FILE holds exactly this block between the
                                 BEGIN/END marker lines (the ctest ms5837_vectors_up_to_date)
"""
import random
import sys

BEGIN = "// BEGIN gen_vectors.py (do not edit by hand)"
END = "// END gen_vectors.py"

POLY = 0b10011  # x^4 + x + 1


def crc4_poly(words):
    w = list(words)
    w[0] &= 0x0FFF
    m = 0
    for x in w:
        m = (m << 16) | x
    m <<= 12
    while m.bit_length() >= 5:
        m ^= POLY << (m.bit_length() - 5)
    return m


def crc4_register(words):
    """The datasheet's routine, transcribed: only used to confirm crc4_poly."""
    n = list(words) + [0]
    n[0] &= 0x0FFF
    rem = 0
    for cnt in range(16):
        rem ^= (n[cnt >> 1] & 0xFF) if cnt % 2 else (n[cnt >> 1] >> 8)
        for _ in range(8):
            rem = (((rem << 1) ^ 0x3000) if rem & 0x8000 else (rem << 1)) & 0xFFFF
    return (rem >> 12) & 0xF


def with_crc(words):
    w = list(words)
    w[0] = (w[0] & 0x0FFF) | (crc4_poly(w) << 12)
    return w


def compensate(c, d1, d2):
    dT = d2 - c[5] * 2**8
    temp = 2000 + dT * c[6] // 2**23
    off = c[2] * 2**16 + c[4] * dT // 2**7
    sens = c[1] * 2**15 + c[3] * dT // 2**8
    p1 = (d1 * sens // 2**21 - off) // 2**13
    if temp < 2000:
        ti = 3 * dT * dT // 2**33
        offi = 3 * (temp - 2000) ** 2 // 2
        sensi = 5 * (temp - 2000) ** 2 // 2**3
        if temp < -1500:
            offi += 7 * (temp + 1500) ** 2
            sensi += 4 * (temp + 1500) ** 2
    else:
        ti = 2 * dT * dT // 2**37
        offi = (temp - 2000) ** 2 // 2**4
        sensi = 0
    temp2 = temp - ti
    p2 = (d1 * (sens - sensi) // 2**21 - (off - offi)) // 2**13
    for v in (dT, temp, off, sens, p1, ti, offi, sensi, temp2, p2):
        assert -(2**63) <= v < 2**63
    return [dT, temp, off, sens, p1, ti, offi, sensi, temp2, p2]


# Datasheet PROM (REV C2 p.11, DATASHEET.md "Golden vectors") with C0 = product version 0x1A << 5 (REV C2 p.9) and the
# CRC nibble computed here: the datasheet gives no C0.
DATASHEET = with_crc([0x1A << 5, 34982, 36352, 20328, 22354, 26646, 26146])
# A second, arbitrary PROM (values made up, within 16 bits) and edge PROMs.
OTHER = with_crc([0x0123, 46372, 43981, 29059, 27842, 31553, 28165])
ALL_FF = [0xFFFF] * 7

PROMS = [
    ("datasheet", DATASHEET),
    ("other", OTHER),
    ("all_zero", [0] * 7),  # CRC of zeros is 0: the CRC alone does not catch a dead bus
    ("all_ones", ALL_FF),
]

COMP = [
    # name, PROM, D1, D2. Branch noted for each; the values are whatever compensate() gives.
    ("datasheet_vector", DATASHEET, 4958179, 6815414),  # REV C2 p.11: TEMP 1981, P 39998 (low branch)
    ("high_31c", DATASHEET, 4958179, 7200000),  # TEMP >= 2000
    ("high_boundary_2000", DATASHEET, 4958179, 6821376),  # dT = 0: TEMP = 2000 exactly, high branch
    ("low_boundary_1999", DATASHEET, 4958179, 6821375),  # dT = -1: floor gives 1999 (truncation: 2000)
    ("low_minus_5c", DATASHEET, 4500000, 6000000),  # -1500 <= TEMP < 2000 with Ti != 0
    ("low_boundary_minus1500", DATASHEET, 4500000, 6821376 - 1122930),  # TEMP = -1500 (the lowest dT giving it): not very low
    ("very_low_boundary", DATASHEET, 4500000, 6821376 - 1122931),  # TEMP = -1501 (dT one lower): very-low branch
    ("very_low_minus21c", DATASHEET, 4300000, 5500000),  # TEMP < -1500
    ("deep_10bar", DATASHEET, 6500000, 6900000),  # high pressure, warm
    ("extreme_max", ALL_FF, 0xFFFFFF, 0xFFFFFF),  # largest inputs: no overflow in 64 bits
    ("extreme_min_d", ALL_FF, 1, 1),  # most negative dT
]


def block():
    out = [BEGIN]
    out.append("// PROMs: name, C0..C6 (C0 with the CRC nibble), crc4")
    out.append("const PromVector kPromVectors[] = {")
    for name, w in PROMS:
        ws = ", ".join("0x%04X" % x for x in w)
        out.append('    {"%s", {%s}, %d},' % (name, ws, crc4_poly(w)))
    out.append("};")
    out.append("// Compensation: name, C0..C6, D1, D2, dT, TEMP, OFF, SENS, P1, Ti, OFFi, SENSi, TEMP2, P2")
    out.append("const CompVector kCompVectors[] = {")
    for name, w, d1, d2 in COMP:
        ws = ", ".join("0x%04X" % x for x in w)
        vals = ", ".join("%d" % v for v in compensate(w, d1, d2))
        out.append('    {"%s", {%s}, %d, %d, {%s}},' % (name, ws, d1, d2, vals))
    out.append("};")
    out.append(END)
    return "\n".join(out) + "\n"


def self_check():
    rng = random.Random(5837)
    for _ in range(2000):
        w = [rng.randrange(65536) for _ in range(7)]
        assert crc4_poly(w) == crc4_register(w)
    c = [0, 34982, 36352, 20328, 22354, 26646, 26146]
    r = compensate(c, 4958179, 6815414)
    assert r[0] == -5962 and r[1] == 1981 and r[3] == 1145816755 and r[9] == 39998, r  # DATASHEET.md / [DS]


def main(argv):
    self_check()
    text = block()
    if len(argv) == 3 and argv[1] == "--check":
        src = open(argv[2], encoding="utf-8").read()
        try:
            start = src.index(BEGIN)
            stop = src.index(END, start) + len(END) + 1
        except ValueError:
            print("markers not found in %s" % argv[2])
            return 1
        if src[start:stop] != text:
            print("%s: generated block differs; regenerate with gen_vectors.py" % argv[2])
            print(text)
            return 1
        print("vectors up to date")
        return 0
    if len(argv) != 1:
        print(__doc__)
        return 2
    sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
