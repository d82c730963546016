#!/usr/bin/env python3
"""Generates dronecan_vectors.inc: DroneCAN test vectors produced by the independent `dronecan`
PyPI package (the reference DroneCAN stack in Python, with its own DSDL definitions).

  python3 gen_vectors.py                      # rewrite the checked-in dronecan_vectors.inc
  python3 gen_vectors.py --output X --check Y # write X, exit 1 (with a diff) if it differs from Y

Exit code 77 (ctest SKIP_RETURN_CODE) when `import dronecan` fails. The output is deterministic:
fixed inputs plus a seeded PRNG, no versions or dates.
"""
import argparse
import difflib
import math
import os
import random
import struct
import sys
from fractions import Fraction

SKIP = 77

try:
    import dronecan
    from dronecan import transport
except Exception as exc:  # noqa: BLE001 - any import failure means "cannot generate"
    print(f"SKIP: cannot import the dronecan Python package ({exc}); install it with `pip install dronecan`")
    sys.exit(SKIP)

RawCommand = dronecan.uavcan.equipment.esc.RawCommand
EscStatus = dronecan.uavcan.equipment.esc.Status
NodeStatus = dronecan.uavcan.protocol.NodeStatus


def f32_bits(x):
    return struct.unpack("<I", struct.pack("<f", x))[0]


def f32_from_bits(b):
    return struct.unpack("<f", struct.pack("<I", b))[0]


def to_frames(msg, node_id, transfer_id, priority):
    t = transport.Transfer(transfer_id=transfer_id, source_node_id=node_id, payload=msg, transfer_priority=priority)
    return t.to_frames()


def from_frames(frames):
    t = transport.Transfer()
    t.from_frames(frames)  # checks tail bytes and, for multi-frame transfers, the CRC
    return t.payload


def c_frame(f):
    data = ", ".join(f"0x{b:02X}" for b in f.bytes)
    return f"{{0x{f.message_id:08X}U, {len(f.bytes)}, {{{data}}}}}"


def c_frames(frames):
    return "{" + ", ".join(c_frame(f) for f in frames) + "}"


def c_str(s):
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'


# ---- float16 -------------------------------------------------------------------------------------

def ieee_half(x):
    """IEEE 754 round-to-nearest-even, overflow to inf; NaN -> 0x7FFF | sign (the DroneCAN convention)."""
    sign = 0x8000 if math.copysign(1.0, x) < 0 else 0
    if math.isnan(x):
        return 0x7FFF | sign
    try:
        return struct.unpack("<H", struct.pack("<e", x))[0]
    except OverflowError:
        return 0x7C00 | sign


def half_value(h):
    e, m = (h >> 10) & 0x1F, h & 0x3FF
    v = Fraction(m, 1 << 24) if e == 0 else Fraction(1024 + m, 1024) * Fraction(2) ** (e - 15)
    return -v if h & 0x8000 else v


def is_tie(x):
    """True when finite x lies exactly halfway between two adjacent finite halves (or 65504 and 65536)."""
    if math.isnan(x) or math.isinf(x) or abs(x) >= 65536.0:
        return False
    h = ieee_half(abs(x))
    fx = Fraction(abs(x))
    lo = h if half_value(h) <= fx else h - 1
    hi_v = Fraction(65536) if lo == 0x7BFF else half_value(lo + 1)
    return fx - half_value(lo) == hi_v - fx


def float16_vectors():
    inputs = [0.0, -0.0, math.inf, -math.inf, math.nan, -math.nan, 1.0, -1.0, 0.5, 2.0, 0.1, 1.0 / 3.0, math.pi,
              -2.5, 100.0, 16.8, 300.15, 273.15, 65504.0, -65504.0, 65505.0, 65519.0, 65520.0, -65520.0, 65536.0,
              1e10, 3.4028234663852886e38, 2.0 ** -14, -(2.0 ** -14), 2.0 ** -14 - 2.0 ** -24, 2.0 ** -24,
              -(2.0 ** -24), 2.0 ** -25, 2.0 ** -25 + 2.0 ** -48, 3 * 2.0 ** -25, 5 * 2.0 ** -25, 1e-8, 1.4e-45,
              6.1e-5, 6.1035e-5, 1 + 2.0 ** -11, 1 + 3 * 2.0 ** -11, 1 + 2.0 ** -11 + 2.0 ** -23, 2049.0, 2051.0,
              -2049.0, 4097.0, 0.0001, 12.34, -12.34]
    rng = random.Random(0x1034)
    bits = [f32_bits(x) for x in inputs]
    for _ in range(80):  # random f32 patterns across the half range: exponents 95..150
        e = rng.randint(95, 150)
        bits.append((rng.getrandbits(1) << 31) | (e << 23) | rng.getrandbits(23))
    rows = []
    for b in bits:
        x = f32_from_bits(b)
        rows.append((b, ieee_half(x), transport.f16_from_f32(x) & 0xFFFF, is_tie(x), repr(x)))
    return rows


