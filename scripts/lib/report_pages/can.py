"""CAN throughput and latency: the virtual bus, and SocketCAN over vcan against raw AF_CAN sockets."""
from loom_report import Command

TITLE = "CAN: virtual bus and SocketCAN"
LONG = True
ABOUT = """
`scripts/bench-can`: frames per second through the in-process virtual bus against a plain ring
copy, and through loom's SocketCAN bus on vcan0 (user-mode Linux here: the host kernel has no
CAN) against raw AF_CAN sockets doing the same work in the same run, plus the send-to-receive
latency from kernel receive timestamps. It needs a kernel with vcan or user-mode Linux:
`scripts/report --all` or `scripts/report can`. Measured on the shared VM: read the ratios.
"""
COMMANDS = {"bench": Command(["{root}/scripts/bench-can"], kind="text", deterministic=False,
                             shown="scripts/bench-can")}


def render(r):
    return r.measured("bench", lambda t: "```\n" + "\n".join(
        l for l in t.splitlines() if not l.startswith("[loom]")).strip() + "\n```")


SUMMARY_MEASURED = True


def summary(r):
    import re
    t = r.get("bench")
    m = re.search(r"ratio loom/raw:\s+([0-9.]+)", t or "")
    return ("SocketCAN over vcan (user-mode Linux), 8-byte frames",
            f"{m.group(1)}x the time per frame" if m else "(not measured in this run)",
            "raw AF_CAN socket, the same calls (write, recvmmsg of 32)")
