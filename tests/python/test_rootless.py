"""The SIL chain without root (issue 12, item 2): `make sil SCENARIO=baseline` and the
end-to-end SIL test pass as an unprivileged user, whose private network namespace lives in a
user namespace of its own (unshare -rn).

Run as root, the test drops to `nobody` (uid 65534, no capabilities) with setpriv; run as a
normal user, it runs as that user. The build tree stays root's: `make` uses a build tree its
user cannot write as it is (see the Makefile's build rule). Where the project's interpreter
sits under a directory `nobody` cannot enter (a pyenv under /root), the test shows it that one
directory through a private mount namespace, and changes nothing on the machine."""

import os
import shlex
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest
from conftest import ROOT
from oscnav_tools import netns

NOBODY = 65534


def _blocking_ancestor(path: Path) -> Path | None:
    """The first ancestor of path that other users cannot enter (no o+x), if any."""
    for d in reversed(path.parents):
        if d != Path("/") and not os.stat(d).st_mode & 0o001:
            return d
    return None


def _as_unprivileged(cmd: str, home: Path) -> subprocess.CompletedProcess:
    """Runs a shell command as an unprivileged user (see the module docstring)."""
    env = f"env -i HOME={home} PATH=/usr/local/bin:/usr/bin:/bin LANG=C.UTF-8 bash -c "
    cmd = shlex.quote(cmd)
    if os.geteuid() != 0:
        return subprocess.run(
            ["bash", "-c", env + cmd], capture_output=True, text=True, timeout=900
        )
    base = Path(sys.base_prefix).resolve()
    setup = ""
    blocked = _blocking_ancestor(base)
    if blocked is not None:
        child = blocked / base.relative_to(blocked).parts[0]
        keep = home / "keep"
        setup = (
            f"mkdir -p {keep} && mount --bind {child} {keep} && "
            f"mount -t tmpfs -o mode=755 tmpfs {blocked} && mkdir -p {child} && "
            f"mount --move {keep} {child} && "
        )
    drop = f"setpriv --reuid={NOBODY} --regid={NOBODY} --clear-groups --inh-caps=-all "
    return subprocess.run(
        ["unshare", "-m", "--propagation", "private", "--", "bash", "-c", setup + drop + env + cmd],
        capture_output=True,
        text=True,
        timeout=900,
    )


@pytest.fixture(scope="module")
def home():
    if os.geteuid() == 0 and shutil.which("setpriv") is None:
        pytest.skip("SKIPPED LOUDLY: setpriv (util-linux) is missing: cannot drop to nobody")
    d = Path(tempfile.mkdtemp(prefix="oscnav-rootless-", dir="/tmp"))
    if os.geteuid() == 0:
        os.chown(d, NOBODY, NOBODY)
    probe = _as_unprivileged("unshare -rn true", d)
    if probe.returncode != 0:
        ok, why = netns.available()
        pytest.skip(
            "SKIPPED LOUDLY: this machine does not let an unprivileged user create a user "
            f"namespace (unshare -rn: {probe.stderr.strip()})" + ("" if ok else f"; {why}")
        )
    yield d
    shutil.rmtree(d, ignore_errors=True)


def test_make_sil_baseline_as_an_unprivileged_user(home):
    out = home / "out"
    res = _as_unprivileged(f"id -u; make -C {ROOT} sil SCENARIO=baseline OUT={out}", home)
    print(res.stdout[-3000:], res.stderr[-3000:])
    assert res.returncode == 0, res.stderr[-3000:]
    uid = int(res.stdout.split()[0])
    assert uid != 0, "the command ran as root"
    assert "dropped messages: 0 in every run" in res.stdout
    assert (out / "sil" / "baseline" / "run.lcmlog").stat().st_uid == uid
    assert (out / "report" / "index.html").exists()


def test_e2e_sil_test_as_an_unprivileged_user(home):
    test = "tests/python/test_sil.py::test_baseline_lockstep_nothing_dropped_and_processes_exit"
    cmd = (
        f"cd {ROOT} && {ROOT / '.venv/bin/python'} -m pytest -q -p no:cacheprovider "
        f"--basetemp={home / 'pytest'} {test}"
    )
    res = _as_unprivileged(cmd, home)
    print(res.stdout[-3000:], res.stderr[-2000:])
    assert res.returncode == 0, res.stdout[-3000:]
    assert "1 passed" in res.stdout and "skipped" not in res.stdout
