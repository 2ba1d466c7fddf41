"""Worst-case stack depth of the Cortex-M7 image from its call graph.

Frame sizes come from GCC's -fstack-usage (.su files) for our objects and, for library code
without .su files, from the function prologue (push/vpush/sub sp). Edges are the direct
calls (bl/b.w to a symbol) in `arm-none-eabi-objdump -d`. The firmware has no recursion and
no function pointers, so the deepest path from each entry point is a sound bound; a cycle
is reported as an error."""

import re
import subprocess
import sys
from pathlib import Path

ENTRIES = ["on_init", "on_load_ephemeris", "on_ins_sample_in", "on_gnss_epoch_in",
           "on_get_solution", "on_get_diagnostics", "on_can_encode", "main"]


def su_frames(obj_dir: Path) -> dict[str, int]:
    frames = {}
    for su in obj_dir.glob("*.su"):
        for line in su.read_text().splitlines():
            parts = line.split("\t")
            name = parts[0].split(":")[-1]
            frames[name] = int(parts[1])
    return frames


def disassemble(elf: str):
    text = subprocess.run(["arm-none-eabi-objdump", "-d", "--no-show-raw-insn", elf],
                          capture_output=True, text=True, check=True).stdout
    funcs, calls, cur = {}, {}, None
    for line in text.splitlines():
        m = re.match(r"^[0-9a-f]+ <([^>]+)>:$", line)
        if m:
            cur = m.group(1)
            funcs[cur] = 0
            calls[cur] = set()
            continue
        if cur is None:
            continue
        ins = line.split("\t")[1:] if "\t" in line else []
        if len(ins) < 1:
            continue
        op = ins[0].strip()
        args = ins[1] if len(ins) > 1 else ""
        if op.startswith("push"):
            funcs[cur] += 4 * (args.count(",") + 1)
        elif op.startswith("vpush"):
            regs = re.findall(r"d(\d+)", args)
            if "-" in args and len(regs) == 2:
                funcs[cur] += 8 * (int(regs[1]) - int(regs[0]) + 1)
            else:
                funcs[cur] += 8 * len(regs)
        elif op.startswith("sub") and "sp, sp, #" in args.replace("sub.w", "sub"):
            funcs[cur] += int(args.split("#")[1].split()[0], 0)
        if op.startswith(("bl", "b.w", "b ")) or op in ("bl", "b.w"):
            t = re.search(r"<([^>+]+)>", args)
            if t and t.group(1) != cur:
                calls[cur].add(t.group(1))
    return funcs, calls


def main() -> int:
    elf, obj_dir = sys.argv[1], Path(sys.argv[2])
    prologue, calls = disassemble(elf)
    frames = dict(prologue)
    frames.update({k: v for k, v in su_frames(obj_dir).items() if k in frames})
    memo, path = {}, []

    def depth(fn: str) -> int:
        if fn in path:
            raise SystemExit(f"stack_report: recursion through {fn}: {' -> '.join(path)}")
        if fn in memo:
            return memo[fn]
        path.append(fn)
        worst = max((depth(c) for c in calls.get(fn, ()) if c in frames), default=0)
        path.pop()
        memo[fn] = frames.get(fn, 0) + worst
        return memo[fn]

    print("worst-case stack per entry point (bytes, call graph + -fstack-usage):")
    for e in ENTRIES:
        if e in frames:
            print(f"  {e:22s} {depth(e):6d}")
    api = max(depth(e) for e in ENTRIES if e in frames and e != "main")
    print(f"worst-case stack of the filter API: {api} bytes")
    return 0


if __name__ == "__main__":
    sys.exit(main())
