"""The fault campaign's table: every case, its expected outcome, what happened, the worst invariant."""
from loom_report import Command, table, fmt

TITLE = "Fault campaign"
ABOUT = """
`loom-faults` runs the Panda controller and the simulated arm (seven virtual CiA 402 drives) in
lockstep on the in-process virtual bus, with a third node on each bus for hostile traffic, through
bus, drive, hostile-input, bad-command and process faults. Every cycle it checks the safety
invariants (sim/faults `InvariantChecker`): the commanded positions inside the joint limits and
their velocity, acceleration and jerk (backward differences at the period) within the limits, the
simulated arm's true positions and velocities within the limits, no contact between its capsules
and the cubby walls (sim/scene, independent of the fabric's spheres), no NaN. A case passes if its
expected outcome is met, the fault shows in the controller's report or the bus counters, and every
invariant held. "Worst invariant" is the largest ratio to a limit and the smallest distance to a
position limit over the run. Lockstep runs are exactly reproducible: the table is compared by
`scripts/report --check` (test `test_docs_results_faults`); each case is also a test in
`tests/sim/faults` (`test_sim_faults`), and `test_sim_faults_invariants` plants one violation of
each invariant and expects it reported.
"""
COMMANDS = {"faults": Command(["{bin}/loom-faults", "--json", "--quiet"], targets=["loom-faults"], exit_ok=(0, 1))}


def cell(s):
    return str(s).replace("|", "\\|").replace("\n", " ")


def render(r):
    d = r["faults"]
    cases = d["cases"]
    rows = []
    for c in cases:
        outcome = c["outcome"] + (f" ({c['note']})" if c["note"] else "") + "; seen as: " + c["seen_as"]
        rows.append([cell(c["fault"]), cell(c["injected"]), cell(c["expected"]), cell(outcome), cell(c["worst"]),
                     "pass" if c["pass"] else "**FAIL**"])
    out = f"**{d['passed']} of {len(cases)} cases pass.**\n\n"
    out += table(["fault", "injected", "expected", "outcome", "worst invariant", "result"], rows, "llllll")
    ref = next((c for c in cases if c["id"] == "bus-clean"), None)
    if ref:
        gap = ref["invariants"]["tracking_gap_rad"]
        out += (f"\nOn the reference run (`bus-clean`) the measured positions stay within "
                f"{1000 * gap:.1f} mrad of the previous command (`tracking_gap_rad`: the drives' following "
                f"error plus one cycle of motion); the supervisor's tracking window is 0.05 rad plus the "
                f"feedback's age at full speed.\n")
    return out


def summary(r):
    d = r["faults"]
    worst = max(max(c["invariants"]["command_velocity_ratio"], c["invariants"]["command_acceleration_ratio"],
                    c["invariants"]["command_jerk_ratio"], c["invariants"]["sim_velocity_ratio"])
                for c in d["cases"] if c["invariants"]["judged_cycles"] > 0)
    return (f"fault campaign: {len(d['cases'])} bus, drive, hostile, command and process faults, controller + "
            f"simulated arm in lockstep", f"{d['passed']} of {len(d['cases'])} pass; worst {worst:.2f} of a limit",
            "every invariant, every cycle")
