"""Test helper: publishes bad messages on the SIL node's input channels while a run is in
progress: random bytes (undecodable), a valid message of the wrong type (wrong fingerprint)
and stale messages (duplicate / out-of-order sequence numbers)."""

import argparse
import random
import sys
import time

import lcm

from . import paths  # noqa: F401  (puts the generated LCM types on sys.path)

# isort: split
from oscnav import gps_ephemeris_t, gps_measurement_t, ins_t, truth_t  # noqa: E402

CHANNELS = {"INS": ins_t, "GPS_EPHEM": gps_ephemeris_t, "GPS_MEAS": gps_measurement_t}


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--url", default=paths.DEFAULT_URL)
    ap.add_argument("--delay", type=float, default=0.3)
    args = ap.parse_args()
    lc = lcm.LCM(args.url)
    rnd = random.Random(7)
    time.sleep(args.delay)
    for ch, t in CHANNELS.items():
        lc.publish(ch, bytes(rnd.getrandbits(8) for _ in range(40)))  # garbage
        lc.publish(ch, t().encode()[:-3] if ch != "GPS_MEAS" else t().encode()[:20])  # truncated
        lc.publish(ch, truth_t().encode())  # wrong type
        stale = t()
        stale.seq = 0  # a sequence number the node has already seen
        lc.publish(ch, stale.encode())
        time.sleep(0.05)
    print("inject: 4 bad messages on each of INS, GPS_EPHEM, GPS_MEAS", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
