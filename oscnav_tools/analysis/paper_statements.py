"""The paper's statements and the rules that decide them, defined once: the single-run report
(report.suite_report.statements: one run paired with its baseline) and the Monte Carlo
campaigns (montecarlo.statements.judge: every run paired with its baseline by seed, a 95 %
interval over runs) both measure with `measure` and decide with `holds`. A single run is the
degenerate interval [v, v].

Each statement's metrics are computed from one run of its scenario `e`, the paired baseline
run `b` (same seed, the statement's cause the only difference) and, where one exists, the
paired reference `ref` (for modified_all: the paper's filter flying the same world)."""

from collections.abc import Callable
from dataclasses import dataclass, fields, replace

import numpy as np

from oscnav_tools.analysis import errors as analysis

CALIBRATION_END_S = 60.0  # [s] end of the stationary clock calibration (paper Fig. 7)
SHOCK_T_S = 330.0  # [s] scenarios/baseline.toml [oscillator.shock] t_s [assumed]
SHOCK_DIVERGE_S = 350.0  # [s] the paper's "errors diverge after t = 350 s"
WARMUP_KEYS = ("clock_frequency_mps", "horizontal_velocity_mps", "clock_phase_m",
               "horizontal_position_m")  # fmt: skip
ACCEL_RANGES = {  # the paper's ~200 m, ~1 m/s, 60-70 m with a factor 2 either way
    "clock_phase_peak_m": (100.0, 400.0),
    "horizontal_velocity_peak_mps": (0.5, 2.0),
    "horizontal_position_peak_m": (30.0, 140.0),
}


def rms(x, sel=None) -> float:
    x = np.asarray(x) if sel is None else np.asarray(x)[sel]
    return float(np.sqrt(np.mean(x**2)))


def _ratio(a: float, b: float) -> float:
    return a / max(b, 1e-12)


def _nav_worst(e, b, ref) -> dict:
    worst = max(
        abs(_ratio(rms(f(e)), rms(f(b))) - 1.0)
        for q, f in analysis.QUANTITIES.items()
        if not q.startswith("clock")
    )
    return {"worst_nav_rms_ratio_minus_1": worst}


def _warmup(e, b, ref) -> dict:
    return {
        f"{k}_rms_ratio": _ratio(rms(analysis.QUANTITIES[k](e)), rms(analysis.QUANTITIES[k](b)))
        for k in WARMUP_KEYS
    }


def _acceleration(e, b, ref) -> dict:
    fly = e.t > CALIBRATION_END_S  # peaks after take-off, not the start-up transient
    return {
        "clock_phase_peak_m": float(np.max(np.abs(e.clock[fly]))),
        "horizontal_velocity_peak_mps": float(np.max(e.horiz_vel[fly])),
        "horizontal_position_peak_m": float(np.max(e.horiz_pos[fly])),
    }


def _shock(e, b, ref) -> dict:
    # The step c df = 0.30 m/s must show as a frequency-error jump in the 20 s after t_s beyond
    # the baseline's, the phase must grow beyond the baseline's, and the horizontal position
    # error after 350 s must exceed the baseline's.
    win = (e.t > SHOCK_T_S) & (e.t <= SHOCK_T_S + 20)
    after, late = e.t > SHOCK_T_S, e.t > SHOCK_DIVERGE_S
    return {
        "frequency_jump_minus_baseline_mps": float(
            np.max(np.abs(e.freq[win])) - np.max(np.abs(b.freq[win]))
        ),
        "clock_phase_peak_ratio": _ratio(
            float(np.max(np.abs(e.clock[after]))), float(np.max(np.abs(b.clock[after])))
        ),
        "horizontal_position_rms_ratio_after_350s": _ratio(
            rms(e.horiz_pos, late), rms(b.horiz_pos, late)
        ),
    }


def _modified_all(e, b, ref) -> dict:
    last = e.t > e.t[-1] - 120
    out = {
        "horizontal_position_rms_ratio": _ratio(rms(e.horiz_pos), rms(b.horiz_pos)),
        "altitude_rms_last_120s_m": rms(e.pos[:, 2], last),
        "vertical_velocity_rms_last_120s_mps": rms(e.vel[:, 2], last),
    }
    if ref is not None:  # "much smaller than with the original filter", same world and seed
        out["altitude_minus_paper_filter_m"] = out["altitude_rms_last_120s_m"] - rms(
            ref.pos[:, 2], last
        )
        out["vertical_velocity_minus_paper_filter_mps"] = out[
            "vertical_velocity_rms_last_120s_mps"
        ] - rms(ref.vel[:, 2], last)
    return out


def _modified_benign(e, b, ref) -> dict:
    return {
        "worst_rms_ratio": max(_ratio(rms(f(e)), rms(f(b))) for f in analysis.QUANTITIES.values())
    }


