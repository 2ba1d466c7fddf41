"""CAN bridge: forwards the firmware's CAN_TX frames to any python-can interface.

The interface is chosen by the usual python-can configuration (a config file, or the
CAN_INTERFACE / CAN_CHANNEL environment variables) unless --interface/--channel are given:
socketcan, virtual, ... Frames can also be logged to ASC or BLF (--log out.asc / out.blf).
Input is either a live LCM network (default) or a recorded log (--from-log run.lcmlog).

  python -m oscnav_tools.can_bridge [--interface virtual --channel vcan0] [--log out.asc]
                                    [--from-log run.lcmlog | --lcm-url URL] [--count N]
"""

import argparse
import sys

import can
import lcm

from . import paths  # noqa: F401  (puts the generated LCM types on sys.path)

# isort: split
from oscnav import can_frame_t  # noqa: E402  (generated LCM types)


def to_can_message(f) -> can.Message:
    return can.Message(
        timestamp=f.utime / 1e6,
        arbitration_id=f.id,
        is_extended_id=bool(f.extended),
        dlc=f.dlc,
        data=bytes(b & 0xFF for b in f.data[: f.dlc]),
    )


class Bridge:
    def __init__(self, bus: can.BusABC, log_path: str | None):
        self.bus = bus
        self.writer = can.Logger(log_path) if log_path else None
        self.forwarded = 0
        self.undecodable = 0

    def forward(self, data: bytes) -> None:
        try:
            f = can_frame_t.decode(data)
        except Exception:  # noqa: BLE001 - counted
            self.undecodable += 1
            return
        msg = to_can_message(f)
        self.bus.send(msg)
        if self.writer:
            self.writer.on_message_received(msg)
        self.forwarded += 1

    def close(self) -> None:
        if self.writer:
            self.writer.stop()


def open_bus(interface: str | None, channel: str | None) -> can.BusABC:
    kwargs = {}
    if interface:
        kwargs["interface"] = interface
    if channel:
        kwargs["channel"] = channel
    return can.Bus(**kwargs)  # falls back to python-can's configuration for what is not given


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--interface")
    ap.add_argument("--channel")
    ap.add_argument("--log", help="also write the frames to an .asc or .blf file")
    ap.add_argument("--from-log", help="replay CAN_TX from an LCM log instead of listening live")
    ap.add_argument("--lcm-url", default=paths.DEFAULT_URL)
    ap.add_argument(
        "--count", type=int, default=0, help="stop after N frames (0 = run until Ctrl-C)"
    )
    args = ap.parse_args(argv)
    try:
        bus = open_bus(args.interface, args.channel)
    except Exception as e:  # noqa: BLE001 - python-can raises many types for a bad config
        print(f"can_bridge: cannot open the CAN interface: {e}", file=sys.stderr)
        return 2
    bridge = Bridge(bus, args.log)
    try:
        if args.from_log:
            for ev in lcm.EventLog(args.from_log, "r"):
                if ev.channel == "CAN_TX":
                    bridge.forward(ev.data)
                    if args.count and bridge.forwarded >= args.count:
                        break
        else:
            lc = lcm.LCM(args.lcm_url)
            sub = lc.subscribe("CAN_TX", lambda _ch, data: bridge.forward(data))
            sub.set_queue_capacity(10000)
            while not args.count or bridge.forwarded < args.count:
                lc.handle_timeout(200)
    except KeyboardInterrupt:
        pass
    finally:
        bridge.close()
        bus.shutdown()
    print(
        f"can_bridge: forwarded {bridge.forwarded} frames, {bridge.undecodable} undecodable",
        file=sys.stderr,
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
