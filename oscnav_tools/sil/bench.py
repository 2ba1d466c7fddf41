"""SIL benchmark (make bench): wall time of the 480-s baseline in lockstep, messages per
second through the chain, and end-to-end latency INS in -> NAV_SOLUTION out in real-time
mode (p50 / p99 over a 30-s real-time run; both stamps are the logger's receive times)."""

import numpy as np

from oscnav_tools.core import lcmlog, paths
from oscnav_tools.sil import chain as sil


def main() -> int:
    out = paths.OUT / "bench" / "sil"
    run = sil.run_scenario(paths.SCENARIOS / "baseline.toml", out / "lockstep")
    log = lcmlog.read(out / "lockstep" / "run.lcmlog")
    counts = sil.check_log(log, "baseline", run)
    n = sum(counts.values())
    print(
        f"SIL baseline 480 s lockstep: {run['sim_wall_s']:.2f} s wall for the simulation "
        f"({run['wall_s']:.2f} s with start-up and shutdown; target <= 3 s)"
    )
    print(f"SIL messages: {n} logged, {n / run['sim_wall_s']:.0f} messages/s, 0 dropped")
    short = out / "realtime_30s.toml"
    short.parent.mkdir(parents=True, exist_ok=True)
    short.write_text(
        f'[scenario]\nbase = "{paths.SCENARIOS / "baseline.toml"}"\nname = "latency30"\n'
        'duration_s = 30.0\n[[trajectory.segment]]\nname = "hold"\nphase = "calibration"\n'
        "duration_s = 30.0\naccel_mps2 = 0.0\nturn_rate_dps = 0.0\nclimb_rate_mps = 0.0\n"
    )
    sil.run_scenario(short, out / "realtime", realtime=True)
    rt = lcmlog.read(out / "realtime" / "run.lcmlog")
    ins = dict(zip((m.utime for m in rt.messages["INS"]), rt.stamps["INS"], strict=True))
    lat = [
        t - ins[m.utime]
        for m, t in zip(rt.messages["NAV_SOLUTION"], rt.stamps["NAV_SOLUTION"], strict=True)
        if m.utime in ins
    ]
    lat = np.array(lat, dtype=float)
    print(
        f"SIL latency INS -> NAV_SOLUTION (real time, {len(lat)} samples): p50 {np.percentile(lat, 50):.0f} us, "
        f"p99 {np.percentile(lat, 99):.0f} us, max {lat.max():.0f} us"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
