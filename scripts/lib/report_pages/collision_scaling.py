"""The cubby fabric's collision layer against the number of collision spheres and walls (x86-64 instructions)."""
from loom_report import Command, fmt_int, table

TITLE = "Panda cubby fabric: cost against spheres and walls"
ABOUT = """
What one control cycle costs for a scene of another size: callgrind instructions per collision
pass on x86-64 (robots/panda cubby_collision.hpp: broad phase per cluster of spheres, nearest
wall per sphere, the barrier of every sphere and its pull-back; without memos of nearest walls,
so every sphere is searched, as in a cycle in which no memo holds) with K barrier spheres on the
Panda (15, 30, 59, 120) against W walls (6, 22, 60), at the state of the cubby-cycle benchmark
(the arm 1.5 s from front-mid-left toward right-low), and the whole cycle estimated as the rest
of the cubby cycle (kinematics, layers 1-2, root solve: the cycle minus its own collision pass
with the memos it keeps, both measured in the same run) plus that pass. Spheres: 59 is the fitted (cuRobo) set; 15 and 30
take every 59/K-th of it, 120 adds it again shifted half a radius along each frame's +z (and two
more along -z). Walls: 22 is the cubby scene (three shelves, the table); 6 its right-hand shelf
alone (the one the arm moves toward, no table); 60 the cubby scene with 38 boxes of 5 x 5 x 10 cm
standing in its cubbies. The cubby fabric itself also reports the clearance of 39 covering
spheres without barriers, which its own pass includes. A barrier whose velocity gate is off
(the sphere moving away from its nearest wall) costs no Jacobian: the cost follows the number of
spheres approaching their walls more than the number of walls, which the broad phase mostly
skips: in the 6-wall scene every wall is ahead of the arm, more barriers are on than among
the 22 walls, and it costs more.
Deterministic for one build; the reference, the cubby cycle, is measured in the same run.
"""
COMMANDS = {"scaling": Command(["{bin}/loom_bench_collision_scaling", "--json"],
                               targets=["loom_bench_collision_scaling"])}


def render(r):
    s = r["scaling"]
    rest = s["fabric_cycle"] - s["fabric_collision_layer"]
    walls = s["walls"]
    pass_rows = [[str(k)] + [fmt_int(v) for v in row] for k, row in zip(s["spheres"], s["collision_layer"])]
    cycle_rows = [[str(k)] + [f"{fmt_int(rest + v)} ({(rest + v) / s['fabric_cycle']:.2f}x)" for v in row]
                  for k, row in zip(s["spheres"], s["collision_layer"])]
    out = table(["collision pass: barrier spheres \\ walls"] + [str(w) for w in walls], pass_rows)
    out += "\n" + table(["cycle (rest + pass, ratio to the cubby cycle): spheres \\ walls"] + [str(w) for w in walls],
                        cycle_rows)
    out += "\n" + table(["reference, same run", "instructions"], [
        ["the cubby cycle (59 barrier + 39 clearance spheres, 22 walls)", fmt_int(s["fabric_cycle"])],
        ["... its collision pass", fmt_int(s["fabric_collision_layer"])],
        ["... the rest of the cycle", fmt_int(rest)]])
    out += (f"\nInstructions are callgrind's count over {s['passes']} passes at one state, divided by "
            f"{s['passes']}; the Cortex-M7's counts per cycle are on [target](target.md).\n")
    return out
