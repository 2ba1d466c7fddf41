"""The float build's navigation output against the double build's over a long mission.

The Cortex-M4F runs the float build (-DOSCNAV_USE_FLOAT): its INS output step (the error
state's Euler steps between epochs and the corrected solution at every INS sample) is in single
precision, the coordinates themselves (latitude, longitude) in double. This runs one truth
mission (the baseline, its duration stretched), replays it through the host double build
(fw_replay) and the host float build (fw_replay_float), and reports how far the float output
is from the double one at the INS sample before each epoch (after its longest propagation, 10 s
of Euler steps), up to each reported time: position, velocity, attitude and clock.

Usage: python -m oscnav_tools.analysis.float_output [--hours H] [--at S ...] [--work DIR]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from oscnav_tools.core.paths import BUILD, HOST_SIM, SCENARIOS

FW = BUILD / "tests" / "firmware"
SOLUTION_FIELDS = (
    "utime",
    "lat",
    "lon",
    "h",
    "vn",
    "ve",
    "vd",
    "roll",
    "pitch",
    "yaw",
    "bias",
    "drift",
)
R_EARTH_M = 6371e3  # [m] for the small latitude/longitude differences only


def read_solutions(path: Path) -> np.ndarray:
    """fw_replay's OUT_PREFIX.solution.bin: rows of 12 doubles (SOLUTION_FIELDS)."""
    rows = np.fromfile(path, dtype="<f8")
    if rows.size % len(SOLUTION_FIELDS):
        raise ValueError(f"{path}: {rows.size} doubles is not a whole number of solution rows")
    return rows.reshape(-1, len(SOLUTION_FIELDS))


def differences(double: np.ndarray, single: np.ndarray) -> dict[str, np.ndarray]:
    """Per row: |float - double| in metres (horizontal, vertical), m/s (velocity), rad (attitude,
    largest axis), m and m/s (clock)."""
    if double.shape != single.shape or not np.array_equal(double[:, 0], single[:, 0]):
        raise ValueError("the two builds' solution rows do not pair (different epochs)")
    d, s = double, single
    dn = (s[:, 1] - d[:, 1]) * R_EARTH_M
    de = (s[:, 2] - d[:, 2]) * R_EARTH_M * np.cos(d[:, 1])
    att = np.abs(np.angle(np.exp(1j * (s[:, 7:10] - d[:, 7:10]))))
    return {
        "t_s": (d[:, 0] - d[0, 0]) * 1e-6,
        "horizontal_m": np.hypot(dn, de),
        "vertical_m": np.abs(s[:, 3] - d[:, 3]),
        "velocity_mps": np.linalg.norm(s[:, 4:7] - d[:, 4:7], axis=1),
        "attitude_rad": att.max(axis=1),
        "clock_bias_m": np.abs(s[:, 10] - d[:, 10]),
        "clock_drift_mps": np.abs(s[:, 11] - d[:, 11]),
    }


def worst_until(diff: dict[str, np.ndarray], t_s: float) -> dict[str, float]:
    """The largest of each difference over the rows up to t_s (the first row, before any
    epoch, left out)."""
    keep = (diff["t_s"] <= t_s) & (diff["t_s"] > 0)
    return {k: float(v[keep].max()) for k, v in diff.items() if k != "t_s"}


def replay_pair(scenario: Path, log: Path, work: Path) -> dict[str, np.ndarray]:
    """The scenario's log through both host builds; the paired differences."""
    sols = {}
    for tool in ("fw_replay", "fw_replay_float"):
        prefix = work / tool
        subprocess.run(
            [str(FW / tool), str(scenario), str(log), str(prefix)], check=True, capture_output=True
        )
        sols[tool] = read_solutions(prefix.with_suffix(".solution.bin"))
        prefix.with_suffix(".tape").unlink(missing_ok=True)  # the PIL input, not needed here
    return differences(sols["fw_replay"], sols["fw_replay_float"])


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--hours", type=float, default=3.0, help="mission length [h] (default 3)")
    ap.add_argument(
        "--at", type=float, nargs="+", default=[480.0], help="also report up to these times [s]"
    )
    ap.add_argument("--work", type=Path, help="keep the files here (default: a temporary dir)")
    a = ap.parse_args(argv)
    if not a.hours > 0 or a.hours > 24:
        print("float_output: --hours must be in (0, 24]", file=sys.stderr)
        return 2
    for tool in (HOST_SIM, FW / "fw_replay", FW / "fw_replay_float"):
        if not tool.exists():
            print(f"float_output: {tool} missing: run `make build` first", file=sys.stderr)
            return 2
    try:
        return run(a)
    except KeyboardInterrupt:  # the child got the same SIGINT; a temporary work dir is gone
        kept = f"; the partial files stay in {a.work}" if a.work else "; nothing kept"
        print(f"float_output: interrupted{kept}", file=sys.stderr)
        return 130


def run(a: argparse.Namespace) -> int:
    with tempfile.TemporaryDirectory() as tmp:
        work = a.work or Path(tmp)
        work.mkdir(parents=True, exist_ok=True)
        duration = a.hours * 3600.0
        scenario = work / "long.toml"
        scenario.write_text(
            f'[scenario]\nbase = "{SCENARIOS / "baseline.toml"}"\nname = "float_output"\n'
            f"duration_s = {duration}\n"
        )
        log = work / "long.lcmlog"
        subprocess.run(
            [str(HOST_SIM), "--scenario", str(scenario), "--log", str(log), "--quiet"], check=True
        )
        diff = replay_pair(scenario, log, work)
        log.unlink()
    print(f"float build vs double build, INS output before each epoch ({len(diff['t_s'])} epochs):")
    for t in sorted({*a.at, duration}):
        w = worst_until(diff, t)
        print(
            f"  up to {t:7.0f} s: position {w['horizontal_m']:.2e} m horizontal, "
            f"{w['vertical_m']:.2e} m vertical; velocity {w['velocity_mps']:.2e} m/s; attitude "
            f"{w['attitude_rad']:.2e} rad; clock {w['clock_bias_m']:.2e} m, "
            f"{w['clock_drift_mps']:.2e} m/s"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
