"""The report a paper reader reads (issue 12, item 1).

- Every verdict can fail: each paper statement is judged against its paired reference run
  (same seed, the cause the only difference), and flips when its cause is switched off (an
  effect statement) or made large (a "no effect" statement). Runs in process (the harness
  module: truth simulator + firmware, byte-identical to SIL): the suite takes < 1 s.
- The suite's report opens in headless Chromium: every image loads and is shown at its natural
  width (the figures' >= 10 pt fonts are 10 pt on screen), each scenario section names its
  paper figure, a one-scenario run writes its own report beside the suite's, no stale
  figure is left. A screenshot is kept under out/report/ for review.
"""

import dataclasses
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from netns import require_netns

from oscnav_tools.analysis import errors as analysis
from oscnav_tools.core import paths
from oscnav_tools.montecarlo.engine import import_mission
from oscnav_tools.report import figures
from oscnav_tools.report import suite_report as report

mission = import_mission()  # built by make build (build/harness/python); not built is an error


def _errors(scenario: Path, receiver: str | Path):
    rx = receiver if isinstance(receiver, Path) else paths.RECEIVERS / f"{receiver}.toml"
    return analysis.errors_from_arrays(mission.run(str(scenario), str(rx)))


@pytest.fixture(scope="module")
def suite(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("worlds")

    def derived(name: str, base: str, body: str) -> Path:
        p = tmp / f"{name}.toml"
        p.write_text(f'[scenario]\nbase = "{paths.SCENARIOS / base}"\nname = "{name}"\n{body}')
        return p

    errs = {
        n: _errors(paths.SCENARIOS / f"{n}.toml", paths.paired_receiver(n)) for n in paths.SUITE
    }
    errs["modified_all__paper"] = _errors(paths.SCENARIOS / "modified_all.toml", "paper")
    return errs, derived


def _verdict(errs: dict, scenario: str) -> dict:
    return next(s for s in report.statements(errs, []) if s["scenario"] == scenario)


def test_every_statement_is_judged_against_its_paired_reference(suite):
    errs, _ = suite
    stmts = report.statements(errs, [])
    assert {s["scenario"] for s in stmts} == {
        "temperature",
        "vibration",
        "warmup",
        "acceleration",
        "shock",
        "modified_all",
        "modified_benign",
    }
    for s in stmts:
        print(s["scenario"], "reproduces" if s["reproduces"] else "does not", s["measured"])
        assert s["values"], s["scenario"]


def test_a_baseline_that_lost_samples_is_compared_on_the_common_times(suite):
    """A run whose baseline lost samples (a SIL log cut short, a dropped message) is judged on
    the times both have, with the same verdict, and the note says so; no IndexError."""
    errs, _ = suite
    b = errs["baseline"]
    keep = np.ones(len(b.t), bool)
    keep[100:124] = False  # 24 samples gone, as in the CI log that found this
    short = dataclasses.replace(
        b, **{f.name: getattr(b, f.name)[keep] for f in dataclasses.fields(b)}
    )
    full = _verdict(errs, "shock")
    cut = _verdict({**errs, "baseline": short}, "shock")
    assert cut["reproduces"] == full["reproduces"], (full, cut)
    assert f"({len(b.t)} in this run, {len(short.t)} in the baseline)" in cut["note"], cut["note"]


def test_effect_statements_flip_when_their_cause_is_switched_off(suite):
    """The baseline world in place of the cause's world (the cause switched off, the seed
    the same) must fail every effect statement; a strong enough cause must pass it."""
    errs, derived = suite
    b = errs["baseline"]
    # shock: the paper's 1e-9 step does not make our position diverge (the verdict says no);
    # a 1e-8 step does; no step fails it
    strong = dict(errs, shock=_errors(derived("shock10", "shock.toml", "[oscillator.shock]\ndf = 1.0e-8\n"), "paper"))  # fmt: skip
    assert _verdict(strong, "shock")["reproduces"], _verdict(strong, "shock")["measured"]
    assert not _verdict(dict(errs, shock=b), "shock")["reproduces"]
    assert not _verdict(dict(errs, shock=errs["temperature"]), "shock")["reproduces"]
    # warm-up: switched on at take-off (t_on = 0) it raises every error; off it cannot
    strong = dict(errs, warmup=_errors(derived("warm0", "warmup.toml", "[oscillator.warmup]\nt_on_s = 0.0\n"), "paper"))  # fmt: skip
    assert _verdict(strong, "warmup")["reproduces"], _verdict(strong, "warmup")["measured"]
    assert not _verdict(dict(errs, warmup=b), "warmup")["reproduces"]
    # modified filter in a harsh world (warm-up at take-off, 1e-8 shock): it beats the paper's
    # filter there; the paper's filter in its place (the modification off) cannot
    harsh = derived("harsh", "modified_all.toml", "[oscillator.shock]\ndf = 1.0e-8\n[oscillator.warmup]\nt_on_s = 0.0\n")  # fmt: skip
    paper_in_harsh = _errors(harsh, "paper")
    strong = dict(errs, modified_all=_errors(harsh, "modified"), modified_all__paper=paper_in_harsh)
    assert _verdict(strong, "modified_all")["reproduces"], _verdict(strong, "modified_all")
    off = dict(strong, modified_all=paper_in_harsh)
    assert not _verdict(off, "modified_all")["reproduces"]
    # modified filter in the benign world: the degradation vanishes with the modification off
    assert _verdict(errs, "modified_benign")["reproduces"], _verdict(errs, "modified_benign")
    assert not _verdict(dict(errs, modified_benign=b), "modified_benign")["reproduces"]
    # acceleration: our trajectory cannot reach the paper's velocity and position with any
    # K_g (the report says why); its clock-phase part reacts to the cause: K_g x50 gives the
    # paper's ~200 m, K_g off leaves it below 100 m
    acc50 = derived("acc50", "acceleration.toml", "[oscillator.acceleration]\nk_g_per_g = 5.0e-8\n")
    v = _verdict(dict(errs, acceleration=_errors(acc50, "paper")), "acceleration")["values"]
    assert 100.0 <= v["clock_phase_peak_m"] <= 400.0, v
    v_off = _verdict(dict(errs, acceleration=b), "acceleration")
    assert v_off["values"]["clock_phase_peak_m"] < 100.0 and not v_off["reproduces"]


def test_no_effect_statements_flip_when_their_cause_is_made_large(suite):
    """'Indistinguishable from baseline' passes for the paper's levels and fails for a cause
    1000x larger (the verdict is not a constant)."""
    errs, derived = suite
    assert _verdict(errs, "temperature")["reproduces"] and _verdict(errs, "vibration")["reproduces"]
    hot = derived("temp1000", "temperature.toml", "[oscillator.temperature]\nk_tv_per_degc = 1.0e-7\n")  # fmt: skip
    assert not _verdict(dict(errs, temperature=_errors(hot, "paper")), "temperature")["reproduces"]
    shaky = derived("vib1000", "vibration.toml", "[oscillator.vibration]\nk_v_per_g = 6.0e-7\nq_v_g2s = 2.0\n")  # fmt: skip
    assert not _verdict(dict(errs, vibration=_errors(shaky, "paper")), "vibration")["reproduces"]


CHECK_PAGE = """<!doctype html><html><body><pre id="out">pending</pre>
<iframe id="f" src="index.html" style="width:1280px;height:2000px"></iframe><script>
document.getElementById('f').onload = function () {
  const d = this.contentDocument;
  const imgs = Array.from(d.images).map(i => ({src: i.getAttribute('src'),
    ok: i.complete && i.naturalWidth > 0, natural: i.naturalWidth,
    shown: i.getBoundingClientRect().width, link: i.parentElement.getAttribute('href')}));
  const sections = Array.from(d.querySelectorAll('section')).map(s => ({id: s.id,
    head: s.querySelector('h3').textContent}));
  document.getElementById('out').textContent = JSON.stringify({imgs, sections});
};</script></body></html>"""


def _chromium() -> str:
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if exe is None:
        pytest.skip("SKIPPED LOUDLY: chromium is missing (make deps installs it)")
    return exe


def _browse(report_dir: Path) -> dict:
    """Opens the report in headless Chromium; returns its images and sections."""
    check = report_dir / "_browser_check.html"
    check.write_text(CHECK_PAGE)
    try:
        res = subprocess.run(
            [_chromium(), "--headless", "--no-sandbox", "--disable-gpu",
             "--allow-file-access-from-files", "--virtual-time-budget=15000", "--dump-dom",
             check.as_uri()],
            capture_output=True, text=True, timeout=120,
        )  # fmt: skip
    finally:
        check.unlink()
    dom = res.stdout
    a, b = dom.find('<pre id="out">') + len('<pre id="out">'), dom.find("</pre>")
    assert a > 13 and b > a, f"chromium gave no page: {res.stderr[-2000:]}"
    return json.loads(dom[a:b].replace("&amp;", "&").replace("&lt;", "<").replace("&gt;", ">"))


def _screenshot(page: Path, out: Path) -> None:
    subprocess.run(
        [_chromium(), "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
         "--window-size=1280,6000", f"--screenshot={out}", page.as_uri()],
        capture_output=True, timeout=120, check=True,
    )  # fmt: skip


pytestmark = pytest.mark.xdist_group("station_0759")  # shares the replay with test_replay


@pytest.fixture(scope="module")
def suite_report(station_0759_replay):
    """The suite through the SIL chain (no fault campaign, no sweeps, no filter-design
    ensembles: test_filter_design checks that section) into the OUT root where the session's
    replay of station 0759 already is (its real-data section; --no-replay: not run twice)."""
    require_netns()
    _, out = station_0759_replay
    env = dict(os.environ, OSCNAV_OUT=str(out))
    cmd = [sys.executable, "-m", "oscnav_tools.apps.sil_suite", "--no-faults", "--no-sweep",
           "--no-filter-design", "--no-replay"]  # fmt: skip
    res = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=900)
    assert res.returncode == 0, res.stderr[-3000:]
    return out, env


