#!/usr/bin/env bash
# Where the Cortex-M7 instructions of a GNSS epoch go: the firmware built with its trace points
# (-DON_PROFILE, firmware/include/oscnav/on_profile.h) under qemu-system-arm -icount shift=0 on
# the baseline (20 states) and modified_benign (21 states) tapes. Prints the mean instructions
# per on_gnss_epoch_in by phase over every epoch of the mission (the first epoch includes the
# clock-block Van Loan exponential; the trace points themselves cost ~15 instructions each).
set -euo pipefail
cd "$(dirname "$0")/.."
FW_OUT=build/firmware/m7-profile FW_EXTRA_CFLAGS=-DON_PROFILE bash tools/build_firmware.sh > /dev/null
W=out/bench/profile
mkdir -p "$W"
for sc in baseline modified_benign; do
  build/host_sim/host_sim --scenario "scenarios/$sc.toml" --log "$W/$sc.lcmlog" --quiet
  build/tests/firmware/fw_replay "scenarios/$sc.toml" "$W/$sc.lcmlog" "$W/$sc" > /dev/null
  d="$W/run_$sc"; rm -rf "$d"; mkdir -p "$d"; cp "$W/$sc.tape" "$d/pil.tape"
  (cd "$d" && timeout 300 qemu-system-arm -M mps2-an500 -cpu cortex-m7 -nographic -monitor none \
     -serial none -semihosting-config enable=on,target=native -icount shift=0 \
     -kernel ../../../../build/firmware/m7-profile/oscnav_pil.elf) > "$d/console.txt" 2>&1
  grep -q PIL_DONE "$d/console.txt" || { echo "profile_m7: $sc did not finish" >&2; cat "$d/console.txt"; exit 1; }
  echo "-- $sc ($(grep -o 'epochs = [0-9]*' "$d/console.txt"))"
  grep "^PROFILE" "$d/console.txt" | sed 's/^PROFILE instructions per epoch, /  /'
done
