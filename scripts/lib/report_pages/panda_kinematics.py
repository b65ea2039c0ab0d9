"""Panda kinematics: loom against Orocos KDL, each used as its users would."""
from loom_report import benchmark_medians, callgrind, fmt_int, google_benchmark, table

TITLE = "Panda kinematics against Orocos KDL"
CALLS = 500
ABOUT = f"""
loom's hand-written Franka Panda kinematics (robots/panda) against Orocos KDL 1.5 on the same
chain, each used the best way its users would (tests/bench/panda/panda_bench_cases.hpp):
(a) the flange pose and its 6x7 Jacobian: loom `forward_kinematics` + `frame_jacobian`, KDL
`ChainFkSolverPos_recursive::JntToCart` + `ChainJntToJacSolver::JntToJac` on a chain to the
flange; (b) position, Jacobian and Jdot*qd of all 59 collision-sphere centres: loom's pass
(`forward_kinematics(q, qd)` + `point_states`, 3x7 Jacobians as the fabric uses them, and the
same with KDL's 6x7 Jacobian and 6-D Jdot*qd), KDL solved once per call on one chain with a
segment end at every link frame (`JntToCart` of every segment, `JntToJac` once, `JntToJacDot`
once per link) with the spheres placed on their link frames. Both sides of (b) compute the same
numbers within 1e-9 (`test_bench_panda_kdl_baseline_matches`). Instructions are callgrind's
count over {CALLS:,} calls cycling through 64 seeded configurations (deterministic); times are
Google Benchmark's CPU-time medians of 5 repetitions on the shared VM. `scripts/bench-panda`
prints the same table in its own build folder.
"""
CASES = ["loom-flange", "kdl-flange", "loom-spheres", "loom-spheres6", "kdl-spheres"]
COMMANDS = {c: callgrind(["{bin}/loom_callgrind_panda", "--case", c, "--calls", str(CALLS)],
                         targets=["loom_callgrind_panda"]) for c in CASES}
COMMANDS["timing"] = google_benchmark("{bin}/loom_bench_panda", "loom_bench_panda")

ROWS = [("(a) flange pose + 6x7 Jacobian", "loom-flange", "kdl-flange",
         "a_flange_pose_jacobian/loom", "a_flange_pose_jacobian/kdl"),
        ("(b) 59 spheres: x, 3x7 J, Jdot qd", "loom-spheres", "kdl-spheres",
         "b_collision_points_59/loom", "b_collision_points_59/kdl"),
        ("(b) 59 spheres: x, 6x7 J, 6-D Jdot qd", "loom-spheres6", "kdl-spheres",
         "b6_collision_points_59_6d/loom", "b_collision_points_59/kdl")]


def render(r):
    rows = []
    for label, loom, kdl, _, _ in ROWS:
        li, ki = r[loom] / CALLS, r[kdl] / CALLS
        rows.append([label, fmt_int(li), fmt_int(ki), f"{ki / li:.1f}x"])
    out = table(["instructions per call (callgrind)", "loom", "KDL", "KDL / loom"], rows)

    def times(t):
        m = benchmark_medians(t)
        rows = [[label, f"{m[ln]:.0f} ns", f"{m[kn]:.0f} ns", f"{m[kn] / m[ln]:.1f}x"]
                for label, _, _, ln, kn in ROWS]
        return "\n" + table(["CPU time per call (median of 5)", "loom", "KDL", "KDL / loom"], rows)

    return out + r.measured("timing", times)


def summary(r):
    l, k = r["loom-spheres6"] / CALLS, r["kdl-spheres"] / CALLS
    lf, kf = r["loom-flange"] / CALLS, r["kdl-flange"] / CALLS
    return ("Panda kinematics: 59 sphere positions, 6x7 Jacobians, Jdot qd (flange pose + Jacobian)",
            f"{fmt_int(l)} ({fmt_int(lf)}) instructions",
            f"KDL solved once per call: {k / l:.1f}x ({kf / lf:.1f}x)")
