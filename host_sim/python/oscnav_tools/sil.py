"""`make sil`: runs the paper suite through the software-in-the-loop chain and reports.

For each scenario it starts lcm-logger, the SIL node (firmware core over LCM) and the truth
simulator inside a private network namespace (loopback only, multicast routed on lo, ttl=0),
in lockstep by default (host_sim waits for each NAV_SOLUTION), verifies by sequence numbers
that nothing was dropped, stops every process (on success, failure and Ctrl-C alike), then
analyses the log. Logs go to out/sil/<scenario>/run.lcmlog, the report to out/report/.

  python -m oscnav_tools.sil [--scenario NAME ...] [--realtime] [--no-sweep] [--no-faults]
                             [--no-replay] [--no-filter-design]
                             [--out-dir DIR]

A scenario is a name under scenarios/ (e.g. `baseline`, `faults/clock_jump`); anything that
resolves outside scenarios/ is refused. The full suite also runs the fault campaign
(scenarios/faults/) for the report's "faults and integrity" section unless --no-faults, and
the replay of real data (replay.py: station 0759 beside RTKLIB) for its "real data" section
unless --no-replay, and the filter-design ensembles (filter_design.py: consistent ranging, all in
view, the adaptive filter, 20 runs per pair, about a minute on two cores) for its "filter
design" section unless --no-filter-design.
SIGINT, SIGTERM and SIGHUP stop every process of the run and remove its namespace and pid file;
so does the death of the parent (make). A full disk or an unwritable output directory gives
one message and exit status 1. Exit status: 0 ok, 1 a run failed, 2 bad arguments, 130
interrupted.
"""

import argparse
import ctypes
import errno
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

from . import faults, netns, paths

NETNS_SETUP = netns.SETUP
SPY_PID = paths.LIVE_PID
DISK_ERRNOS = {errno.ENOSPC, errno.EDQUOT, errno.EROFS, errno.EACCES, errno.EPERM, errno.ENOENT}


class RunError(RuntimeError):
    pass


class OutputError(RuntimeError):
    """The output directory cannot be written (full disk, read-only, no permission)."""


def _die_with_parent() -> None:
    """Linux: SIGTERM to this process when its parent (make) dies, so `kill make` stops the
    chain too (prctl PR_SET_PDEATHSIG)."""
    try:
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGTERM)
    except OSError:
        pass


