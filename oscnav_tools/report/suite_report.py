"""Analysis of the SIL logs and the offline HTML report (out/report/index.html) with every
scenario side by side, the RMS/peak table by flight phase, the paper's statements (docs/design.md §8)
beside our numbers, and the same numbers in out/report/summary.json."""

import html
import json
import os
from pathlib import Path

import numpy as np

from oscnav_tools.analysis import errors as analysis
from oscnav_tools.analysis import faults, paper_statements
from oscnav_tools.core import lcmlog, oscillator_file, paths
from oscnav_tools.report import figures

PHASE_ORDER = ["calibration", "maneuver", "turns", "straight_level"]
CALIBRATION_END_S = paper_statements.CALIBRATION_END_S
SHOCK_T_S = paper_statements.SHOCK_T_S


# Reference runs a verdict is judged against (paired seeds): scenario -> [(world, receiver,
# run name)]. Every statement needs the baseline; modified_all also the paper's filter flying
# its all-environment world.

# The channels the report's analysis reads (analysis.errors: NAV_SOLUTION at the TRUTH times);
# the others are only counted (sequence numbers), not decoded: a 480-s log holds 83k messages,
# of which 24k INS and 34k CAN frames the report never looks at.
REPORT_CHANNELS = ("NAV_SOLUTION", "TRUTH")


def read_for_report(path):
    """The log with NAV_SOLUTION and TRUTH decoded and every channel's sequence numbers."""
    return lcmlog.scan(path, lambda channel, _utime: channel in REPORT_CHANNELS)


def references(name: str) -> list:
    refs = (
        [] if name == "baseline" else [("baseline", paths.paired_receiver("baseline"), "baseline")]
    )
    if name == "modified_all":
        refs.append(("modified_all", "paper", "modified_all__paper"))
    return refs


def run_kg_sweep(run_scenario) -> list:
    """Acceleration scenario with K_g x 1..4 (paper Q&A: real coefficients up to 4x worse)."""
    rows = []
    base = paths.SCENARIOS / "acceleration.toml"
    for k in (1, 2, 3, 4):
        d = paths.OUT / "sil" / f"sweep_kg{k}"
        d.mkdir(parents=True, exist_ok=True)
        sc = d / "scenario.toml"
        sc.write_text(
            f'[scenario]\nbase = "{base}"\nname = "acceleration_kg{k}"\n'
            f"[oscillator.acceleration]\nk_g_per_g = {k}.0e-9\n"
        )
        print(f"[sil] K_g sweep: x{k}", flush=True)
        run_scenario(sc, d)
        e = analysis.errors(read_for_report(d / "run.lcmlog"))
        rows.append(
            {
                "k_g_scale": k,
                "clock_phase_peak_m": float(np.max(np.abs(e.clock[e.t > CALIBRATION_END_S]))),
                "horizontal_velocity_peak_mps": float(np.max(e.horiz_vel[e.t > CALIBRATION_END_S])),
                "horizontal_position_peak_m": float(np.max(e.horiz_pos[e.t > CALIBRATION_END_S])),
                "altitude_peak_m": float(np.max(np.abs(e.pos[e.t > CALIBRATION_END_S, 2]))),
            }
        )
    return rows


def _segment_toml(seg: dict) -> str:
    return "[[trajectory.segment]]\n" + "".join(
        f"{k} = {v!r}\n".replace("'", '"') for k, v in seg.items()
    )


def run_turn_sweep(run_scenario, scales=(1, 2, 4, 8)) -> list:
    """Acceleration scenario (K_g as the paper) with every turn lasting `scale` times longer
    (same 15 deg/s, so 90 deg becomes 90 x scale deg); the final straight leg is shortened so
    the mission keeps its 480 s. Fig. 7's turn lengths are not stated in the paper."""
    import tomllib  # noqa: PLC0415

    base = tomllib.loads((paths.SCENARIOS / "baseline.toml").read_text())
    rows = []
    for k in scales:
        segs = [dict(s) for s in base["trajectory"]["segment"]]
        extra = 0.0
        for s in segs:
            if s["phase"] == "turn":
                extra += s["duration_s"] * (k - 1)
                s["duration_s"] = s["duration_s"] * k
        segs[-1]["duration_s"] -= extra
        d = paths.OUT / "sil" / f"sweep_turn{k}"
        d.mkdir(parents=True, exist_ok=True)
        sc = d / "scenario.toml"
        sc.write_text(
            f'[scenario]\nbase = "{paths.SCENARIOS / "acceleration.toml"}"\nname = "acceleration_turn{k}"\n'
            + "\n".join(_segment_toml(s) for s in segs)
        )
        print(f"[sil] turn-length sweep: x{k}", flush=True)
        run_scenario(sc, d)
        e = analysis.errors(read_for_report(d / "run.lcmlog"))
        rows.append(
            {
                "turn_scale": k,
                "turning_s": sum(s["duration_s"] for s in segs if s["phase"] == "turn"),
                "clock_phase_peak_m": float(np.max(np.abs(e.clock[e.t > CALIBRATION_END_S]))),
                "horizontal_velocity_peak_mps": float(np.max(e.horiz_vel[e.t > CALIBRATION_END_S])),
                "horizontal_position_peak_m": float(np.max(e.horiz_pos[e.t > CALIBRATION_END_S])),
            }
        )
    return rows


