"""Real receiver files as they come (issue 26): mixed-system RINEX 3, cut records, 10 Hz, missing
observables, u-blox logs, a moving receiver, and the corpus of data/real (data/real/README.md).

Bounds, and why:
- the Reach M2 file (u-blox M8T, RINEX 3.03 mixed, 10 Hz) within 1.5x RTKLIB's horizontal and
  vertical RMS against its header position (the issue's bound, as station 0759's);
- a mixed file and the same file reduced to GPS give byte-identical replay inputs and
  byte-identical NAV_SOLUTION messages (the other systems are read past, so exactly nothing
  may change);
- drop counts exact: the test blanks a known number of observables and counts them back;
- UBX against its RINEX conversion: the same epochs (time tags to 1 us), the same satellites,
  pseudo-ranges within 1 mm (RINEX writes them to 1 mm) and range rates within 1 mm/s (the
  Doppler's 3 decimals in Hz are 0.2 mm/s);
- a moving receiver: the Spirent circle trajectory (18 m/s) refused; every static corpus file
  passes (median speed 0.01-0.11 m/s measured, the threshold 0.5 m/s)."""

import gzip
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT

from oscnav_tools.core import lcmlog
from oscnav_tools.realdata import motion, replay, rinex_input, rinex_scan, ubx_input

REAL = ROOT / "data" / "real"
REACH = REAL / "reach-m2-01_raw_202306291111.23O.gz"
REACH_NAV = REAL / "reach-m2-01_raw_202306291111.nav"
F9P = REAL / "ublox_f9p_spirent_20230108"
CIRCLE = REAL / "spirent_circle_20230219"
MAX_FILE_BYTES = 1_000_000  # the repository's limit per data file (data/real/README.md)


def _slice(src: Path, dst: Path, first: int, stop: int, keep=None) -> Path:
    """records[first:stop] of src as a valid file; keep(line) filters satellite lines."""
    s = rinex_scan.scan(src)
    if keep is not None:
        for r in s.records:
            sats = [ln for ln in r.lines[1:] if keep(ln)]
            r.lines = [r.lines[0][:32] + f"{len(sats):3d}" + r.lines[0][35:], *sats]
    dst.write_text(s.text(first, stop))
    return dst


def _replay_lines(out: Path) -> list:
    return [ln for ln in (out / "replay.gnss").read_text().splitlines() if not ln.startswith("#")]


def _nav_solutions(out: Path) -> list:
    log = lcmlog.scan(out / "run.lcmlog", lambda ch, _t: ch == "NAV_SOLUTION")
    return [m.encode() for m in log.messages["NAV_SOLUTION"]]


def test_corpus_files_within_the_size_limit_and_documented():
    readme = (REAL / "README.md").read_text()
    for f in sorted(REAL.iterdir()):
        if f.name == "README.md":
            continue
        assert f.stat().st_size <= MAX_FILE_BYTES, f"{f.name}: {f.stat().st_size} bytes"
        assert f"`{f.name}`" in readme, f"{f.name} has no provenance line in data/real/README.md"


def test_reach_m2_mixed_10hz_replays_beside_rtklib(tmp_path):
    s = replay.run(
        REACH, REACH_NAV, receiver="ublox_tcxo", out_root=tmp_path, progress=lambda *_: None
    )
    r, q = s["oscnav"]["all"], s["rtklib"]["stats"]
    info = s["input"]
    print(f"\nReach M2: {s['input_text']}\n  oscnav H {r['horizontal_rms_m']:.2f} V "
          f"{r['vertical_rms_m']:.2f} m | RTKLIB H {q['horizontal_rms_m']:.2f} V "
          f"{q['vertical_rms_m']:.2f} m")  # fmt: skip
    assert info["epochs_in_file"] == 610 and info["interval_s"] == pytest.approx(0.1)
    by_sys = info["satellite_observations_by_system"]
    assert by_sys["G"] == 6710 and by_sys["R"] == 5490 and by_sys["E"] == 5369
    assert by_sys["C"] == 3660  # counted from the file's lines: 11 GPS of 34-36 per epoch
    assert q["epochs"] == 610
    assert r["epochs"] >= 600
    assert r["horizontal_rms_m"] <= 1.5 * q["horizontal_rms_m"], s["verdict"]
    assert r["vertical_rms_m"] <= 1.5 * q["vertical_rms_m"], s["verdict"]
    assert s["oscnav"]["counters"]["rejected_input"] == 0


