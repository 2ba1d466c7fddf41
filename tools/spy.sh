#!/usr/bin/env bash
# `make spy`: lcm-spy with the generated types jar. While a `make sil` run is live it joins
# that run's private network namespace (the SIL chain never touches the host's network).
set -euo pipefail
cd "$(dirname "$0")/.."
export CLASSPATH="$PWD/build/lcm_types/oscnav_types.jar"
source tools/venv_paths.sh
SPY="$LCM_BIN/lcm-spy"
URL='udpm://239.255.76.67:7667?ttl=0'
pidfile=out/sil/live_netns.pid
if [ -z "${DISPLAY:-}" ] && [ -z "${WAYLAND_DISPLAY:-}" ]; then
  echo "make spy: no display (DISPLAY is not set): lcm-spy is a window; run it on a desktop, over ssh -X, or under Xvfb (xvfb-run make spy)" >&2
  exit 2
fi
if [ -f "$pidfile" ] && kill -0 "$(cat "$pidfile")" 2>/dev/null; then
  echo "make spy: joining the live SIL run's network namespace (pid $(cat "$pidfile"))"
  exec nsenter -t "$(cat "$pidfile")" -n "$SPY" --lcm-url="$URL"
fi
echo "make spy: no live SIL run; listening on the host ($URL)"
exec "$SPY" --lcm-url="$URL"
