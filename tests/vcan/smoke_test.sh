#!/usr/bin/env bash
# Smoke test for the vcan harness; run it inside tests/vcan/with_vcan.sh:
#   tests/vcan/with_vcan.sh --auto -- tests/vcan/smoke_test.sh
# Checks, on the real vcan0:
#   1. candump -L captures the frame sent by `cansend vcan0 0704060A#D01CC380003FDFC3`
#      with exactly that (29-bit) id and data;
#   2. /usr/bin/python3 with python-can (socketcan) receives a frame sent by cansend.
# Exits nonzero on any mismatch.
set -uo pipefail

IFACE=${VCAN_SMOKE_IFACE:-vcan0}
ID=0704060A
DATA=D01CC380003FDFC3
fails=0; passes=0
pass() { echo "PASS: $*"; passes=$((passes+1)); }
fail() { echo "FAIL: $*" >&2; fails=$((fails+1)); }

for tool in candump cansend; do
  command -v "$tool" >/dev/null || { echo "FAIL: $tool not found (apt-get install can-utils)" >&2; exit 1; }
done
[[ -e /sys/class/net/$IFACE ]] || { echo "FAIL: no $IFACE (run me inside with_vcan.sh)" >&2; exit 1; }

TMP=$(mktemp -d "${TMPDIR:-/tmp}/vcan_smoke.XXXXXX") || exit 1
CDPID=
trap '[[ -n $CDPID ]] && kill "$CDPID" 2>/dev/null; rm -rf "$TMP"' EXIT

# ---- 1. candump/cansend
# Raw-socket receivers bound to $IFACE (/proc/net/can/rcvlist_all rows "  vcan0  000 ... raw").
receivers() { awk -v ifc="$IFACE" '$1 == ifc && $NF == "raw" { n++ } END { print n + 0 }' \
                /proc/net/can/rcvlist_all 2>/dev/null || echo 0; }
before=$(receivers)
candump -L "$IFACE" > "$TMP/candump.log" 2> "$TMP/candump.err" &
CDPID=$!
# Wait until candump's raw socket is bound (a new receiver on $IFACE), max ~10 s.
for _ in $(seq 100); do
  (( $(receivers) > before )) && break
  kill -0 "$CDPID" 2>/dev/null || break
  sleep 0.1
done
if (( $(receivers) <= before )); then
  sleep 1   # no /proc/net/can (or it looks different): fall back to a delay
fi
if cansend "$IFACE" "$ID#$DATA"; then
  for _ in $(seq 50); do [[ -s $TMP/candump.log ]] && break; sleep 0.1; done
  sleep 0.2
else
  fail "cansend $IFACE $ID#$DATA failed"
fi
kill "$CDPID" 2>/dev/null; wait "$CDPID" 2>/dev/null; CDPID=

# candump -L: "(1700000000.123456) vcan0 0704060A#D01CC380003FDFC3"
frames=()
mapfile -t frames < <(awk -v ifc="$IFACE" '$2 == ifc { print $3 }' "$TMP/candump.log")
if ((${#frames[@]} == 0)); then
  fail "candump captured nothing (stderr: $(head -c 300 "$TMP/candump.err"))"
else
  mine=0; bad=0
  for f in "${frames[@]}"; do
    if [[ $f == "$ID#$DATA" ]]; then mine=$((mine+1))
    elif [[ ${f%%#*} == "$ID" ]]; then bad=$((bad+1)); fi
  done
  if ((mine == 1 && bad == 0)); then
    pass "candump captured $ID#$DATA exactly once"
  else
    fail "candump: expected one $ID#$DATA, got: ${frames[*]}"
  fi
fi

# ---- 2. python-can receives a cansend frame
PY=/usr/bin/python3
if [[ ! -x $PY ]]; then
  fail "$PY not found"
else
  "$PY" - "$IFACE" <<'EOF'
import subprocess, sys
try:
    import can
except ImportError as e:
    print(f"FAIL: python-can not importable ({e}); apt-get install python3-can", file=sys.stderr)
    sys.exit(2)
iface = sys.argv[1]
want_id, want_data = 0x0704060A, bytes.fromhex("D01CC380003FDFC3")
with can.Bus(interface="socketcan", channel=iface) as bus:   # bound before sending: no race
    subprocess.run(["cansend", iface, "0704060A#D01CC380003FDFC3"], check=True)
    msg = bus.recv(timeout=5.0)
    while msg is not None and msg.arbitration_id != want_id:
        msg = bus.recv(timeout=5.0)     # tolerate unrelated traffic on a host's vcan0
if msg is None:
    print("FAIL: python-can received nothing within 5 s", file=sys.stderr); sys.exit(1)
if not msg.is_extended_id or bytes(msg.data) != want_data or msg.dlc != 8:
    print(f"FAIL: python-can got {msg}", file=sys.stderr); sys.exit(1)
print(f"PASS: python-can {can.__version__} received {msg.arbitration_id:08X}#{bytes(msg.data).hex().upper()}")
EOF
  rc=$?
  if ((rc == 0)); then passes=$((passes+1)); else fails=$((fails+1)); fi
fi

echo "vcan smoke: $passes passed, $fails failed"
((fails == 0))
