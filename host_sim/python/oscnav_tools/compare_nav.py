"""Compares the NAV_SOLUTION streams of two SIL output roots run by run (regression check
before/after a change): which runs are byte-identical and, where not, the largest difference
of each field. Fields present in only one of the two message versions are listed, not compared.

    python -m oscnav_tools.compare_nav OLD_ROOT NEW_ROOT      (roots as given to sil --out-dir)
"""

import argparse
import sys
from pathlib import Path

import numpy as np

from . import lcmlog

SCALE = {"lat": 6.371e6, "lon": 6.371e6}  # [m/rad] differences of angles shown in metres


def _fields(msg) -> list[str]:
    return [f for f in msg.__slots__ if f not in ("utime", "seq")]


def _nav(path: Path) -> list:
    log = lcmlog.read(path)
    bad = log.undecodable.get("NAV_SOLUTION", 0)
    if bad:
        raise ValueError(
            f"{path}: {bad} NAV_SOLUTION messages do not decode with this checkout's types (the "
            "message layout changed since the log was written); compare with the types of the "
            "build that wrote it"
        )
    return log.messages["NAV_SOLUTION"]


def compare_run(old_log: Path, new_log: Path) -> dict:
    old = _nav(old_log)
    new = _nav(new_log)
    out = {"messages": (len(old), len(new)), "identical": 0, "max_diff": {}, "only_in_one": []}
    if len(old) != len(new):
        return out
    common = [f for f in _fields(old[0]) if f in _fields(new[0])]
    out["only_in_one"] = sorted(set(_fields(old[0])) ^ set(_fields(new[0])))
    for a, b in zip(old, new, strict=True):
        same = a.utime == b.utime
        for f in common:
            x = np.asarray(getattr(a, f), dtype=float)
            y = np.asarray(getattr(b, f), dtype=float)
            if np.array_equal(x, y):
                continue
            same = False
            d = float(np.nanmax(np.abs(x - y))) * SCALE.get(f, 1.0)
            out["max_diff"][f] = max(out["max_diff"].get(f, 0.0), d)
        out["identical"] += int(same)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("old_root")
    ap.add_argument("new_root")
    args = ap.parse_args(argv)
    old_root, new_root = Path(args.old_root) / "sil", Path(args.new_root) / "sil"
    runs = sorted(p.relative_to(old_root).parent for p in old_root.rglob("run.lcmlog"))
    if not runs:
        print(f"compare_nav: no run.lcmlog under {old_root}", file=sys.stderr)
        return 2
    worst = 0
    for run in runs:
        new_log = new_root / run / "run.lcmlog"
        if not new_log.exists():
            print(f"{run}: missing in {new_root}")
            worst = 1
            continue
        try:
            r = compare_run(old_root / run / "run.lcmlog", new_log)
        except ValueError as err:
            print(f"compare_nav: {err}", file=sys.stderr)
            return 2
        n_old, n_new = r["messages"]
        if n_old != n_new:
            print(f"{run}: {n_old} vs {n_new} messages")
            worst = 1
            continue
        extra = (
            f" (fields in one version only: {', '.join(r['only_in_one'])})"
            if r["only_in_one"]
            else ""
        )
        if r["identical"] == n_old:
            print(f"{run}: {n_old} messages identical{extra}")
            continue
        worst = 1
        diffs = ", ".join(f"{k} {v:.3g}" for k, v in sorted(r["max_diff"].items()))
        print(f"{run}: {r['identical']}/{n_old} identical; max |diff| {diffs}{extra}")
    return worst


if __name__ == "__main__":
    sys.exit(main())
