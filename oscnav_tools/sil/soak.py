"""Soak: N missions back to back through one SIL node and one logger (lockstep), in a private
network namespace. Reports the resident memory of the node and the logger after each mission,
the messages logged per channel, and whether the node's counters add up.

  python -m oscnav_tools.sil.soak [--missions 10] [--scenario baseline] [--out DIR]
"""

import argparse
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from oscnav_tools.core import lcmlog, paths
from oscnav_tools.sil import netns
from oscnav_tools.sil.chain import NETNS_SETUP, terminate, wait_for


def _rss_kb(pid: int) -> int:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1])
    return -1


def _logger_heap(logger: subprocess.Popen, err: Path, k: int) -> int:
    """Asks the recorder (SIGUSR1) to drain its queue and report its heap in use; returns it.
    The resident size keeps the high-water mark of a transient backlog (a descheduled logger
    queues a burst), the heap in use after the drain does not: a leak shows in the latter."""
    logger.send_signal(signal.SIGUSR1)
    tag = "[recorder] stats "
    deadline = time.monotonic() + 30.0
    while time.monotonic() < deadline:
        lines = [ln for ln in err.read_text().splitlines() if ln.startswith(tag)]
        if len(lines) > k:
            return int(lines[k].split("heap_in_use_bytes ")[1].split()[0])
        if logger.poll() is not None:
            break
        time.sleep(0.05)
    raise RuntimeError(f"the recorder did not report its heap after mission {k + 1}: see {err}")


def run_inner(scenario: Path, out: Path, missions: int, url: str, receiver: Path) -> int:
    for cmd in NETNS_SETUP:
        subprocess.run(cmd.split(), check=True)
    out.mkdir(parents=True, exist_ok=True)
    log = out / "soak.lcmlog"
    log.unlink(missing_ok=True)
    big = url + ("&" if "?" in url else "?") + "recv_buf_size=4194304"
    result = {"missions": missions, "rss_kb": {"sil": [], "logger": []}, "sim_rc": []}
    result["logger_heap_in_use_bytes"] = []
    procs = {}
    logger_err = out / "logger.err"
    try:
        procs["logger"] = subprocess.Popen(
            [str(paths.RECORDER), "--url", big, "--ack", str(log)],
            stdout=logger_err.open("w"),
            stderr=subprocess.STDOUT,
        )
        wait_for(logger_err, "[recorder] ready", procs["logger"], 10.0)
        sil_err = out / "sil.err"
        procs["sil"] = subprocess.Popen(
            [str(paths.SIL_NODE), "--receiver", str(receiver), "--url", big, "--quiet"]
            + ["--missions", str(missions)],
            stderr=sil_err.open("w"),
        )
        wait_for(sil_err, "[sil] ready", procs["sil"], 10.0)
        time.sleep(0.3)
        for k in range(missions):
            rc = subprocess.run(
                [str(paths.HOST_SIM), "--scenario", str(scenario), "--url", url, "--quiet"]
                + ["--mode", "fast", "--lockstep-recorder"],
                stderr=(out / f"host_sim_{k}.err").open("w"),
            ).returncode
            result["sim_rc"].append(rc)
            wait_for(sil_err, f"[sil] mission {k + 1} done", procs["sil"], 30.0)
            # The node reports its own resident memory at the end of each mission (it exits
            # after the last one); the logger is read from outside.
            line = [
                ln
                for ln in sil_err.read_text().splitlines()
                if ln.startswith(f"[sil] mission {k + 1} done: rss_kb ")
            ][0]
            result["rss_kb"]["sil"].append(int(line.split("rss_kb ")[1].split()[0]))
            result["rss_kb"]["logger"].append(_rss_kb(procs["logger"].pid))
            result["logger_heap_in_use_bytes"].append(_logger_heap(procs["logger"], logger_err, k))
            print(
                f"[soak] mission {k + 1}/{missions}: SIL node {result['rss_kb']['sil'][-1]} kB, "
                f"logger {result['rss_kb']['logger'][-1]} kB "
                f"(heap in use {result['logger_heap_in_use_bytes'][-1]} B)",
                file=sys.stderr,
                flush=True,
            )
        result["sil_rc"] = procs["sil"].wait(timeout=30)
        time.sleep(0.3)
    finally:
        terminate(procs)
        result["logger_rc"] = procs["logger"].returncode if "logger" in procs else None
        text = (out / "sil.err").read_text() if (out / "sil.err").exists() else ""
        summary = [ln for ln in text.splitlines() if ln.startswith("[sil] summary ")]
        result["sil_summary"] = (
            json.loads(summary[-1][len("[sil] summary ") :]) if summary else None
        )
        (out / "soak.json").write_text(json.dumps(result, indent=1))
    return 0


def run(scenario: Path, out: Path, missions: int = 10, url: str = paths.DEFAULT_URL) -> dict:
    """Runs the soak in a fresh network namespace; returns its result with the log counts."""
    receiver = paths.RECEIVERS / f"{paths.paired_receiver(paths.scenario_name(scenario))}.toml"
    cmd = [*netns.unshare_prefix(), "--", sys.executable, "-m", "oscnav_tools.sil.soak", "--inner"]
    cmd += ["--receiver-file", str(receiver)]
    cmd += ["--scenario-file", str(scenario), "--out", str(out), "--missions", str(missions)]
    env = dict(os.environ)
    subprocess.run(cmd, check=True, timeout=60 + 30 * missions, env=env)
    result = json.loads((out / "soak.json").read_text())
    log = lcmlog.read(out / "soak.lcmlog")
    result["logged"] = {ch: len(m) for ch, m in log.messages.items()}
    result["output_sequence_problems"] = {
        ch: p
        for ch, p in log.sequence_problems().items()
        if ch in ("NAV_SOLUTION", "FILTER_DIAG", "CAN_TX")  # one publisher for the whole soak
    }
    return result


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--missions", type=int, default=10)
    ap.add_argument("--scenario", default="baseline")
    ap.add_argument("--scenario-file", help=argparse.SUPPRESS)
    ap.add_argument("--receiver-file", help=argparse.SUPPRESS)
    ap.add_argument("--out", default=str(paths.OUT / "soak"))
    ap.add_argument("--inner", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    scenario = Path(args.scenario_file or paths.SCENARIOS / f"{args.scenario}.toml")
    if args.inner:
        return run_inner(
            scenario, Path(args.out), args.missions, paths.DEFAULT_URL, Path(args.receiver_file)
        )
    r = run(scenario, Path(args.out), args.missions)
    sil_rss = r["rss_kb"]["sil"]
    print(
        f"soak: {args.missions} missions, SIL node RSS {sil_rss[0]} -> {sil_rss[-1]} kB "
        f"(max {max(sil_rss)}), logger {r['rss_kb']['logger'][0]} -> {r['rss_kb']['logger'][-1]} kB, "
        f"logged {r['logged']}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
