#!/usr/bin/env python3
"""The paper's Franka figures from loom-paper's output (scripts/paper-figures runs it).

Usage: paper_figures.py RUNS_DIR FIGURES_DIR
  RUNS_DIR/cubbies* loom-paper cubbies --out: cubby_sweeps.csv, ee_paths_<sweep>.csv; every
                    such folder's sweeps are read (the nominal base with the ablation in
                    cubbies/, the other bases each in cubbies-<base>/)
  RUNS_DIR/speeds   loom-paper speeds --json --out: speed_<v>.csv, speed_0.50.replay.json
                    (its walls are the nominal base's scene, which the layer sweeps share)
Writes FIGURES_DIR/cubby_layers.png (the end-effector paths of every pair with layer 1,
layers 1-2 and layers 1-3, top and front views), cubby_speeds.png (the path-consistency
task at the five execution speeds) and cubby_bases.png (the success table of the bases).
Host tool: python3 with matplotlib (Debian python3-matplotlib, scripts/deps/paper.list).
"""
import csv
import glob
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import Polygon  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "replay"))
from make_page import load_run  # noqa: E402

SPEED_COLOURS = ["#1971c2", "#2f9e44", "#f08c00", "#e8590c", "#c2255c"]


def fail(message):
    print("paper_figures: " + message, file=sys.stderr)
    sys.exit(1)


def read_csv(path):
    try:
        with open(path, newline="") as f:
            return list(csv.DictReader(f))
    except OSError as e:
        fail("cannot read %s (%s): run scripts/paper-figures without --from first" % (path, e))


def walls_of(replay_json):
    run = load_run(replay_json)  # scripts/lib/replay: reads and checks replay data
    return [w for w in run["walls"] if w["kind"] != "table"], run["cubbies"]


def box_outline(w, axes):
    """The box's outline projected on two axes (0 = x, 1 = y, 2 = z); yaw is about z."""
    c, h, yaw = w["center"], w["half_extents"], w["yaw"]
    cy, sy = math.cos(yaw), math.sin(yaw)
    corners = []
    for dx in (-1, 1):
        for dy in (-1, 1):
            for dz in (-1, 1):
                lx, ly, lz = dx * h[0], dy * h[1], dz * h[2]
                p = (c[0] + cy * lx - sy * ly, c[1] + sy * lx + cy * ly, c[2] + lz)
                corners.append((p[axes[0]], p[axes[1]]))
    # Convex hull (monotone chain) of the projected corners.
    pts = sorted(set(corners))
    if len(pts) < 3:
        return pts

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower, upper = [], []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return lower[:-1] + upper[:-1]


def draw_scene(ax, walls, cubbies, axes, view):
    for w in walls:
        ax.add_patch(Polygon(box_outline(w, axes), closed=True, facecolor="#e9dcc4", edgecolor="#8a6d3b",
                             linewidth=0.6, alpha=0.55, zorder=1))
    for c in cubbies:
        if c["reachable"]:
            ax.plot(c["target"][axes[0]], c["target"][axes[1]], "o", color="#e8590c", markersize=3, zorder=4)
    ax.plot(0, 0, "s" if view == "top" else "^", color="#495057", markersize=5, zorder=4)
    ax.set_aspect("equal")
    names = "xyz"
    ax.set_xlabel("%s [m]" % names[axes[0]])
    ax.set_ylabel("%s [m]" % names[axes[1]])
    if view == "top":
        ax.set_xlim(-0.45, 1.0)
        ax.set_ylim(-0.95, 0.95)
    else:
        ax.set_xlim(0.95, -0.95)  # y seen from behind the robot: left (+y) on the left
        ax.set_ylim(0.0, 1.25)


def sweep_paths(path):
    """{(from, to): (success, [(x, y, z), ...])} from an ee_paths_<sweep>.csv."""
    pairs = {}
    for row in read_csv(path):
        key = (int(float(row["from"])), int(float(row["to"])))
        entry = pairs.setdefault(key, [float(row["success"]) > 0.5, []])
        entry[1].append((float(row["x_m"]), float(row["y_m"]), float(row["z_m"])))
    return pairs