def _lo(iv: dict, k: str) -> float:
    return iv[k][0]


def _hi(iv: dict, k: str) -> float:
    return iv[k][1]


@dataclass(frozen=True)
class Statement:
    scenario: str
    paper: str  # what the paper says
    rule: str  # how it is decided, in words (on 95 % intervals; a single run: the value)
    measure: Callable  # (e, b, ref) -> {metric: value}
    holds: Callable  # {metric: (lo, hi)} -> bool


def _modified_all_holds(iv: dict) -> bool:
    h = iv["horizontal_position_rms_ratio"]
    ok = 0.67 <= h[0] and h[1] <= 1.5
    ok = ok and _hi(iv, "altitude_rms_last_120s_m") <= 8.0
    ok = ok and _hi(iv, "vertical_velocity_rms_last_120s_mps") <= 0.1
    if "altitude_minus_paper_filter_m" in iv:
        ok = ok and _hi(iv, "altitude_minus_paper_filter_m") < 0.0
        ok = ok and _hi(iv, "vertical_velocity_minus_paper_filter_mps") < 0.0
    return ok


STATEMENTS = [
    *(
        Statement(
            name,
            "indistinguishable from baseline",
            "upper bound of the worst navigation RMS ratio minus 1 < 0.10",
            _nav_worst,
            lambda iv: _hi(iv, "worst_nav_rms_ratio_minus_1") < 0.10,
        )
        for name in ("temperature", "vibration")
    ),
    Statement(
        "warmup",
        "raises frequency, velocity, phase and position errors",
        "every RMS ratio to the baseline: lower bound > 1",
        _warmup,
        lambda iv: all(_lo(iv, f"{k}_rms_ratio") > 1.0 for k in WARMUP_KEYS),
    ),
    Statement(
        "acceleration",
        "clock phase error ~200 m, horizontal velocity ~1 m/s, horizontal position 60-70 m",
        "each peak after take-off inside its range (100-400 m, 0.5-2 m/s, 30-140 m)",
        _acceleration,
        lambda iv: all(lo <= iv[k][0] and iv[k][1] <= hi for k, (lo, hi) in ACCEL_RANGES.items()),
    ),
    Statement(
        "shock",
        "jump in frequency error at t_s, phase growth, errors diverge after ~350 s",
        "paired with the baseline: frequency-error jump in the 20 s after t_s lower bound > "
        "0.1 m/s (a third of c df), clock phase peak and horizontal position RMS after 350 s "
        "ratios lower bound > 1.1",
        _shock,
        lambda iv: _lo(iv, "frequency_jump_minus_baseline_mps") > 0.1
        and _lo(iv, "clock_phase_peak_ratio") > 1.1
        and _lo(iv, "horizontal_position_rms_ratio_after_350s") > 1.1,
    ),
    Statement(
        "modified_all",
        "horizontal errors like baseline; altitude settles at 4-5 m; vertical velocity "
        "~0.05 m/s; both much smaller than with the original filter",
        "horizontal position RMS ratio inside 0.67-1.5, last 120 s altitude RMS upper bound "
        "<= 8 m and vertical velocity RMS <= 0.1 m/s; where the paper's filter flew the same "
        "world, both below its (upper bounds of the differences < 0)",
        _modified_all,
        _modified_all_holds,
    ),
    Statement(
        "modified_benign",
        "minor degradation in a benign environment",
        "the largest RMS ratio to the baseline over all quantities: lower bound > 1.05",
        _modified_benign,
        lambda iv: _lo(iv, "worst_rms_ratio") > 1.05,
    ),
]
BY_SCENARIO = {s.scenario: s for s in STATEMENTS}


def on_common_times(e, b):
    """e and b restricted to the sample times both have (a statement compares them sample by
    sample; two runs of one mission have the same times unless one lost samples)."""
    if len(e.t) == len(b.t) and np.array_equal(e.t, b.t):
        return e, b
    common = np.intersect1d(e.t, b.t)
    if common.size == 0:
        raise ValueError("the run and its baseline share no sample time")

    def keep(x):
        m = np.isin(x.t, common)
        return replace(x, **{f.name: getattr(x, f.name)[m] for f in fields(x)})

    return keep(e), keep(b)


def single_run(scenario: str, e, b, ref=None) -> tuple[dict, bool]:
    """One run: (metrics, verdict), the verdict on the degenerate intervals [v, v]; the run,
    its baseline and its reference paired on their common sample times."""
    st = BY_SCENARIO[scenario]
    e, b = on_common_times(e, b)
    if ref is not None:
        e, ref = on_common_times(e, ref)
        b, _ = on_common_times(b, e)
    values = st.measure(e, b, ref)
    return values, bool(st.holds({k: (v, v) for k, v in values.items()}))