def test_mixed_file_gives_the_gps_only_solution(tmp_path):
    mixed = _slice(REACH, tmp_path / "mixed.23O", 0, 50)
    gps = _slice(REACH, tmp_path / "gps.23O", 0, 50, keep=lambda ln: ln.startswith("G"))
    assert "R 1" in mixed.read_text() and "R 1" not in gps.read_text()
    outs = []
    for f in (mixed, gps):
        s = replay.run(f, REACH_NAV, out_root=tmp_path / f.stem, with_rtklib=False,
                       progress=lambda *_: None)  # fmt: skip
        outs.append(tmp_path / f.stem / s["name"])
    assert _replay_lines(outs[0]) == _replay_lines(outs[1])
    a, b = _nav_solutions(outs[0]), _nav_solutions(outs[1])
    assert len(a) > 100 and a == b


@pytest.mark.parametrize("src", ["reach", "station_0759"])
def test_cut_last_record_is_dropped_and_named(tmp_path, src):
    if src == "reach":
        full = _slice(REACH, tmp_path / "full.23O", 0, 20).read_text()
        nav = REACH_NAV
    else:
        full = (REAL / "07590920.05o").read_text()
        nav = REAL / "07590920.05n"
    cut = tmp_path / ("cut.23O" if src == "reach" else "cut.05o")
    cut.write_text(full[: len(full) - 200])  # a logger stopped mid-record: mid-line, no line end
    n_full = len(rinex_scan.scan(_write(tmp_path / "f.obs", full)).records)
    prep = replay.prepare(cut, nav)
    dropped = prep["input"]["records_dropped"]
    assert len(dropped) == 1 and dropped[0]["reason"].startswith("cut:"), dropped
    assert prep["input"]["epochs_in_file"] == n_full - 1
    assert f"line {dropped[0]['line']}" in replay.input_text(prep["input"])
    if src == "reach":  # and through the chain: the complete epochs reach the firmware
        s = replay.run(
            cut, nav, out_root=tmp_path / "run", with_rtklib=False, progress=lambda *_: None
        )
        assert s["input"]["epochs_used"] == n_full - 1 and "records dropped: 1" in s["input_text"]
        assert s["oscnav"]["counters"]["epochs"] == n_full - 1
    res = subprocess.run(  # the command line says it too, and goes on
        [sys.executable, "-m", "oscnav_tools.realdata.rinex_scan", str(cut)],
        capture_output=True, text=True, check=False,
    )  # fmt: skip
    assert res.returncode == 0 and "cut: the file ends inside it" in res.stdout


def _write(p: Path, text: str) -> Path:
    p.write_text(text)
    return p


def test_missing_observables_are_dropped_and_counted(tmp_path):
    """Blank the pseudo-range of some GPS satellite-epochs and the Doppler and phase of others:
    the first are dropped as no_pseudorange, the second written without a range rate."""
    src = rinex_scan.scan(_slice(REACH, tmp_path / "base.23O", 0, 30))
    no_pr = no_rate = 0
    for k, r in enumerate(src.records):
        for j, ln in enumerate(r.lines[1:], start=1):
            if not ln.startswith("G"):
                continue
            if ln.startswith(("G 8", "G21")) and k % 3 == 0:  # both high (above the mask)
                r.lines[j] = ln[:3] + " " * 16 + ln[19:]  # C1C blank
                no_pr += 1
            elif ln.startswith("G10") and k % 2 == 1:
                r.lines[j] = ln[:19] + " " * 32 + ln[51:]  # L1C and D1C blank
                no_rate += 1
    f = _write(tmp_path / "holes.23O", src.text())
    prep = replay.prepare(f, REACH_NAV)
    info = prep["input"]
    print(f"\n{replay.input_text(info)}")
    assert info["gps_channels_dropped"]["no_pseudorange"] == no_pr
    assert info["gps_channels_without_range_rate"] == no_rate
    for e in prep["epochs"]:
        for c in e["channels"]:
            assert math.isfinite(c["pseudorange"]) and math.isfinite(c["elevation"])
    out = tmp_path / "r.gnss"
    t0 = prep["epochs"][0]["gps_s"]
    replay.write_replay_file(
        out, prep["epochs"], replay.ephemeris_records(prep["nav"], t0), t0, "t"
    )
    assert "nan" not in out.read_text().lower()


