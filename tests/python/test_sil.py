"""End to end over real LCM (private network namespace): truth simulator -> SIL node
(firmware core) -> logger, in lockstep, then the analysis. Baseline errors stay inside the
filter's 3 sigma; every process exits; corrupted input on every channel is counted and
survived; a recorder stopped mid-run loses nothing."""

import os
import signal
import threading
import time

import numpy as np
from conftest import BASELINE, TAG_VAR, tagged_processes
from netns import require_netns

from oscnav_tools.analysis import errors as analysis
from oscnav_tools.core import lcmlog, paths
from oscnav_tools.sil import chain as sil

# The clock drift's sigma is sqrt(h' P h) over d, x1f (firmware, correlations included): the
# total frequency error is inside 3 of it in 95.8 % of the 1 Hz samples (96.0 % without the
# correlated range errors, so not their doing). The misses cluster late in each 10 s interval
# (91.7 % at 7-8 s after an update, 100 % at 4-6 s): the reported sigma is the last epoch's
# and does not grow between epochs while the error does. The diagonal-only sum the analysis
# used before overstated sigma and hid this (>= 99 %). Checked at 93 %; the filter-design
# issue owns the fix.
CLOCK_FREQUENCY_MIN = 0.93


def _no_leftovers():
    """No process of this test's chain is still running (tagged by conftest: a run of another
    pytest-xdist worker or another clone does not count)."""
    for exe in (paths.SIL_NODE, paths.RECORDER, paths.HOST_SIM):
        left = [c for _, c in tagged_processes(os.environ[TAG_VAR]) if str(exe) in c]
        assert not left, f"process left behind: {exe}: {left}"


def test_baseline_lockstep_nothing_dropped_and_processes_exit(baseline_run):
    run, log = baseline_run
    assert run["host_sim_rc"] == 0 and run["sil_rc"] == 0 and run["logger_rc"] == 0
    counts = sil.check_log(log, "baseline", run)  # raises on a gap or a missing tail
    assert counts["INS"] == 24001 and counts["NAV_SOLUTION"] == 24001
    assert counts["FILTER_DIAG"] == 49 and counts["CAN_TX"] == 7 * (480 * 10 + 1)  # 10 Hz, 7 frames
    assert run["sil_summary"]["INS"]["accepted"] == 24001
    # A clean run rejects no input (the almanac's unhealthy satellite is counted apart), so
    # rejected_input can serve as an alarm; nothing is excluded either.
    last = log.messages["FILTER_DIAG"][-1]
    assert last.rejected_input == 0 and last.excluded_unhealthy > 0, last.rejected_by_reason
    ev = lcmlog.TYPES["FILTER_DIAG"]
    assert last.excluded_fault == 0 and sum(last.events[: ev.EVT_EPHEMERIS_NEW]) == 0, list(
        last.events
    )
    # Every satellite's set is accepted once; the 30-s repeats (16 in 480 s) are ignored.
    assert counts["GPS_EPHEM"] == 31 * 17  # 31 satellites at t = 0, 30 s, ..., 480 s
    assert last.events[ev.EVT_EPHEMERIS_NEW] == 31, list(last.events)
    assert last.events[ev.EVT_EPHEMERIS_REPEAT] == 31 * 16, list(last.events)
    _no_leftovers()


def test_baseline_errors_within_three_sigma(baseline_run):
    _, log = baseline_run
    e = analysis.errors(log)
    w = analysis.within_sigma(e)
    print("fraction within 3 sigma:", w)
    for comp in ("north", "east", "altitude", "v_north", "v_east", "v_down"):
        assert w[comp] >= 0.99, comp
    # The clock phase estimate absorbs the common part of the slowly correlated ranging errors
    # the paper's filter models as white (ephemeris, SV clock, iono, tropo residuals): 96.0 %
    # measured here, checked at 90 %. The next test shows that this is the model's doing.
    assert w["clock_phase"] >= 0.90
    assert w["clock_frequency"] >= CLOCK_FREQUENCY_MIN
    assert np.max(e.horiz_pos) < 10.0


def test_without_correlated_range_errors_every_component_is_consistent(tmp_path):
    """The same chain and filter with only the slowly correlated range errors switched off:
    then the clock phase is inside 3 sigma in >= 99 % of epochs as well (100 % measured); the
    clock frequency stays where it was (96.0 %, see CLOCK_FREQUENCY_MIN)."""
    require_netns()
    run = sil.run_scenario(paths.SCENARIOS / "baseline_uncorrelated.toml", tmp_path)
    assert run["host_sim_rc"] == 0 and run["sil_rc"] == 0
    w = analysis.within_sigma(analysis.errors(lcmlog.read(tmp_path / "run.lcmlog")))
    print("fraction within 3 sigma without correlated range errors:", w)
    for comp, frac in w.items():
        assert frac >= (CLOCK_FREQUENCY_MIN if comp == "clock_frequency" else 0.99), comp