def _rms(x, sel=None):
    x = x if sel is None else x[sel]
    return float(np.sqrt(np.mean(x**2)))


def _accel_note(values: dict, ok: bool, sweep, accel_phase_budget, turn_sweep) -> str:
    """Why the acceleration statement's magnitudes differ (what the paper does not state)."""
    if ok:
        return ""
    # What the g-term alone can put into phase: int c K_g |a| / g0 dt along the trajectory.
    budget = float(accel_phase_budget[-1]) if accel_phase_budget is not None else float("nan")
    note = (
        f"; the g-term integrated along our trajectory is only {budget:.1f} m of phase "
        "(0.32 m/s while turning at 15 deg/s and 40 m/s = 10.5 m/s^2, 24 s of turns in all); "
        "the magnitudes depend on Fig. 7's unstated speeds and turn lengths"
    )
    if sweep:
        reach = [r["k_g_scale"] for r in sweep if r["clock_phase_peak_m"] >= 200]
        note += (
            f"; 200 m of clock phase error is reached at K_g x{reach[0]}"
            if reach
            else f"; even K_g x4 gives {sweep[-1]['clock_phase_peak_m']:.0f} m of clock phase error"
        )
    if turn_sweep:
        reach = [r["turn_scale"] for r in turn_sweep if r["clock_phase_peak_m"] >= 200]
        last = turn_sweep[-1]
        note += (
            f"; 200 m is reached with turns x{reach[0]} longer"
            if reach
            else f"; turns x{last['turn_scale']} longer ({last['turning_s']:.0f} s of turning) give "
            f"{last['clock_phase_peak_m']:.0f} m"
        )
    return note


def _warmup_note(values: dict) -> str:
    if values["clock_phase_m_rms_ratio"] > 1.0:
        return ""
    return (
        "; the phase error is not raised here: the warm-up offset decays with tau_w = 100 s, "
        "mostly inside the 60 s calibration, where the filter takes it into its frequency "
        "state (the frequency error rises), and the phase estimate is dominated by the "
        "common-mode range errors the filter does not model (several metres)"
    )


def statements(errs: dict, sweep: list, accel_phase_budget=None, turn_sweep=()) -> list:
    """The paper's statements beside our measured numbers, one run of each scenario paired with
    the baseline run of the same seed (rules: analysis.paper_statements, the ensembles' too)."""
    out = []
    b = errs.get("baseline")
    if b is None:
        return out
    for st in paper_statements.STATEMENTS:
        e = errs.get(st.scenario)
        if e is None:
            continue
        ref = errs.get(f"{st.scenario}__paper") if st.scenario == "modified_all" else None
        values, ok = paper_statements.single_run(st.scenario, e, b, ref)
        note = "paired seeds; " + st.rule
        if len(e.t) != len(b.t):  # said, not hidden: one of the two runs lost samples
            note += f"; compared on their common samples ({len(e.t)} in this run, {len(b.t)} in the baseline)"
        if st.scenario == "acceleration":
            note += _accel_note(values, ok, sweep, accel_phase_budget, turn_sweep)
        elif st.scenario == "warmup":
            note += _warmup_note(values)
        elif st.scenario == "modified_all" and ref is None:
            note += "; no paired paper-filter run (make sil runs it)"
        out.append(
            {
                "scenario": st.scenario,
                "paper": st.paper,
                "measured": ", ".join(f"{k} {v:.3g}" for k, v in values.items()),
                "reproduces": ok,
                "note": note,
                "values": values,  # the measured numbers, machine-readable
            }
        )
    return out


