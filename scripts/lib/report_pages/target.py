"""The Panda fabric firmware on its targets: Cortex-M7 image size, stack, instructions per cycle."""
from loom_report import Command

TITLE = "Firmware on the targets: Cortex-M7 and aarch64"
LONG = True
ABOUT = """
`scripts/measure-target` builds the Cortex-M7 images of the Panda layer-1 fabric and of the full
three-layer cubby fabric (presets cortex-m7, aarch64), and reports flash and static RAM
(arm-none-eabi-size), the worst-case stack of one control cycle (call graph) and the stack painted
on the target, the instructions per cycle on QEMU mps2-an500 (`-icount shift=0` with SysTick over
1,000 closed-loop cycles, and an exact per-instruction trace of 3 cycles), the same cycle under
qemu-aarch64, and the time per cycle estimated at 480 MHz with one instruction per clock (real
silicon can differ by about 2x either way: dual issue against multi-cycle double divides). QEMU
counts are deterministic; the run takes 3-15 minutes: `scripts/report --all` or
`scripts/report target`.
"""
COMMANDS = {"measure": Command(["{root}/scripts/measure-target"], kind="text", shown="scripts/measure-target")}


def render(r):
    text = r["measure"]
    # The script prints its tables first (Markdown), then the notes and profiles (plain text).
    tables, rest = [], []
    for line in text.splitlines():
        (tables if line.startswith("|") or (not rest and not line.strip()) else rest).append(line)
    return "\n".join(tables).strip() + "\n\n```\n" + "\n".join(rest).strip() + "\n```\n"


def summary(r):
    import re
    shares = re.findall(r"estimated time/cycle \(mean, CPI 1\) \| ([0-9.]+) us = ([0-9.]+) % of 1 ms", r["measure"])
    text = ", ".join(f"{p} %" for _, p in shares) if shares else "see the page"
    return ("Cortex-M7 at 480 MHz (estimate, CPI 1): layer-1 fabric, full cubby fabric", f"{text} of 1 ms",
            "goal < 10 %")