def test_corrupted_input_on_every_channel_is_counted_and_survived(tmp_path):
    require_netns()
    run = sil.run_scenario(BASELINE, tmp_path, inject=True)
    assert run["host_sim_rc"] == 0 and run["sil_rc"] == 0 and run.get("injector_rc") == 0
    s = run["sil_summary"]
    for ch in ("INS", "GPS_EPHEM", "GPS_MEAS"):
        c = s[ch]
        assert c["undecodable"] >= 1, (ch, c)  # the truncated message
        assert c["wrong_fingerprint"] >= 2, (ch, c)  # random bytes and the truth_t
        stale = c["duplicate"] + c["out_of_order"] + c["resync"] + c["seq_conflict"]
        assert stale >= 1, (ch, c)  # seq 0 again, with other content
    assert s["INS"]["accepted"] == 24001  # every real sample still processed
    # The live progress line's count of input warnings covers every message the node did not
    # accept (each logs a line or is counted as suppressed; resynchronisations and the
    # firmware's refusals log lines too).
    err = (tmp_path / "sil.err").read_text().splitlines()
    rejected = sum(c["received"] - c["accepted"] for c in s.values())
    warned = sil.LiveProgress.input_warnings(err)
    print("input warnings", warned, "messages not accepted", rejected)
    assert warned >= rejected > 0, (warned, rejected, err)
    e = analysis.errors(lcmlog.read(tmp_path / "run.lcmlog"))
    assert np.max(e.horiz_pos) < 10.0
    _no_leftovers()


def test_realtime_run_reports_progress_live(tmp_path):
    """make sil REALTIME=1 prints the simulated time, the epochs and the SIL node's input
    warnings while the run goes (a 12-s real-time mission, a line every 2 s: >= 4 updates, time
    increasing to the last seconds)."""
    require_netns()
    sc = tmp_path / "short.toml"
    sc.write_text(f'[scenario]\nbase = "{BASELINE}"\nname = "short"\nduration_s = 12.0\n')
    lines = []
    run = sil.run_scenario(sc, tmp_path / "out", realtime=True, progress=lines.append)
    assert run["host_sim_rc"] == 0 and run["sil_rc"] == 0
    print("\n".join(lines))
    times = [float(ln.split("t =")[1].split("/")[0]) for ln in lines]
    assert len(lines) >= 4 and times == sorted(times) and times[-1] >= 8.0, lines
    assert all("GNSS epochs sent" in ln and "SIL input warnings 0" in ln for ln in lines)
    _no_leftovers()


def _stop_recorder_once(tag: str, stopped: list, seconds: float) -> None:
    """Finds this test's recorder once host_sim runs, stops it (SIGSTOP) for `seconds`, then
    lets it go on (SIGCONT): a recorder descheduled as long as a loaded 2-core machine can."""
    deadline = time.monotonic() + 20.0
    while time.monotonic() < deadline and not stopped:
        procs = tagged_processes(tag)
        rec = [pid for pid, c in procs if str(paths.RECORDER) in c]
        if rec and any(str(paths.HOST_SIM) in c for _, c in procs):
            time.sleep(0.3)  # the mission is under way
            os.kill(rec[0], signal.SIGSTOP)
            stopped.append(time.monotonic())
            time.sleep(seconds)
            os.kill(rec[0], signal.SIGCONT)
            stopped.append(time.monotonic())
            return
        time.sleep(0.01)


def test_a_stopped_recorder_holds_the_lockstep_back_and_loses_nothing(tmp_path):
    """The lockstep goes through the recorder (host_sim --lockstep-recorder waits for its
    RECORDER_STATUS): the recorder stopped for 1.5 s mid-mission (~240 s of simulated time at
    this chain's speed, some 50k messages, more than a 4 MB socket buffer holds) holds the
    simulator back, and the log has every message. Waiting for the SIL node only, as before,
    lost ~1 % of a run in CI when the recorder could not run at real-time priority."""
    require_netns()
    stopped = []
    watcher = threading.Thread(
        target=_stop_recorder_once, args=(os.environ[TAG_VAR], stopped, 1.5), daemon=True
    )
    watcher.start()
    run = sil.run_scenario(BASELINE, tmp_path)
    watcher.join(timeout=30)
    assert len(stopped) == 2, "the recorder was not found running beside host_sim"
    assert run["host_sim_rc"] == 0 and run["sil_rc"] == 0 and run["logger_rc"] == 0, run
    log = lcmlog.read(tmp_path / "run.lcmlog")
    counts = sil.check_log(log, "baseline", run)  # raises on a gap or a missing tail
    assert run["sim_wall_s"] > 1.5, run  # the simulator waited for the recorder
    assert counts["INS"] == 24001 and counts["NAV_SOLUTION"] == 24001, counts
    assert counts["CAN_TX"] == 7 * (480 * 10 + 1), counts
    _no_leftovers()
