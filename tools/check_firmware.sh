#!/usr/bin/env bash
# Static checks of the firmware core and ports: cppcheck (double and float builds) and the
# core's walls (no heap, no stdio, no LCM, nothing from host_sim).
set -euo pipefail
cd "$(dirname "$0")/.."
CPPCHECK=(cppcheck --error-exitcode=1 --enable=warning,style,performance,portability --std=c11
          --inline-suppr --quiet -I firmware/include)
"${CPPCHECK[@]}" firmware/src firmware/ports/mps2_an500
"${CPPCHECK[@]}" -DOSCNAV_USE_FLOAT firmware/src
"${CPPCHECK[@]}" -DON_PROFILE firmware/src firmware/ports/mps2_an500
if grep -rnE '\b(malloc|calloc|realloc|free)\s*\(|#include\s*[<"](stdio\.h|stdlib\.h|string\.h|lcm/|.*host_sim|oscnav_sim)' \
     firmware/src firmware/include; then
  echo "check_firmware: the core must not use the heap, stdio, LCM or host_sim (above)" >&2
  exit 1
fi
echo "check_firmware: cppcheck clean (double, float, trace-point build), core walls hold"
