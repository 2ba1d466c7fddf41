"""Real receiver data in (issue 14, item 1): RINEX observation and navigation files read with
georinex (no parser of our own), checked, and turned into what the replay feeds the filter.

- Observations (RINEX 2.10/2.11 and 3.02-3.05, any mix of systems): the file's structure is
  checked first (rinex_scan: a record cut by the end of the file or by the next epoch line is
  dropped and named, event records and header records inside the body are read past, every
  system's satellites are counted); georinex reads the clean copy, GPS only: the L1 C/A
  pseudo-range (C1 / C1C), the L1 carrier phase with its loss-of-lock indicator, Doppler
  (D1 / D1C) and signal strength (S1 / S1C) where the file has them. RINEX 2 goes through
  georinex's per-system reader (`rinexsystem2`): its top-level `load` merges systems into an
  empty float-time dataset, which numpy 2 refuses (georinex 1.16.1). The epoch interval is
  the data's (the header's INTERVAL is noted when it disagrees).
- A range rate where the file has no Doppler: the L1 phase differenced over one interval,
  refused (NaN) across a gap, a power failure (epoch flag 1), a loss of lock (LLI bit 0) or a
  cycle slip (the phase rate departing from the code rate by more than SLIP_MPS).
- Navigation (RINEX 2/3, GPS or mixed: GPS LNAV used): every ephemeris term, T_GD, health,
  and the Klobuchar coefficients of the header (ION ALPHA / ION BETA, or GPSA / GPSB).
- Checks with a clear message (RinexError): a file without one complete epoch or without GPS
  L1; a navigation file without ephemerides for the observed satellites; an observation file
  of another day than the navigation file.

  python -m oscnav_tools.realdata.rinex_input OBS NAV [--out epochs.npz]   (exit 0 ok, 1 bad input)
"""

import argparse
import math
import os
import sys
import tempfile
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from oscnav_tools.realdata import rinex_scan

C = 299792458.0
F_L1 = 1575.42e6  # [Hz] IS-GPS-200
LAMBDA_L1 = C / F_L1  # [m]
LAMBDA_L2 = C / 1227.60e6  # [m]
SLIP_MPS = 0.2  # [m/s] phase rate vs code rate over one interval (measured spread 0.013 m/s)
SLIP_GF_M = 0.1  # [m] geometry-free (L1 - L2) phase step over one interval: measured max 0.047 m on
# station 0759 (ionosphere); a one-cycle slip moves it 0.19 m (L1) or 0.24 m (L2)
EPH_VALID_S = 4 * 3600.0  # [s] an ephemeris counts for an epoch within 4 h of its toe
GPS_EPOCH = np.datetime64("1980-01-06T00:00:00")
# Klobuchar alpha (s, s/sc, s/sc^2, s/sc^3) and beta (s, ...) when a navigation file has none:
# RTKLIB's default set (rtkcmn.c ion_default, "2004/1/1"), so the replay and RTKLIB agree
KLOBUCHAR_DEFAULT = np.array([0.1118e-07, -0.7451e-08, -0.5961e-07, 0.1192e-06,
                              0.1167e06, -0.2294e06, -0.1311e06, 0.1049e07])  # fmt: skip


class RinexError(ValueError):
    """A RINEX input the replay cannot use; the message says which file and why."""


@dataclass
class Observations:
    path: Path
    time: np.ndarray  # [datetime64] epochs
    gps_s: np.ndarray  # [s] GPS seconds since 1980-01-06 of each epoch
    sv: list  # PRNs, int
    pr: np.ndarray  # [m] L1 C/A pseudo-range (epoch, sv), NaN where none
    phase: np.ndarray  # [cycles] L1 carrier phase
    lli: np.ndarray  # [-] loss-of-lock indicator of the L1 phase (0 where none)
    phase2: np.ndarray | None  # [cycles] L2 carrier phase (the geometry-free slip test)
    doppler: np.ndarray | None  # [Hz] L1 Doppler, or None when the file has none
    position: np.ndarray  # [m] APPROX POSITION XYZ (ECEF)
    interval_s: float  # [s] the data's median epoch spacing
    cn0: np.ndarray | None = None  # [dB-Hz] L1 C/A signal strength (S1 / S1C), None if absent
    power_failure: np.ndarray | None = None  # [-] bool per epoch: a power failure before it
    input_summary: dict | None = None  # what the file held (rinex_scan.Scan.summary, interval)


