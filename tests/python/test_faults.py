"""Fault campaign through the real chain (truth simulator -> LCM -> SIL node -> log), for a
representative subset of scenarios/faults/ (the in-process path in
tests/firmware/fault_campaign_test.cpp covers every fault), plus the SIL node's own findings:
a message that crashed it, sequence numbers that silenced a channel, and a reject flood."""

import numpy as np
from conftest import ROOT
from netns import require_netns

from oscnav_tools.analysis import errors as analysis
from oscnav_tools.analysis import faults
from oscnav_tools.core import lcmlog
from oscnav_tools.sil import chain as sil

FAULTS = ROOT / "scenarios" / "faults"
BASELINE = ROOT / "scenarios" / "baseline.toml"


def _run(name, tmp_path):
    require_netns()
    out = tmp_path / name
    run = sil.run_scenario(FAULTS / f"{name}.toml", out, expect_input_faults=True)
    assert run["host_sim_rc"] == 0 and run["sil_rc"] == 0, run
    log = lcmlog.read(out / "run.lcmlog")
    return run, log, faults.metrics(log, FAULTS / f"{name}.toml")


def test_pr_step_all_in_view_excluded_over_lcm(tmp_path):
    run, log, m = _run("pr_step_all_in_view", tmp_path)
    assert m["solution_finite"]
    assert m["detection_delay_s"] is not None and m["detection_delay_s"] <= 20.0, m
    assert m["events"]["fault_excluded"] >= 1, m["events"]
    assert m["peak_error_sigma"] <= 3.0, m
    assert m["recovery_s"] is not None and m["recovery_s"] <= 30.0, m
    assert m["hpl_bounds_fraction"] == 1.0 and m["vpl_bounds_fraction"] == 1.0, m
    excluded = {p for d in log.messages["FILTER_DIAG"] for p in d.excluded_prn[: d.num_excluded]}
    assert len(excluded) == 1, excluded  # one satellite, the faulty one
    # The flags reach the NAV_SOLUTION: bit 8 (a satellite excluded) while it is out.
    assert any(n.flags & 8 for n in log.messages["NAV_SOLUTION"])


def test_long_ins_gap_reanchors_and_navigation_resumes(tmp_path):
    run, log, m = _run("ins_gap_long", tmp_path)
    assert m["solution_finite"]
    assert m["events"]["time_jump"] == 1 and m["events"]["reanchor"] == 1, m["events"]
    nav = log.messages["NAV_SOLUTION"]
    assert nav[-1].utime == 480_000_000, "NAV_SOLUTION must run to the end of the mission"
    degraded = [n for n in nav if 290e6 <= n.utime < 320e6 and n.health == 1]
    assert degraded, "health degraded while recovering"
    assert nav[-1].health == 0
    assert m["recovery_s"] is not None and m["recovery_s"] <= 60.0, m
    # The refused first samples after the gap are counted, not silent.
    assert run["sil_summary"]["INS"]["filter_rejected"] == 2


def test_receiver_clock_jump_recovered(tmp_path):
    run, log, m = _run("clock_jump", tmp_path)
    assert m["solution_finite"]
    assert m["events"]["divergence"] == 1 and m["events"]["reanchor"] == 1, m["events"]
    e = analysis.errors(log)
    late = e.t > 300.0
    assert np.all(np.abs(e.clock[late]) <= 3.0 * e.sig_clock[late])
    assert log.messages["NAV_SOLUTION"][-1].health == 0


def test_duplicated_and_reordered_messages_counted(tmp_path):
    run, log, m = _run("duplicate_reorder", tmp_path)
    ins = run["sil_summary"]["INS"]
    assert ins["duplicate"] == 1000, ins  # 20 s at 50 Hz, each sent twice: all dropped
    assert ins["out_of_order"] == 500, ins  # 20 s swapped in pairs: the late half passed on
    assert ins["filter_rejected"] == 500, ins  # ... and refused by the firmware's time check
    assert m["input"]["in_duplicate"] == 1000 and m["input"]["in_out_of_order"] == 500
    assert m["peak_error_sigma"] <= 3.0
    assert log.messages["NAV_SOLUTION"][-1].health == 0


