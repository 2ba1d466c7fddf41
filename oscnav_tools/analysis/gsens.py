"""The g-sensitivity states in flight (issue 24, item 3): what a run's filter learnt of the
oscillator's Gamma, per body axis, against the truth, and how much the mission could teach it.

Gamma is observable only along the directions the specific force f_b has moved in: a constant
f_b (gravity at rest) is a constant frequency offset the clock frequency state absorbs. The
information a mission carries about Gamma is therefore that of f_b about its mean,

    J = sum_k (f_b,k - f_mean)(f_b,k - f_mean)' dt        [(m/s^2)^2 s]

(the regressor of the range-rate innovations, up to the noise level): its eigenvalues say
which directions were flown and its condition how evenly. An axis with no share of J keeps its
prior sigma; the filter must not let it drift.

  python -m oscnav_tools.analysis.gsens RUN_DIR --scenario S.toml [--first-state 20]
      RUN_DIR holds run.lcmlog (make sil OUT=...); prints Gamma and its sigma per axis at
      the end of each trajectory segment, the truth, and J's eigenvalues.
"""

import argparse
import json
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np

from oscnav_tools.core import lcmlog, paths

C = 299792458.0
G0 = 9.80665
PER_PPB_PER_G = C * 1e-9 / G0  # [s] the state of 1 ppb/g (on_config.h ON_GSENS_PER_PPB_PER_G)


def _dcm(rpy) -> np.ndarray:
    """Body to platform (NED) rotation of roll, pitch, yaw (3-2-1), as the firmware's."""
    cr, sr, cp, sp = np.cos(rpy[0]), np.sin(rpy[0]), np.cos(rpy[1]), np.sin(rpy[1])
    cy, sy = np.cos(rpy[2]), np.sin(rpy[2])
    return np.array([
        [cp * cy, sr * sp * cy - cr * sy, cr * sp * cy + sr * sy],
        [cp * sy, sr * sp * sy + cr * cy, cr * sp * sy - sr * cy],
        [-sp, sr * cp, cr * cp],
    ])  # fmt: skip


def truth_gamma_body(scenario: Path) -> np.ndarray:
    """[ppb/g] the Gamma the truth simulator applies in body axes (oscnav_oscillator)."""
    exe = paths.BUILD / "host_sim" / "oscnav_oscillator"
    res = subprocess.run([str(exe), "--scenario", str(scenario)], capture_output=True, text=True,
                         check=True)  # fmt: skip
    return np.array(json.loads(res.stdout)["gamma_body_per_g"]) * 1e9


def segment_ends(scenario: Path) -> list:
    """(end time [s], name) of the scenario's own trajectory segments (none: [])."""
    segs = tomllib.loads(Path(scenario).read_text()).get("trajectory", {}).get("segment", [])
    t, out = 0.0, []
    for s in segs:
        t += float(s["duration_s"])
        out.append((t, s["name"]))
    return out


def analyse(log_path: Path, scenario: Path, first_state: int | None = None) -> dict:
    log = lcmlog.scan(log_path, lambda ch, _t: ch in ("NAV_SOLUTION", "INS"))
    nav, ins = log.messages["NAV_SOLUTION"], log.messages["INS"]
    gs = nav[0].num_states - 3 if first_state is None else first_state
    t = np.array([m.utime for m in nav]) * 1e-6
    est = np.array([[m.state[gs + k] for k in range(3)] for m in nav]) / PER_PPB_PER_G
    sig = np.array([[m.sigma[gs + k] for k in range(3)] for m in nav]) / PER_PPB_PER_G
    fb = np.array([_dcm(m.attitude).T @ np.array(m.f_ned) for m in ins])
    dt = np.median(np.diff([m.utime for m in ins])) * 1e-6
    d = fb - fb.mean(axis=0)
    info = d.T @ d * dt  # [(m/s^2)^2 s]
    eig = np.linalg.eigvalsh(info)
    truth = truth_gamma_body(scenario)
    rows = []
    for t_end, name in segment_ends(scenario) or [(t[-1], "end")]:
        k = min(int(np.searchsorted(t, t_end - 1e-6)), len(t) - 1)
        rows.append({"t_s": float(t[k]), "segment": name, "gamma_ppb_per_g": est[k].tolist(),
                     "sigma_ppb_per_g": sig[k].tolist()})  # fmt: skip
    return {
        "first_state": gs,
        "truth_ppb_per_g": truth.tolist(),
        "prior_ppb_per_g": sig[0].tolist(),
        "final_gamma_ppb_per_g": est[-1].tolist(),
        "final_sigma_ppb_per_g": sig[-1].tolist(),
        "specific_force_rms_about_mean_mps2": np.sqrt(np.mean(d**2, axis=0)).tolist(),
        "information_eigenvalues": eig.tolist(),
        "information_condition": float(eig[-1] / eig[0]) if eig[0] > 0 else float("inf"),
        "segments": rows,
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("run_dir")
    ap.add_argument("--scenario", required=True)
    ap.add_argument("--first-state", type=int, help="index of Gamma_x (default num_states - 3)")
    a = ap.parse_args(argv)
    log = Path(a.run_dir) / "run.lcmlog"
    if not log.is_file():
        print(f"gsens: {log}: no such file (make sil OUT=DIR writes it)", file=sys.stderr)
        return 1
    r = analyse(log, Path(a.scenario), a.first_state)
    print(f"truth Gamma (body axes) [ppb/g]: {np.round(r['truth_ppb_per_g'], 3).tolist()}; "
          f"prior sigma {np.round(r['prior_ppb_per_g'], 3).tolist()}")  # fmt: skip
    for s in r["segments"]:
        g, e = s["gamma_ppb_per_g"], s["sigma_ppb_per_g"]
        cols = "  ".join(f"{g[i]:6.3f} +- {e[i]:5.3f}" for i in range(3))
        print(f"  t {s['t_s']:6.0f} s  {cols}   after {s['segment']}")
    print(f"specific force about its mean, RMS per body axis [m/s^2]: "
          f"{np.round(r['specific_force_rms_about_mean_mps2'], 3).tolist()}; information "
          f"eigenvalues {np.array(r['information_eigenvalues']).round(1).tolist()} "
          f"(condition {r['information_condition']:.1f})")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
