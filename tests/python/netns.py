"""Runs a shell script inside a private network namespace with only loopback up and the
multicast route on lo (DEVELOPERS.md networking rule), so LCM traffic cannot leave the host."""

import shutil
import subprocess

import pytest

SETUP = "ip link set lo up && ip route add 224.0.0.0/4 dev lo && "


def require_netns() -> None:
    """Skips (loudly, with the reason) where no network namespace can be created."""
    if subprocess.run(["unshare", "-n", "true"], capture_output=True).returncode != 0:
        pytest.skip(
            "SKIPPED LOUDLY: cannot create a network namespace (needs root or CAP_SYS_ADMIN)"
        )


def run_in_netns(script: str, timeout: float = 120.0) -> subprocess.CompletedProcess:
    if shutil.which("unshare") is None or shutil.which("ip") is None:
        pytest.skip(
            "SKIPPED LOUDLY: unshare/ip (util-linux, iproute2) missing; `make deps` installs them"
        )
    probe = subprocess.run(["unshare", "-n", "true"], capture_output=True)
    if probe.returncode != 0:
        pytest.skip(
            "SKIPPED LOUDLY: cannot create a network namespace (needs root or CAP_SYS_ADMIN): "
            + probe.stderr.decode().strip()
        )
    return subprocess.run(
        ["unshare", "-n", "--", "bash", "-c", SETUP + script],
        capture_output=True,
        text=True,
        timeout=timeout,
    )
