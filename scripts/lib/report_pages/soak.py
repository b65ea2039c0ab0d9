"""The 1,000,000-cycle soak of the fault campaign, with random bus faults."""
from loom_report import Command, table

TITLE = "Fault campaign: the 1,000,000-cycle soak"
LONG = True
SEEDS = ["7", "1"]
ABOUT = """
The soak restarts loom-panda's tour (every reachable cubby) whenever it ends, with 100 ppm of
frames dropped, 100 ppm duplicated, 100 ppm delayed by a cycle and 50 ppm destroyed by error
frames on every bus, for 1,000,000 cycles (17 min of robot time, 3-4 min of CPU each), checking
every invariant of the [fault campaign](faults.md) every cycle. The normal suite runs 40,000
cycles (`test_sim_faults_soak`); the extended one (`scripts/test --extended`) the 1,000,000 of
seed 7. Only with `scripts/report --all` or `scripts/report soak`.
"""
COMMANDS = {f"seed{s}": Command(["{bin}/loom-faults", "--case", "bus-clean", "--soak", "1000000", "--seed", s,
                                 "--json", "--quiet"], targets=["loom-faults"], exit_ok=(0, 1))
            for s in SEEDS}


def render(r):
    rows = []
    for s in SEEDS:
        k = r[f"seed{s}"]["soak"]
        rows.append([s, "pass" if k["pass"] else "**FAIL**", k["invariants"]["violated"] or "-",
                     k["summary"].replace("|", "\\|")])
    return table(["seed", "result", "invariants violated", "summary"], rows, "llll")


def summary(r):
    res = [(s, r[f"seed{s}"]["soak"]) for s in SEEDS]
    return ("fault soak: 1,000,000 cycles of random bus faults",
            ", ".join(f"seed {s}: {'pass' if k['pass'] else 'FAIL (' + k['invariants']['violated'] + ')'}"
                      for s, k in res), "every invariant, every cycle")
