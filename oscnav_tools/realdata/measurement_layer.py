"""The replay's measurement layer (issue 14, item 2, first part): what a receiver applies to
its raw measurements before the navigation filter, for real RINEX data.

Who corrects what (the filter's side is firmware/README.md):
- here: the ionosphere (the broadcast Klobuchar model, IS-GPS-200 20.3.3.5.2.5), the
  troposphere (Saastamoinen 1972 with a standard atmosphere), the elevation mask, and the
  range rate from differenced carrier phase (rinex_input.range_rates);
- in the firmware: the satellite clock (af0..af2, the relativistic term, T_GD) and the
  satellite position from the broadcast ephemeris, the Sagnac term.

  python -m oscnav_tools.realdata.measurement_layer OBS NAV   (prints the corrections per satellite)
"""

import math
import sys
import warnings

import numpy as np

from oscnav_tools.realdata import rinex_input
from oscnav_tools.realdata.rtklib import ecef_to_geodetic

C = 299792458.0
PI = math.pi
MASK_DEG = 10.0  # [deg] the elevation mask (RTKLIB's in the comparison)


def klobuchar_delay(lat, lon, az, el, tow, alpha, beta) -> float:
    """L1 ionospheric delay [m] of the broadcast model, IS-GPS-200 20.3.3.5.2.5 (angles in
    the ICD's semicircles internally; lat, lon, az, el given in radians; tow in s)."""
    e = el / PI
    psi = 0.0137 / (e + 0.11) - 0.022  # earth-centred angle [semicircles]
    phi_i = lat / PI + psi * math.cos(az)  # ionospheric point latitude
    phi_i = max(-0.416, min(0.416, phi_i))
    lam_i = lon / PI + psi * math.sin(az) / math.cos(phi_i * PI)
    phi_m = phi_i + 0.064 * math.cos((lam_i - 1.617) * PI)  # geomagnetic latitude
    t = (4.32e4 * lam_i + tow) % 86400.0  # local time [s]
    f = 1.0 + 16.0 * (0.53 - e) ** 3  # obliquity factor
    amp = max(0.0, sum(a * phi_m**n for n, a in enumerate(alpha)))
    per = max(72000.0, sum(b * phi_m**n for n, b in enumerate(beta)))
    x = 2.0 * PI * (t - 50400.0) / per
    if abs(x) < 1.57:
        return C * f * (5.0e-9 + amp * (1.0 - x * x / 2.0 + x**4 / 24.0))
    return C * f * 5.0e-9


def saastamoinen_delay(lat, h, el, humidity=0.7) -> float:
    """Tropospheric delay [m] of Saastamoinen (1972), hydrostatic + wet, with the standard
    atmosphere at height h (pressure 1013.25 hPa, 15 C at sea level, lapse 6.5 K/km,
    relative humidity 70 %), mapped by 1/cos(zenith). Zero below the mask's use (el <= 0)."""
    if el <= 0.0:
        return 0.0
    h = max(0.0, h)
    p = 1013.25 * (1.0 - 2.2557e-5 * h) ** 5.2568  # [hPa]
    t = 15.0 - 6.5e-3 * h + 273.16  # [K]
    e = 6.108 * humidity * math.exp((17.15 * t - 4684.0) / (t - 38.45))  # water vapour [hPa]
    z = PI / 2.0 - el
    dry = 0.0022768 * p / (1.0 - 0.00266 * math.cos(2.0 * lat) - 0.00028 * h / 1e3)
    wet = 0.002277 * (1255.0 / t + 0.05) * e
    return (dry + wet) / math.cos(z)


def az_el(rx_ecef, sv_ecef) -> tuple:
    """Azimuth and elevation [rad] of a satellite seen from rx (local east/north/up)."""
    lat, lon, _ = ecef_to_geodetic(rx_ecef)
    d = np.asarray(sv_ecef, dtype=float) - np.asarray(rx_ecef, dtype=float)
    sl, cl, so, co = math.sin(lat), math.cos(lat), math.sin(lon), math.cos(lon)
    east = -so * d[0] + co * d[1]
    north = -sl * co * d[0] - sl * so * d[1] + cl * d[2]
    up = cl * co * d[0] + cl * so * d[1] + sl * d[2]
    return math.atan2(east, north) % (2 * PI), math.atan2(up, math.hypot(east, north))


