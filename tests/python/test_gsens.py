"""The oscillator's g-sensitivity estimated in flight (issue 24): the receiver with three Gamma
states (receivers/gsens.toml) against the paper's filter, on paired ensembles of the all-axes
world (scenarios/gsens_all_axes.toml: Gamma = 1 ppb/g per body axis, level accelerations and
flat turns that move the specific force along x, y and z) and of the same world without
g-sensitivity (the floor), and in benign worlds (Gamma = 0).

Bounds, and why:
- clock-frequency RMS (after the first minute) of the Gamma receiver within 10 % of the floor's
  (the issue's bound; measured 8.8 % on 30 runs), and below the paper filter's beyond the paired
  95 % interval;
- Gamma per axis by the end: each run's estimate within 20 % of the truth or 2 of its own sigma
  in at least 80 % of runs (a consistent estimator gives 95 %; measured x 97 %, y 97 %, z 83 %:
  z is pulled low by the clock effects the paper's filter does not model, which the
  manoeuvres' z excitation shares), and the ensemble mean within 2 sigma of the truth;
- benign (baseline, Gamma = 0): horizontal position and velocity RMS within 2 % of the paper
  filter's (measured +0.05 %, -0.02 %);
- unexcited axes (a static site: f_b constant, its gravity part absorbed by the clock frequency):
  every sigma within 5 % of the prior after an hour (measured x, y 0.99999, z 0.958 of it), and
  the estimates near 0 (no drift)."""

import subprocess
import sys

import numpy as np
from conftest import ROOT

from oscnav_tools.analysis import errors as er
from oscnav_tools.analysis.gsens import PER_PPB_PER_G
from oscnav_tools.montecarlo import engine

N = 30  # paired runs; 0.12 s each in-process
G_WORLD = str(ROOT / "scenarios" / "gsens_all_axes.toml")
FLOOR = str(ROOT / "scenarios" / "gsens_all_axes_floor.toml")
GSENS, PAPER = (str(ROOT / "receivers" / f"{r}.toml") for r in ("gsens", "paper"))
GS = 20  # Gamma_x's index: after the paper's 20 states


def _rms(x, t):
    return float(np.sqrt(np.mean(x[t > 60.0] ** 2)))


def test_gamma_states_on_paired_ensembles():
    m = engine.import_mission()
    freq = {"paper": [], "gsens": [], "floor": []}
    gam, sig = [], []
    benign = {"paper": [], "gsens": []}
    for i in range(N):
        seed = engine.derive_seed(2026, i)
        for key, sc, rx in (("paper", G_WORLD, PAPER), ("gsens", G_WORLD, GSENS), ("floor", FLOOR, PAPER)):  # fmt: skip
            d = m.run(sc, rx, seed=seed, truth="world")
            e = er.errors_from_arrays(d)
            freq[key].append(_rms(e.freq, e.t))
            if key == "gsens":
                gam.append(np.array(d["state"])[-1, GS : GS + 3] / PER_PPB_PER_G)
                sig.append(np.array(d["sigma"])[-1, GS : GS + 3] / PER_PPB_PER_G)
        for key, rx in (("paper", PAPER), ("gsens", GSENS)):
            d = m.run(str(ROOT / "scenarios" / "baseline.toml"), rx, seed=seed, truth="world")
            e = er.errors_from_arrays(d)
            benign[key].append((_rms(e.horiz_pos, e.t), _rms(e.horiz_vel, e.t)))
    f = {k: np.array(v) for k, v in freq.items()}
    diff = f["paper"] - f["gsens"]
    ci = 1.96 * diff.std(ddof=1) / np.sqrt(N)
    removed = (f["paper"].mean() - f["gsens"].mean()) / (f["paper"].mean() - f["floor"].mean())
    gam, sig = np.array(gam), np.array(sig)
    ok = (np.abs(gam - 1.0) <= np.maximum(0.2, 2.0 * sig)).mean(axis=0)
    b = {k: np.array(v).mean(axis=0) for k, v in benign.items()}
    print(f"\nclock frequency RMS [m/s]: paper {f['paper'].mean():.4f}, Gamma states "
          f"{f['gsens'].mean():.4f}, floor {f['floor'].mean():.4f}; paper - Gamma "
          f"{diff.mean():.4f} +- {ci:.4f}; g-induced part removed {removed:.0%}\n"
          f"Gamma [ppb/g] mean {gam.mean(0).round(3)} sd {gam.std(0).round(3)} filter sigma "
          f"{sig.mean(0).round(3)}; runs within 20 % or 2 sigma {ok.round(2)}\n"
          f"benign: H position {b['gsens'][0] / b['paper'][0]:.4f}, H velocity "
          f"{b['gsens'][1] / b['paper'][1]:.4f} of the paper filter's")  # fmt: skip
    assert f["gsens"].mean() <= 1.10 * f["floor"].mean()
    assert diff.mean() - ci > 0.0
    assert np.all(ok >= 0.80), ok
    assert np.all(np.abs(gam.mean(0) - 1.0) <= 2.0 * sig.mean(0))
    assert abs(b["gsens"][0] / b["paper"][0] - 1.0) <= 0.02
    assert abs(b["gsens"][1] / b["paper"][1] - 1.0) <= 0.02