def test_sil_node_survives_crash_and_lockout_messages(tmp_path):
    """Findings: one 28-byte SIM_STATUS crashed the node (uncaught std::length_error); a huge
    sequence number silenced INS for the rest of the run; a future sequence number made the
    genuine message of that number a dropped duplicate. A reject flood is rate-limited."""
    require_netns()
    run = sil.run_scenario(BASELINE, tmp_path, inject="attack")
    assert run["sil_rc"] == 0, run  # no SIGABRT
    assert run["host_sim_rc"] == 0 and run.get("injector_rc") == 0, run
    s = run["sil_summary"]
    assert s["SIM_STATUS"]["undecodable"] == 1, s["SIM_STATUS"]
    ins = s["INS"]
    assert ins["resync"] == 1, ins  # the huge number: passed on, the window stays
    assert ins["seq_conflict"] == 1, ins  # the genuine message with the forged number
    assert ins["duplicate"] == 0, ins
    # Every message reached the firmware (none dropped by the node): the stale copy with the
    # huge number is refused by the firmware's time check, and so are at most the 3 genuine
    # samples that arrive after the forged one 60 ms ahead (how many depends on the race
    # between the injector and the simulator).
    assert ins["received"] == 24001 + 2, ins
    assert ins["accepted"] + ins["filter_rejected"] == ins["received"], ins
    assert ins["accepted"] >= 24001 - 3, ins
    log = lcmlog.read(tmp_path / "run.lcmlog")
    assert log.messages["NAV_SOLUTION"][-1].utime == 480_000_000
    eph = s["GPS_EPHEM"]
    assert eph["undecodable"] + eph["wrong_fingerprint"] == 300, eph
    err = (tmp_path / "sil.err").read_text()
    assert err.count("[sil] GPS_EPHEM:") <= 25, "the reject log is rate-limited"
    assert "similar lines suppressed" in err
    assert "log lines suppressed in all: " in err


def test_soak_ten_missions_one_node_one_logger(tmp_path):
    """10 missions back to back through one SIL node and one logger: the node's resident
    memory flat within 10 % and the logger's heap flat (after the first mission, which
    includes the start-up allocations), no message lost, the node's counters consistent with
    what was logged. The missions are the baseline's first 120 s (a leak shows per message or
    per mission, whatever a mission's length; the criteria below scale with it)."""
    require_netns()
    from oscnav_tools.sil import soak

    n, t = 10, 120
    sc = tmp_path / "soak120.toml"
    sc.write_text(f'[scenario]\nbase = "{BASELINE}"\nname = "soak120"\nduration_s = {t}.0\n')
    ins, epochs = 50 * t + 1, t // 10 + 1  # 50 Hz INS, a GNSS epoch every 10 s, t = 0 included
    r = soak.run(sc, tmp_path, missions=n)
    assert r["sim_rc"] == [0] * n and r["sil_rc"] == 0 and r["logger_rc"] == 0, r
    rss = r["rss_kb"]["sil"]
    print("SIL node RSS kB per mission:", rss)
    assert max(rss[1:]) <= 1.10 * rss[1], rss  # the node has no queue: fixed-size buffers
    # The lockstep goes through the recorder (host_sim --lockstep-recorder), so its queue holds
    # a few samples' messages however the machine is loaded (the test runs beside others); its
    # resident size is still held only to one mission's log bytes. A leak is judged on its heap
    # in use after the queue drains:
    # flat within 1/9 byte per message of a mission over the nine missions after the first
    # (a leak of one byte per message would add a whole mission's count in each).
    logged = r["logged"]
    per_mission_msgs = sum(logged.values()) / n
    per_mission_kb = (tmp_path / "soak.lcmlog").stat().st_size / n / 1024
    rss = r["rss_kb"]["logger"]
    heap = r["logger_heap_in_use_bytes"]
    print("logger RSS kB per mission:", rss, f"(one mission logs {per_mission_kb:.0f} kB)")
    print("logger heap in use B per mission:", heap, f"({per_mission_msgs:.0f} msgs/mission)")
    assert max(rss[1:]) <= rss[1] + per_mission_kb, rss
    assert max(heap[1:]) - heap[1] <= per_mission_msgs, heap
    assert logged["INS"] == n * ins and logged["NAV_SOLUTION"] == n * ins, logged
    assert logged["GPS_MEAS"] == n * epochs and logged["FILTER_DIAG"] == n * epochs, logged
    assert logged["CAN_TX"] == n * 7 * (t * 10 + 1), logged  # 7 frames at 10 Hz
    assert r["output_sequence_problems"] == {}, r["output_sequence_problems"]
    s = r["sil_summary"]
    assert s["INS"]["received"] == s["INS"]["accepted"] == n * ins, s["INS"]
    assert s["GPS_MEAS"]["accepted"] == n * epochs and s["SIM_STATUS"]["accepted"] == n * (t + 1), s
    for ch, c in s.items():
        assert c["missing"] == c["undecodable"] == c["duplicate"] == c["filter_rejected"] == 0, ch