def _consistency_html(summ: dict) -> str:
    """Baseline filter consistency: the clock phase against the diagnostic run without the
    slowly correlated range errors."""
    if "baseline" not in summ or "baseline_uncorrelated" not in summ:
        return ""
    b = summ["baseline"]["within_3_sigma"]
    u = summ["baseline_uncorrelated"]["within_3_sigma"]
    rows = "".join(
        f"<tr><td>{html.escape(k)}</td><td>{100 * b[k]:.1f} %</td><td>{100 * u[k]:.1f} %</td></tr>"
        for k in b
    )
    return (
        "<h2>Filter consistency (fraction of epochs within 3 sigma)</h2><table><tr><th>component"
        "</th><th>baseline</th><th>baseline_uncorrelated</th></tr>"
        + rows
        + "</table><p>The paper's"
        " filter treats every pseudo-range error as white (7.5 m). The baseline world also has"
        " slowly correlated range errors (ephemeris, satellite clock, iono and tropo residuals,"
        " tau 0.5-1 h); their common part over the four satellites is indistinguishable from"
        " receiver clock phase, so the clock-phase estimate carries it while its sigma does not."
        " With those four sources off (baseline_uncorrelated, everything else identical) the"
        " clock phase is consistent again: the shortfall is the paper filter's model, not the"
        " implementation.</p>"
    )


MEASURED_RANGING = "baseline_measured_ranging"


def _ranging_calibration_html(summ: dict, info: dict) -> str:
    """How the baseline changes when the truth's ephemeris and satellite-clock errors take
    the values measured on real orbits (broadcast minus IGS final, data/real/)."""
    if MEASURED_RANGING not in summ or "baseline" not in summ:
        return ""
    st = paths.scenario_settings(paths.SCENARIOS / f"{MEASURED_RANGING}.toml")["gps"]
    base = paths.scenario_settings(paths.SCENARIOS / "baseline.toml")["gps"]
    params = [
        ("ephemeris radial sigma [m]", "ephemeris_error", "radial_sigma_m"),
        ("ephemeris along-track sigma [m]", "ephemeris_error", "along_sigma_m"),
        ("ephemeris cross-track sigma [m]", "ephemeris_error", "cross_sigma_m"),
        ("ephemeris correlation time [s]", "ephemeris_error", "tau_s"),
        ("satellite clock sigma [m]", "sv_clock", "sigma_m"),
        ("satellite clock correlation time [s]", "sv_clock", "tau_s"),
    ]
    rows = "".join(
        f"<tr><td>{lab}</td><td>{base[t][k]:g}</td><td>{st[t][k]:g}</td></tr>"
        for lab, t, k in params
    )
    b, m = summ["baseline"], summ[MEASURED_RANGING]
    res = "".join(
        f"<tr><td>{q}</td><td>{b['errors'][q]['all']['rms']:.3g}</td>"
        f"<td>{m['errors'][q]['all']['rms']:.3g}</td>"
        f"<td>{m['errors'][q]['all']['rms'] / b['errors'][q]['all']['rms']:.2f}</td></tr>"
        for q in analysis.QUANTITIES
    )
    w_b, w_m = b["within_3_sigma"]["clock_phase"], m["within_3_sigma"]["clock_phase"]
    return (
        "<h2>Ranging errors calibrated on real orbits</h2><p>Broadcast minus IGS final orbits "
        "and clocks of 2010-07-01 (<code>data/real/</code>; <code>python -m "
        "oscnav_tools.realdata.orbit_calibration</code>): the truth's ephemeris and satellite-clock "
        "error models with the measured values (scenario <code>baseline_measured_ranging</code>"
        ", the same seed as the baseline). The radial value is the RMS about each satellite's "
        "mean: the mean (-0.75 m) is the antenna phase centre vs centre of mass convention; the "
        "clock's correlation time stays assumed (the shipped clock file spans 55 min).</p>"
        "<table><tr><th>parameter</th><th>assumed (baseline)</th><th>measured</th></tr>"
        f"{rows}</table><p>The baseline's errors with them (RMS over the mission):</p><table>"
        "<tr><th>quantity</th><th>baseline</th><th>measured ranging</th><th>ratio</th></tr>"
        f"{res}</table><p>Clock phase inside 3 sigma: {100 * w_b:.1f} % (baseline) and "
        f"{100 * w_m:.1f} % (measured ranging): the paper's filter models these errors as "
        "white either way.</p>"
    )


def _table_rows(summ: dict) -> list:
    rows = []
    for name, s in summ.items():
        for q in analysis.QUANTITIES:
            row = [name, q]
            for ph in ["all", *PHASE_ORDER]:
                v = s["errors"][q].get(ph)
                row.append(f"{v['rms']:.3g} / {v['peak']:.3g}" if v else "-")
            rows.append(row)
    return rows


