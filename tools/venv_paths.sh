# Sourced by the tools: where the venv's packages keep their CMake configs and programs, asked
# of the installed packages (no Python minor version or distribution release in a path).
LCM_SITE=$(.venv/bin/python -c 'import importlib.util, pathlib; print(pathlib.Path(importlib.util.find_spec("lcm").origin).resolve().parent.parent)')
LCM_DIR="$LCM_SITE/lib/lcm/cmake"  # lcm's CMake package config
LCM_BIN="$LCM_SITE/bin"            # lcm-gen, lcm-spy, lcm-logger
export LCM_DIR LCM_BIN
