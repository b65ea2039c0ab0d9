"""The executive's wake-up latency at 1 kHz, side by side with cyclictest."""
from loom_report import Command, table

TITLE = "Executive: wake-up latency at 1 kHz"
ABOUT = """
`loom-timing` runs loom's cyclic executive on CLOCK_MONOTONIC (clock_nanosleep, TIMER_ABSTIME,
SCHED_FIFO 80, memory locked) for 10 s and alternates, in the same run, with Debian's cyclictest
at the same period, priority and memory locking (10 rounds, each tool starting first in half of
them). Both distributions go through the same summary code (1 us bins). The VM is not real-time
(MACHINE_NOTES.md: p99 between 0.1 and 1.3 ms run to run): read the ratio, not the microseconds.
"""
COMMANDS = {"timing": Command(["{bin}/loom-timing", "--duration", "10", "--vs-cyclictest", "--json"],
                              targets=["loom-timing"], deterministic=False)}


def render(r):
    def body(d):
        rows = []
        for name, key in (("loom executive", "loom"), ("cyclictest", "cyclictest")):
            s = d[key]
            rows.append([name, s["samples"], s["p50_us"], s["p99_us"], s["p999_us"], s["max_us"]])
        l, c = d["loom"], d["cyclictest"]
        ratio = lambda a, b: f"{a / b:.2f}" if b else "-"
        rows.append(["ratio loom / cyclictest", "", ratio(l["p50_us"], c["p50_us"]), f"{d['ratio_p99']:.2f}",
                     ratio(l["p999_us"], c["p999_us"]), ratio(l["max_us"], c["max_us"])])
        return table(["wake-up latency (us)", "samples", "p50", "p99", "p99.9", "max"], rows)
    return r.measured("timing", body)


SUMMARY_MEASURED = True


def summary(r):
    d = r.get("timing")
    ratio = f"p99 ratio {d['ratio_p99']:.2f}" if d else "(not measured in this run)"
    return ("executive wake-up latency at 1 kHz, SCHED_FIFO (noisy VM)", ratio, "cyclictest, alternating in one run")
