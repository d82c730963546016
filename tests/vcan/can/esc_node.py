#!/usr/bin/env python3
"""A DroneCAN ESC node whose transfers are serialized by the `dronecan` PyPI package (the
independent reference stack) and sent on a raw CAN socket.

  esc_node.py --iface vcan0 --node-id 30 --indices 0,1,...,7 --rate 20 --duration 4
              [--silent-index 3 --silent-after 2.0]

Broadcasts uavcan.equipment.esc.Status for every ESC index at --rate Hz and, like every DroneCAN node,
uavcan.protocol.NodeStatus at 1 Hz (mode OPERATIONAL, health OK, uptime in seconds). The values are a
pure function of the index (expected_status() below, shared with can_scenarios.py) and exactly
representable in float16. --silent-index stops that index's reports after --silent-after seconds.
Prints "ESC_NODE_READY" once the node is up and "SILENT t=<monotonic>" when an index goes silent.

Why not dronecan.make_node() and node.broadcast(): in the emulated test VM the package's pure-Python
serializer and its decoding of every RawCommand on the bus cost tens of milliseconds per transfer, so a
node publishing 8 ESCs at 10-20 Hz fell behind and the firmware (rightly) declared ESCs silent. Here each
esc.Status transfer is serialized once by dronecan.transport.Transfer.to_frames() (payload, transfer
CRC, tail bytes); a later transfer differs only in the 5-bit transfer id of every tail byte, which is
patched in. NodeStatus (its uptime changes) is serialized by the package once per second. The socket
has an empty receive filter: the node consumes nothing.
"""
import argparse
import socket
import struct
import sys
import time

CAN_EFF_FLAG = 0x80000000
FRAME = struct.Struct("=IB3x8s")


def expected_status(index):
    """Telemetry the node reports for an ESC index (float16-exact)."""
    return {
        "error_count": 100 + index,
        "voltage": 16.0 + 0.25 * index,
        "current": 0.5 * index - 1.25,
        "temperature": 300.0 + index,
        "rpm": (1000 * (index + 1)) * (-1 if index % 3 == 2 else 1),
        "power_rating_pct": 10 + index,
    }


def frames_of(transport, msg, node_id):
    """[(can_id, data)] of a broadcast transfer with transfer id 0, by the dronecan package."""
    # priority 20: what dronecan's Node.broadcast() uses by default
    t = transport.Transfer(payload=msg, source_node_id=node_id, transfer_id=0, transfer_priority=20,
                           service_not_message=False)
    return [(f.message_id, bytes(f.bytes)) for f in t.to_frames()]


def send_transfer(sock, frames, tid):
    for can_id, data in frames:
        data = data[:-1] + bytes([(data[-1] & 0xE0) | (tid & 0x1F)])
        sock.send(FRAME.pack(can_id | CAN_EFF_FLAG, len(data), data.ljust(8, b"\0")))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--iface", default="vcan0")
    ap.add_argument("--node-id", type=int, default=30)
    ap.add_argument("--indices", default="0,1,2,3,4,5,6,7")
    ap.add_argument("--rate", type=float, default=20.0)
    ap.add_argument("--duration", type=float, default=4.0)
    ap.add_argument("--silent-index", type=int, default=-1)
    ap.add_argument("--silent-after", type=float, default=1e9)
    a = ap.parse_args()
    import dronecan
    from dronecan import transport

    indices = [int(x) for x in a.indices.split(",") if x != ""]
    Status = dronecan.uavcan.equipment.esc.Status
    NodeStatus = dronecan.uavcan.protocol.NodeStatus
    status_frames = {}
    for i in indices:
        e = expected_status(i)
        status_frames[i] = frames_of(transport, Status(error_count=e["error_count"], voltage=e["voltage"],
                                                       current=e["current"], temperature=e["temperature"],
                                                       rpm=e["rpm"], power_rating_pct=e["power_rating_pct"],
                                                       esc_index=i), a.node_id)

    def node_status(uptime):
        return frames_of(transport, NodeStatus(uptime_sec=uptime, health=NodeStatus().HEALTH_OK,
                                               mode=NodeStatus().MODE_OPERATIONAL, sub_mode=0,
                                               vendor_specific_status_code=0), a.node_id)

    sock = socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW)
    sock.setsockopt(socket.SOL_CAN_RAW, socket.CAN_RAW_FILTER, b"")  # receive nothing
    sock.bind((a.iface,))
    print("ESC_NODE_READY", flush=True)
    t0 = time.monotonic()
    period = 1.0 / a.rate
    next_t, next_ns = t0, t0
    tid_status, tid_ns, uptime = 0, 0, 0
    silent_reported = False
    while True:
        now = time.monotonic()
        if now - t0 >= a.duration:
            break
        if now >= next_ns:
            next_ns += 1.0
            try:
                send_transfer(sock, node_status(uptime), tid_ns)
            except OSError:
                pass  # ENOBUFS: a real node drops the frame too
            tid_ns, uptime = (tid_ns + 1) % 32, uptime + 1
        if now >= next_t:
            next_t += period
            if next_t < now:
                next_t = now + period
            for i in indices:
                if i == a.silent_index and now - t0 >= a.silent_after:
                    if not silent_reported:
                        print(f"SILENT t={now:.4f} index={i}", flush=True)
                        silent_reported = True
                    continue
                try:
                    send_transfer(sock, status_frames[i], tid_status)
                except OSError:
                    pass
                tid_status = (tid_status + 1) % 32
        time.sleep(max(0.0, min(next_t, next_ns, t0 + a.duration) - time.monotonic()))
    sock.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
