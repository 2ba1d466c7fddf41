"""Test helper: subscribes to every LCM channel, decodes each message with the generated
Python types, checks per-channel sequence numbers and prints a JSON summary at the end
(when SIM_STATUS says done, or on timeout)."""

import argparse
import json
import sys
import time
from pathlib import Path

import lcm

from oscnav_tools.core.lcmlog import LIVE_TYPES as TYPES  # one table of channel -> type


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--url", default="udpm://239.255.76.67:7667?ttl=0")
    ap.add_argument("--timeout", type=float, default=30.0)
    ap.add_argument("--ready", required=True, help="file to create once subscribed")
    args = ap.parse_args()
    lc = lcm.LCM(args.url)
    counts, gaps, undecodable, done, first = {}, {}, {}, [False], {}
    last_seq, first_utime, eph_utime_by_prn = {}, {}, {}

    def handler(channel, data):
        try:
            msg = TYPES[channel].decode(data)
        except Exception:  # noqa: BLE001 - counted, the test asserts on it
            undecodable[channel] = undecodable.get(channel, 0) + 1
            return
        counts[channel] = counts.get(channel, 0) + 1
        first.setdefault(channel, msg.seq)
        first_utime.setdefault(channel, msg.utime)
        if channel == "GPS_EPHEM":
            eph_utime_by_prn.setdefault(str(msg.prn), msg.utime)
        if channel in last_seq and msg.seq != last_seq[channel] + 1:
            gaps[channel] = gaps.get(channel, 0) + 1
        last_seq[channel] = msg.seq
        if channel == "SIM_STATUS" and msg.done:
            done[0] = True

    sub = lc.subscribe(".*", handler)
    # LCM keeps at most 30 undelivered messages per subscription by default and silently drops
    # the rest; the t = 0 burst (31 ephemerides + first samples) needs more.
    sub.set_queue_capacity(10000)
    Path(args.ready).write_text("ready")
    deadline = time.monotonic() + args.timeout
    while not done[0] and time.monotonic() < deadline:
        lc.handle_timeout(100)
    print(
        json.dumps(
            {
                "counts": counts,
                "gaps": gaps,
                "undecodable": undecodable,
                "done": done[0],
                "first_seq": first,
                "first_utime": first_utime,
                "first_ephemeris_utime_by_prn": eph_utime_by_prn,
            }
        )
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
