"""The paper's Franka cubby experiment: 90 ordered pairs on each of 8 bases, and the layer ablation."""
from loom_report import Command, table

TITLE = "Paper: Franka cubbies (720 pairs)"
LONG = True
ABOUT = """
The paper's Franka experiment: 10 target cubbies, every ordered pair (90), the end effector
reaching the first cubby from the default posture and then sent to the second. Success: within
1 cm, inside the target cubby, within 10 s, no contact, no joint-limit violation. Each pair runs
loom-panda's controller against the simulated arm (rigid-body dynamics, seven virtual CiA 402
drives) on the in-process virtual bus in lockstep, exactly reproducible, judged on the arm's true
state; contacts from the simulator's capsule check and ours. Bases: nominal, rotated 30 degrees,
and the perturbed (-0.1 m, +-0.1 m, +-pi/6) and (-0.1 m, +-0.1 m, 0). The paper: 96.7 % nominal
and 92.2 % rotated after its first tuning round, 100 % after its second. Then the layer ablation
on the nominal base (the paper's layer sweep). "Clearance" is the smallest distance of the
spheres covering Franka's collision capsules from the walls over the sweep. About 17 CPU-minutes:
`scripts/report --all` or `scripts/report cubbies`.
"""
COMMANDS = {"cubbies": Command(["{bin}/loom-paper", "cubbies", "--json"], targets=["loom-paper"], exit_ok=(0, 1))}


def render(r):
    d = r["cubbies"]
    rows = [[b["base"], b["n"], f"{100 * b['success']:.1f} %", b["contacts"], b["limit_violations"],
             f"{b['mean_time_s']:.2f} s", f"{b['min_clearance_m']:.3f} m"] for b in d["bases"]]
    out = table(["base", "pairs", "success", "pairs with contact", "pairs with a limit violation",
                 "mean time to target", "min clearance"], rows)
    if d.get("ablation"):
        names = {1: "1 (global navigation)", 2: "1-2 (+ cubby heuristics)", 3: "1-3 (+ collision avoidance)"}
        out += "\nLayer ablation, nominal base:\n\n" + table(
            ["layers", "pairs", "success", "pairs with contact"],
            [[names.get(a["layers"], a["layers"]), a["n"], f"{100 * a['success']:.1f} %", a["contacts"]]
             for a in d["ablation"]])
    return out


def summary(r):
    b = r["cubbies"]["bases"]
    succ = [x["success"] for x in b]
    contacts = sum(x["contacts"] for x in b)
    n = sum(x["n"] for x in b)
    return (f"paper, Franka cubbies: {n} ordered pairs on {len(b)} bases (sim plant)",
            f"{100 * min(succ):.1f}-{100 * max(succ):.1f} % per base, {contacts} pairs with contact",
            "paper: 96.7 % nominal, 92.2 % rotated, then 100 %")