def print_table(summ: dict) -> None:
    head = ["scenario", "quantity", "all", *PHASE_ORDER]
    rows = _table_rows(summ)
    widths = [max(len(str(r[i])) for r in [head, *rows]) for i in range(len(head))]
    print("RMS / peak |error| by flight phase")
    print("  ".join(h.ljust(w) for h, w in zip(head, widths, strict=True)))
    for r in rows:
        print("  ".join(str(c).ljust(w) for c, w in zip(r, widths, strict=True)))


def campaign_statements() -> tuple[str, list]:
    """(campaign name, statements) of the newest campaign under out/mc that judged the paper's
    statements on its ensemble (make montecarlo), or ("", [])."""
    mc = paths.OUT / "mc"
    files = (
        sorted(mc.glob("*/statements.json"), key=lambda p: p.stat().st_mtime) if mc.is_dir() else []
    )
    if not files:
        return "", []
    return files[-1].parent.name, json.loads(files[-1].read_text())


def _newest_campaign(result_file: str) -> tuple:
    """The newest campaign under out/mc that wrote result_file: (its result, with "campaign"
    set to the campaign's name, and its directory), or ({}, None)."""
    mc = paths.OUT / "mc"
    files = (
        sorted(mc.glob(f"*/{result_file}"), key=lambda p: p.stat().st_mtime) if mc.is_dir() else []
    )
    if not files:
        return {}, None
    res = json.loads(files[-1].read_text())
    res["campaign"] = files[-1].parent.name
    return res, files[-1].parent


def _tradeoff_result() -> dict:
    """The newest trade-off campaign's result (make tradeoff), or {}."""
    return _newest_campaign("tradeoff.json")[0]


def _filter_design_result() -> tuple:
    """The newest filter-design campaign (make sil, make filter-design): (its result, the
    directory), or ({}, None)."""
    return _newest_campaign("filter_design.json")


def _filter_design_html(report_dir) -> str:
    """The filter-design section: consistency, all in view, the adaptive filter, the detector
    curve and the M7 cost per option (the figure copied beside the report's)."""
    import shutil  # noqa: PLC0415

    from oscnav_tools.montecarlo import filter_design  # noqa: PLC0415

    res, where = _filter_design_result()
    head = '<h2 id="filter-design">Filter design: consistent ranging, all in view, adaptive</h2>'
    if not res:
        return head + (
            "<p>No filter-design campaign yet: <code>make filter-design</code> (or the full "
            "<code>make sil</code>) runs the receiver options on ensembles.</p>"
        )
    shutil.copyfile(where / "detector.png", Path(report_dir) / "fd_detector.png")
    return (
        head
        + f"<p>Campaign <code>{html.escape(res['campaign'])}</code>: receivers/*.toml options on "
        'ensembles paired by seed (docs/firmware.md "Consistent ranging" and "Adaptive '
        'frequency noise").</p>' + filter_design.html_section(res, img="fd_detector.png")
    )


def _integrity_html(report_dir) -> str:
    """The slow-fault integrity campaign (make integrity; make sil runs one seed of it): the
    Stanford diagrams, misleading samples, availability and detection delay (its figures
    copied beside the report's, prefixed int_)."""
    import shutil  # noqa: PLC0415

    from oscnav_tools.montecarlo import integrity  # noqa: PLC0415

    res, where = _newest_campaign("integrity.json")
    head = '<h2 id="integrity">Integrity under slow faults: Stanford diagrams</h2>'
    if not res:
        return head + (
            "<p>No integrity campaign yet: <code>make integrity</code> (or the full "
            "<code>make sil</code>) runs the pseudo-range ramps on every receiver.</p>"
        )
    figures = {}
    for f in sorted(where.glob("*.png")):
        shutil.copyfile(f, Path(report_dir) / f"int_{f.name}")
        figures[f.stem] = f"int_{f.name}"
    return (
        head + f"<p>Campaign <code>{html.escape(res['campaign'])}</code>: {len(res['satellites'])} "
        f"satellites x {len(res['rates_mps'])} rates x {res['seeds']} seed(s) per receiver.</p>"
        + integrity.html_section(res, figures)
    )


def _real_data() -> tuple:
    """The newest replay of real data under out/replay (make replay; the full `make sil` runs
    station 0759): (its summary.json, the directory), or ({}, None)."""
    root = paths.OUT / "replay"
    files = (
        sorted(root.glob("*/summary.json"), key=lambda p: p.stat().st_mtime)
        if root.is_dir()
        else []
    )
    if not files:
        return {}, None
    return json.loads(files[-1].read_text()), files[-1].parent