@dataclass
class Navigation:
    path: Path
    ephemerides: list  # dicts: prn, week, toe, toc, every term, tgd, health, iode
    klobuchar_alpha: np.ndarray  # [s, s/sc, s/sc^2, s/sc^3]
    klobuchar_beta: np.ndarray  # [s, s/sc, s/sc^2, s/sc^3]
    klobuchar_source: str = "header"  # "header", or "default" when the file has none


def _gps_seconds(t: np.ndarray) -> np.ndarray:
    return (t - GPS_EPOCH) / np.timedelta64(1, "ns") / 1e9


def _scan_time(t: str, version: float) -> np.datetime64:
    """The datetime64 of an epoch line's time field as rinex_scan keeps it."""
    f = t.split()
    year = int(f[0])
    if version < 3:
        year += 2000 if year < 80 else 1900  # RINEX 2.11 6.5: two-digit years 1980..2079
    sec = float(f[5])
    day = f"{year:04d}-{int(f[1]):02d}-{int(f[2]):02d}T{int(f[3]):02d}:{int(f[4]):02d}"
    return np.datetime64(day) + np.timedelta64(int(round(sec * 1e9)), "ns")


def _read_clean(clean: Path, version: float):
    """georinex on the clean copy, GPS only (RINEX 2 through its per-system reader)."""
    import georinex as gr  # noqa: PLC0415

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        if version < 3:
            from georinex.obs2 import rinexsystem2  # noqa: PLC0415

            return gr.rinexheader(clean), rinexsystem2(
                clean, system="G", fast=False, useindicators=True
            )
        return gr.rinexheader(clean), gr.load(clean, use="G", useindicators=True)


def load_observations(path, clean_to=None) -> Observations:
    """Scans the file (rinex_scan: cut records dropped and named, events read past, every
    system counted), writes the clean copy (to clean_to, else a temporary file) and reads its
    GPS observations with georinex."""
    path = Path(path)
    try:
        sc = rinex_scan.scan(path)
    except rinex_scan.ScanError as e:
        raise RinexError(str(e)) from e
    clean, tmp = (Path(clean_to), None) if clean_to else (None, None)
    if clean is None:
        fd, tmp = tempfile.mkstemp(suffix=".obs", prefix="oscnav-rinex-")
        os.close(fd)
        clean = Path(tmp)
    try:
        clean.write_text(sc.text())
        hdr, ds = _read_clean(clean, sc.version)
    except Exception as e:  # noqa: BLE001 - georinex raises many types on a bad file
        raise RinexError(f"{path}: not a readable RINEX observation file ({e})") from e
    finally:
        if tmp:
            os.unlink(tmp)
    return _observations(path, sc, hdr, ds)


def _near(t: np.ndarray, marks: np.ndarray) -> np.ndarray:
    """Per epoch of t, whether one of marks is within 0.5 ms (georinex's float seconds carry
    microsecond rounding: 42.2940000 reads as 42.293999)."""
    out = np.zeros(len(t), dtype=bool)
    tn = t.astype("datetime64[ns]").astype(np.int64)
    for m in marks.astype(np.int64):
        k = int(np.argmin(np.abs(tn - m)))
        out[k] |= abs(int(tn[k]) - int(m)) < 500_000
    return out


def _observations(path: Path, sc, hdr: dict, ds) -> Observations:
    code = "C1" if "C1" in ds else "C1C" if "C1C" in ds else None
    ph = "L1" if "L1" in ds else "L1C" if "L1C" in ds else None
    if code is None or ph is None or len(ds.time) == 0:
        raise RinexError(
            f"{path}: no GPS L1 C/A pseudo-range and phase (C1/L1 or C1C/L1C); satellite "
            f"observations by system: {sc.satellites_by_system}"
        )
    dop = "D1" if "D1" in ds else "D1C" if "D1C" in ds else None
    snr = "S1" if "S1" in ds else "S1C" if "S1C" in ds else None
    lli_name = f"{ph}lli"
    lli = ds[lli_name].values if lli_name in ds else np.zeros(ds[ph].shape)
    pos = np.asarray(hdr.get("position", ds.attrs.get("position", [np.nan] * 3)), dtype=float)
    t = ds.time.values
    gps_s = _gps_seconds(t)
    interval = (
        round(float(np.median(np.diff(gps_s))), 6)
        if len(t) > 1
        else float(hdr.get("interval") or 1)
    )
    pf = np.array([_scan_time(x, sc.version) for x in sc.power_failure_times], "datetime64[ns]")
    summary = {**sc.summary(), "interval_s": interval}
    hdr_int = float(hdr.get("interval") or 0.0)
    if hdr_int and abs(hdr_int - interval) > 1e-3 * interval:
        summary["header_interval_s"] = hdr_int  # the header says otherwise: the data is used
    ph2 = "L2" if "L2" in ds else "L2W" if "L2W" in ds else None
    return Observations(
        path, t, gps_s, [int(s[1:]) for s in ds.sv.values], ds[code].values, ds[ph].values,
        np.nan_to_num(lli, nan=0.0).astype(int), ds[ph2].values if ph2 else None,
        ds[dop].values if dop else None, pos, interval, ds[snr].values if snr else None,
        _near(t, pf), summary,
    )  # fmt: skip


