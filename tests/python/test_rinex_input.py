"""Real receiver data in (issue 14, item 1): RINEX read with georinex, the L1 range rate from
differenced carrier phase with its gap, loss-of-lock and cycle-slip checks, and bad inputs
refused with a clear message and a non-zero exit, nothing half-written."""

import os
import subprocess
import sys

import numpy as np
import pytest
from conftest import ROOT
from oscnav_tools import rinex_input as ri

OBS = ROOT / "data" / "real" / "07590920.05o"
NAV = ROOT / "data" / "real" / "07590920.05n"
OTHER_DAY_NAV = ROOT / "data" / "real" / "brdc1820.10n"


@pytest.fixture(scope="module")
def obs():
    return ri.load_observations(OBS)


def test_station_0759(obs):
    assert len(obs.gps_s) == 120 and obs.interval_s == 30.0 and len(obs.sv) == 11
    assert obs.doppler is None and obs.phase2 is not None
    assert obs.position == pytest.approx([-3976219.5082, 3382372.5671, 3652512.9849])
    nav = ri.load_navigation(NAV)
    assert len(nav.ephemerides) == 162 and nav.klobuchar_alpha[0] == pytest.approx(1.118e-08)
    assert nav.klobuchar_beta[0] == pytest.approx(8.806e04)
    e = nav.ephemerides[0]
    for k in ("sqrt_a", "e", "i0", "omega0", "omega", "m0", "delta_n", "idot", "omega_dot",
              "cuc", "cus", "crc", "crs", "cic", "cis", "af0", "af1", "af2", "tgd", "iode"):  # fmt: skip
        assert np.isfinite(e[k]), k
    assert ri.check_consistent(obs, nav)["without_ephemeris"] == []


def test_range_rate_from_phase_agrees_with_the_code_rate(obs):
    rate, why = ri.range_rates(obs)
    print(why)
    assert why == {"gap": 0, "loss_of_lock": 5, "cycle_slip": 0, "no_phase": 9}
    code = np.diff(obs.pr, axis=0) / np.diff(obs.gps_s)[:, None]
    d = rate[1:] - code
    assert np.nanstd(d) < 0.03 and np.nanmax(np.abs(d)) < 0.1  # code noise over 30 s
    assert np.isfinite(rate).sum() == 926


def test_cycle_slip_and_gap_are_refused(obs):
    import copy

    o = copy.deepcopy(obs)
    j = next(j for j in range(len(o.sv)) if np.all(np.isfinite(o.phase[40:60, j])))
    o.phase[50:, j] += 3.0  # a 3-cycle slip on L1 at epoch 50, no loss-of-lock flag
    rate, why = ri.range_rates(o)
    assert why["cycle_slip"] == 1 and np.isnan(rate[50, j]) and np.isfinite(rate[51, j])
    keep = np.r_[0:70, 71:120]  # epoch 70 missing: a 60-s gap
    g = copy.deepcopy(obs)
    g.gps_s, g.pr, g.phase, g.lli = g.gps_s[keep], g.pr[keep], g.phase[keep], g.lli[keep]
    g.phase2 = g.phase2[keep]
    rate, why = ri.range_rates(g)
    assert why["gap"] == int(np.sum(np.isfinite(g.phase[70]))) and np.all(np.isnan(rate[70]))


def _cli(*args, out=None):
    cmd = [sys.executable, "-m", "oscnav_tools.rinex_input", *map(str, args)]
    cmd += ["--out", str(out)] if out else []
    env = dict(os.environ, PYTHONPATH=str(ROOT / "host_sim" / "python"))
    return subprocess.run(cmd, capture_output=True, text=True, timeout=120, env=env)


def test_bad_inputs_are_refused_and_nothing_is_written(tmp_path):
    text = OBS.read_text()
    cut_line = tmp_path / "cut_line.05o"
    cut_line.write_text(text[:40000])  # ends inside a line
    lines = text.splitlines(keepends=True)
    epoch = [i for i, ln in enumerate(lines) if ri.EPOCH2.match(ln)][-2]
    cut_epoch = tmp_path / "cut_epoch.05o"
    cut_epoch.write_text("".join(lines[: epoch + 3]))  # the epoch line and one satellite
    nav_lines = NAV.read_text().splitlines(keepends=True)
    end = next(i for i, ln in enumerate(nav_lines) if "END OF HEADER" in ln) + 1
    observed = set(ri.load_observations(OBS).sv)
    body = [
        "".join(nav_lines[i : i + 8])
        for i in range(end, len(nav_lines), 8)
        if int(nav_lines[i][:2]) not in observed
    ]
    foreign = tmp_path / "foreign.05n"
    foreign.write_text("".join(nav_lines[:end]) + "".join(body))
    cases = [
        (cut_line, NAV, "truncated (the file ends inside a line)"),
        (cut_epoch, NAV, "truncated (the last epoch announces"),
        (OBS, OTHER_DAY_NAV, "of another day"),
        (OBS, foreign, "no ephemeris for the observed satellites"),
        (tmp_path / "missing.05o", NAV, "no such file"),
    ]
    for o, n, message in cases:
        out = tmp_path / "epochs.npz"
        r = _cli(o, n, out=out)
        assert r.returncode == 1, (o, n, r.stdout, r.stderr)
        assert message in r.stderr and "Traceback" not in r.stderr, r.stderr
        assert not out.exists() and not list(tmp_path.glob("*.npz")), "something was written"
    r = _cli(OBS, NAV, out=tmp_path / "ok" / "epochs.npz")
    assert r.returncode == 0, r.stderr
    d = np.load(tmp_path / "ok" / "epochs.npz")
    assert d["pr"].shape == (120, 11)