def _real_data_summary(summ: dict) -> dict:
    """The replay's numbers for the report's summary.json (no time series)."""
    if not summ:
        return {}
    r = summ["oscnav"]
    return {
        "name": summ["name"],
        "receiver": summ["receiver"],
        "oscnav": {k: r[k] for k in ("all", "after_convergence", "counters")},
        "rtklib": (summ.get("rtklib") or {}).get("stats"),
        "verdict": summ["verdict"],
    }


def _real_data_html(report_dir) -> str:
    """The real-data section: the replay's table, figures (copied beside the report's, so
    the page stands alone) and verdict."""
    import shutil  # noqa: PLC0415

    from oscnav_tools.realdata import replay  # noqa: PLC0415

    summ, where = _real_data()
    if not summ:
        return (
            '<h2 id="real-data">Real data</h2><p>No replay yet: <code>make replay</code> runs '
            "station 0759's RINEX hour through the firmware beside RTKLIB.</p>"
        )
    for f in summ["figures"]:
        shutil.copyfile(where / f, Path(report_dir) / f"real_{f}")
    return replay.section_html(summ, img_prefix="real_")


def _tradeoff_html(report_dir) -> str:
    """The filter-design section: the trade-off campaign's Pareto fronts (make tradeoff)."""
    res = _tradeoff_result()
    if not res:
        return (
            "<h2>Filter design: the benign/harsh trade-off</h2><p>No trade-off campaign yet: "
            "<code>make tradeoff</code> sweeps the modified filter's knobs on ensembles.</p>"
        )
    page = paths.OUT / "mc" / res["campaign"] / "index.html"
    rows = []
    marked = [n for n in ("paper", "modified", "adaptive") if n in res["rms"]]
    f95 = res.get("front_95", {})

    def cell(n, q):
        r = res["rms"][n]
        on = " (front)" if n in res["front"][q] else " (95 %)" if n in f95.get(q, []) else ""
        return f"<td>{r['benign'][q]:.3g} / {r['harsh'][q]:.3g}{on}</td>"

    for q, front in res["front"].items():
        rows.append(
            f"<tr><td>{html.escape(q)}</td>" + "".join(cell(n, q) for n in marked)
            + f"<td>{len(front)}: "
            + html.escape(", ".join(front[:6]) + (" ..." if len(front) > 6 else ""))
            + (f"</td><td>{len(f95[q])}" if q in f95 else "</td><td>-")
            + "</td></tr>"
        )  # fmt: skip
    return (
        "<h2>Filter design: the benign/harsh trade-off</h2><p>The modified filter's knobs "
        f"swept on ensembles ({res['runs']} runs per filter and world, paired seeds; campaign "
        f"<a href='{os.path.relpath(page, report_dir)}'>{html.escape(res['campaign'])}</a>, "
        "its Pareto figure and tables). Ensemble RMS, benign (baseline) / harsh (every "
        "environmental source); (front): on the strict Pareto front, (95 %): no filter beats it "
        "in both worlds beyond the paired 95 % interval:</p><table><tr><th>quantity</th>"
        + "".join(f"<th>{n} filter</th>" for n in marked)
        + "<th>Pareto front</th><th>filters within 95 %</th></tr>" + "".join(rows) + "</table>"
    )  # fmt: skip


def campaigns_html(report_dir) -> str:
    """Links to the Monte Carlo campaigns under out/mc (make montecarlo), beside the single
    runs, and the newest campaign's statements with their intervals."""
    from oscnav_tools.montecarlo import ensemble_page as ensemble_figures  # noqa: PLC0415

    mc = paths.OUT / "mc"
    pages = sorted(mc.glob("*/index.html")) if mc.is_dir() else []
    if not pages:
        return (
            "<h2>Ensembles</h2><p>No Monte Carlo campaign yet: <code>make montecarlo</code> runs "
            "the suite on ensembles (out/mc/), and its pages are linked here.</p>"
        )
    items = "".join(
        f"<li><a href='{os.path.relpath(p, report_dir)}'>{p.parent.name}</a></li>" for p in pages
    )
    name, stmts = campaign_statements()
    table = (
        ensemble_figures.statements_html(stmts)
        .replace(
            "<h2>Paper statements on the ensemble",
            f"<h3>Campaign {html.escape(name)}: paper statements on the ensemble",
        )
        .replace("intervals)</h2>", "intervals)</h3>")
        if stmts
        else ""
    )
    return (
        "<h2>Ensembles</h2><p>The figures above are single runs; the Monte Carlo campaigns "
        f"show the same quantities over many seeds:</p><ul>{items}</ul>{table}"
    )


REPORT_FILES = ("*.png", "index.html", "summary.json")  # what a report writes (and replaces)