def range_rates(obs: Observations) -> tuple:
    """(range rate [m/s] per epoch and satellite, why refused: a dict of counts). The rate at
    epoch k is the L1 phase change from k-1 to k over the interval (its mean over it), so the
    filter's range-rate model should average over the same interval."""
    rate = np.full(obs.pr.shape, np.nan)
    why = {"gap": 0, "loss_of_lock": 0, "cycle_slip": 0, "no_phase": 0, "power_failure": 0}
    dt = np.diff(obs.gps_s)
    for k in range(1, len(obs.gps_s)):
        if obs.power_failure is not None and obs.power_failure[k]:  # the phase is not continuous
            why["power_failure"] += int(np.sum(np.isfinite(obs.phase[k])))
            continue
        if abs(dt[k - 1] - obs.interval_s) > 0.01 * obs.interval_s:  # time tags jitter by ms
            why["gap"] += int(np.sum(np.isfinite(obs.phase[k])))
            continue
        dphi = obs.phase[k] - obs.phase[k - 1]
        ok = np.isfinite(dphi)
        why["no_phase"] += int(np.sum(np.isfinite(obs.pr[k]) & ~ok))
        lost = ok & ((obs.lli[k] & 1) != 0)
        why["loss_of_lock"] += int(np.sum(lost))
        # RINEX phase has the sign of the pseudo-range (RINEX 2.11, 5.2): rate = dphi lambda / dt
        r_phase = dphi * LAMBDA_L1 / dt[k - 1]
        r_code = (obs.pr[k] - obs.pr[k - 1]) / dt[k - 1]
        slip = ok & ~lost & np.isfinite(r_code) & (np.abs(r_phase - r_code) > SLIP_MPS)
        if obs.phase2 is not None:
            gf = obs.phase * LAMBDA_L1 - obs.phase2 * LAMBDA_L2
            step = np.abs(gf[k] - gf[k - 1])
            slip |= ok & ~lost & np.isfinite(step) & (step > SLIP_GF_M)
        why["cycle_slip"] += int(np.sum(slip))
        good = ok & ~lost & ~slip
        rate[k, good] = r_phase[good]
    return rate, why


NAV_TERMS = {  # our name: georinex's
    "sqrt_a": "sqrtA", "e": "Eccentricity", "i0": "Io", "omega0": "Omega0", "omega": "omega",
    "m0": "M0", "delta_n": "DeltaN", "idot": "IDOT", "omega_dot": "OmegaDot", "cuc": "Cuc",
    "cus": "Cus", "crc": "Crc", "crs": "Crs", "cic": "Cic", "cis": "Cis", "af0": "SVclockBias",
    "af1": "SVclockDrift", "af2": "SVclockDriftRate", "tgd": "TGD", "health": "health",
    "iode": "IODE", "toe": "Toe", "week": "GPSWeek",
}  # fmt: skip


