#!/usr/bin/env bash
# `make firmware`: cross-compiles the firmware core + the MPS2-AN500 PIL port for Cortex-M7
# (double-precision FPU), producing ELF, map, size report and worst-case stack report under
# build/firmware/m7/, and fails if the link contains malloc/free/realloc/calloc/sbrk.
set -euo pipefail
cd "$(dirname "$0")/.."
# FW_OUT / FW_EXTRA_CFLAGS select a variant (tools/profile_m7.sh: the trace-point build).
OUT=${FW_OUT:-build/firmware/m7}
read -r -a EXTRA <<< "${FW_EXTRA_CFLAGS:-}"
mkdir -p "$OUT/obj"
CC=arm-none-eabi-gcc
# -ffreestanding (no hosted library assumed) turns the math builtins off, so every sqrt, fabs
# and ceil was a call into newlib; -fbuiltin puts them back as single instructions (vsqrt,
# vabs, vrintp; correctly rounded, the same values), and -fno-tree-loop-distribute-patterns
# keeps the short zeroing loops inline instead of calls to newlib's memset.
CFLAGS=(-mcpu=cortex-m7 -mfpu=fpv5-d16 -mfloat-abi=hard -mthumb -O2 -std=c11 -ffreestanding -fbuiltin -fno-tree-loop-distribute-patterns
        -ffunction-sections -fdata-sections -fstack-usage -fno-math-errno -ffp-contract=off
        -Wall -Wextra -Werror -Wshadow -Wvla -Ifirmware/include -Ifirmware/ports/pil -Ifirmware/ports/mps2_an500
        ${EXTRA[@]+"${EXTRA[@]}"})
SOURCES=(firmware/src/*.c firmware/ports/mps2_an500/*.c)
objs=()
for src in "${SOURCES[@]}"; do
  obj="$OUT/obj/$(basename "${src%.c}").o"
  "$CC" "${CFLAGS[@]}" -c "$src" -o "$obj"
  objs+=("$obj")
done
"$CC" -mcpu=cortex-m7 -mfpu=fpv5-d16 -mfloat-abi=hard -mthumb -nostartfiles \
  -T firmware/ports/mps2_an500/mps2_an500.ld -Wl,--gc-sections -Wl,-Map="$OUT/oscnav_pil.map" \
  "${objs[@]}" -lm -lc -lgcc -o "$OUT/oscnav_pil.elf"

# No heap: none of the allocator entry points may be linked.
if arm-none-eabi-nm "$OUT/oscnav_pil.elf" | grep -E ' [TtWw] (_?malloc|_?free|_?realloc|_?calloc|_sbrk|sbrk|_sbrk_r|_malloc_r|_free_r)$'; then
  echo "make firmware: error: the link contains a heap allocator (above)" >&2
  exit 1
fi

# Sizes: the whole image, and the firmware core's own objects.
arm-none-eabi-size -A "$OUT/oscnav_pil.elf" > "$OUT/size_sections.txt"
core_objs=()
for src in firmware/src/*.c; do core_objs+=("$OUT/obj/$(basename "${src%.c}").o"); done
{
  echo "Cortex-M7 (fpv5-d16, -O2) sizes in bytes"
  echo "firmware core objects (text data bss):"
  arm-none-eabi-size -t "${core_objs[@]}" | tail -n 1
  echo "linked PIL image (incl. newlib libm, start-up, semihosting):"
  arm-none-eabi-size "$OUT/oscnav_pil.elf" | tail -n 1
  echo "sizeof(on_filter) (caller-owned filter state):"
  echo $((16#$(arm-none-eabi-nm -S "$OUT/oscnav_pil.elf" | awk '$4=="filter"{print $2}')))
} > "$OUT/size.txt"
.venv/bin/python tools/stack_report.py "$OUT/oscnav_pil.elf" "$OUT/obj" > "$OUT/stack.txt"
cat "$OUT/size.txt" "$OUT/stack.txt"
echo "make firmware: $OUT/oscnav_pil.elf (map: $OUT/oscnav_pil.map)"
