#!/usr/bin/python3
"""Plays a Seatex MRU ($PSXN,20/23/24) into a pseudo-terminal, with pynmea2.

Every sentence is rendered and checksummed by pynmea2 (ProprietarySentence.render) and
parsed back by pynmea2.parse(check=True); the expected sample is computed from pynmea2's
parsed values, the documented ranges (hal/mru/PROTOCOL.md, "Value ranges") and the documented sample
rules of SerialMru (serial_mru.hpp), independently of the C++ code.

Protocol with the test (lock step, one telegram set at a time):
  for each set: print "SET k nbytes status mask roll pitch yaw heave heave_ok p q r vv vv_ok"
  to stdout, write the set's nbytes bytes into --fd (the pty master) in random pieces, wait
  for one ack byte on stdin. Finally print "END". Exit 77 when pynmea2 is missing.
status: ok | invalid | nodata. Angles in rad (yaw wrapped to [-pi, pi)), rates rad/s.
"""

import argparse
import math
import os
import random
import select
import sys
import time

try:
    import pynmea2
    from pynmea2.types.proprietary import sxn
except ImportError as e:  # pragma: no cover
    print('SKIP pynmea2 not importable: %s' % e, flush=True)
    sys.exit(77)

ATT_LIMITS = [(-180.0, 180.0, True), (-90.0, 90.0, True), (0.0, 360.0, False), (-100.0, 100.0, True)]
RATE_LIMITS = [(-1000.0, 1000.0, True)] * 3 + [(-100.0, 100.0, True)]


def in_range(v, lim):
    lo, hi, incl = lim
    return v is not None and math.isfinite(v) and v >= lo and (v <= hi if incl else v < hi)


def fmt(rng, v):
    r = rng.random()
    if r < 0.6:
        return '%.2f' % v
    if r < 0.7:
        return '%.0f' % v
    if r < 0.8:
        return '%.3f' % v
    if r < 0.9:
        return '%.6f' % v
    s = '%.2f' % v
    return s if s.startswith('-') else '+' + s


def render(msg_type, fields):
    text = sxn.SXN('SXN', ['', msg_type] + list(fields)).render()
    parsed = pynmea2.parse(text, check=True)
    want = {'20': sxn.SXN20, '23': sxn.SXN23, '24': sxn.SXN24}[msg_type]
    if type(parsed) is not want:
        raise SystemExit('pynmea2 parsed %s as %s' % (text, type(parsed).__name__))
    return text, parsed


def corrupt(rng, text):
    """A copy with one payload character changed; pynmea2 must reject its checksum."""
    body = text[1:text.index('*')]
    i = rng.randrange(len(body))
    repl = '7' if body[i] != '7' else '3'
    bad = '$' + body[:i] + repl + body[i + 1:] + text[text.index('*'):]
    try:
        pynmea2.parse(bad, check=True)
    except pynmea2.ChecksumError:
        return bad
    except Exception:  # any other rejection: not the case this is for
        return None
    return None  # the change kept the checksum (cannot happen for one char); skip


def value(rng, lo, hi, wide_lo, wide_hi):
    r = rng.random()
    if r < 0.05:
        return ''
    if r < 0.12:
        return fmt(rng, wide_lo + (wide_hi - wide_lo) * rng.random())
    return fmt(rng, lo + (hi - lo) * rng.random())


def wrap_yaw_rad(head_deg):
    w = head_deg - 360.0 if head_deg >= 180.0 else head_deg
    return math.radians(w)


