#!/usr/bin/env bash
# `make bench`: prints performance numbers (targets in the issues; no pass/fail here).
set -euo pipefail
cd "$(dirname "$0")/.."
mkdir -p out/bench
echo "== truth simulator speed (baseline, one core)"
build/host_sim/oscnav_bench_sim scenarios/baseline.toml out/bench/baseline_bench.lcmlog 5