def load_navigation(path) -> Navigation:
    import georinex as gr  # noqa: PLC0415

    path = Path(path)
    if not path.is_file():
        raise RinexError(f"{path}: no such file")
    first = rinex_scan.read_text(path).split("\n", 1)[0]
    if "RINEX VERSION / TYPE" not in first:
        raise RinexError(f"{path}:1: not a RINEX file (no RINEX VERSION / TYPE line)")
    if first[20:21] not in ("N", "n"):
        raise RinexError(f"{path}:1: not a navigation file (type {first[20:21]!r}): give NAV=")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ds = gr.load(path, use="G")
    except Exception as e:  # noqa: BLE001
        raise RinexError(f"{path}: not a readable RINEX navigation file ({e})") from e
    missing = [v for v in NAV_TERMS.values() if v not in ds]
    if missing:
        raise RinexError(f"{path}: ephemeris terms missing: {missing}")
    ephs = []
    for sv in ds.sv.values:
        d = ds.sel(sv=sv)
        for i in range(len(d.time)):
            row = {k: float(d[v].values[i]) for k, v in NAV_TERMS.items()}
            if not np.isfinite(row["sqrt_a"]):
                continue
            toc = d.time.values[i]
            row["prn"] = int(str(sv)[1:])
            row["toc_gps_s"] = float(_gps_seconds(np.array([toc]))[0])
            # A week written modulo 1024 (the broadcast's 10 bits; some writers keep them
            # across the rollovers of 1999-08-22 and 2019-04-07): the full week nearest the toc's
            week_toc = math.floor(row["toc_gps_s"] / 604800.0)
            row["week"] += 1024.0 * round((week_toc - row["week"]) / 1024.0)
            row["toe_gps_s"] = row["week"] * 604800.0 + row["toe"]
            ephs.append(row)
    if not ephs:
        raise RinexError(f"{path}: no GPS ephemeris")
    iono = np.asarray(ds.attrs.get("ionospheric_corr_GPS", []), dtype=float)
    if iono.size != 8:  # a log without the almanac page 18 (a short u-blox log, convbin)
        warnings.warn(
            f"{path}: no Klobuchar coefficients (ION ALPHA / ION BETA, GPSA / GPSB) in the "
            "header: RTKLIB's default set is used, as RTKLIB does",
            stacklevel=2,
        )
        return Navigation(path, ephs, KLOBUCHAR_DEFAULT[:4], KLOBUCHAR_DEFAULT[4:], "default")
    return Navigation(path, ephs, iono[:4], iono[4:])


def check_consistent(obs: Observations, nav: Navigation) -> dict:
    """The navigation file covers the observations: the same days, and an ephemeris within
    4 h for at least four of the satellites observed at the first epoch. Returns the
    satellites without one."""
    toes = np.array([e["toe_gps_s"] for e in nav.ephemerides])
    t0, t1 = float(obs.gps_s[0]), float(obs.gps_s[-1])
    if np.min(np.abs(toes - t0)) > EPH_VALID_S and np.min(np.abs(toes - t1)) > EPH_VALID_S:
        day_o = str(obs.time[0])[:10]
        day_n = str(GPS_EPOCH + np.timedelta64(int(np.median(toes)), "s"))[:10]
        raise RinexError(
            f"{obs.path} ({day_o}) and {nav.path} ({day_n}): the navigation file is of another "
            "day than the observations"
        )
    seen = [sv for j, sv in enumerate(obs.sv) if np.isfinite(obs.pr[0, j])]
    have = {
        e["prn"] for e in nav.ephemerides if abs(e["toe_gps_s"] - t0) <= EPH_VALID_S
    }  # fmt: skip
    without = sorted(set(seen) - have)
    if len(set(seen) & have) < 4:
        raise RinexError(
            f"{nav.path}: no ephemeris for the observed satellites {without} "
            f"(only {sorted(set(seen) & have)} have one): need at least four"
        )
    return {"observed": seen, "without_ephemeris": without}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("obs")
    ap.add_argument("nav")
    ap.add_argument("--out", help="write the epochs (pr, range rate, ...) to this .npz")
    a = ap.parse_args(argv)
    try:
        obs = load_observations(a.obs)
        nav = load_navigation(a.nav)
        cov = check_consistent(obs, nav)
    except RinexError as e:
        print(f"rinex_input: {e}", file=sys.stderr)
        return 1
    rate, why = range_rates(obs)
    print(
        f"{obs.path.name}: {len(obs.gps_s)} epochs of {obs.interval_s:g} s, {len(obs.sv)} "
        f"satellites, Doppler {'yes' if obs.doppler is not None else 'no (phase-differenced range rate)'}; "
        f"{nav.path.name}: {len(nav.ephemerides)} ephemerides; range rates refused: {why}; "
        f"observed without ephemeris: {cov['without_ephemeris']}; records dropped: "
        f"{len(obs.input_summary['records_dropped'])} {obs.input_summary['records_dropped'] or ''}"
    )
    if a.out:  # written whole or not at all (temporary file, then renamed)
        out = Path(a.out)
        out.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=out.parent, suffix=".npz")
        os.close(fd)
        try:
            np.savez(tmp, gps_s=obs.gps_s, sv=np.array(obs.sv), pr=obs.pr, range_rate=rate)
            os.replace(tmp, out)
        finally:
            if os.path.exists(tmp):
                os.unlink(tmp)
    return 0


if __name__ == "__main__":
    sys.exit(main())