def half_to_float_vectors():
    hs = sorted(set(list(range(0, 0x10000, 61)) + [0x0000, 0x0001, 0x03FF, 0x0400, 0x3C00, 0x7BFF, 0x7C00, 0x7C01,
                                                     0x7E00, 0x7FFF, 0x8000, 0x8001, 0xFBFF, 0xFC00, 0xFFFF]))
    return [(h, f32_bits(transport.f32_from_f16(h))) for h in hs]


# ---- messages ------------------------------------------------------------------------------------

def raw_command_cases():
    cases = [
        ("doc_single_frame", [2000, -2000, 0, 8191], 7, 10, 3),
        ("doc_three_frames", [2000, -2000, 0, 8191, -8192, 1, -1, 4096], 7, 10, 3),
        ("one_zero", [0], 0, 1, 0),
        ("one_max", [8191], 31, 127, 31),
        ("one_min", [-8192], 7, 64, 17),
        ("two", [1, -1], 7, 10, 4),
        ("three", [100, 200, 300], 7, 10, 5),
        ("four_extremes", [8191, -8192, 8191, -8192], 7, 10, 6),
        ("five", [1, 2, 3, 4, 5], 7, 11, 7),
        ("six", [-1, -2, -3, -4, -5, -6], 7, 12, 8),
        ("seven", [8191, 0, -8192, 0, 8191, 0, -8192], 7, 13, 9),
        ("eight_extremes", [8191, -8192] * 4, 7, 14, 31),
        ("clamp_four", [9000, -9000, 100000, -100000], 7, 10, 0),
        ("clamp_eight", [8192, -8193, 2 ** 31 - 1, -(2 ** 31), 0, 0, 0, 0], 7, 10, 1),
        ("twelve", list(range(-6000, 6000, 1000)), 7, 10, 2),
        ("twenty_max_len", [(-1) ** i * (i * 431) for i in range(20)], 7, 10, 30),
    ]
    rng = random.Random(1030)
    for i in range(24):
        n = rng.randint(1, 8)
        cmd = [rng.randint(-8192, 8191) for _ in range(n)]
        cases.append((f"random_{i}", cmd, rng.randint(0, 31), rng.randint(1, 127), rng.randint(0, 31)))
    return cases


def node_status_cases():
    cases = [
        ("zeros", (0, 0, 0, 0, 0), 16, 10, 0),
        ("ones", (1, 1, 1, 1, 1), 16, 10, 1),
        ("all_max", (0xFFFFFFFF, 3, 7, 7, 0xFFFF), 31, 127, 31),
        ("operational_vendor", (123456, 0, 0, 0, 0xBEEF), 24, 20, 7),
        ("error_update", (42, 2, 3, 5, 0x1234), 0, 1, 12),
        ("saturating", (10, 5, 9, 8, 0), 16, 10, 2),
    ]
    rng = random.Random(341)
    for i in range(8):
        v = (rng.getrandbits(32), rng.randint(0, 3), rng.choice([0, 1, 2, 3, 7]), rng.randint(0, 7),
             rng.getrandbits(16))
        cases.append((f"random_{i}", v, rng.randint(0, 31), rng.randint(1, 127), rng.randint(0, 31)))
    return cases


NAN = math.nan
INF = math.inf