def clean_report_dir(report_dir) -> None:
    """Removes a previous report's own files (not subdirectories: one-scenario reports live
    under the suite's), so no stale figure is left beside new ones."""
    for pattern in REPORT_FILES:
        for f in report_dir.glob(pattern):
            if f.is_file():
                f.unlink()


def model_adev(scenario_path) -> tuple:
    """(tau [s], sigma_y) of the FM terms the truth simulator draws for the scenario."""
    rows = oscillator_file.of_scenario(scenario_path)["adev"]
    return [r["tau_s"] for r in rows], [r["simulated_terms"] for r in rows]


def _scenario_info(run: dict, name: str) -> dict:
    """What the report says of a scenario: its paper figure, description, shock and warm-up
    times (from the scenario file with its base chain), and the Allan deviation of the oscillator
    it simulates (its part with the scenario's overrides, as the C++ reader resolves them)."""
    path = run.get("scenario") or (paths.SCENARIOS / f"{name}.toml")
    st = paths.scenario_settings(path)
    osc = st.get("oscillator", {})
    desc = st.get("scenario", {}).get("description", "")
    shock, warm = osc.get("shock", {}), osc.get("warmup", {})
    return {
        "description": desc,
        "paper_figure": figures.paper_figure(desc),
        "shock_t_s": shock.get("t_s") if shock.get("enabled") else None,
        "warmup_s": 3.0 * warm.get("tau_s", 0.0) if warm.get("enabled") else None,
        "adev_model": model_adev(path),
    }


def build(
    names, runs, sweep, check_log, turn_sweep=None, fault_rows=None, refs=(), report_dir=None
) -> str:
    """Writes the report (figures, index.html, summary.json) into report_dir (default
    OUT/report) from the runs' logs under OUT/sil/; refs are reference runs the verdicts are
    judged against (paired seeds), read but not shown as sections."""
    turn_sweep = turn_sweep or []
    fault_rows = fault_rows or {}
    REPORT = Path(report_dir) if report_dir else paths.OUT / "report"  # noqa: N806
    REPORT.mkdir(parents=True, exist_ok=True)
    clean_report_dir(REPORT)
    errs, summ, info, allan = {}, {}, {}, {}
    acceleration_truth = []  # its TRUTH messages (the acceleration budget below)
    for n in names:
        log = read_for_report(paths.OUT / "sil" / n / "run.lcmlog")
        run = runs[n]
        counts = check_log(log, n, run)
        e = analysis.errors(log)
        errs[n] = e
        if n == "acceleration":
            acceleration_truth = log.messages["TRUTH"]
        info[n] = _scenario_info(run, n)
        fig = info[n]["paper_figure"]
        figures.scenario_figure(
            e,
            f"{n}"
            + (f" (paper {fig})" if fig else "")
            + f", receiver {run.get('receiver_name', '?')}",
            REPORT / f"{_file_name(n)}.png",
            scenario=n,
            shock_t_s=info[n]["shock_t_s"],
            warmup_s=info[n]["warmup_s"],
        )
        allan[n] = (
            np.array([m.clock_phase for m in log.messages["TRUTH"]]),
            info[n]["adev_model"],
        )
        summ[n] = {
            "receiver": run.get("receiver_name", "?"),
            "paper_figure": fig,
            "errors": analysis.summary(e),
            "within_3_sigma": analysis.within_sigma(e),
            "messages": counts,
            "dropped": 0,
            "sil_wall_s": run["wall_s"],
            "sim_wall_s": run["sim_wall_s"],
        }
    for r in refs:
        if r not in errs:  # a reference run is checked like the others (dropped messages)
            ref_log = read_for_report(paths.OUT / "sil" / r / "run.lcmlog")
            check_log(ref_log, r, runs.get(r))
            errs[r] = analysis.errors(ref_log)
    figures.comparison_figure(summ, REPORT / "comparison.png")
    figures.allan_figure(allan, REPORT / "allan.png")
    if sweep:
        figures.sweep_figure(sweep, REPORT / "kg_sweep.png")
    budget = None
    if "acceleration" in names:
        tr = acceleration_truth
        t = np.array([m.utime for m in tr]) / 1e6
        dfa = analysis.C * np.array([m.clock_df_a for m in tr])
        budget = np.concatenate([[0.0], np.cumsum(0.5 * (dfa[1:] + dfa[:-1]) * np.diff(t))])
    stmts = statements(errs, sweep, budget, turn_sweep)
    if fault_rows:
        faults.pl_figure(fault_rows, REPORT / "faults_pl.png")
    (REPORT / "summary.json").write_text(
        json.dumps(
            {
                "scenarios": summ,
                "reference_runs": list(refs),
                "paper_statements": stmts,
                "kg_sweep": sweep,
                "turn_sweep": turn_sweep,
                # the newest ensemble's verdicts, with 95 % intervals (make montecarlo)
                "ensemble_statements": dict(
                    zip(["campaign", "statements"], campaign_statements(), strict=False)
                ),
                # the newest trade-off campaign (make tradeoff): the Pareto fronts
                "tradeoff": _tradeoff_result(),
                # the newest filter-design campaign: consistency, adaptive filter, detector
                "filter_design": _filter_design_result()[0],
                # the newest replay of real data (make replay): oscnav beside RTKLIB
                "real_data": _real_data_summary(_real_data()[0]),
                "faults": {
                    n: {k: v for k, v in r.items() if not k.startswith("_")}
                    for n, r in fault_rows.items()
                },
                # the newest slow-fault integrity campaign (make integrity): the counts
                "integrity": _newest_campaign("integrity.json")[0],
            },
            indent=1,
        )
    )
    page = _html(names, summ, stmts, sweep, turn_sweep, info, refs)
    if fault_rows:
        section = faults.html_section(fault_rows, "faults_pl.png")
        page = page.replace("</body></html>", section + "</body></html>")
    page = page.replace("</body></html>", _integrity_html(REPORT) + "</body></html>")
    page = page.replace("</body></html>", _real_data_html(REPORT) + "</body></html>")
    page = page.replace("</body></html>", _tradeoff_html(REPORT) + "</body></html>")
    page = page.replace("</body></html>", _filter_design_html(REPORT) + "</body></html>")
    page = page.replace("</body></html>", campaigns_html(REPORT) + "</body></html>")
    (REPORT / "index.html").write_text(page)
    print_table(summ)
    print(
        f"dropped messages: 0 in every run ({sum(sum(s['messages'].values()) for s in summ.values())} logged)"
    )
    return str(REPORT / "index.html")