def _nav_records(nav_path):
    """The navigation file's records (gnss_lib_py) and the columns the search needs, read
    once per file."""
    from gnss_lib_py.parsers.rinex_nav import RinexNav  # noqa: PLC0415
    from gnss_lib_py.utils.time_conversions import tow_to_gps_millis  # noqa: PLC0415

    cached = _nav_cache.get(str(nav_path))
    if cached is None:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            nav = RinexNav(str(nav_path))
        toe = np.asarray(tow_to_gps_millis(nav["gps_week"], nav["t_oe"]), dtype=float)
        # GPS records only: in a mixed file GLONASS R01, Galileo E01, BeiDou C01 share the
        # number, and a nearer toe of theirs propagated as a GPS orbit gives NaN (issue 26)
        gps = np.asarray(nav["gnss_id"]) == "gps"
        cached = _nav_cache[str(nav_path)] = (nav, toe, np.asarray(nav["sv_id"]), gps)
    return cached


def satellite_positions_at(nav_path, gps_s, prns) -> np.ndarray:
    """ECEF positions [m] (N x 3) of satellite prns[i] at gps_s[i], each from its broadcast
    ephemeris with the nearest toe (gnss_lib_py's IS-GPS-200 implementation, one call for all:
    it takes a time per column); NaN rows where the file has no GPS ephemeris for it. The
    measurement layer uses them for elevation and azimuth only: the filter computes its own
    from the same ephemerides."""
    from gnss_lib_py.utils.sv_models import find_sv_states  # noqa: PLC0415

    nav, toe_ms, sv_id, is_gps = _nav_records(nav_path)
    t_ms = np.asarray(gps_s, dtype=float) * 1e3
    out = np.full((len(t_ms), 3), np.nan)
    rows, cols = [], []
    for i, (t, prn) in enumerate(zip(t_ms, prns, strict=True)):
        k = np.where((sv_id == prn) & is_gps)[0]
        if len(k):
            rows.append(i)
            cols.append(int(k[np.argmin(np.abs(toe_ms[k] - t))]))
    if cols:
        st = find_sv_states(t_ms[rows], nav.copy(cols=cols))
        out[rows] = np.column_stack([np.atleast_1d(st[f"{a}_sv_m"]) for a in "xyz"])
    return out


def satellite_positions(nav_path, gps_s: float, prns: list) -> dict:
    """{prn: ECEF position [m]} of the given satellites at gps_s (satellite_positions_at)."""
    pos = satellite_positions_at(nav_path, [gps_s] * len(prns), prns)
    return {int(p): pos[i] for i, p in enumerate(prns) if np.all(np.isfinite(pos[i]))}


def satellite_velocities(nav_path, gps_s: float, prns: list) -> dict:
    """(position [m], velocity [m/s]) ECEF of the given satellites (as satellite_positions):
    the central difference over 1 s."""
    n = len(prns)
    pos = satellite_positions_at(nav_path, [gps_s - 0.5] * n + [gps_s + 0.5] * n, list(prns) * 2)
    return {
        int(p): ((pos[i] + pos[n + i]) / 2.0, pos[n + i] - pos[i])
        for i, p in enumerate(prns)
        if np.all(np.isfinite(pos[i])) and np.all(np.isfinite(pos[n + i]))
    }


_nav_cache: dict = {}


def instantaneous_range_rates(obs) -> np.ndarray:
    """Range rate [m/s] at each epoch's time tag, what the filter's pseudo-range-rate model
    is (an instantaneous rate): the phase rates of rinex_input.range_rates are means over the
    interval before the epoch, centred half an interval back, off by the line-of-sight
    acceleration times T/2 (~0.1 m/s^2 x 15 s = 1.5 m/s at 30 s). Extrapolating the last two
    means linearly to the epoch, r(t_k) = (3 r_k - r_(k-1)) / 2, is the causal second-order
    backward difference of the phase, (3 phi_k - 4 phi_(k-1) + phi_(k-2)) lambda / 2T: its
    error is the jerk times T^2/3, below 0.01 m/s here. NaN where either mean was refused.
    Where the file has an L1 Doppler (D1 / D1C), the Doppler is used instead."""
    mean, _ = rinex_input.range_rates(obs)
    out = np.full(mean.shape, np.nan)
    out[2:] = 1.5 * mean[2:] - 0.5 * mean[1:-1]
    if obs.doppler is not None:  # a measured Doppler is the rate at the time tag itself
        # RINEX Doppler is positive for an approaching satellite (RINEX 3.04, 5.9)
        dop = -np.asarray(obs.doppler, dtype=float) * rinex_input.LAMBDA_L1
        out = np.where(np.isfinite(dop), dop, out)
    return out


DROP_REASONS = {
    "no_pseudorange": "tracked (phase, Doppler or signal strength) but no L1 C/A pseudo-range",
    "no_ephemeris": "no GPS ephemeris for the satellite in the navigation file",
    "satellite_position": "satellite position not computable from its ephemeris",
    "below_mask": "below the elevation mask",
    "correction": "ionosphere or troposphere correction not computable",
}