def layers_figure(folders, walls, cubbies, sweeps, out):
    fig, axs = plt.subplots(2, 3, figsize=(15, 9.2), gridspec_kw={"height_ratios": [1.35, 1]})
    for col, (layers, title) in enumerate([(1, "layer 1"), (2, "layers 1-2"), (3, "layers 1-3")]):
        name = "layers1-%d" % layers
        paths = sweep_paths(os.path.join(folders[name], "ee_paths_%s.csv" % name))
        row = sweeps.get(name)
        for r, (axes, view) in enumerate([((0, 1), "top"), ((1, 2), "front")]):
            ax = axs[r][col]
            draw_scene(ax, walls, cubbies, axes, view)
            for ok, pts in paths.values():
                ax.plot([p[axes[0]] for p in pts], [p[axes[1]] for p in pts], color="#2f9e44" if ok else "#e03131",
                        linewidth=0.6, alpha=0.45 if ok else 0.6, zorder=3)
            if r == 0:
                caption = title
                if row:
                    caption += ": %s of %s pairs, %s with contact" % (row["successes"], row["pairs"],
                                                                       row["pairs_with_contact"])
                ax.set_title(caption, fontsize=11)
            if col == 0:
                ax.text(0.01, 0.99, "top view" if view == "top" else "front view (from behind the robot)",
                        transform=ax.transAxes, va="top", fontsize=9, color="#495057")
    fig.suptitle("Layer ablation on the nominal base: the end effector's path in every ordered pair of the 10 "
                 "cubbies (green: success, red: failed)", fontsize=12)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def speeds_figure(runs, walls, cubbies, out):
    files = sorted(glob.glob(os.path.join(runs, "speeds", "speed_*.csv")),
                   key=lambda p: float(os.path.basename(p)[len("speed_"):-len(".csv")]))
    if not files:
        fail("no speed_*.csv under %s/speeds" % runs)
    table = None
    log = os.path.join(runs, "speeds.json")
    if os.path.exists(log):
        with open(log) as f:
            lines = [l for l in f.read().splitlines() if l.startswith("{")]
        if lines:
            table = json.loads(lines[-1]).get("table")
    fig = plt.figure(figsize=(15, 8.6))
    top = fig.add_subplot(2, 2, 1)
    front = fig.add_subplot(2, 2, 2)
    speed_ax = fig.add_subplot(2, 1, 2)
    draw_scene(top, walls, cubbies, (0, 1), "top")
    draw_scene(front, walls, cubbies, (1, 2), "front")
    for i, path in enumerate(files):
        v = os.path.basename(path)[len("speed_"):-len(".csv")]
        rows = read_csv(path)
        t = [float(r["t_s"]) for r in rows]
        x = [float(r["x_m"]) for r in rows]
        y = [float(r["y_m"]) for r in rows]
        z = [float(r["z_m"]) for r in rows]
        colour = SPEED_COLOURS[i % len(SPEED_COLOURS)]
        top.plot(x, y, color=colour, linewidth=1.1, label="%s m/s" % v, zorder=3)
        front.plot(y, z, color=colour, linewidth=1.1, zorder=3)
        speed_ax.plot(t, [float(r["speed_m_s"]) for r in rows], color=colour, linewidth=0.9, label="%s m/s" % v)
    top.legend(loc="lower left", fontsize=9)
    top.set_title("end-effector paths, top view")
    front.set_title("front view (from behind the robot)")
    speed_ax.set_xlabel("t [s]")
    speed_ax.set_ylabel("end-effector speed [m/s]")
    speed_ax.set_title("the same tour of 7 cubbies at five execution speeds (ideal plant, no motion limits)")
    speed_ax.grid(alpha=0.3)
    speed_ax.legend(loc="upper right", fontsize=9, ncol=5)
    title = "Path consistency across execution speeds"
    if table:
        off = [c for i, r in enumerate(table) for j, c in enumerate(r) if i != j]
        title += ": configuration-space path difference %.2f to %.2f rad (paper: 0.027 to 0.119)" % (min(off),
                                                                                                       max(off))
    fig.suptitle(title, fontsize=12)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def bases_figure(sweeps, order, out):
    header = ["base", "layers", "pairs", "success", "pairs with contact", "limit violations",
              "mean time", "mean path", "min clearance"]
    cells, colours = [], []
    for name in order:
        r = sweeps[name]
        n, ok = int(r["pairs"]), int(r["successes"])
        rate = ok / n if n else 0
        layers = int(r["layers"])
        cells.append([r["base"] + (" (ablation)" if name.startswith("layers") else ""),
                      "1" if layers == 1 else "1-%d" % layers, str(n), "%d (%.1f %%)" % (ok, 100 * rate),
                      r["pairs_with_contact"], r["limit_violations"],
                      "%.2f s" % float(r["mean_time_s"]) if float(r["mean_time_s"]) >= 0 else "-",
                      "%.3f m" % float(r["mean_path_m"]) if ok else "-", "%.3f m" % float(r["min_clearance_m"])])
        shade = "#d3f9d8" if rate >= 0.999 else "#fff3bf" if rate >= 0.9 else "#ffe3e3"
        colours.append(["#ffffff"] * 3 + [shade] + ["#ffffff"] * 5)
    fig, ax = plt.subplots(figsize=(13, 0.5 + 0.36 * (len(cells) + 2)))
    ax.axis("off")
    widths = [0.2, 0.06, 0.06, 0.12, 0.13, 0.11, 0.1, 0.1, 0.11]
    table = ax.table(cellText=cells, colLabels=header, cellColours=colours, colWidths=widths, loc="center",
                     cellLoc="center")
    table.auto_set_font_size(False)
    table.set_fontsize(10)
    table.scale(1, 1.45)
    for k in range(len(header)):
        table[0, k].set_facecolor("#e9ecef")
        table[0, k].set_text_props(weight="bold")
    ax.set_title("Franka cubbies: every ordered pair of the 10 cubbies on each robot base, and the layer ablation\n"
                 "(sim plant: loom-panda's controller against the simulated arm; mean time to the target; mean path "
                 "over the successful pairs; clearance of the covering spheres)", fontsize=11)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def main():
    if len(sys.argv) != 3:
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    runs, figures = sys.argv[1], sys.argv[2]
    os.makedirs(figures, exist_ok=True)
    sweeps, order, folders = {}, [], {}
    found = sorted(glob.glob(os.path.join(runs, "cubbies*", "cubby_sweeps.csv")))
    if not found:
        fail("no cubbies*/cubby_sweeps.csv under %s: run scripts/paper-figures without --from first" % runs)
    for path in found:
        for r in read_csv(path):
            if r["sweep"] not in sweeps:
                order.append(r["sweep"])
            sweeps[r["sweep"]] = r
            folders[r["sweep"]] = os.path.dirname(path)
    # The table in the paper's order of the bases (loom-paper's), then the ablation.
    base_order = ["nominal", "rotated-30ccw", "(-0.1,+0.1,+pi/6)", "(-0.1,+0.1,-pi/6)", "(-0.1,-0.1,+pi/6)",
                  "(-0.1,-0.1,-pi/6)", "(-0.1,+0.1,0)", "(-0.1,-0.1,0)"]
    rank = {name: i for i, name in enumerate(base_order)}
    order.sort(key=lambda name: (name.startswith("layers"), rank.get(name, len(rank)), name))
    for needed in ("layers1-1", "layers1-2", "layers1-3"):
        if needed not in sweeps:
            fail("no sweep %s in %s (loom-paper cubbies --bases nominal with its ablation)" % (needed, found))
    replay = os.path.join(runs, "speeds", "speed_0.50.replay.json")
    walls, cubbies = walls_of(replay)
    made = []
    for name, draw in [("cubby_layers.png", lambda p: layers_figure(folders, walls, cubbies, sweeps, p)),
                       ("cubby_speeds.png", lambda p: speeds_figure(runs, walls, cubbies, p)),
                       ("cubby_bases.png", lambda p: bases_figure(sweeps, order, p))]:
        path = os.path.join(figures, name)
        draw(path)
        made.append(path)
    for p in made:
        print("paper_figures: %s" % p)
    return 0


if __name__ == "__main__":
    sys.exit(main())
