#!/usr/bin/env python3
"""A DroneCAN ESC node built on the `dronecan` PyPI package (the independent reference stack).

  esc_node.py --iface vcan0 --node-id 30 --indices 0,1,...,7 --rate 20 --duration 4
              [--silent-index 3 --silent-after 2.0]

Broadcasts uavcan.equipment.esc.Status for every ESC index at --rate Hz and, like every DroneCAN node,
uavcan.protocol.NodeStatus at 1 Hz (by the dronecan Node itself, mode OPERATIONAL). The values are a
pure function of the index (expected_status() below, shared with can_scenarios.py) and exactly
representable in float16. --silent-index stops that index's reports after --silent-after seconds.
Prints "ESC_NODE_READY" once the node is up and "SILENT t=<monotonic>" when an index goes silent.
"""
import argparse
import sys
import time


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

    indices = [int(x) for x in a.indices.split(",") if x != ""]
    node = dronecan.make_node(a.iface, node_id=a.node_id, bitrate=1000000,
                              mode=dronecan.uavcan.protocol.NodeStatus().MODE_OPERATIONAL)
    Status = dronecan.uavcan.equipment.esc.Status
    print("ESC_NODE_READY", flush=True)
    t0 = time.monotonic()
    period = 1.0 / a.rate
    next_t = t0
    silent_reported = False
    while True:
        now = time.monotonic()
        if now - t0 >= a.duration:
            break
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
                e = expected_status(i)
                node.broadcast(Status(error_count=e["error_count"], voltage=e["voltage"], current=e["current"],
                                      temperature=e["temperature"], rpm=e["rpm"],
                                      power_rating_pct=e["power_rating_pct"], esc_index=i))
        node.spin(max(0.0, min(next_t, t0 + a.duration) - time.monotonic()))
    node.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
