"""Monte Carlo throughput (`make bench`): 480-s baseline missions (truth simulator + firmware
core, in process, Parquet written) per second on a LocalCluster of 1 and of 2 workers, the
scaling efficiency, and from the per-mission cost the wall time of a 100,000-mission campaign
on a 100-node cluster. Cluster start-up and one warm-up block per worker are excluded."""

import os
import sys
import tempfile
import time
from pathlib import Path

from . import montecarlo, paths

TARGET_RATE = 30.0  # [missions/s] on this 2-core machine
TARGET_EFFICIENCY = 1.8  # [-] 2 workers vs 1


def _rate(workers: int, missions: int, block: int, root: Path) -> float:
    from dask.distributed import Client, LocalCluster, wait  # noqa: PLC0415

    os.environ["PYTHONPATH"] = os.pathsep.join(
        [str(montecarlo.MODULE_DIR), str(montecarlo.LCM_PY), str(montecarlo.TOOLS_DIR)]
    )
    sc = str(paths.SCENARIOS / "baseline.toml")
    rx = str(paths.RECEIVERS / "paper.toml")
    meta = {"bench": True}
    with (
        LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            host="127.0.0.1",
        ) as cluster,  # fmt: skip
        Client(cluster) as client,
    ):
        warm = [
            client.submit(
                montecarlo.run_block, sc, rx, [w], [w + 1], str(root / f"warm{w}"), meta, pure=False
            )  # fmt: skip
            for w in range(workers)
        ]
        wait(warm)
        t0 = time.perf_counter()
        futs = []
        for first in range(0, missions, block):
            idx = list(range(first, min(first + block, missions)))
            seeds = [montecarlo.derive_seed(7, i) for i in idx]
            futs.append(client.submit(montecarlo.run_block, sc, rx, idx, seeds,
                                      str(root / f"w{workers}"), meta, pure=False))  # fmt: skip
        done = sum(f.result() for f in futs)
        return done / (time.perf_counter() - t0)


def main() -> int:
    mission = montecarlo._import_mission()
    sc = str(paths.SCENARIOS / "baseline.toml")
    rx = str(paths.RECEIVERS / "paper.toml")
    best = float("inf")
    for _ in range(5):
        t0 = time.perf_counter()
        mission.run(sc, rx)
        best = min(best, time.perf_counter() - t0)
    print(f"mc: one 480-s mission in process (truth + firmware, no LCM): {1e3 * best:.1f} ms")
    with tempfile.TemporaryDirectory() as tmp:
        r1 = _rate(1, 100, 10, Path(tmp))
        r2 = _rate(2, 200, 10, Path(tmp))
    eff = r2 / r1
    print(f"mc: LocalCluster, Parquet written: 1 worker {r1:.1f} missions/s, 2 workers "
          f"{r2:.1f} missions/s (target >= {TARGET_RATE:.0f}); scaling x{eff:.2f} "
          f"(target >= {TARGET_EFFICIENCY})")  # fmt: skip
    per_mission = 1.0 / r1  # [s] on one worker, campaign overheads included
    cores = 100 * 32
    wall = 100_000 * per_mission / cores
    print(f"mc: 100,000 missions on 100 nodes x 32 cores at this core's {1e3 * per_mission:.0f} "
          f"ms per mission (perfect scaling, scheduler not the bottleneck at ~{cores / (per_mission * 10):.0f}"
          f" tasks/s of 10 runs): {wall:.1f} s")  # fmt: skip
    ok = r2 >= TARGET_RATE and eff >= TARGET_EFFICIENCY
    print(f"mc: {'targets met' if ok else 'TARGET MISSED'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