# ---------------------------------------------------------------- inside the namespace
def _terminate(procs: dict, grace: float = 3.0) -> None:
    for p in procs.values():
        if p.poll() is None:
            p.send_signal(signal.SIGINT)
    deadline = time.monotonic() + grace
    for p in procs.values():
        try:
            p.wait(timeout=max(0.1, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()


def _wait_for(path: Path, text: str, proc, timeout: float) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if path.exists() and text in path.read_text(errors="replace"):
            return
        if proc.poll() is not None:
            raise RunError(
                f"{proc.args[0]} exited early ({proc.returncode}): {path.read_text()[-2000:]}"
            )
        time.sleep(0.02)
    raise RunError(f"timed out waiting for '{text}' in {path}")


def _can_chrt() -> bool:
    return (
        shutil.which("chrt") is not None
        and subprocess.run(["chrt", "-f", "20", "true"], capture_output=True).returncode == 0
    )


def _write_spy_pid() -> bool:
    """Tells `make spy` where the live run is (this process's pid: its network namespace is
    the run's). A checkout the user cannot write (a shared, read-only tree) only loses that."""
    try:
        SPY_PID.parent.mkdir(parents=True, exist_ok=True)
        SPY_PID.write_text(str(os.getpid()))
    except OSError as e:
        print(
            f"[sil] warning: cannot write {SPY_PID} ({e.strerror}): make spy will not find "
            "this run",
            file=sys.stderr,
        )
        return False
    return True


def _remove_spy_pid() -> None:
    """Removes the pid file if it is still this run's (a later run may have replaced it)."""
    try:
        if SPY_PID.read_text().strip() == str(os.getpid()):
            SPY_PID.unlink()
    except OSError:
        pass


def _raise_interrupt(*_):
    raise KeyboardInterrupt


def run_inner(
    scenario: Path,
    out: Path,
    realtime: bool,
    url: str,
    inject: str | None = None,
    receiver: Path | None = None,
    gnss_replay: Path | None = None,
) -> int:
    """Runs logger + SIL + host_sim; writes out/run.json. Must run inside the namespace.
    gnss_replay: host_sim takes GPS_EPHEM and GPS_MEAS from this recording (replay.py)."""
    for cmd in NETNS_SETUP:
        subprocess.run(cmd.split(), check=True)
    out.mkdir(parents=True, exist_ok=True)
    # `make spy` and `make can` join this namespace (nsenter -t PID) while the run is live.
    spy_pid_written = _write_spy_pid()
    log = out / "run.lcmlog"
    if log.exists():
        log.unlink()
    procs, result = {}, {"scenario": str(scenario), "receiver": str(receiver), "realtime": realtime}
    signal.signal(signal.SIGTERM, _raise_interrupt)
    t0 = time.monotonic()
    try:
        logger_err = (out / "logger.err").open("w")
        # A large socket buffer (clamped by net.core.rmem_max) so bursts are not lost while the
        # logger's thread is descheduled on a 2-core machine.
        big = url + ("&" if "?" in url else "?") + "recv_buf_size=4194304"
        # Lockstep bursts: lcm-logger keeps LCM's default 30-message subscription queue and lost
        # 5-140 messages per run here (2 cores), so lockstep runs record with oscnav_recorder
        # (same log format, unbounded queue); real-time runs use lcm-logger. Both run at
        # real-time priority where allowed (root / CAP_SYS_NICE).
        prio = ["chrt", "-f", "20"] if _can_chrt() else []
        if realtime:
            logger_cmd = [str(paths.LCM_BIN / "lcm-logger"), f"--lcm-url={big}", "-q", str(log)]
        else:
            logger_cmd = [str(paths.RECORDER), "--url", big, str(log)]
        procs["logger"] = subprocess.Popen(
            [*prio, *logger_cmd], stdout=logger_err, stderr=subprocess.STDOUT
        )
        sil_err_path = out / "sil.err"
        sil_err = sil_err_path.open("w")
        procs["sil"] = subprocess.Popen(
            [str(paths.SIL_NODE), "--receiver", str(receiver), "--url", big], stderr=sil_err
        )
        _wait_for(sil_err_path, "[sil] ready", procs["sil"], 10.0)
        if inject:  # corrupted / wrong-type / stale messages on every input channel (tests)
            procs["injector"] = subprocess.Popen(
                [sys.executable, "-m", "oscnav_tools.inject", "--url", url]
                + (["--attack"] if inject == "attack" else []),
                stderr=(out / "inject.err").open("w"),
            )
        deadline = time.monotonic() + 5.0
        while not log.exists() and time.monotonic() < deadline:
            time.sleep(0.02)
        time.sleep(0.2)  # the logger has opened its file; give it time to join the group
        mode = (
            ["--mode", "realtime", "--rate", "1"] if realtime else ["--mode", "fast", "--lockstep"]
        )
        sim_err = (out / "host_sim.err").open("w")
        t_sim = time.monotonic()
        replay = ["--gnss-replay", str(gnss_replay)] if gnss_replay else []
        procs["host_sim"] = subprocess.Popen(
            [str(paths.HOST_SIM), "--scenario", str(scenario), "--url", url, *mode, *replay],
            stderr=sim_err,
        )
        result["host_sim_rc"] = procs["host_sim"].wait()
        if "injector" in procs:
            result["injector_rc"] = procs["injector"].wait(timeout=30)
        result["sim_wall_s"] = time.monotonic() - t_sim
        try:
            result["sil_rc"] = procs["sil"].wait(timeout=30.0)
        except subprocess.TimeoutExpired:
            result["sil_rc"] = "timeout"
        time.sleep(0.3)  # let the logger write the last messages
    except KeyboardInterrupt:
        result["interrupted"] = True
    finally:
        _terminate(procs)
        result["logger_rc"] = procs["logger"].returncode if "logger" in procs else None
        result["wall_s"] = time.monotonic() - t0
        summary = [
            ln
            for ln in (out / "sil.err").read_text().splitlines()
            if ln.startswith("[sil] summary ")
        ]
        result["sil_summary"] = (
            json.loads(summary[-1][len("[sil] summary ") :]) if summary else None
        )
        (out / "run.json").write_text(json.dumps(result, indent=1))
        if spy_pid_written:
            _remove_spy_pid()
    return 130 if result.get("interrupted") else 0


# ---------------------------------------------------------------- outside
def _stop_group(proc) -> None:
    """Stops the inner run's whole process group (logger, SIL node, host_sim) and waits."""
    try:
        os.killpg(proc.pid, signal.SIGTERM)
    except ProcessLookupError:
        return
    try:
        proc.wait(timeout=10)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    deadline = time.monotonic() + 5.0
    while time.monotonic() < deadline:  # the group's other members exit after the leader
        try:
            os.killpg(proc.pid, 0)
        except ProcessLookupError:
            return
        time.sleep(0.05)
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass


class LiveProgress:
    """Relays a real-time run's progress to the terminal: the truth simulator's latest
    simulated time (host_sim.err), the GNSS epochs sent so far (counted at epoch_s, the suite's
    10 s interval) and the SIL node's input warnings (sil.err), at most every `every` seconds."""

    PATTERN = re.compile(r"^\[host_sim\] (\S+) t=\s*([\d.]+)/([\d.]+) s")

    def __init__(self, out: Path, epoch_s: float = 10.0, every: float = 2.0):
        self.out, self.epoch_s, self.every = out, epoch_s, every
        self.last = 0.0
        self.t_sim = -1.0

    def poll(self, emit) -> None:
        now = time.monotonic()
        if now - self.last < self.every:
            return
        self.last = now
        try:
            lines = (self.out / "host_sim.err").read_text(errors="replace").splitlines()
        except OSError:
            return
        hits = [m for m in map(self.PATTERN.match, lines) if m]
        if not hits or float(hits[-1].group(2)) == self.t_sim:
            return
        name, t, dur = hits[-1].group(1), float(hits[-1].group(2)), float(hits[-1].group(3))
        self.t_sim = t
        try:
            sil = (self.out / "sil.err").read_text(errors="replace").splitlines()
        except OSError:
            sil = []
        warnings = sum(1 for ln in sil if not ln.startswith("[sil]"))
        epochs = f"{int(t // self.epoch_s) + 1} GNSS epochs sent, " if self.epoch_s else ""
        emit(
            f"[live] {name}: t = {t:6.1f} / {dur:.0f} s, {epochs}SIL input warnings {warnings} "
            "(watch it: make spy)"
        )


def run_scenario(
    scenario: Path,
    out: Path,
    realtime: bool = False,
    url: str = paths.DEFAULT_URL,
    inject: bool | str = False,
    expect_input_faults: bool = False,
    receiver: Path | None = None,
    progress=None,
    gnss_replay: Path | None = None,
) -> dict:
    """Runs one scenario flown by one receiver (a receivers/*.toml file; default: the
    scenario's pair in suite.toml, else paper) in a fresh network namespace; raises RunError
    with a clear message. expect_input_faults: the scenario injects faults, so the SIL node's
    input counters may move (duplicates, late samples, refused samples) without that being a
    failure. progress: a callable given a line of live progress now and then (real-time runs
    and replays; the CLI prints them)."""
    if receiver is None:
        receiver = paths.RECEIVERS / f"{paths.paired_receiver(paths.scenario_name(scenario))}.toml"
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = out / ".write_test"
        probe.write_bytes(b"\0" * 65536)  # a full disk fails here, before any process starts
        probe.unlink()
    except OSError as e:
        raise OutputError(f"cannot write the output directory {out}: {e.strerror}") from e
    try:
        prefix = list(netns.unshare_prefix())
    except netns.NetnsUnavailable as e:
        raise RunError(f"{scenario.stem}: {e}; nothing was run, {out} is unchanged") from e
    cmd = (
        [
            *prefix,
            "--",
            sys.executable,
            "-m",
            "oscnav_tools.sil",
            "--inner",
            str(scenario),
            "--out",
            str(out),
            "--url",
            url,
            "--receiver",
            str(receiver),
        ]
        + (["--realtime"] if realtime else [])
        + (["--inject", "attack" if inject == "attack" else "basic"] if inject else [])
        + (["--gnss-replay", str(gnss_replay)] if gnss_replay else [])
    )
    env = dict(
        os.environ,
        PYTHONPATH=os.pathsep.join(
            [str(paths.ROOT / "host_sim" / "python"), os.environ.get("PYTHONPATH", "")]
        ),
    )
    # The inner run's own stderr is a few lines at most (its processes write to files).
    proc = subprocess.Popen(cmd, env=env, start_new_session=True, stderr=subprocess.PIPE, text=True)
    parent = os.getppid()
    # progress: real-time runs and replays (an hour of recording takes a minute in lockstep)
    live = None
    if progress and gnss_replay:  # the recording's epochs are not on the 10-s grid
        live = LiveProgress(out, epoch_s=0.0, every=5.0)
    elif progress and realtime:
        live = LiveProgress(out)
    try:
        while True:
            try:
                rc = proc.wait(timeout=0.5)
                break
            except subprocess.TimeoutExpired:
                if os.getppid() != parent:  # make died without a signal reaching us
                    raise KeyboardInterrupt from None
                if live:
                    live.poll(progress)
    except KeyboardInterrupt:
        _stop_group(proc)
        raise
    inner_err = proc.stderr.read() if proc.stderr else ""
    if rc == 3:
        raise OutputError(inner_err.strip().splitlines()[-1] if inner_err.strip() else str(out))
    if inner_err:
        sys.stderr.write(inner_err)
    run = json.loads((out / "run.json").read_text()) if (out / "run.json").exists() else {}
    if rc != 0 or not run:
        raise RunError(f"{scenario.stem}: the SIL run failed (rc {rc}); see {out}/*.err")
    if run.get("logger_rc") == 3:  # oscnav_recorder: log writes failed (a full disk)
        raise OutputError(
            f"cannot write the run log {out / 'run.lcmlog'}: "
            + ((out / "logger.err").read_text(errors="replace").strip() or "write failures")
        )
    problems = []
    if run.get("host_sim_rc") != 0:
        problems.append(
            f"host_sim exited {run.get('host_sim_rc')}: {(out / 'host_sim.err').read_text()[-500:]}"
        )
    if run.get("sil_rc") != 0:
        problems.append(
            f"SIL node exited {run.get('sil_rc')}: {(out / 'sil.err').read_text()[-500:]}"
        )
    for ch, c in (run.get("sil_summary") or {}).items():
        bad = {k: v for k, v in c.items() if k not in ("received", "accepted") and v}
        if bad and not inject and not expect_input_faults:
            problems.append(f"SIL node input {ch}: {bad}")
    if problems:
        raise RunError(f"{scenario.stem}: " + "; ".join(problems))
    run["receiver_name"] = Path(receiver).stem
    return run


def _reference_runs(ok: list, runs: dict, url: str, failed: list) -> list:
    """Runs what the verdicts of the runs in ok are judged against (report.references: the
    baseline, the paper's filter in the all-environment world), lockstep, same seed; returns
    the reference names that ran (those in ok not repeated)."""
    from . import report  # noqa: PLC0415

    needed = []
    for n in ok:
        for world, rx, ref in report.references(n):
            if ref not in ok and ref not in [r for _, _, r in needed]:
                needed.append((world, rx, ref))
    done = []
    for world, rx, ref in needed:
        if ref not in runs:
            print(f"[sil] reference run {ref} ({world} flown by {rx}) for the verdicts", flush=True)
            try:
                runs[ref] = run_scenario(
                    scenario_path(world), paths.OUT / "sil" / ref, False, url,
                    receiver=receiver_path(rx),
                )  # fmt: skip
            except RunError as e:
                print(f"make sil: error: {e}", file=sys.stderr)
                failed.append(ref)
                continue
        done.append(ref)
    return done


def check_log(log, name: str) -> dict:
    """Zero dropped messages, by sequence numbers, on every channel of the log."""
    problems = log.sequence_problems()
    if problems or log.undecodable:
        raise RunError(
            f"{name}: messages dropped or undecodable in the log: {problems} {log.undecodable}"
        )
    return {ch: len(m) for ch, m in log.messages.items()}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--scenario", action="append", help="scenario name (default: the paper suite)")
    ap.add_argument("--realtime", action="store_true", help="pace at wall-clock rate (for lcm-spy)")
    ap.add_argument("--no-sweep", action="store_true", help="skip the K_g and turn-length sweeps")
    ap.add_argument(
        "--receiver",
        help="receiver name under receivers/ (default: each scenario's pair in suite.toml, else paper)",
    )
    ap.add_argument("--no-faults", action="store_true", help="skip the fault campaign")
    ap.add_argument(
        "--no-replay", action="store_true", help="skip the real-data replay (station 0759)"
    )
    ap.add_argument(
        "--no-filter-design",
        action="store_true",
        help="skip the filter-design ensembles (consistent ranging, adaptive filter)",
    )
    ap.add_argument("--out-dir", help="output root instead of out/ (logs, report)")
    ap.add_argument("--url", default=paths.DEFAULT_URL)
    ap.add_argument("--inner", help=argparse.SUPPRESS)
    ap.add_argument("--out", help=argparse.SUPPRESS)
    ap.add_argument("--inject", choices=["basic", "attack"], help=argparse.SUPPRESS)
    ap.add_argument("--gnss-replay", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.inner:
        for sig in (signal.SIGTERM, signal.SIGHUP):
            signal.signal(sig, _raise_interrupt)
        try:
            return run_inner(
                Path(args.inner),
                Path(args.out),
                args.realtime,
                args.url,
                args.inject,
                Path(args.receiver) if args.receiver else None,
                Path(args.gnss_replay) if args.gnss_replay else None,
            )
        except OSError as e:
            print(
                f"sil (inner): cannot write {e.filename or args.out}: {e.strerror}", file=sys.stderr
            )
            return 3

    if args.out_dir:
        paths.OUT = Path(args.out_dir).resolve()
    from . import report  # noqa: PLC0415 (matplotlib import only where needed)

    names = args.scenario or paths.SUITE
    if not args.inner and args.receiver and receiver_path(args.receiver) is None:
        avail = " ".join(sorted(p.stem for p in paths.RECEIVERS.glob("*.toml")))
        print(
            f"make sil: no receiver '{args.receiver}' under receivers/ (available: {avail})",
            file=sys.stderr,
        )
        return 2
    for n in names:
        if scenario_path(n) is None:
            avail = " ".join(sorted(p.stem for p in paths.SCENARIOS.glob("*.toml")))
            print(
                f"make sil: no scenario '{n}' under scenarios/ (available: {avail}; "
                "the fault campaign: faults/<name>)",
                file=sys.stderr,
            )
            return 2
    with_faults = not args.scenario and not args.no_faults and not args.realtime
    with_replay = not args.scenario and not args.no_replay and not args.realtime
    with_design = not args.scenario and not args.no_filter_design and not args.realtime
    for sig in (signal.SIGTERM, signal.SIGHUP):
        signal.signal(sig, _raise_interrupt)
    _die_with_parent()
    runs, failed = {}, []
    total = len(names) + (len(faults.fault_names()) if with_faults else 0) + with_replay
    try:
        for i, n in enumerate(names, 1):
            print(
                f"[sil] ({i}/{len(names)}) {n}: running {'real-time' if args.realtime else 'lockstep'}",
                flush=True,
            )
            try:
                rx = args.receiver or paths.paired_receiver(n)
                runs[n] = run_scenario(
                    scenario_path(n),
                    paths.OUT / "sil" / n,
                    args.realtime,
                    args.url,
                    expect_input_faults=n.startswith("faults/"),
                    receiver=receiver_path(rx),
                    progress=lambda line: print(line, flush=True),
                )
            except RunError as e:
                print(f"make sil: error: {e}", file=sys.stderr)
                failed.append(n)
                continue
            except OutputError:
                failed.append(n)
                raise
            print(
                f"[sil] ({i}/{len(names)}) {n}: done in {runs[n]['wall_s']:.1f} s "
                f"(simulation {runs[n]['sim_wall_s']:.2f} s)",
                flush=True,
            )
        ok = [n for n in names if n in runs and not n.startswith("faults/")]
        refs = _reference_runs(ok, runs, args.url, failed)
        sweep = (
            [] if args.no_sweep or "acceleration" not in ok else report.run_kg_sweep(run_scenario)
        )
        turns = (
            [] if args.no_sweep or "acceleration" not in ok else report.run_turn_sweep(run_scenario)
        )
        fault_rows = {}
        if with_faults:
            fault_rows = faults.run_campaign(
                run_scenario,
                progress=lambda m: print(m, flush=True),
                done=runs,
                failed=failed,
                recoverable=(RunError,),
            )
        if with_replay:  # the full suite: real data too (station 0759 beside RTKLIB)
            from . import replay  # noqa: PLC0415

            print("[sil] real data: station 0759 replayed through the firmware", flush=True)
            try:
                replay.run(replay.SHIPPED_OBS, replay.SHIPPED_NAV, out_root=paths.OUT / "replay",
                           progress=lambda m: print(m, flush=True))  # fmt: skip
            except (RunError, replay.ReplayError, replay.rtklib.RtklibError,
                    replay.rinex_input.RinexError) as e:  # fmt: skip
                print(f"make sil: error: real-data replay: {e}", file=sys.stderr)
                failed.append("replay")
        if with_design:  # the full suite: the filter-design ensembles too
            from . import filter_design  # noqa: PLC0415

            print("[sil] filter design: ensembles of the receiver options (20 runs per pair)",
                  flush=True)  # fmt: skip
            if filter_design.main(["-n", "20", "--out-dir", str(paths.OUT / "mc")]) != 0:
                print("make sil: error: the filter-design ensembles failed", file=sys.stderr)
                failed.append("filter_design")
        # One scenario's (or a few's) report goes beside the suite's, never over it.
        report_dir = paths.OUT / "report"
        if args.scenario and not args.out_dir:
            report_dir = report_dir / "+".join(n.replace("/", "_") for n in names)
        path = (
            report.build(ok, runs, sweep, check_log, turns, fault_rows, refs, report_dir)
            if ok
            else None
        )
    except (OutputError, OSError) as e:
        if isinstance(e, OSError) and e.errno not in DISK_ERRNOS:
            raise
        what = str(e) if isinstance(e, OutputError) else f"cannot write {e.filename}: {e.strerror}"
        completed = len(runs)
        print(
            f"make sil: error: {what}; {completed} of {total} runs completed, {len(failed)} "
            f"failed, {total - completed - len(failed)} not run",
            file=sys.stderr,
        )
        return 1
    except RunError as e:
        print(f"make sil: error: {e}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("make sil: interrupted; every process was stopped", file=sys.stderr)
        return 130
    if failed:
        print(
            f"make sil: {len(failed)} of {total} runs failed: {' '.join(failed)}", file=sys.stderr
        )
        return 1
    print(f"[sil] report: {path}")
    return 0


def receiver_path(name: str) -> Path | None:
    """receivers/<name>.toml if the name is a plain receiver name inside receivers/."""
    if not SCENARIO_NAME.match(name) or "/" in name:
        return None
    p = (paths.RECEIVERS / f"{name}.toml").resolve()
    if not p.is_file() or not p.is_relative_to(paths.RECEIVERS.resolve()):
        return None
    return p


SCENARIO_NAME = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_-]*(/[A-Za-z0-9_][A-Za-z0-9_-]*)?$")


def scenario_path(name: str) -> Path | None:
    """scenarios/<name>.toml if the name is a plain scenario name inside scenarios/."""
    if not SCENARIO_NAME.match(name):
        return None
    p = (paths.SCENARIOS / f"{name}.toml").resolve()
    if not p.is_file() or not p.is_relative_to(paths.SCENARIOS.resolve()):
        return None
    return p


if __name__ == "__main__":
    sys.exit(main())
