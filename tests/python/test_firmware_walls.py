"""The firmware side shares only the message contract with the truth world (receiver-file
issue): no host_sim symbol in the firmware targets' link, and the wall check fails when a
firmware/ports file includes an oscnav_sim header or a firmware header lacks its extern "C"
guard."""

import os
import subprocess

import pytest
from conftest import BUILD, ROOT

TARGETS = [
    BUILD / "firmware" / "liboscnav_fw.a",
    BUILD / "firmware" / "liboscnav_sil_port.a",
    BUILD / "firmware" / "oscnav_sil",
    BUILD / "firmware" / "m7" / "oscnav_pil.elf",
]


@pytest.mark.parametrize("target", TARGETS, ids=lambda p: p.name)
def test_no_host_sim_symbol_in_firmware_targets(target):
    assert target.exists(), f"{target} not built (make build firmware)"
    nm = "arm-none-eabi-nm" if target.suffix == ".elf" else "nm"
    out = subprocess.run([nm, "-C", str(target)], capture_output=True, text=True, check=True).stdout
    assert len(out) > 1000, "nm printed no symbols"
    hits = [ln for ln in out.splitlines() if "oscnav::sim::" in ln or "oscnav_sim" in ln]
    assert not hits, hits[:10]


def _wall_check_with(probe, text: str) -> subprocess.CompletedProcess:
    """tools/check_firmware.sh with a temporary file `probe` holding `text` in the tree."""
    probe.write_text(text)
    try:
        return subprocess.run(
            ["bash", "tools/check_firmware.sh"], cwd=ROOT, capture_output=True, text=True
        )
    finally:
        probe.unlink()


def test_wall_check_fails_on_a_port_including_the_truth_simulator():
    probe = ROOT / "firmware" / "ports" / "sil" / f"_wall_probe_{os.getpid()}.hpp"
    res = _wall_check_with(probe, '#pragma once\n#include "oscnav_sim/scenario.hpp"\n')
    assert res.returncode == 1, res.stdout + res.stderr
    assert probe.name in res.stdout and "must not include the truth simulator" in res.stderr


def test_wall_check_fails_on_a_firmware_header_without_extern_c():
    probe = ROOT / "firmware" / "include" / "oscnav" / f"_guard_probe_{os.getpid()}.h"
    res = _wall_check_with(probe, "#ifndef P\n#define P\nint on_probe(void);\n#endif\n")
    assert res.returncode == 1, res.stdout + res.stderr
    assert probe.name in res.stderr and 'no extern "C" guard' in res.stderr
