#!/usr/bin/python3
"""Builds $PSXN test vectors with the independent pynmea2 library (Debian python3-nmea2).

Every sentence is assembled and checksummed by pynmea2 (ProprietarySentence.render), then
parsed back by pynmea2.parse(check=True); the expected field values written out are the
ones pynmea2 parsed, so the C++ parser is checked against another implementation rather
than against itself. Output: a C++ initializer list (nmea_vectors.inc) included by
test_psxn_vectors.cpp. Deterministic: a fixed seed, only random.Random.random() is used.

Usage:
  /usr/bin/python3 gen_vectors.py OUT.inc               write the vectors
  /usr/bin/python3 gen_vectors.py --check REF.inc OUT.inc
                                                        write OUT.inc and diff it with REF.inc
Exit codes: 0 ok, 1 mismatch or self-check failure, 77 pynmea2 not importable (ctest skip).
"""

import difflib
import math
import random
import re
import sys

try:
    import pynmea2
    from pynmea2.types.proprietary import sxn
except ImportError as e:  # pragma: no cover - exercised on machines without python3-nmea2
    print("pynmea2 not importable (%s): install python3-nmea2; skipping" % e)
    sys.exit(77)

SEED = 20240613
MAX_SENTENCE = 82  # NMEA 0183, including '$' and CR LF

# Documented ranges (hal/mru/PROTOCOL.md, "Value ranges", and the parser's Limits), wire units.
ATTITUDE_LIMITS = [  # (min, max, max_inclusive)
    (-180.0, 180.0, True),   # roll [deg]
    (-90.0, 90.0, True),     # pitch [deg]
    (0.0, 360.0, False),     # heading [deg], [0, 360)
    (-100.0, 100.0, True),   # heave [m]
]
RATE_LIMITS = [
    (-1000.0, 1000.0, True),  # roll rate [deg/s]
    (-1000.0, 1000.0, True),  # pitch rate [deg/s]
    (-1000.0, 1000.0, True),  # yaw rate [deg/s]
    (-100.0, 100.0, True),    # vertical velocity [m/s] (parser's own bound)
]
# The parser's number grammar: sign, digits, one optional point; no exponent, no spaces.
DECIMAL_RE = re.compile(r'^[+-]?(\d+\.?\d*|\.\d+)$')

ATTITUDE_ATTRS = ('roll', 'pitch', 'head', 'heave')
RATE_ATTRS = ('roll_rate', 'pitch_rate', 'yaw_rate', 'vertical_vel')
QUALITY_ATTRS = ('horiz_qual', 'hgt_qual', 'head_qual', 'rp_qual')


def in_range(v, lim):
    lo, hi, hi_incl = lim
    if not math.isfinite(v) or v < lo:
        return False
    return v <= hi if hi_incl else v < hi


def fmt(rng, v):
    """Formats v the way a sender might: mostly Seatex's d.dd, sometimes other shapes."""
    r = rng.random()
    if r < 0.55:
        return '%.2f' % v
    if r < 0.65:
        return '%.0f' % v
    if r < 0.75:
        return '%.3f' % v
    if r < 0.82:
        return '%.6f' % v
    if r < 0.87:
        s = '%.2f' % v  # explicit plus sign
        return s if s.startswith('-') else '+' + s
    if r < 0.92:
        s = '%.1f' % v  # no leading zero: ".5", "-.5"
        return re.sub(r'^(-?)0\.', r'\1.', s)
    if r < 0.96:
        return '%d.' % int(v) if v >= 0 else '-%d.' % int(-v)  # trailing point
    return '%.9f' % v


def rand_in(rng, lo, hi):
    return lo + (hi - lo) * rng.random()


class Builder:
    def __init__(self):
        self.entries = []  # C++ initializer lines

    def add(self, msg_type, fields, lower_hex=False):
        msg = sxn.SXN('SXN', [''] + [msg_type] + list(fields))
        text = msg.render()  # '$PSXN,...*HH', checksum computed by pynmea2
        if lower_hex:
            text = text[:-2] + text[-2:].lower()
        if len(text) + 2 > MAX_SENTENCE:
            raise SystemExit('generated sentence too long: %s' % text)
        parsed = pynmea2.parse(text, check=True)  # round trip through pynmea2's parser
        expected_class = {'20': sxn.SXN20, '23': sxn.SXN23, '24': sxn.SXN24}[msg_type]
        if type(parsed) is not expected_class:
            raise SystemExit('pynmea2 parsed %s as %s' % (text, type(parsed).__name__))

        values, valid = [], []
        if msg_type == '20':
            for i, attr in enumerate(QUALITY_ATTRS):
                q = getattr(parsed, attr)
                values.append(float(q) if isinstance(q, int) else -1.0)
                valid.append(isinstance(q, int))
        else:
            attrs = ATTITUDE_ATTRS if msg_type == '23' else RATE_ATTRS
            limits = ATTITUDE_LIMITS if msg_type == '23' else RATE_LIMITS
            for i, attr in enumerate(attrs):
                v = getattr(parsed, attr)
                raw = fields[i] if i < len(fields) else ''
                ok = (isinstance(v, float) and DECIMAL_RE.match(raw) is not None and in_range(v, limits[i]))
                values.append(v if ok else 0.0)
                valid.append(ok)
        vals = ', '.join(repr(float(v)) for v in values)
        oks = ', '.join('true' if b else 'false' for b in valid)
        self.entries.append('    {"%s", %s, {%s}, {%s}},' % (text, msg_type, vals, oks))


