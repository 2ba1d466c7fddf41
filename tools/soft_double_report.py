"""Double-precision library calls on the Cortex-M4F's per-epoch path (issue 25, item 3).

The M4F has a single-precision FPU: every double operation is a call into libgcc's soft-float
routines (__aeabi_dadd, __aeabi_dmul, ...) and every double libm function (sin, cos, atan2,
sqrt, ...) runs in software. This walks the linked image's call graph (objdump) from the filter
API's per-epoch entry points and lists the firmware functions that call such a routine directly,
with the routines they call. Prints a report; exits 0 (a measurement for `make bench`).

Usage: python tools/soft_double_report.py build/firmware/m4f/oscnav_pil.elf [--check]
  --check: exit 1 if any is found (the M4F's symbol test, tests/python/test_pil.py)
"""

import re
import subprocess
import sys
from collections import defaultdict, deque

ENTRIES = ("on_gnss_epoch_in", "on_ins_sample_in")
# libgcc's double-precision soft-float entry points (AEABI names and the GCC ones they alias)
# (AEABI: dadd, dsub, drsub, dmul, ddiv, dneg, [c]dcmp*, cdrcmple, d2*; f2d, [u]i2d, [u]l2d;
# GCC: __adddf3, __floatsidf, __extendsfdf2, __truncdfsf2, __fixdfsi, __unorddf2, ...)
SOFT_DOUBLE = re.compile(r"^(__aeabi_(c?d\w+|\w*2d)|__\w*df\w*)$")
LIBM_DOUBLE = {
    "sin", "cos", "tan", "asin", "acos", "atan", "atan2", "sqrt", "exp", "log", "pow",
    "floor", "ceil", "fabs", "fmod", "sincos", "__ieee754_sqrt", "__ieee754_atan2",
    "__ieee754_asin", "__ieee754_exp", "__kernel_sin", "__kernel_cos", "__ieee754_rem_pio2",
}  # fmt: skip


def call_graph(elf: str):
    text = subprocess.run(
        ["arm-none-eabi-objdump", "-d", "--no-show-raw-insn", elf],
        capture_output=True, text=True, check=True,
    ).stdout  # fmt: skip
    calls, fn = defaultdict(set), None
    for line in text.splitlines():
        m = re.match(r"^[0-9a-f]+ <([^>]+)>:$", line)
        if m:
            fn = m.group(1)
            continue
        m = re.search(r"\sbl?x?\s+[0-9a-f]+ <([^>+]+)>", line)
        if fn and m:
            calls[fn].add(m.group(1))
    return calls


def is_double(name: str) -> bool:
    return bool(SOFT_DOUBLE.match(name)) or name in LIBM_DOUBLE


def main() -> int:
    args = sys.argv[1:]
    check = "--check" in args
    elfs = [a for a in args if a != "--check"]
    if len(elfs) != 1:
        print("usage: soft_double_report.py ELF [--check]", file=sys.stderr)
        return 2
    calls = call_graph(elfs[0])
    seen, queue = set(), deque(ENTRIES)
    while queue:
        f = queue.popleft()
        if f in seen or is_double(f):
            continue
        seen.add(f)
        queue.extend(calls.get(f, ()))
    users = {f: sorted(c for c in calls.get(f, ()) if is_double(c)) for f in sorted(seen)}
    users = {f: c for f, c in users.items() if c}
    routines = sorted({c for cs in users.values() for c in cs})
    print(f"double-precision library calls reachable from {', '.join(ENTRIES)}: "
          f"{len(routines)} routines, called from {len(users)} firmware functions "
          "(target: none)")  # fmt: skip
    for f, cs in users.items():
        print(f"  {f}: {' '.join(cs)}")
    return 1 if check and users else 0


if __name__ == "__main__":
    sys.exit(main())