def test_unexcited_axes_keep_their_prior():
    m = engine.import_mission()
    d = m.run(str(ROOT / "scenarios" / "static_site.toml"), GSENS, seed=5, truth="world")
    sigma = np.array(d["sigma"])[-1, GS : GS + 3] / PER_PPB_PER_G
    est = np.array(d["state"])[-1, GS : GS + 3] / PER_PPB_PER_G
    prior = np.array(d["sigma"])[0, GS : GS + 3] / PER_PPB_PER_G
    print(
        f"\nstatic site, 1 h: sigma {sigma.round(5)} of prior {prior.round(5)}; estimate {est.round(4)}"
    )
    assert np.allclose(prior, 1.0, rtol=1e-6)
    assert np.all(sigma >= 0.95 * prior) and np.all(sigma <= prior * (1 + 1e-9))
    assert np.all(np.abs(est) <= 0.5 * sigma)  # no drift where nothing is learnt


def test_observability_report_through_the_sil_chain(tmp_path):
    """The all-axes mission over LCM with the Gamma receiver, and the report of what it taught
    the filter: every direction flown (information condition below 10), y the best observed
    axis (the flat turns' 3.5 m/s^2), each sigma below its prior."""
    from oscnav_tools.analysis import gsens
    from oscnav_tools.sil import chain as sil

    sil.run_scenario(ROOT / "scenarios" / "gsens_all_axes.toml", tmp_path, receiver=ROOT / "receivers" / "gsens.toml",
                     progress=lambda *_: None)  # fmt: skip
    r = gsens.analyse(tmp_path / "run.lcmlog", ROOT / "scenarios" / "gsens_all_axes.toml")
    print(r["final_gamma_ppb_per_g"], r["final_sigma_ppb_per_g"], r["information_condition"])
    assert r["first_state"] == GS and r["truth_ppb_per_g"] == [1.0, 1.0, 1.0]
    assert r["information_condition"] < 10.0 and min(r["information_eigenvalues"]) > 50.0
    s = r["final_sigma_ppb_per_g"]
    assert max(s) < 0.7 and s[1] == min(s)
    res = subprocess.run(
        [sys.executable, "-m", "oscnav_tools.analysis.gsens", str(tmp_path), "--scenario",
         str(ROOT / "scenarios" / "gsens_all_axes.toml")],
        capture_output=True, text=True, check=False, timeout=120,
    )  # fmt: skip
    assert res.returncode == 0 and "after flat turn left" in res.stdout, res.stderr
