#!/usr/bin/env bash
# `make test`: C++ unit tests (CTest) then the Python model/streaming tests (pytest). LCM
# traffic stays inside a private network namespace (tests/python/netns.py) or a log file.
set -euo pipefail
cd "$(dirname "$0")/.."
echo "== ctest"
ctest --test-dir build --output-on-failure -j2
echo "== pytest"
.venv/bin/python -m pytest -q tests/python
