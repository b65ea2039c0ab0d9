"""The default Panda bus plan: frames per cycle and utilisation per bus."""
from loom_report import Command, table

TITLE = "Bus plan"
ABOUT = """
`loom-busplan` computes, from the bit timing of every frame (stuff bits included), how much of each
1 ms cycle the controller's frames take on each bus. The default plan puts the Panda's seven CiA
402 drives on two CAN FD buses (1 Mbit/s arbitration, 5 Mbit/s data); a plan above 70 % is refused.
The reference is the same traffic on one classic CAN bus.
"""
COMMANDS = {
    "default": Command(["{bin}/loom-busplan", "--json"], targets=["loom-busplan"]),
    "classic": Command(["{bin}/loom-busplan", "--json", "--config", "panda-classic-1"], targets=["loom-busplan"],
                       exit_ok=(0, 2)),
}


def plan_rows(d):
    return [[b["name"], f"{b['bitrate'] / 1e6:g} Mbit/s" + (" FD" if b["fd"] else " classic"), b["frames_per_cycle"],
             f"{100 * b['utilization']:.1f} %"] for b in d["buses"]]


def render(r):
    out = "Default plan:\n\n" + table(["bus", "bit rate", "frames per cycle", "utilisation of 1 ms"],
                                      plan_rows(r["default"]), "llrr")
    c = r["classic"]
    out += (f"\nThe same traffic on one classic bus: "
            + ", ".join(f"{100 * b['utilization']:.0f} %" for b in c["buses"])
            + (" (refused)" if not c.get("fits", True) else "") + ".\n")
    return out


def summary(r):
    d, c = r["default"], r["classic"]
    return ("default Panda bus plan: 2 CAN FD buses (1/5 Mbit/s), 1 ms cycle",
            " / ".join(f"{100 * b['utilization']:.1f} %" for b in d["buses"]) + " per bus",
            f"one classic bus: {100 * c['buses'][0]['utilization']:.0f} %, refused")