def write_all(fd, data):
    view = memoryview(data)
    while view:
        try:
            n = os.write(fd, view)
            view = view[n:]
        except BlockingIOError:
            select.select([], [fd], [], 1.0)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--fd', type=int, required=True)
    ap.add_argument('--sets', type=int, default=300)
    ap.add_argument('--seed', type=int, default=1)
    a = ap.parse_args()
    rng = random.Random(a.seed)
    quality = {'hgt': None, 'head': None, 'rp': None}  # None: not reported yet
    pending24 = None  # (parsed values per field or None) of a 24 not yet attached
    for k in range(a.sets):
        chunks = []
        if rng.random() < 0.3:
            junk = bytes(rng.choice(b'abcXYZ019,.*\r\n\x00\x7f\xff\x90') for _ in range(rng.randrange(1, 30)))
            chunks.append(junk)
        if rng.random() < 0.25:
            codes = [rng.choice('0001112') for _ in range(4)]
            text, p = render('20', codes)
            quality = {'hgt': p.hgt_qual, 'head': p.head_qual, 'rp': p.rp_qual}
            chunks.append(text.encode() + b'\r\n')
        have24 = rng.random() < 0.85
        if have24:
            fields = [value(rng, -60, 60, -1100, 1100) for _ in range(3)] + [value(rng, -3, 3, -110, 110)]
            text, p = render('24', fields)
            vals = []
            for i, attr in enumerate(('roll_rate', 'pitch_rate', 'yaw_rate', 'vertical_vel')):
                v = getattr(p, attr)
                vals.append(v if fields[i] != '' and in_range(v, RATE_LIMITS[i]) else None)
            # The sensor's quality in force when the 24 was parsed applies to it.
            if quality['rp'] == 2:
                vals[0] = vals[1] = None
            if quality['head'] == 2:
                vals[2] = None
            if quality['hgt'] == 2:
                vals[3] = None
            pending24 = vals
            chunks.append(text.encode() + b'\r\n')
        fields = [value(rng, -30, 30, -185, 185), value(rng, -20, 20, -95, 95), value(rng, 0, 359.99, 0, 400),
                  value(rng, -5, 5, -105, 105)]
        text, p = render('23', fields)
        if rng.random() < 0.1:
            bad = corrupt(rng, text)
            if bad is not None:
                chunks.append(bad.encode() + b'\r\n')
        chunks.append(text.encode() + rng.choice([b'\r\n', b'\n', b'\r\n']))
        att = []
        for i, attr in enumerate(('roll', 'pitch', 'head', 'heave')):
            v = getattr(p, attr)
            att.append(v if fields[i] != '' and in_range(v, ATT_LIMITS[i]) else None)
        heave = att[3] if quality['hgt'] != 2 else None
        if quality['rp'] == 2 or quality['head'] == 2:
            status, mask, out, rates = 'invalid', 0, [0.0] * 3, [None] * 3
        elif att[0] is None and att[1] is None and att[2] is None:
            status, mask, out, rates = 'nodata', 0, [0.0] * 3, [None] * 3
        else:
            status = 'ok'
            out = [math.radians(att[0]) if att[0] is not None else 0.0,
                   math.radians(att[1]) if att[1] is not None else 0.0,
                   wrap_yaw_rad(att[2]) if att[2] is not None else 0.0]
            mask = sum(1 << (3 + i) for i in range(3) if att[i] is not None)
            rates = [None] * 3
            if pending24 is not None:
                rates = pending24[:3]
                pending24 = None
            mask |= sum(1 << (9 + i) for i in range(3) if rates[i] is not None)
        vv = vals[3] if have24 else None  # heave() keeps the latest 24's vertical velocity
        rr = [math.radians(r) if r is not None else 0.0 for r in rates]
        data = b''.join(chunks)
        print('SET %d %d %s %d %r %r %r %r %d %r %r %r %r %d %d' % (
            k, len(data), status, mask, out[0], out[1], out[2], heave if heave is not None else 0.0,
            heave is not None, rr[0], rr[1], rr[2], vv if vv is not None else 0.0, vv is not None, have24),
            flush=True)
        # Random split points; sometimes a short pause so pieces arrive in separate reads.
        pos = 0
        while pos < len(data):
            n = rng.randint(1, max(1, len(data) - pos))
            write_all(a.fd, data[pos:pos + n])
            pos += n
            if rng.random() < 0.3:
                time.sleep(rng.random() * 0.002)
        ack = sys.stdin.buffer.read(1)
        if ack != b'A':
            raise SystemExit('no ack from the test (got %r)' % ack)
    print('END', flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
