"""Consistent ranging (issue "Filter design beyond the paper", item 1): on a baseline ensemble
paired by seed (N = 20), the receiver with range-bias states and the common ionosphere state
(receivers/consistent.toml) puts the clock phase inside its 3 sigma in more epochs than the
paper filter, by more than the confidence intervals of the two fractions (the paper filter:
80.5 % [64.0, 96.9]; consistent: 100.0 % [99.9, 100.0], measured), with horizontal position RMS
no worse (3.32 m against 3.35 m measured; allowed 5 % for the ensemble's spread). The same
receiver's matched-model ensemble (truth drawn from its own 25-state model) is chi-square
consistent: the model the firmware carries is the one it claims."""

import os
import subprocess
import sys

import numpy as np
from conftest import ROOT
from oscnav_tools import ensemble, montecarlo

MC = [sys.executable, "-m", "oscnav_tools.montecarlo"]
ENV = {**os.environ, "PYTHONPATH": str(ROOT / "host_sim" / "python")}
RUNS = 20


def _campaign(tmp_path, receiver, truth="world"):
    r = subprocess.run(
        [*MC, "--scenario", "baseline", "--receiver", receiver, "-n", str(RUNS),
         "--block", "5", "--workers", "2", "--truth", truth, "--campaign", receiver,
         "--out-dir", str(tmp_path)],
        env=ENV, capture_output=True, text=True,
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    return montecarlo.read_pair(tmp_path / receiver, "baseline", receiver, "samples"), r


def _horizontal_rms(samples):
    e_n = samples.column("err_n").to_numpy()
    e_e = samples.column("err_e").to_numpy()
    return float(np.sqrt(np.mean(e_n**2 + e_e**2)))


def test_range_bias_states_make_the_clock_phase_sigma_honest(tmp_path):
    paper, _ = _campaign(tmp_path, "paper")
    cons, _ = _campaign(tmp_path, "consistent")
    assert np.array_equal(
        np.unique(paper.column("seed").to_numpy()), np.unique(cons.column("seed").to_numpy())
    ), "the two ensembles must be paired by seed"
    p = ensemble.sample_stats(paper)
    c = ensemble.sample_stats(cons)
    for q in montecarlo.QUANTITY_COLUMNS:
        print(f"{q:22s} paper {100 * p[q]['inside_3sigma']:5.1f} % "
              f"[{100 * p[q]['inside_3sigma_ci95'][0]:5.1f}, {100 * p[q]['inside_3sigma_ci95'][1]:5.1f}]"
              f"   consistent {100 * c[q]['inside_3sigma']:5.1f} % "
              f"[{100 * c[q]['inside_3sigma_ci95'][0]:5.1f}, {100 * c[q]['inside_3sigma_ci95'][1]:5.1f}]")  # fmt: skip
    clock_p, clock_c = p["clock_phase_m"], c["clock_phase_m"]
    # beyond both intervals: the consistent filter's lower bound above the paper's upper bound
    assert clock_c["inside_3sigma_ci95"][0] > clock_p["inside_3sigma_ci95"][1], (clock_p, clock_c)
    assert clock_c["inside_3sigma"] >= 0.99
    # position and altitude stay honest too
    for q in ("north_m", "east_m", "altitude_m"):
        assert c[q]["inside_3sigma"] >= 0.99, (q, c[q]["inside_3sigma"])
    h_p, h_c = _horizontal_rms(paper), _horizontal_rms(cons)
    print(f"horizontal RMS: paper {h_p:.3f} m, consistent {h_c:.3f} m")
    assert h_c <= 1.05 * h_p


def test_consistent_receiver_matched_model_ensemble_is_chi_square_consistent(tmp_path):
    _campaign(tmp_path, "consistent", truth="matched")
    c = ensemble.consistency(
        montecarlo.read_pair(tmp_path / "consistent", "baseline", "consistent", "epochs")
    )
    lo, hi = c["nees_bounds"]
    print(f"consistent, matched model: NEES {c['nees_mean']:.2f} in [{lo:.2f}, {hi:.2f}] "
          f"({c['states']} states), NIS/meas {c['nis_mean']:.3f} in {c['nis_bounds']}")  # fmt: skip
    assert c["states"] == 25  # 20 + ionosphere + 4 range-bias slots
    assert lo <= c["nees_mean"] <= hi
    assert c["nis_bounds"][0] <= c["nis_mean"] <= c["nis_bounds"][1]
