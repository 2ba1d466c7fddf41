#!/usr/bin/env bash
# Cortex-M7 cost under qemu-system-arm -icount shift=0 (1 instruction = 1 virtual ns; SysTick
# on the 25 MHz core clock = one tick per 40 instructions, calibrated by pil_main at start-up).
# Prints the filter-only epoch cost (propagation + 8 scalar updates) for 20 and 21 states and
# the full on_gnss_epoch_in / INS-sample cost from every epoch of the mission; writes the
# deterministic figures to out/bench/m7_cost.json (test_pil holds them to tests/data/m7_cost.json).
set -euo pipefail
cd "$(dirname "$0")/.."
source tools/m7_qemu.sh
mkdir -p out/bench
rm -f out/bench/m7_cost.json  # written afresh below (the reference: tests/data/m7_cost.json)
for sc in baseline modified_benign baseline:all_in_view baseline:consistent \
  baseline:consistent_all_in_view shock:adaptive baseline:gsens; do
  d=$(m7_run_scenario build/firmware/m7/oscnav_pil.elf "$sc" out/bench/pil)
  echo "-- $sc"
  grep "PIL bench" "$d/console.txt" | sed 's/^PIL bench: /  M7 /'
  .venv/bin/python - "$d/pil.out" "$d/console.txt" "$sc" out/bench/m7_cost.json <<'PY'
import json
import sys
from pathlib import Path
import numpy as np
from oscnav_tools.core.pil_format import cost_figures, read_outputs
o = read_outputs(sys.argv[1])
# the deterministic figures, one entry per scenario[:receiver], for tests/data/m7_cost.json
cost = Path(sys.argv[4])
figures = json.loads(cost.read_text()) if cost.exists() else {}
figures[sys.argv[3]] = cost_figures(Path(sys.argv[2]).read_text(), o)
cost.write_text(json.dumps(figures, indent=1, sort_keys=True) + "\n")
full = o["cycles"][1:]
acc = o["accepted"][1:]
print(f"  accepted scalar measurements per epoch: mean {np.mean(acc):.1f} (min {acc.min()}, max {acc.max()})")
ins = o["ins_cycles"][1:]
per_s = (np.median(full) + 50 * 10 * np.median(ins)) / 10.0  # 1 epoch + 500 INS samples per 10 s
print(f"  M7 full on_gnss_epoch_in (geometry + selection + filter): median {np.median(full):.0f}, "
      f"max {full.max():.0f} instructions")
print(f"  M7 on_ins_sample_in: median {np.median(ins):.0f} instructions")
print(f"  M7 load at 50 Hz INS + 0.1 Hz GNSS: {per_s:.0f} instructions/s = "
      f"{100 * per_s / 400e6:.4f} % of a 400 MHz Cortex-M7 at 1 instruction/cycle (target <= 1 %)")
PY
done
# What the g-sensitivity states cost against the same paper receiver without them (issue 24's
# targets: filter epoch <= +15 %, INS sample <= +20 %).
.venv/bin/python - out/bench/m7_cost.json <<'PY'
import json
import sys
c = json.load(open(sys.argv[1]))
base, gs = c["baseline"], c["baseline:gsens"]
for key, what, target in (("filter_epoch", "filter epoch", 15.0),
                          ("ins_sample_median", "INS sample", 20.0)):
    rise = 100.0 * (gs[key] / base[key] - 1.0)
    print(f"-- g-sensitivity states (baseline:gsens vs baseline): {what} {base[key]} -> "
          f"{gs[key]} instructions, {rise:+.1f} % (target <= +{target:.0f} %)"
          f"{'' if rise <= target else '  OVER TARGET'}")
PY
