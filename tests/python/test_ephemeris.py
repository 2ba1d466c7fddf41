"""The firmware's IS-GPS-200 satellite position, velocity and clock on *real* broadcast
ephemerides (data/real/brdc1820.10n, IGS merged navigation file of 2010-07-01: non-zero T_GD,
all six harmonic terms, delta-n and IDOT), against gnss_lib_py's independent implementation
(its RINEX parser and find_sv_states), for evaluation times from -2 h to +2 h around toe and
across a GPS week boundary. Tolerances (reliability issue): 1 cm, 1 mm/s, 1 cm of c * clock.

gnss_lib_py 1.1.0 forms the clock's t - toc without the week (`_estimate_sv_clock_corr`; its
week wrap test is `np.abs(x).any() > 302400`, always false), so for evaluations in the next
week its ephemeris is given the same toc expressed in that week (toc - 604800 s): the same
instant, the form that library can take. The orbit part handles the week itself."""

import subprocess

import numpy as np
import pytest
from conftest import BUILD, ROOT
from gnss_lib_py.parsers.rinex_nav import RinexNav
from gnss_lib_py.utils.sv_models import find_sv_states
from gnss_lib_py.utils.time_conversions import tow_to_gps_millis

NAV = ROOT / "data" / "real" / "brdc1820.10n"
FW_SATPOS = BUILD / "tests" / "firmware" / "fw_satpos"
C = 299792458.0
WEEK_S = 604800.0
FIELDS = [
    "sv_id",
    "gps_week",
    "t_oe",
    "t_oc",
    "sqrtA",
    "e",
    "i_0",
    "Omega_0",
    "omega",
    "M_0",
    "deltaN",
    "IDOT",
    "OmegaDot",
    "C_uc",
    "C_us",
    "C_ic",
    "C_is",
    "C_rc",
    "C_rs",
    "SVclockBias",
    "SVclockDrift",
    "SVclockDriftRate",
    "TGD",
]


@pytest.fixture(scope="module")
def nav():
    n = RinexNav(str(NAV))
    # One ephemeris per satellite (the first of the day), as a receiver would hold.
    _, first = np.unique(n["sv_id"], return_index=True)
    return n.copy(cols=sorted(first))


def _firmware(tmp_path, eph_rows, times):
    eph = tmp_path / "eph.bin"
    tim = tmp_path / "times.bin"
    out = tmp_path / "out.bin"
    np.asarray(eph_rows, dtype="<f8").tofile(eph)
    np.asarray(times, dtype="<f8").tofile(tim)
    subprocess.run([str(FW_SATPOS), "--ephemerides", eph, tim, out], check=True, timeout=60)
    return np.fromfile(out, dtype="<f8").reshape(-1, 10)


def _reference(row_nav, week, tow):
    s = find_sv_states(tow_to_gps_millis(week, tow), row_nav)

    def one(key):
        return float(np.atleast_1d(s[key])[0])

    pos = np.array([one("x_sv_m"), one("y_sv_m"), one("z_sv_m")])
    vel = np.array([one("vx_sv_mps"), one("vy_sv_mps"), one("vz_sv_mps")])
    return pos, vel, one("b_sv_m")


def _compare(nav, tmp_path, cases):
    """cases: (column, week, tow, toc_for_reference)."""
    eph_rows = [[float(nav[f][i]) for f in FIELDS] for i in range(len(nav))]
    fw = _firmware(tmp_path, eph_rows, [(i, w, t) for i, w, t, _ in cases])
    worst = np.zeros(3)
    for (i, w, t, toc_ref), r in zip(cases, fw, strict=True):
        assert r[9] == 0, f"firmware refused PRN {int(nav['sv_id'][i])}: status {r[9]}"
        ref_nav = nav.copy(cols=[i])
        ref_nav["t_oc"] = np.array([toc_ref])
        pos, vel, clk_m = _reference(ref_nav, w, t)
        worst = np.maximum(
            worst,
            [np.linalg.norm(r[1:4] - pos), np.linalg.norm(r[4:7] - vel), abs(C * r[7] - clk_m)],
        )
    return worst


def test_real_ephemerides_have_every_term(nav):
    for f in ("TGD", "C_rs", "C_rc", "C_us", "C_uc", "C_is", "C_ic", "deltaN", "IDOT"):
        assert np.count_nonzero(nav[f]) >= len(nav) - 1, f
    assert len(nav) >= 28


def test_firmware_matches_gnss_lib_py_within_two_hours_of_toe(nav, tmp_path):
    cases = []
    for i in range(len(nav)):
        week, toe, toc = int(nav["gps_week"][i]), float(nav["t_oe"][i]), float(nav["t_oc"][i])
        for dt in np.arange(-7200.0, 7201.0, 900.0):
            cases.append((i, week, toe + dt, toc))
    worst = _compare(nav, tmp_path, cases)
    print(
        f"{len(cases)} evaluations, {len(nav)} SVs: worst |dr| {worst[0]:.2e} m, |dv| "
        f"{worst[1]:.2e} m/s, c|dclk| {worst[2]:.2e} m"
    )
    assert worst[0] < 0.01 and worst[1] < 0.001 and worst[2] < 0.01


def test_firmware_matches_gnss_lib_py_across_a_week_boundary(nav, tmp_path):
    """The same ephemerides moved to 1 h before the end of their week: evaluations from -2 h
    to +2 h around toe run into the next week (week + 1, small tow)."""
    moved = nav.copy()
    shift = (WEEK_S - 3600.0) - moved["t_oe"]
    moved["t_oe"] = moved["t_oe"] + shift
    moved["t_oc"] = moved["t_oc"] + shift
    # M_0 is given at toe; moving toe is a different (but valid) orbit: both implementations
    # see the same numbers, which is all the comparison needs.
    cases = []
    for i in range(len(moved)):
        week, toe, toc = int(moved["gps_week"][i]), float(moved["t_oe"][i]), float(moved["t_oc"][i])
        for dt in np.arange(-7200.0, 7201.0, 900.0):
            t = toe + dt
            if t >= WEEK_S:
                cases.append((i, week + 1, t - WEEK_S, toc - WEEK_S))
            else:
                cases.append((i, week, t, toc))
    assert any(w > int(moved["gps_week"][0]) for _, w, _, _ in cases)
    worst = _compare(moved, tmp_path, cases)
    print(
        f"across the week: worst |dr| {worst[0]:.2e} m, |dv| {worst[1]:.2e} m/s, c|dclk| {worst[2]:.2e} m"
    )
    assert worst[0] < 0.01 and worst[1] < 0.001 and worst[2] < 0.01
