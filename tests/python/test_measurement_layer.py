"""The replay's measurement layer (issue 14, item 2, first part): the broadcast Klobuchar
ionosphere against gnss_lib_py's independent implementation, Saastamoinen against its
standard-atmosphere magnitudes, and the whole layer end to end: a plain least-squares single
point solution from its corrected pseudo-ranges on station 0759 lands where RTKLIB's does
(0.52 m horizontal, 1.09 m vertical RMS), which it cannot with a correction's sign or size
wrong (without the ionosphere correction the height is off by metres)."""

import math

import numpy as np
import pytest
from conftest import ROOT

from oscnav_tools.realdata import measurement_layer as ml
from oscnav_tools.realdata import rinex_input, rtklib

OBS = ROOT / "data" / "real" / "07590920.05o"
NAV = ROOT / "data" / "real" / "07590920.05n"
C = 299792458.0
OMEGA_E = 7.2921151467e-5


@pytest.fixture(scope="module")
def data():
    obs = rinex_input.load_observations(OBS)
    nav = rinex_input.load_navigation(NAV)
    return obs, nav, ml.corrected_epochs(obs, nav)[0]


def test_klobuchar_agrees_with_gnss_lib_py(data):
    from gnss_lib_py.navdata.navdata import NavData
    from gnss_lib_py.utils.gnss_models import _calculate_iono_delay

    obs, nav, epochs = data
    rx = obs.position
    params = {"gps": np.vstack([nav.klobuchar_alpha, nav.klobuchar_beta])}
    n = 0
    for e in epochs[::20]:
        pos = ml.satellite_positions(NAV, e["gps_s"] - 0.075, [c["prn"] for c in e["channels"]])
        for c in e["channels"]:
            sv = NavData()
            for a, v in zip("xyz", pos[c["prn"]], strict=True):
                sv[f"{a}_sv_m"] = np.array([v])
                sv[f"v{a}_sv_mps"] = np.array([0.0])
            ref = _calculate_iono_delay(e["gps_s"] * 1e3, params, rx, sv_posvel=sv)
            # gnss_lib_py's obliquity factor uses 1.6755 rad where IS-GPS-200's
            # 1 + 16 (0.53 - E)^3 means 0.53 pi = 1.6650 rad: up to ~2 % apart
            assert c["iono_m"] == pytest.approx(float(np.atleast_1d(ref)[0]), rel=0.025)
            n += 1
    assert n > 30


def test_saastamoinen_magnitudes():
    lat = math.radians(45.0)
    zenith = ml.saastamoinen_delay(lat, 0.0, math.pi / 2)
    assert 2.35 < zenith < 2.50  # 2.31 m hydrostatic + ~0.12 m wet (70 %, 15 C)
    assert ml.saastamoinen_delay(lat, 0.0, math.radians(30.0)) == pytest.approx(2 * zenith)
    assert ml.saastamoinen_delay(lat, 2000.0, math.pi / 2) < 0.8 * zenith  # thinner air
    assert ml.saastamoinen_delay(lat, 0.0, -0.1) == 0.0


def _satellites(epochs):
    """Per epoch, per channel: the satellite position at transmit time from gnss_lib_py, its
    clock (polynomial, relativistic, minus T_GD), the corrected pseudo-range and the
    ionosphere correction applied to it (computed once for both solutions below)."""
    from gnss_lib_py.parsers.rinex_nav import RinexNav
    from gnss_lib_py.utils.sv_models import find_sv_states
    from gnss_lib_py.utils.time_conversions import tow_to_gps_millis

    rn = RinexNav(str(NAV))
    toe = tow_to_gps_millis(rn["gps_week"], rn["t_oe"])
    out = []
    for e in epochs:
        rows = []
        for c in e["channels"]:
            t_tx = e["gps_s"] - c["pseudorange"] / C  # on the satellite's clock
            k = np.where(rn["sv_id"] == c["prn"])[0]
            j = int(k[np.argmin(np.abs(toe[k] - t_tx * 1e3))])
            st = find_sv_states(t_tx * 1e3, rn.copy(cols=[j]))
            # in GPS time: less the satellite clock offset (up to ~1 ms: 4 m of orbit)
            t_tx -= float(np.atleast_1d(st["b_sv_m"])[0]) / C
            st = find_sv_states(t_tx * 1e3, rn.copy(cols=[j]))
            p = np.array([float(np.atleast_1d(st[f"{a}_sv_m"])[0]) for a in "xyz"])
            clk = float(np.atleast_1d(st["b_sv_m"])[0])  # gnss_lib_py's: T_GD already in
            rows.append((p, c["pseudorange"] + clk, c["iono_m"]))
        out.append(rows)
    return out


def _spp(satellites, use_iono=True):
    """Plain iterative least squares per epoch (x, y, z, c dt) with Sagnac rotation: the test's
    own reference solver, unweighted; use_iono=False puts the ionosphere correction back."""
    sols = []
    for sats in satellites:
        rows = [(p, pr + (0.0 if use_iono else iono)) for p, pr, iono in sats]
        if len(rows) < 5:
            continue
        x = np.zeros(4)
        for _ in range(8):
            h, r = [], []
            for p, pr in rows:
                tau = np.linalg.norm(p - x[:3]) / C
                rot = OMEGA_E * tau  # Earth rotation during the transit (Sagnac)
                pe = np.array([p[0] * math.cos(rot) + p[1] * math.sin(rot),
                               -p[0] * math.sin(rot) + p[1] * math.cos(rot), p[2]])  # fmt: skip
                rho = np.linalg.norm(pe - x[:3])
                h.append(np.r_[(x[:3] - pe) / rho, 1.0])
                r.append(pr - rho - x[3])
            dx = np.linalg.lstsq(np.array(h), np.array(r), rcond=None)[0]
            x += dx
        sols.append(x[:3])
    return np.array(sols)


def test_corrected_pseudoranges_position_like_rtklib(data):
    obs, nav, epochs = data
    assert len(epochs) == 120
    assert all(all(math.degrees(c["elevation"]) >= 10.0 for c in e["channels"]) for e in epochs)
    sats = _satellites(epochs)
    s = rtklib.statistics(rtklib.enu_errors(_spp(sats), obs.position))
    print("measurement layer + least squares:", s)
    assert s["epochs"] == 120
    assert s["horizontal_rms_m"] < 1.5 * 0.52 and s["vertical_rms_m"] < 1.5 * 1.09
    no_iono = rtklib.statistics(rtklib.enu_errors(_spp(sats, False), obs.position))
    print("without the ionosphere correction:", no_iono)
    assert no_iono["vertical_rms_m"] > 2.0 * s["vertical_rms_m"]