def _file_name(name: str) -> str:
    """A scenario name as a file name (faults/x -> faults_x)."""
    return name.replace("/", "_")


def _figure(src: str, alt: str, caption: str) -> str:
    """A figure shown at its natural size (fonts >= 10 pt as drawn), opening full size on click."""
    esc = html.escape
    return (
        f"<figure><a href='{esc(src)}'><img src='{esc(src)}' alt='{esc(alt)}'></a>"
        f"<figcaption>{caption}</figcaption></figure>"
    )


SCENARIO_CAPTION = (
    "Each panel: estimation error (estimate minus truth, black) and the filter's &plusmn;1&sigma; "
    "(red dashed); north and east are shown separately, each with its own &sigma;. The y-range "
    "follows the errors and &sigma; from t = 20 s on (the third GNSS epoch); what is larger "
    "before it is noted in the panel. Shaded: stationary calibration (blue), turns (orange)"
)


def _html(names, summ, stmts, sweep, turn_sweep, info=None, refs=()) -> str:
    esc = html.escape
    parts = [
        "<!doctype html><html><head><meta charset='utf-8'><title>oscnav SIL report</title>",
        "<style>body{font-family:sans-serif;margin:2em;font-size:15px;line-height:1.4}"
        "table{border-collapse:collapse;font-size:14px}td,th{border:1px solid #bbb;"
        "padding:3px 6px;vertical-align:top}th{background:#eee}.ok{color:#060}.no{color:#a00}"
        "figure{margin:1em 0}img{display:block}figcaption{max-width:960px;font-size:14px;"
        "color:#333}section{margin-top:2em}</style></head><body>",
        "<h1>oscnav: receiver oscillator errors and user navigation (Mealy, TASC) &mdash; SIL report</h1>",
        "<p>Each scenario ran through the truth simulator, LCM and the firmware filter (SIL node) in "
        "lockstep; estimation error = estimate minus truth, beside the filter's 1-sigma. Every "
        "verdict is judged against the paired reference run (same seed, the cause the only "
        "difference)" + (f": {', '.join(refs)}" if refs else "") + ".</p>",
        "<h2>Paper statements vs measured</h2><table><tr><th>scenario</th><th>paper</th>"
        "<th>measured</th><th>reproduces</th><th>note</th></tr>",
    ]
    for s in stmts:
        cls = "ok" if s["reproduces"] else "no"
        parts.append(
            f"<tr><td>{esc(s['scenario'])}</td><td>{esc(s['paper'])}</td><td>{esc(s['measured'])}</td>"
            f"<td class='{cls}'>{'yes' if s['reproduces'] else 'no'}</td><td>{esc(s['note'])}</td></tr>"
        )
    parts.append("</table>")
    if sweep:
        parts.append(
            "<h2>K_g sweep (acceleration scenario)</h2><table><tr><th>K_g scale</th>"
            "<th>clock phase peak after take-off [m]</th><th>horizontal velocity peak [m/s]</th>"
            "<th>horizontal position peak [m]</th><th>altitude peak [m]</th></tr>"
        )
        for r in sweep:
            parts.append(
                f"<tr><td>x{r['k_g_scale']}</td><td>{r['clock_phase_peak_m']:.1f}</td>"
                f"<td>{r['horizontal_velocity_peak_mps']:.2f}</td><td>{r['horizontal_position_peak_m']:.1f}"
                f"</td><td>{r['altitude_peak_m']:.1f}</td></tr>"
            )
        parts.append(
            "</table>"
            + _figure(
                "kg_sweep.png",
                "K_g sweep",
                "Peaks after take-off against K_g; green: the paper's Fig. 10 values (200 m, "
                "1 m/s, 60-70 m); y from zero.",
            )
        )
    if turn_sweep:
        parts.append(
            "<h2>Turn-length sweep (acceleration scenario, K_g as the paper)</h2><table><tr>"
            "<th>turn scale</th><th>turning [s]</th><th>clock phase peak after take-off [m]</th>"
            "<th>horizontal velocity peak [m/s]</th><th>horizontal position peak [m]</th></tr>"
        )
        for r in turn_sweep:
            parts.append(
                f"<tr><td>x{r['turn_scale']}</td><td>{r['turning_s']:.0f}</td>"
                f"<td>{r['clock_phase_peak_m']:.1f}</td><td>{r['horizontal_velocity_peak_mps']:.2f}</td>"
                f"<td>{r['horizontal_position_peak_m']:.1f}</td></tr>"
            )
        parts.append("</table>")
    parts.append(_consistency_html(summ))
    parts.append(_ranging_calibration_html(summ, info or {}))
    parts.append(
        "<h2>RMS / peak |error| by flight phase</h2><table><tr><th>scenario</th><th>quantity</th>"
        + "".join(f"<th>{p}</th>" for p in ["all", *PHASE_ORDER])
        + "</tr>"
    )
    for r in _table_rows(summ):
        parts.append("<tr>" + "".join(f"<td>{esc(str(c))}</td>" for c in r) + "</tr>")
    parts.append("</table><h2>All scenarios</h2>")
    parts.append(
        _figure(
            "comparison.png",
            "RMS per scenario",
            "Small multiples: one panel per quantity, one bar per scenario (RMS over the "
            "480-s mission); dotted: the baseline. The numbers are in the table above.",
        )
    )
    parts.append(
        _figure(
            "allan.png",
            "Allan deviation",
            "Overlapping Allan deviation (allantools) of each scenario's simulated oscillator, "
            "from the 1-Hz truth clock phase of the one mission (480 s: few samples at long "
            "tau), against its h-parameter model sigma_y^2 = h0/(2 tau) + 2 ln2 h_-1 + "
            "(2 pi^2/3) h_-2 tau. The environmental scenarios depart from the model where "
            "their effect (warm-up, acceleration, shock) dominates.",
        )
    )
    parts.append("<h2>Per scenario</h2>")
    info = info or {}
    for n in names:
        w = summ[n]["within_3_sigma"]
        i = info.get(n, {})
        fig = i.get("paper_figure")
        head = f"{esc(n)}: paper {fig}" if fig else f"{esc(n)}: no paper figure"
        extra = []
        if i.get("shock_t_s") is not None:
            extra.append(
                f"purple: the shock at t_s = {i['shock_t_s']:g} s, dotted: t = 350 s, after "
                "which the paper sees the errors diverge"
            )
        if i.get("warmup_s"):
            extra.append(f"green: the warm-up decay, 3 tau_w = {i['warmup_s']:.0f} s")
        if n in figures.PAPER_VALUES:
            extra.append("green dotted: the paper's stated value")
        caption = (
            f"<b>{esc(i.get('description', ''))}</b>. "
            + SCENARIO_CAPTION
            + ("; " + "; ".join(extra) if extra else "")
            + ". Within 3&sigma;: "
            + ", ".join(f"{k} {100 * v:.0f}%" for k, v in w.items())
            + f"; messages logged {sum(summ[n]['messages'].values())}, dropped 0; "
            f"SIL wall {summ[n]['sil_wall_s']:.1f} s."
        )
        parts.append(
            f"<section id='{esc(_file_name(n))}'><h3>{head} (receiver "
            f"{esc(summ[n]['receiver'])})</h3>"
            + _figure(f"{_file_name(n)}.png", f"{n} errors", caption)
            + "</section>"
        )
    parts.append("</body></html>")
    return "\n".join(parts)