def test_mixed_navigation_file_gives_gps_positions_not_nan(tmp_path):
    """The cause of the issue's NaN pseudo-ranges: in a mixed navigation file GLONASS R01,
    Galileo E01 ... share the satellite number with GPS PRN 1; the nearest toe was taken over
    every system's records. PRNs 1, 2, 10 and 16 of the Reach file's first epoch."""
    from oscnav_tools.realdata import measurement_layer as ml

    obs = rinex_input.load_observations(_slice(REACH, tmp_path / "one.23O", 0, 1))
    pos = ml.satellite_positions(REACH_NAV, float(obs.gps_s[0]), [1, 2, 10, 16])
    assert sorted(pos) == [1, 2, 10, 16]
    for p in pos.values():
        assert np.all(np.isfinite(p)) and 2.5e7 < np.linalg.norm(p) < 2.7e7


def test_ubx_log_gives_the_epochs_of_its_rinex_conversion(tmp_path):
    """The F9P's UBX log through convbin against the RINEX the corpus ships (RTKCONV demo5's
    conversion by the data's authors): every epoch's time tag and GPS satellites, and over
    the first minute the corrected pseudo-ranges and range rates, with the same
    reference position."""
    shipped = (F9P.with_suffix(".obs.gz"), F9P.with_suffix(".nav"))
    converted = ubx_input.convert(F9P.with_suffix(".ubx.gz"), tmp_path / "ubx")
    scans = [rinex_scan.scan(o) for o in (converted[0], shipped[0])]
    assert len(scans[0].records) == len(scans[1].records) == 931
    for ra, rb in zip(scans[0].records, scans[1].records, strict=True):
        assert (
            ra.time.split() == rb.time.split()
            or abs(  # the same time tag (to 1 us)
                float(ra.time.split()[-1]) - float(rb.time.split()[-1])
            )
            < 1e-6
        ), (ra.time, rb.time)
        gps = [  # GPS satellites with a pseudo-range (RTKCONV also writes a line without one)
            sorted(ln[:3] for ln in r.lines[1:] if ln.startswith("G") and ln[3:17].strip())
            for r in (ra, rb)
        ]
        assert gps[0] == gps[1], ra.time
    ref = rinex_input.load_observations(_slice(shipped[0], tmp_path / "ref.obs", 0, 1)).position
    a, b = (
        replay.prepare(_slice(o, tmp_path / f"{i}.obs", 0, 60), nav, ref)["epochs"]
        for i, (o, nav) in enumerate((converted, shipped))
    )
    worst_pr = worst_rr = 0.0
    for ea, eb in zip(a, b, strict=True):
        ca = {c["prn"]: c for c in ea["channels"]}
        cb = {c["prn"]: c for c in eb["channels"]}
        assert sorted(ca) == sorted(cb), ea["gps_s"]
        for p in ca:
            worst_pr = max(worst_pr, abs(ca[p]["pseudorange"] - cb[p]["pseudorange"]))
            worst_rr = max(worst_rr, abs(ca[p]["range_rate"] - cb[p]["range_rate"]))
    print(f"\nUBX vs RINEX: max |dpr| {worst_pr * 1e3:.2f} mm, |drr| {worst_rr * 1e3:.3f} mm/s")
    assert worst_pr <= 1e-3 and worst_rr <= 1e-3