def esc_status_cases():
    # (name, (error_count, voltage, current, temperature, rpm, power_rating_pct, esc_index), prio, node, tid)
    cases = [
        ("typical", (0, 16.1, 3.2, 300.15, 1500, 45, 3), 16, 20, 0),
        ("zeros", (0, 0.0, 0.0, 0.0, 0, 0, 0), 16, 21, 1),
        ("unknown_nan", (7, NAN, NAN, NAN, 0, 0, 1), 16, 22, 2),
        ("negative_nan", (7, -NAN, 1.0, -NAN, 0, 0, 1), 16, 22, 3),
        ("regen_reverse", (1, 14.8, -12.5, 290.0, -3200, 80, 7), 16, 23, 4),
        ("max_finite", (0xFFFFFFFF, 65504.0, -65504.0, 65504.0, 131071, 127, 31), 31, 127, 31),
        ("saturate_finite", (2, 65519.0, -1e6, 1e30, -131072, 127, 31), 0, 1, 5),
        ("infinities", (3, INF, -INF, INF, 0, 0, 0), 16, 24, 6),
        ("subnormal_and_tiny", (4, 2.0 ** -24, -(2.0 ** -24), 1e-8, 1, 1, 1), 16, 25, 7),
        ("negative_zero", (5, -0.0, -0.0, 0.0, -1, 0, 0), 16, 26, 8),
        ("smallest_normal", (6, 2.0 ** -14, 6.1e-5, -(2.0 ** -14), 100, 10, 2), 16, 27, 9),
        ("half_ties", (8, 1 + 2.0 ** -11, 2049.0, 3 * 2.0 ** -25, 0, 0, 0), 16, 28, 10),
        ("saturate_ints", (9, 12.0, 1.0, 300.0, 200000, 200, 40), 16, 29, 11),
        ("saturate_ints_negative", (9, 12.0, 1.0, 300.0, -200000, 0, 0), 16, 29, 12),
    ]
    rng = random.Random(1034)
    for i in range(10):
        v = (rng.getrandbits(32), round(rng.uniform(10.0, 30.0), 3), round(rng.uniform(-40.0, 80.0), 3),
             round(rng.uniform(270.0, 370.0), 2), rng.randint(-131072, 131071), rng.randint(0, 127),
             rng.randint(0, 31))
        cases.append((f"random_{i}", v, rng.randint(0, 31), rng.randint(1, 127), rng.randint(0, 31)))
    return cases


def field_bits(msg, name):
    return int(msg._fields[name]._bits, 2)  # the raw bits the dronecan package serialized


def our_status_half(x):
    """What this project's encoder writes for a saturated float16: finite clamped to +-65504, inf/NaN kept."""
    if math.isfinite(x):
        x = max(-65504.0, min(65504.0, x))
    return ieee_half(x)


