"""One simulated millisecond of the Panda: loom's simulator against MuJoCo's mj_step."""
from loom_report import benchmark_medians, google_benchmark, table

TITLE = "Simulator: one simulated millisecond"
ABOUT = """
The host-side simulator's dynamics (sim/dynamics: articulated-body forward dynamics of the Panda
from Gaz et al.'s parameters, 10 substeps of 0.1 ms) against MuJoCo's `mj_step` on the same arm
(sim/models/panda_gaz2019.xml), with the same integrator and substeps; and the full simulated
cycle (dynamics, seven virtual CiA 402 drives, the bus exchange). CPU-time medians of 3
repetitions of Google Benchmark on the shared VM: read the ratios.
"""
COMMANDS = {"bench": google_benchmark("{bin}/loom_bench_sim", "loom_bench_sim", repetitions=3)}


def render(r):
    def body(b):
        m = benchmark_medians(b)
        rows = []
        for method in ("euler", "rk4"):
            loom, mj = m[f"BM_loom_dynamics_1ms/{method}"], m[f"BM_mujoco_1ms/{method}"]
            rows.append([f"dynamics, {method}", f"{loom / 1000:.1f} us", f"{mj / 1000:.1f} us", f"{mj / loom:.1f}x"])
        rows.append(["full cycle: dynamics + 7 drives + bus", f"{m['BM_loom_full_cycle_1ms'] / 1000:.1f} us", "", ""])
        return table(["one simulated ms", "loom", "MuJoCo mj_step x10", "MuJoCo / loom"], rows)
    return r.measured("bench", body)


SUMMARY_MEASURED = True


def summary(r):
    b = r.get("bench")
    if not b:
        return ("one simulated millisecond of the Panda", "(not measured in this run)", "MuJoCo mj_step")
    m = benchmark_medians(b)
    loom, mj = m["BM_loom_dynamics_1ms/euler"], m["BM_mujoco_1ms/euler"]
    return ("one simulated millisecond of the Panda (10 substeps)", f"{loom / 1000:.1f} us CPU",
            f"MuJoCo mj_step x10: {mj / loom:.1f}x")
