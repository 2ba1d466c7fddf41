#!/usr/bin/env bash
# `make sim [SCENARIO=name]`: the truth simulator alone into out/sim/<name>.lcmlog. The name
# comes from the environment (OSCNAV_SCENARIO), is checked, and is only ever quoted.
set -euo pipefail
cd "$(dirname "$0")/.."
name="${OSCNAV_SCENARIO:-baseline}"
if ! [[ "$name" =~ ^[A-Za-z0-9_][A-Za-z0-9_-]*(/[A-Za-z0-9_][A-Za-z0-9_-]*)?$ ]] || [ ! -f "scenarios/$name.toml" ]; then
  echo "make sim: no scenario '$name' under scenarios/" >&2
  echo "available: $(ls scenarios/*.toml | xargs -n1 basename | sed 's/\.toml$//' | tr '\n' ' ')" >&2
  exit 2
fi
out="out/sim/$name.lcmlog"
mkdir -p "$(dirname "$out")"
exec build/host_sim/host_sim --scenario "scenarios/$name.toml" --mode log --log "$out"