def generate():
    out = []
    w = out.append
    w("// Generated by tests/unit/dronecan/gen_vectors.py with the dronecan Python package. Do not edit;")
    w("// regenerate with: python3 tests/unit/dronecan/gen_vectors.py")
    w("// clang-format off")
    w("")

    w("inline const CrcSeedVector kCrcSeedVectors[] = {")
    for name, cls in (("RawCommand", RawCommand), ("Status", EscStatus), ("NodeStatus", NodeStatus)):
        t = dronecan.get_dronecan_data_type(cls())
        w(f"    {{{c_str(name)}, {t.default_dtid}, 0x{t.get_data_type_signature():016X}ULL, 0x{t.base_crc:04X}}},")
    w("};")
    w("")

    w("// f32 bits of the input, IEEE round-to-nearest-even half (NaN -> 0x7FFF|sign), the dronecan")
    w("// package's half (libuavcan's algorithm), and whether the input is an exact tie.")
    w("inline const Float16Vector kFloat16Vectors[] = {")
    for b, ieee, dc, tie, text in float16_vectors():
        w(f"    {{0x{b:08X}U, 0x{ieee:04X}, 0x{dc:04X}, {'true' if tie else 'false'}}},  // {text}")
    w("};")
    w("")

    w("// half bits -> f32 bits of dronecan.transport.f32_from_f16")
    w("inline const HalfToFloatVector kHalfToFloatVectors[] = {")
    rows = half_to_float_vectors()
    for i in range(0, len(rows), 4):
        w("    " + " ".join(f"{{0x{h:04X}, 0x{f:08X}U}}," for h, f in rows[i:i + 4]))
    w("};")
    w("")

    w("inline const RawCommandVector kRawCommandVectors[] = {")
    for name, cmd, prio, node, tid in raw_command_cases():
        msg = RawCommand(cmd=cmd)
        frames = to_frames(msg, node, tid, prio)
        decoded = list(from_frames(frames).cmd)
        w(f"    {{{c_str(name)}, {prio}, {node}, {tid}, {len(cmd)},")
        w(f"     {{{', '.join(str(c) for c in cmd)}}},")
        w(f"     {{{', '.join(str(c) for c in decoded)}}},")
        w(f"     {len(frames)}, {c_frames(frames)}}},")
    w("};")
    w("")

    w("inline const NodeStatusVector kNodeStatusVectors[] = {")
    for name, v, prio, node, tid in node_status_cases():
        msg = NodeStatus(uptime_sec=v[0], health=v[1], mode=v[2], sub_mode=v[3], vendor_specific_status_code=v[4])
        frames = to_frames(msg, node, tid, prio)
        assert len(frames) == 1
        d = from_frames(frames)
        dec = (d.uptime_sec, d.health, d.mode, d.sub_mode, d.vendor_specific_status_code)
        w(f"    {{{c_str(name)}, {prio}, {node}, {tid}, {{{v[0]}U, {v[1]}, {v[2]}, {v[3]}, {v[4]}}},")
        w(f"     {{{dec[0]}U, {dec[1]}, {dec[2]}, {dec[3]}, {dec[4]}}}, {c_frame(frames[0])}}},")
    w("};")
    w("")

    w("// Inputs as given to dronecan (floats as f32 bits), the values dronecan decodes back from its own")
    w("// frames, and whether this project's saturated-float16 rule gives the same bits as dronecan's for")
    w("// the inputs (false for exact ties and infinities, where the two conventions differ).")
    w("inline const EscStatusVector kEscStatusVectors[] = {")
    for name, v, prio, node, tid in esc_status_cases():
        msg = EscStatus(error_count=v[0], voltage=v[1], current=v[2], temperature=v[3], rpm=v[4],
                        power_rating_pct=v[5], esc_index=v[6])
        frames = to_frames(msg, node, tid, prio)
        d = from_frames(frames)
        agrees = all(field_bits(msg, f) == our_status_half(f32_from_bits(f32_bits(x)))
                     for f, x in (("voltage", v[1]), ("current", v[2]), ("temperature", v[3])))
        fin = ", ".join(f"0x{f32_bits(x):08X}U" for x in v[1:4])
        fdec = ", ".join(f"0x{f32_bits(x):08X}U" for x in (d.voltage, d.current, d.temperature))
        w(f"    {{{c_str(name)}, {prio}, {node}, {tid},")
        w(f"     {{{v[0]}U, {fin}, {v[4]}, {v[5]}, {v[6]}}},")
        w(f"     {{{d.error_count}U, {fdec}, {d.rpm}, {d.power_rating_pct}, {d.esc_index}}},")
        w(f"     {'true' if agrees else 'false'}, {len(frames)}, {c_frames(frames)}}},")
    w("};")
    w("")
    w("// clang-format on")
    return "\n".join(out) + "\n"


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--output", default=os.path.join(here, "dronecan_vectors.inc"))
    ap.add_argument("--check", help="compare the generated file with this one; exit 1 on any difference")
    args = ap.parse_args()
    text = generate()
    with open(args.output, "w", encoding="utf-8", newline="\n") as f:
        f.write(text)
    print(f"wrote {args.output} (dronecan {getattr(dronecan, '__version__', '?')})")
    if args.check:
        with open(args.check, encoding="utf-8") as f:
            ref = f.read()
        if ref != text:
            sys.stdout.writelines(difflib.unified_diff(ref.splitlines(True), text.splitlines(True), args.check,
                                                       args.output))
            print(f"FAIL: {args.check} is out of date with the dronecan package; regenerate it")
            return 1
        print(f"OK: {args.check} matches the dronecan package")
    return 0


if __name__ == "__main__":
    sys.exit(main())
