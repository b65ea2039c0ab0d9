"""One control cycle of the three-layer Panda cubby fabric on the host."""
from loom_report import benchmark_medians, callgrind, fmt_int, google_benchmark, table

TITLE = "Panda cubby fabric: one control cycle on the host"
CYCLES = 100
ABOUT = f"""
One 1 ms control cycle of the paper's three-layer Franka cubby fabric (robots/panda
`CubbyFabric`: global navigation, cubby heuristics, collision avoidance with 59 barrier spheres
and the clearance of 39 spheres covering Franka's capsules against 22 walls): kinematics, the
forward and backward passes and the root solve, on x86-64. References measured in the same run:
layer 1 alone, and the kinematics of the 59 points (positions, Jacobians, Jdot qd). Instructions
are callgrind's count over {CYCLES:,} cycles at one state on the way between two cubbies (the
arm 1.5 s from front-mid-left toward right-low, every layer active; deterministic for one
build); the times are Google Benchmark's CPU-time medians of 5 repetitions on the shared VM.
The same fabric on the Cortex-M7 and aarch64 targets: [target](target.md).
"""
COMMANDS = {
    "layers3_ir": callgrind(["{bin}/loom_bench_cubby_cycle", "--callgrind", str(CYCLES), "3"],
                            targets=["loom_bench_cubby_cycle"]),
    "layer1_ir": callgrind(["{bin}/loom_bench_cubby_cycle", "--callgrind", str(CYCLES), "1"],
                           targets=["loom_bench_cubby_cycle"]),
    "timing": google_benchmark("{bin}/loom_bench_cubby_cycle", "loom_bench_cubby_cycle"),
}


def render(r):
    l3, l1 = r["layers3_ir"] / CYCLES, r["layer1_ir"] / CYCLES
    out = table(["instructions per cycle (callgrind)", "loom", "ratio to layer 1"], [
        ["layers 1-3 (the cubby fabric)", fmt_int(l3), f"{l3 / l1:.2f}x"],
        ["layer 1 alone (global navigation)", fmt_int(l1), "1.00x"]], "lrr")

    def times(t):
        m = benchmark_medians(t)
        full = m["BM_cubby_fabric_layers_1_3"]
        rows = [["layers 1-3", f"{full / 1000:.1f} us", f"{100 * full / 1e6:.1f} % of 1 ms"],
                ["layer 1 alone", f"{m['BM_cubby_fabric_layer_1'] / 1000:.1f} us", ""],
                ["kinematics of the 59 points", f"{m['BM_kinematics_59_points'] / 1000:.1f} us", ""]]
        return "\n" + table(["CPU time per cycle (median of 5)", "x86-64 host", "share"], rows, "lrr")

    return out + r.measured("timing", times)


def summary(r):
    l3, l1 = r["layers3_ir"] / CYCLES, r["layer1_ir"] / CYCLES
    return ("one cycle of the three-layer cubby fabric on x86-64 (59 barrier + 39 clearance spheres)",
            f"{fmt_int(l3)} instructions", f"layer 1 alone {fmt_int(l1)}")