def test_make_replay_ubx_runs_the_log(tmp_path):
    """`make replay UBX=` end to end on the RTKLIB u-blox log of 2008 (real sky, the older
    RXM-RAW generation, no ionosphere page in its 4 minutes: RTKLIB's default set, said)."""
    res = subprocess.run(
        [sys.executable, "-m", "oscnav_tools.realdata.replay", "--ubx", str(REAL / "ubx_20080526.ubx.gz"),
         "--out-dir", str(tmp_path), "--no-rtklib"],
        capture_output=True, text=True, check=False, timeout=600, stdin=subprocess.DEVNULL,
    )  # fmt: skip
    assert res.returncode == 0, res.stderr
    assert "237 epochs" in res.stdout and "RTKLIB's default set" in res.stdout, res.stdout


def test_moving_receiver_is_refused(tmp_path):
    res = subprocess.run(
        [sys.executable, "-m", "oscnav_tools.realdata.replay", "--obs", str(CIRCLE.with_suffix(".obs.gz")),
         "--nav", str(CIRCLE.with_suffix(".nav")), "--out-dir", str(tmp_path), "--no-rtklib"],
        capture_output=True, text=True, check=False, timeout=300, stdin=subprocess.DEVNULL,
    )  # fmt: skip
    assert res.returncode == 1
    assert "a moving receiver needs an IMU" in res.stderr and "Traceback" not in res.stderr
    assert len(res.stderr.strip().splitlines()) == 1, res.stderr
    assert not any(tmp_path.iterdir())  # refused before anything is written


@pytest.mark.parametrize(
    "obs,nav,epochs",
    [
        ("30400920.05o", "30400920.05n", 12),
        ("septentrio_polarx5tr_skydel_20230108.obs.gz", "septentrio_polarx5tr_skydel_20230108_G.nav", 3),
        ("ublox_f9p_spirent_20230108.obs.gz", "ublox_f9p_spirent_20230108.nav", 60),
    ],  # the Reach M2 file runs whole above; the UBX logs in their own tests
)  # fmt: skip
def test_corpus_slice_replays(tmp_path, obs, nav, epochs):
    """A short slice of each corpus file through the whole chain (the long tier replays each
    whole file beside RTKLIB: python -m oscnav_tools.realdata.corpus)."""
    f = _slice(REAL / obs, tmp_path / Path(obs.removesuffix(".gz")).name, 0, epochs)
    s = replay.run(f, REAL / nav, out_root=tmp_path, with_rtklib=False, progress=lambda *_: None)
    r = s["oscnav"]["all"]
    assert s["input"]["epochs_used"] == epochs
    assert r["epochs"] >= epochs - 2 and s["oscnav"]["counters"]["rejected_input"] == 0
    assert r["horizontal_rms_m"] < 15.0  # a fix, not a divergence (RTKLIB: 0.5-5 m on these)
    assert motion.MOVING_MPS > s["input"]["motion"]["median_speed_mps"]


def test_gz_and_plain_read_alike(tmp_path):
    plain = _write(tmp_path / "r.23O", gzip.decompress(REACH.read_bytes()).decode())
    assert rinex_scan.scan(plain).text() == rinex_scan.scan(REACH).text()