def build():
    rng = random.Random(SEED)
    b = Builder()
    # The hal/mru/PROTOCOL.md example ("Example sentence"), rebuilt by pynmea2 (must come out as *3D).
    b.add('23', ['-2.82', '1.00', '235.18', '-1.66'])
    # pynmea2's own documented sample.
    b.add('23', ['0.30', '-0.97', '298.57', '0.13'])
    # Boundaries, in and out of range.
    b.add('23', ['180.00', '-90.00', '0.00', '100.00'])
    b.add('23', ['-180.00', '90.00', '359.99', '-100.00'])
    b.add('23', ['180.01', '-90.01', '360.00', '100.01'])
    b.add('23', ['-0.00', '+0.00', '-0.00', '0'])
    b.add('23', ['.5', '-.25', '7.', '+.75'])
    b.add('23', ['12.345678901234', '-0.000000000001', '123456789.', '1.00'])
    b.add('24', ['1000.00', '-1000.00', '999.99', '100.00'])
    b.add('24', ['1000.01', '-1000.01', '0.00', '-100.01'])
    # Empty and missing fields.
    b.add('23', ['', '1.00', '235.18', '-1.66'])
    b.add('23', ['-2.82', '', '', ''])
    b.add('23', ['-2.82', '1.00'])
    b.add('24', ['', '', '', ''])
    b.add('24', ['0.50'])
    # Text pynmea2 turns into a float but the parser's grammar refuses (no exponent, no
    # nan/inf, no blanks), and text nobody accepts.
    b.add('23', ['1e1', 'nan', 'inf', ' 1.5'])
    b.add('24', ['1.2.3', '--1', '.', 'abc'])
    # Lower-case checksum digits (pynmea2 accepts them too).
    b.add('23', ['-2.82', '1.00', '235.18', '-1.66'], lower_hex=True)
    b.add('24', ['-12.50', '3.25', '45.00', '-0.75'], lower_hex=True)
    b.add('20', ['0', '1', '2', '1'], lower_hex=True)
    # Quality sentences.
    for codes in (['0', '0', '0', '0'], ['1', '1', '1', '1'], ['2', '2', '2', '2'], ['0', '1', '2', '0'],
                  ['2', '', '1', ''], ['0', '0']):
        b.add('20', codes)
    # Many random values, mostly within range, some beyond.
    for _ in range(120):
        roll = rand_in(rng, -185.0, 185.0) if rng.random() < 0.1 else rand_in(rng, -30.0, 30.0)
        pitch = rand_in(rng, -95.0, 95.0) if rng.random() < 0.1 else rand_in(rng, -20.0, 20.0)
        head = rand_in(rng, 0.0, 359.99)
        heave = rand_in(rng, -105.0, 105.0) if rng.random() < 0.1 else rand_in(rng, -5.0, 5.0)
        b.add('23', [fmt(rng, roll), fmt(rng, pitch), fmt(rng, head), fmt(rng, heave)],
              lower_hex=rng.random() < 0.2)
    for _ in range(120):
        rates = [rand_in(rng, -1100.0, 1100.0) if rng.random() < 0.1 else rand_in(rng, -60.0, 60.0)
                 for _ in range(3)]
        vz = rand_in(rng, -110.0, 110.0) if rng.random() < 0.05 else rand_in(rng, -3.0, 3.0)
        b.add('24', [fmt(rng, r) for r in rates] + [fmt(rng, vz)], lower_hex=rng.random() < 0.2)

    if not b.entries[0].startswith('    {"$PSXN,23,-2.82,1.00,235.18,-1.66*3D"'):
        raise SystemExit('pynmea2 disagrees with the hal/mru/PROTOCOL.md example checksum: ' + b.entries[0])
    header = [
        '// Generated by tests/unit/mru/gen_vectors.py with pynmea2: DO NOT EDIT.',
        '// Regenerate: /usr/bin/python3 tests/unit/mru/gen_vectors.py tests/unit/mru/nmea_vectors.inc',
        '// {sentence (checksummed by pynmea2), type, {values as parsed by pynmea2 (wire units; for',
        '//  type 20 the quality codes, -1 = empty)}, {field expected valid}}',
    ]
    return '\n'.join(header + b.entries) + '\n'


def main(argv):
    if len(argv) == 2:
        ref, out = None, argv[1]
    elif len(argv) == 4 and argv[1] == '--check':
        ref, out = argv[2], argv[3]
    else:
        print(__doc__)
        return 1
    text = build()
    with open(out, 'w', newline='\n') as f:
        f.write(text)
    if ref is None:
        return 0
    with open(ref) as f:
        ref_text = f.read()
    if ref_text == text:
        print('%s matches %s' % (out, ref))
        return 0
    sys.stdout.writelines(difflib.unified_diff(ref_text.splitlines(True), text.splitlines(True), ref, out))
    print('\nThe checked-in vectors differ from what pynmea2 produces now: regenerate them.')
    return 1


if __name__ == '__main__':
    sys.exit(main(sys.argv))
