"""Repository locations and the generated LCM Python types."""

import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[3]
BUILD = ROOT / "build"
SCENARIOS = ROOT / "scenarios"
OUT = Path(os.environ.get("OSCNAV_OUT", ROOT / "out"))  # `make sil OUT=DIR` / --out-dir
LIVE_PID = ROOT / "out" / "sil" / "live_netns.pid"  # where `make spy` looks, whatever OUT is
HOST_SIM = BUILD / "host_sim" / "host_sim"
SIL_NODE = BUILD / "firmware" / "oscnav_sil"
RECORDER = BUILD / "firmware" / "oscnav_recorder"
LCM_BIN = ROOT / ".venv" / "lib" / "python3.11" / "site-packages" / "bin"
TYPES_JAR = BUILD / "lcm_types" / "oscnav_types.jar"
DBC = ROOT / "firmware" / "dbc" / "oscnav.dbc"
DEFAULT_URL = "udpm://239.255.76.67:7667?ttl=0"

_types = BUILD / "lcm_types" / "python" / "oscnav_lcm"
if str(_types) not in sys.path:
    sys.path.insert(0, str(_types))

# The paper suite (DESIGN 8), in report order.
SUITE = [
    "baseline",
    "temperature",
    "vibration",
    "warmup",
    "acceleration",
    "shock",
    "modified_all",
    "modified_benign",
    "baseline_uncorrelated",  # diagnostic, not a paper figure: where clock-phase inconsistency comes from
]