def _tracked(obs, k: int) -> np.ndarray:
    """Satellites with any L1 observable at epoch k."""
    any_ = np.isfinite(obs.pr[k]) | np.isfinite(obs.phase[k])
    for extra in (obs.doppler, obs.cn0):
        if extra is not None:
            any_ |= np.isfinite(extra[k])
    return any_


def corrected_epochs(obs, nav, rx_ecef=None, mask_deg: float = MASK_DEG) -> tuple:
    """(epochs, drops). Per epoch: GPS week and time of week of the receiver's time tag, and
    per satellite above the mask the pseudo-range less the Klobuchar and Saastamoinen delays,
    the range rate at the time tag (instantaneous_range_rates; NaN where refused), C/N0 (0
    where the file has none), the elevation and the two corrections. A satellite without a
    usable pseudo-range is dropped before it is written and counted by reason (DROP_REASONS);
    nothing non-finite is handed on as valid. rx_ecef: the receiver's approximate position
    for the corrections and the mask (default: the RINEX header's, what a receiver has from
    its last fix)."""
    rx = np.asarray(obs.position if rx_ecef is None else rx_ecef, dtype=float)
    lat, lon, h = ecef_to_geodetic(rx)
    rate = instantaneous_range_rates(obs)
    have_eph = {e["prn"] for e in nav.ephemerides}
    drops = dict.fromkeys(DROP_REASONS, 0)
    seen_at = []  # per epoch: (column, PRN) of the satellites with a pseudo-range and a set
    for k in range(len(obs.gps_s)):
        tracked = _tracked(obs, k)
        drops["no_pseudorange"] += int(np.sum(tracked & ~np.isfinite(obs.pr[k])))
        seen = [(j, sv) for j, sv in enumerate(obs.sv) if np.isfinite(obs.pr[k, j])]
        drops["no_ephemeris"] += sum(1 for _, sv in seen if sv not in have_eph)
        seen_at.append([(j, sv) for j, sv in seen if sv in have_eph])
    # one orbit evaluation for the whole file, at each epoch's time less 75 ms (a light time)
    times = [float(t) - 0.075 for t, seen in zip(obs.gps_s, seen_at, strict=True) for _ in seen]
    all_pos = satellite_positions_at(nav.path, times, [sv for seen in seen_at for _, sv in seen])
    out, row = [], 0
    for k, t in enumerate(obs.gps_s):
        week, tow = int(t // 604800.0), float(t % 604800.0)
        chans = []
        for j, sv in seen_at[k]:
            p = all_pos[row]
            row += 1
            if not np.all(np.isfinite(p)):
                drops["satellite_position"] += 1
                continue
            az, el = az_el(rx, p)
            if not math.degrees(el) >= mask_deg:
                drops["below_mask"] += 1
                continue
            iono = klobuchar_delay(lat, lon, az, el, tow, nav.klobuchar_alpha, nav.klobuchar_beta)
            tropo = saastamoinen_delay(lat, h, el)
            pr = float(obs.pr[k, j]) - iono - tropo
            if not math.isfinite(pr):
                drops["correction"] += 1
                continue
            cn0 = float(obs.cn0[k, j]) if obs.cn0 is not None else 0.0
            chans.append(
                {
                    "prn": sv,
                    "pseudorange": pr,
                    "range_rate": float(rate[k, j]),
                    "cn0": cn0 if math.isfinite(cn0) else 0.0,
                    "elevation": el,
                    "azimuth": az,
                    "iono_m": iono,
                    "tropo_m": tropo,
                }
            )
        out.append({"week": week, "tow": tow, "gps_s": float(t), "channels": chans})
    return out, drops


def main(argv=None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 2:
        print("usage: python -m oscnav_tools.realdata.measurement_layer OBS NAV", file=sys.stderr)
        return 2
    try:
        obs = rinex_input.load_observations(args[0])
        nav = rinex_input.load_navigation(args[1])
        rinex_input.check_consistent(obs, nav)
    except rinex_input.RinexError as e:
        print(f"measurement_layer: {e}", file=sys.stderr)
        return 1
    ep, drops = corrected_epochs(obs, nav)
    e0 = ep[0]
    print(f"{len(ep)} epochs; satellites dropped by reason: {drops}; first epoch "
          f"{e0['week']}/{e0['tow']:.3f}:")  # fmt: skip
    for c in e0["channels"]:
        print(
            f"  PRN {c['prn']:2d} el {math.degrees(c['elevation']):5.1f} deg  iono "
            f"{c['iono_m']:5.2f} m  tropo {c['tropo_m']:5.2f} m"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
