"""The SIL chain without root (issue 12, item 2): `make sil SCENARIO=baseline` and the
end-to-end SIL test pass as an unprivileged user, whose private network namespace lives in a
user namespace of its own (unshare -rn).

Run as root, the test drops to `nobody` (uid 65534, no capabilities) with setpriv; run as a
normal user, it runs as that user. The build tree stays root's: `make` uses a build tree its
user cannot write as it is (see the Makefile's build rule). Where the checkout or the
project's interpreter sits under a directory `nobody` cannot enter (a clone in a mktemp
directory, a pyenv under /root), the test shows it those directories through a private mount
namespace (a 0755 tmpfs with their entries bound back), and changes nothing on the machine."""

import os
import shlex
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest
from conftest import ROOT

from oscnav_tools.sil import netns

NOBODY = 65534


def _blocked(path: Path) -> list:
    """The directories on the way to path (itself included) other users cannot enter."""
    return [
        d for d in [*reversed(path.parents), path]
        if d != Path("/") and d.is_dir() and not os.stat(d).st_mode & 0o001
    ]  # fmt: skip


def _expose(d: Path, work: Path, k: int) -> str:
    """Shell lines that, in a private mount namespace, put a 0755 tmpfs over directory d and
    bind its entries back into it: an unprivileged user can then enter d (the files keep
    their own permissions; nothing changes outside the namespace)."""
    keep = work / f"keep{k}"
    lines = [f"mkdir -p {keep}"]
    for e in sorted(d.iterdir()):
        mk = "mkdir -p" if e.is_dir() and not e.is_symlink() else "touch"
        if e.is_symlink():
            continue  # a symlink is recreated as it is below
        lines.append(f"{mk} {keep / e.name} && mount --bind {shlex.quote(str(e))} {keep / e.name}")
    lines.append(f"mount -t tmpfs -o mode=755 tmpfs {shlex.quote(str(d))}")
    for e in sorted(d.iterdir()):
        if e.is_symlink():
            lines.append(f"ln -s {shlex.quote(os.readlink(e))} {shlex.quote(str(e))}")
            continue
        mk = "mkdir -p" if e.is_dir() else "touch"
        lines.append(f"{mk} {shlex.quote(str(e))} && mount --move {keep / e.name} {shlex.quote(str(e))}")  # fmt: skip
    return " && ".join(lines) + " && "


def _as_unprivileged(cmd: str, home: Path) -> subprocess.CompletedProcess:
    """Runs a shell command as an unprivileged user (see the module docstring)."""
    env = f"env -i HOME={home} PATH=/usr/local/bin:/usr/bin:/bin LANG=C.UTF-8 bash -c "
    cmd = shlex.quote(cmd)
    if os.geteuid() != 0:
        return subprocess.run(
            ["bash", "-c", env + cmd], capture_output=True, text=True, timeout=900
        )
    need = set(_blocked(Path(sys.base_prefix).resolve())) | set(_blocked(ROOT))
    setup = "".join(_expose(d, home, k) for k, d in enumerate(sorted(need)))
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


# The long tier (make test-long): the replay runs the same chain (sil.chain.run_scenario) that
# the two tests above run as a normal user in make test; this one costs a full replay (35 s).
@pytest.mark.long
@pytest.mark.parametrize(
    "args,page",
    [
        ("", "07590920_05o"),
        ("OBS=data/real/reach-m2-01_raw_202306291111.23O.gz NAV=data/real/reach-m2-01_raw_202306291111.nav"
         " RECEIVER=ublox_tcxo", "reach-m2-01_raw_202306291111_23O_gz"),
        ("UBX=data/real/ubx_20080526.ubx.gz RECEIVER=ublox_tcxo", "ubx_20080526_ubx_gz"),
    ],
)  # fmt: skip
def test_make_replay_as_an_unprivileged_user(home, args, page):
    """The real-data replay (issues 14, 26) is a user-facing command too: same chain, same
    rules, with a RINEX 2 file, a mixed 10 Hz RINEX 3 file and a u-blox log."""
    out = home / f"out_replay_{page}"
    res = _as_unprivileged(f"id -u; cd {ROOT} && make replay {args} OUT={out}", home)
    print(res.stdout[-2000:], res.stderr[-2000:])
    assert res.returncode == 0, res.stderr[-3000:]
    assert int(res.stdout.split()[0]) != 0, "the command ran as root"
    assert "RTKLIB single point" in res.stdout and "inside 3 sigma" in res.stdout
    assert (out / page / "index.html").exists()