def test_report_in_a_headless_browser(suite_report):
    out, _ = suite_report
    rep = out / "report"
    page = _browse(rep)
    print(json.dumps(page, indent=1)[:3000])
    assert len(page["imgs"]) >= len(paths.SUITE) + 4  # + comparison, Allan, 2 of real data
    assert any(i["src"].startswith("real_") for i in page["imgs"]), "no real-data figures"
    assert "Real data: 07590920_05o" in (rep / "index.html").read_text()
    for img in page["imgs"]:
        assert img["ok"], f"image did not load: {img['src']}"
        assert img["shown"] >= img["natural"] - 1, f"{img['src']} shown scaled down: fonts < 10 pt"
        assert img["link"] == img["src"], f"{img['src']} does not open full size on click"
    heads = {s["id"]: s["head"] for s in page["sections"]}
    assert set(heads) == {n.replace("/", "_") for n in paths.SUITE}
    for n in paths.SUITE:
        desc = paths.scenario_settings(paths.SCENARIOS / f"{n}.toml")["scenario"]["description"]
        fig = figures.paper_figure(desc)
        want = f"paper {fig}" if fig else "no paper figure"
        assert want in heads[n], (n, heads[n])
    assert {"Fig. 8", "Fig. 9", "Fig. 10", "Fig. 11", "Fig. 12"} <= {
        figures.paper_figure(h) for h in heads.values()
    }
    keep = paths.ROOT / "out" / "report"
    keep.mkdir(parents=True, exist_ok=True)
    shot = keep / "browser_test_screenshot.png"
    _screenshot(rep / "index.html", shot)
    assert shot.stat().st_size > 50_000
    print(f"screenshot for review: {shot}")


