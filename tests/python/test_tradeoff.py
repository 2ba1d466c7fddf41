"""The modified filter's trade-off on ensembles (issue 13, item 3): the Pareto front is the
non-dominated set, and on a small grid (3 runs per filter and world, paired seeds) the
campaign marks the paper's two filters and shows what the paper says of them: in the harsh
world the modified filter's errors are far below the paper filter's on every quantity."""

import json

import numpy as np
from oscnav_tools import tradeoff


def test_pareto_front_is_the_non_dominated_set():
    pts = np.array([[1, 5], [2, 2], [3, 1], [2, 3], [4, 4], [1, 5], [0.5, 9]])
    front = set(tradeoff.pareto_front(pts).tolist())
    # (2, 3) is dominated by (2, 2); (4, 4) by (2, 2); the two (1, 5) tie: both kept
    assert front == {0, 1, 2, 5, 6}


def test_grid_holds_the_paper_filters_once():
    names = [n for n, _ in tradeoff.variants(tradeoff.GRIDS["full"])]
    assert names[:3] == ["paper", "modified", "adaptive"] and len(set(names)) == len(names)
    assert "nowarm_q0" not in names and "warm_q1_s3.05_tau100" not in names
    assert len(names) == 3 + 6 + 7 * 9 - 1  # 7 noise levels, 3 x 3 warm-up priors, 2 copies out


def test_small_campaign(tmp_path):
    rc = tradeoff.main(["--grid", "small", "-n", "3", "--workers", "1", "--out-dir", str(tmp_path)])
    assert rc == 0
    root = tmp_path / "tradeoff"
    res = json.loads((root / "tradeoff.json").read_text())
    assert res["runs"] == 3
    assert (root / "index.html").exists() and (root / "tradeoff.png").stat().st_size > 20_000
    rms = res["rms"]
    for q in tradeoff.QUANTITIES:
        print(q, {n: (round(r["benign"][q], 3), round(r["harsh"][q], 3)) for n, r in rms.items()})
        assert rms["modified"]["harsh"][q] < 0.5 * rms["paper"]["harsh"][q], q
        pts = np.array([[rms[n]["benign"][q], rms[n]["harsh"][q]] for n in rms])
        names = list(rms)
        assert sorted(res["front"][q]) == sorted(names[i] for i in tradeoff.pareto_front(pts))
