"""core: one evaluation of the planar 3-DoF fabric, against a 3x3 metric solve."""
from loom_report import benchmark_medians, callgrind, fmt_int, google_benchmark, table

TITLE = "core: one fabric evaluation"
ITERATIONS = 2000
ABOUT = f"""
One evaluation of the paper's planar 3-DoF fabric (robots/planar3: one obstacle, 18 attachments:
9 repelled link points, six joint limits, default configuration, end-effector attractor and
execution energy): the forward pass, the backward pass, the root solve with speed control. The
reference, measured in the same run, is the 3x3 LDLT metric solve that is one part of the root
solve. Instructions are callgrind's count over {ITERATIONS:,} evaluations (deterministic for one
build); the times are Google Benchmark's CPU-time medians of 5 repetitions on the shared 2-core
VM (compare the ratios, not the nanoseconds). `scripts/bench-core` prints the same table in its
own build folder.
"""
COMMANDS = {
    "fabric_ir": callgrind(["{bin}/loom_bench_core_count", "--iterations", str(ITERATIONS)],
                           targets=["loom_bench_core_count"]),
    "solve_ir": callgrind(["{bin}/loom_bench_core_count", "--iterations", str(ITERATIONS), "--reference"],
                          targets=["loom_bench_core_count"]),
    "timing": google_benchmark("{bin}/loom_bench_core", "loom_bench_core"),
}


def render(r):
    f, s = r["fabric_ir"] / ITERATIONS, r["solve_ir"] / ITERATIONS
    out = table(["instructions per call (callgrind)", "loom", "ratio to the 3x3 solve"], [
        ["fabric evaluation (passes + root solve + speed control)", fmt_int(f), f"{f / s:.1f}x"],
        ["reference: 3x3 metric solve (LDLT)", fmt_int(s), "1.0x"]], "lrr")

    def times(t):
        m = benchmark_medians(t)
        solve = m["BM_ReferenceMetricSolve3"]
        rows = [[label, f"{m[name]:.0f} ns", f"{m[name] / solve:.1f}x"] for label, name in [
            ("fabric evaluation (passes + root solve + speed control)", "BM_PlanarFabricCycle"),
            ("forward + backward pass only", "BM_PlanarFabricPassesOnly"),
            ("reference: end-effector kinematics (x, J, Jdot qd)", "BM_ReferenceEndEffectorKinematics"),
            ("reference: 3x3 metric solve (LDLT)", "BM_ReferenceMetricSolve3")]]
        return "\n" + table(["CPU time per call (median of 5)", "loom", "ratio to the 3x3 solve"], rows, "lrr")

    return out + r.measured("timing", times)


def summary(r):
    f, s = r["fabric_ir"] / ITERATIONS, r["solve_ir"] / ITERATIONS
    return ("planar fabric evaluation (forward + backward + root solve + speed control)",
            f"{fmt_int(f)} instructions", f"{f / s:.1f}x a 3x3 metric solve")