def test_one_scenario_report_beside_the_suites_and_no_stale_figures(suite_report):
    out, env = suite_report
    rep = out / "report"
    suite_page = (rep / "index.html").read_text()
    stale = rep / "figure_from_an_old_run.png"
    stale.write_bytes(b"\x89PNG old")
    cmd = [sys.executable, "-m", "oscnav_tools.apps.sil_suite", "--scenario", "shock"]
    res = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr[-3000:]
    one = rep / "shock"
    assert (one / "index.html").exists() and (one / "shock.png").exists()
    assert "reference run baseline" in res.stdout, "the verdict needs its paired baseline"
    assert (rep / "index.html").read_text() == suite_page, "the suite's report was overwritten"
    assert stale.exists(), "a one-scenario run touched the suite's directory"
    page = _browse(one)
    assert [s["id"] for s in page["sections"]] == ["shock"]
    assert all(i["ok"] for i in page["imgs"])
    shock = json.loads((one / "summary.json").read_text())["paper_statements"]
    assert [s["scenario"] for s in shock] == ["shock"]
    # a new report of the suite starts by removing the old one's own files
    report.clean_report_dir(rep)
    assert not stale.exists() and not list(rep.glob("*.png"))
    assert (one / "shock.png").exists(), "cleaning the suite's report removed a subdirectory's"