def test_event_flags_are_read_past_and_counted(tmp_path):
    """Epoch flags of RINEX 3.05 A.3 inside a body: a power failure (1, kept: its phase is not
    differenced across it), start moving (2), header records (4, counted by label), an
    external event (5) and cycle-slip records (6), each read past and counted."""
    s = rinex_scan.scan(_slice(REACH, tmp_path / "base.23O", 0, 12))
    recs = s.records
    t = recs[5].lines[0][1:31]
    sat = recs[5].lines[1]
    inserted = {
        3: [f">{recs[3].lines[0][1:31]}4  2", f"{'a comment':<60}COMMENT", f"{'  -1':<60}ANTENNA: DELTA H/E/N"],
        6: [f">{t}5  0", f">{t}6  1", sat, f">{' ' * 30}2  0"],
    }  # fmt: skip
    recs[8].lines[0] = recs[8].lines[0][:31] + "1" + recs[8].lines[0][32:]  # a power failure
    lines = list(s.header)
    for k, r in enumerate(recs):
        lines += inserted.get(k, []) + r.lines
    f = _write(tmp_path / "events.23O", "\n".join(lines) + "\n")
    sc = rinex_scan.scan(f)
    assert len(sc.records) == 12
    assert sc.flags == {"ok": 11, "header_records": 1, "external_event": 1,
                        "cycle_slip_records": 1, "start_moving": 1, "power_failure": 1}  # fmt: skip
    assert sc.body_header_records == {"COMMENT": 1, "ANTENNA: DELTA H/E/N": 1}
    obs = rinex_input.load_observations(f)
    assert len(obs.gps_s) == 12 and obs.power_failure.tolist() == [k == 8 for k in range(12)]
    obs.doppler = None  # the phase rate path: refused across the power failure
    _, why = rinex_input.range_rates(obs)
    assert why["power_failure"] == int(np.sum(np.isfinite(obs.phase[8])))


def test_week_written_modulo_1024_reads_the_same(tmp_path):
    """A navigation file whose GPS week is written modulo 1024 (the broadcast's 10 bits, as
    some writers keep it across the 1999 and 2019 rollovers) gives the same ephemerides."""
    text = REACH_NAV.read_text().splitlines()
    out, rows = [], 0
    in_gps, k = False, 0
    for ln in text:
        if ln[:1] in "GRECJSI" and ln[1:3].strip().isdigit() and len(ln) > 60:
            in_gps, k = ln[0] == "G", 0
        elif in_gps:
            k += 1
            if k == 5:  # broadcast orbit 5: IDOT, codes on L2, GPS week, L2 P flag
                week = float(ln[42:61].replace("D", "E"))
                ln = ln[:42] + f"{week % 1024:19.12E}" + ln[61:]
                rows += 1
        out.append(ln)
    f = _write(tmp_path / "mod1024.nav", "\n".join(out) + "\n")
    a, b = rinex_input.load_navigation(REACH_NAV), rinex_input.load_navigation(f)
    assert rows == len(a.ephemerides) == 11
    assert [e["week"] for e in b.ephemerides] == [e["week"] for e in a.ephemerides] == [2268.0] * 11
    assert [e["toe_gps_s"] for e in b.ephemerides] == [e["toe_gps_s"] for e in a.ephemerides]


def test_epoch_interval_takes_the_epochs_on_it():
    """10 Hz data at a 1 s filter epoch: one epoch per second, the rest skipped and counted."""
    ep = [{"gps_s": 1000.094 + 0.1 * k + 1e-6 * (k % 3)} for k in range(610)]
    one_hz = replay.select_epochs(ep, 1.0, 0.1)
    assert len(one_hz) == 61 and all(
        abs(b["gps_s"] - a["gps_s"] - 1.0) < 1e-3 for a, b in zip(one_hz, one_hz[1:], strict=False)
    )
    assert replay.select_epochs(ep, 0.0, 0.1) == ep


@pytest.mark.long
def test_corpus_whole_files_beside_rtklib(tmp_path):
    """The long tier: every corpus file replayed whole beside RTKLIB (make replay-corpus),
    each within 1.5x RTKLIB's horizontal and vertical RMS, the moving file refused."""
    from oscnav_tools.realdata import corpus

    assert corpus.main(["--out-dir", str(tmp_path)]) == 0
    rows = {r["name"]: r for r in json.loads((tmp_path / "corpus.json").read_text())}
    assert sorted(rows) == sorted(e.name for e in corpus.CORPUS)
    for name, r in rows.items():
        if "refused" in r:
            assert name == "spirent_circle" and "moving receiver" in r["refused"]
            continue
        o, q = r["oscnav"], r["rtklib"]
        assert o["epochs"] >= 0.95 * q["epochs"], name
        assert o["horizontal_rms_m"] <= 1.5 * q["horizontal_rms_m"], (name, o, q)
        assert o["vertical_rms_m"] <= 1.5 * q["vertical_rms_m"], (name, o, q)
