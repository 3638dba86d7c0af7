#!/usr/bin/python3
"""Maps of a sweep (rosrun diffbot_experiments sweep) from its output directory.

Usage: plot_sweep.py <sweep_dir> [--mark SCENARIO.yaml] [--side-by-side A,B]

Reads, as written by the sweep:
  sweep.csv   gain_set,K1,K2,K3,run,start_x,start_y,start_yaw,goal_x,goal_y,goal_yaw,reached,
              time_to_reach,position_error,yaw_error,path_length,min_v,max_wheel_speed,limited,
              started_in_reverse,simulated_time   (m, rad, s, m/s, rad/s)
  paths.csv   gain_set,run,t,x,y,phi,v,omega   (only with sweep --paths)
Writes into the same directory and prints the paths of, for each gain set <G> of a grid sweep (one
goal, starts on a grid of x, y and headings; one panel per start heading):
  <G>_time_to_reach.png   time from the first controller tick to the goal [s]; grey: not reached
  <G>_path_length.png     length of the path driven [m]; grey: not reached
  <G>_reverse.png         where the law's first command backs up (v < 0)
  <G>_failed.png          the starts whose run did not reach the goal within its time limit
and, when paths.csv is there, <G>_paths.png: every path in the x-y plane with the goals (Fig. 6
for a sweep of config/four_points.yaml). --mark draws a scenario's starts, seen from each goal,
on the grid maps (e.g. config/four_points.yaml: the paper's points A-D among their neighbours).
--side-by-side A,B draws the time-to-reach and path-length maps of gain sets A and B on one colour
scale and puts them side by side in <A>_vs_<B>_time_to_reach.png and <A>_vs_<B>_path_length.png
(rosrun diffbot_experiments tune: shipped,tuned).
Exit code 1 (and a message on stderr) when a file or a column is missing or unreadable.
"""

import argparse
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (the backend must be chosen first)
import numpy as np  # noqa: E402
import yaml  # noqa: E402
from matplotlib.colors import ListedColormap  # noqa: E402

NUMBER_COLUMNS = ["start_x", "start_y", "start_yaw", "goal_x", "goal_y", "goal_yaw", "time_to_reach",
                  "path_length", "min_v", "max_wheel_speed", "simulated_time"]
FLAG_COLUMNS = ["reached", "limited", "started_in_reverse"]
PANEL_COLUMNS = 4          # panels per row of a map
PANEL_SIZE = 3.2           # inches per panel
# A map whose reached starts all have one value spans this fraction of it (at least this much) [-].
ONE_VALUE_SPAN = 0.05
NOT_REACHED_COLOUR = "0.75"
DISCRETE_COLOURS = ["#3b6fb6", "#c0392b"]  # the two values of a yes/no map
ANGLE_DECIMALS = 6         # headings equal to this many decimals are one panel [rad]


class PlotError(Exception):
    pass


def read_rows(path, required):
    try:
        with open(path, newline="") as f:
            reader = csv.DictReader(f)
            missing = [c for c in required if c not in (reader.fieldnames or [])]
            if missing:
                raise PlotError(f"{path}: missing column(s) {', '.join(missing)}")
            return list(reader)
    except OSError as e:
        raise PlotError(f"cannot read {path}: {e.strerror}") from e


def parse_sweep(path):
    rows = []
    for i, raw in enumerate(read_rows(path, ["gain_set", "run", "K1", "K2", "K3"] + NUMBER_COLUMNS + FLAG_COLUMNS), start=2):
        try:
            row = {c: float(raw[c]) for c in NUMBER_COLUMNS}
            row.update({c: raw[c] == "1" for c in FLAG_COLUMNS})
        except ValueError as e:
            raise PlotError(f"{path}:{i}: {e}") from e
        for c in ["gain_set", "run", "K1", "K2", "K3"]:
            row[c] = raw[c]
        rows.append(row)
    if not rows:
        raise PlotError(f"{path}: no runs")
    return rows


def is_grid(rows):
    goals = {(r["goal_x"], r["goal_y"], r["goal_yaw"]) for r in rows}
    return len(goals) == 1 and len({r["start_x"] for r in rows}) > 1 and len({r["start_y"] for r in rows}) > 1


def cell_edges(values):
    """Edges of the cells centred on sorted values."""
    v = np.asarray(values)
    if len(v) == 1:
        return np.array([v[0] - 0.5, v[0] + 0.5])
    mid = (v[1:] + v[:-1]) / 2.0
    return np.concatenate([[2 * v[0] - mid[0]], mid, [2 * v[-1] - mid[-1]]])


def scenario_marks(path, goal):
    """The scenario's starts seen from each of its goals, placed around the sweep's goal."""
    try:
        with open(path) as f:
            scenario = yaml.safe_load(f)
        start = scenario["start"]
        marks = []
        for g in scenario["goals"]:
            dx, dy = start["x"] - g["x"], start["y"] - g["y"]
            # The start in the scenario goal's frame, then in the sweep goal's frame.
            lx, ly = math.cos(g["yaw"]) * dx + math.sin(g["yaw"]) * dy, -math.sin(g["yaw"]) * dx + math.cos(g["yaw"]) * dy
            x = goal[0] + math.cos(goal[2]) * lx - math.sin(goal[2]) * ly
            y = goal[1] + math.sin(goal[2]) * lx + math.cos(goal[2]) * ly
            yaw = math.remainder(start["yaw"] - g["yaw"] + goal[2], 2 * math.pi)
            marks.append((str(g["name"]), x, y, yaw))
        return marks
    except (OSError, KeyError, TypeError, yaml.YAMLError) as e:
        raise PlotError(f"--mark {path}: not a scenario file ({e})") from e


def draw_goal(ax, goal):
    length = 0.1 * (ax.get_xlim()[1] - ax.get_xlim()[0])
    ax.annotate("", xy=(goal[0] + length * math.cos(goal[2]), goal[1] + length * math.sin(goal[2])),
                xytext=(goal[0], goal[1]), arrowprops=dict(arrowstyle="-|>", color="red", lw=2.5))
    ax.plot(goal[0], goal[1], "o", color="red", ms=5)


def heading_arrow(ax, yaw):
    """The panel's start heading, as an arrow in its upper left corner."""
    x0, x1 = ax.get_xlim()
    y0, y1 = ax.get_ylim()
    size = 0.08 * (x1 - x0)
    cx, cy = x0 + 0.12 * (x1 - x0), y1 - 0.12 * (y1 - y0)
    ax.annotate("", xy=(cx + size * math.cos(yaw), cy + size * math.sin(yaw)),
                xytext=(cx - size * math.cos(yaw), cy - size * math.sin(yaw)),
                arrowprops=dict(arrowstyle="-|>", color="black", lw=1.5))


def colour_range(finite, discrete):
    """The colour bar's range, and a note when it has no spread to show: (vmin, vmax, note)."""
    if discrete:
        return 0.0, 1.0, ""
    if finite.size == 0:
        return 0.0, 1.0, "no start reached"
    low, high = float(finite.min()), float(finite.max())
    if low == high:
        half = max(abs(low) * ONE_VALUE_SPAN, ONE_VALUE_SPAN)
        return low - half, high + half, f"every reached start {low:g}"
    return low, high, ""


def grid_map(rows, name, title, value, path, marks, cmap="viridis", discrete=None, vrange=None):
    """One panel per start heading; cells coloured by value(row) (None: not reached, grey); vrange: the
    colour bar's (vmin, vmax) instead of the values' own."""
    goal = (rows[0]["goal_x"], rows[0]["goal_y"], rows[0]["goal_yaw"])
    headings = sorted({round(r["start_yaw"], ANGLE_DECIMALS) for r in rows})
    xs = sorted({r["start_x"] for r in rows})
    ys = sorted({r["start_y"] for r in rows})
    ix = {x: i for i, x in enumerate(xs)}
    iy = {y: i for i, y in enumerate(ys)}
    grids = {h: np.full((len(ys), len(xs)), np.nan) for h in headings}
    for r in rows:
        v = value(r)
        grids[round(r["start_yaw"], ANGLE_DECIMALS)][iy[r["start_y"]], ix[r["start_x"]]] = np.nan if v is None else v
    finite = np.concatenate([g[np.isfinite(g)] for g in grids.values()])
    vmin, vmax, note = colour_range(finite, discrete)
    if vrange is not None and not discrete and vrange[0] < vrange[1]:
        vmin, vmax, note = vrange[0], vrange[1], ""
    ncols = min(PANEL_COLUMNS, len(headings))
    nrows = math.ceil(len(headings) / ncols)
    # One column: the title takes two lines, and the figure room for them.
    title_room = 0.6 if ncols > 1 else 1.0
    fig, axes = plt.subplots(nrows, ncols, figsize=(PANEL_SIZE * ncols + 1.2, PANEL_SIZE * nrows + title_room),
                             squeeze=False, sharex=True, sharey=True)
    colour_map = ListedColormap(DISCRETE_COLOURS) if discrete else plt.get_cmap(cmap).copy()
    colour_map.set_bad(NOT_REACHED_COLOUR)
    mesh = None
    for k, h in enumerate(headings):
        ax = axes[k // ncols][k % ncols]
        mesh = ax.pcolormesh(cell_edges(xs), cell_edges(ys), np.ma.masked_invalid(grids[h]), cmap=colour_map,
                             vmin=vmin, vmax=vmax, shading="flat")
        ax.set_aspect("equal")
        ax.set_title(f"start heading {math.degrees(h):.0f}°", fontsize=9)
        draw_goal(ax, goal)
        heading_arrow(ax, h)
        for label, mx, my, myaw in marks:
            if abs(math.remainder(myaw - h, 2 * math.pi)) < 1e-6:
                ax.plot(mx, my, "s", mfc="none", mec="white", ms=7, mew=1.5)
                ax.annotate(label, (mx, my), xytext=(4, 4), textcoords="offset points", color="white",
                            fontsize=9, fontweight="bold")
        if k // ncols == nrows - 1:
            ax.set_xlabel("start x [m]")
        if k % ncols == 0:
            ax.set_ylabel("start y [m]")
    for k in range(len(headings), nrows * ncols):
        axes[k // ncols][k % ncols].axis("off")
    bar = fig.colorbar(mesh, ax=axes, shrink=0.8)
    if discrete:
        bar.set_ticks([0.25, 0.75])
        bar.set_ticklabels(discrete)
    elif note:
        bar.set_label(f"{title}: {note}")
        bar.set_ticks([] if finite.size == 0 else [float(finite[0])])
    else:
        bar.set_label(title)
    fig.suptitle(f"{title} — gain set {name} (K1 {rows[0]['K1']}, K2 {rows[0]['K2']}, K3 {rows[0]['K3']})"
                 + ("; " if ncols > 1 else "\n") + "goal: red arrow; grey: not reached", fontsize=10)
    fig.savefig(path, dpi=90)
    plt.close(fig)
    print(f"plot_sweep: wrote {path}" + (f" ({title}: {note})" if note else ""), file=sys.stderr)


def paths_figure(rows, paths, name, path):
    fig, ax = plt.subplots(figsize=(6.5, 6.0))
    for run in dict.fromkeys(r["run"] for r in rows):
        xy = [(float(p["x"]), float(p["y"])) for p in paths if p["run"] == run]
        if not xy:
            continue
        xs, ys = zip(*xy)
        line, = ax.plot(xs, ys, lw=1.5, label=run)
        ax.plot(xs[0], ys[0], "o", color=line.get_color(), ms=4)
    for r in rows:
        ax.plot(r["goal_x"], r["goal_y"], "x", color="black", ms=8)
    ax.set_aspect("equal")
    ax.grid(True, lw=0.3)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.legend(fontsize=8)
    ax.set_title(f"paths — gain set {name}; o start, x goal", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    print(f"plot_sweep: wrote {path}", file=sys.stderr)


def side_by_side(rows, names, sweep_dir, marks):
    """The time-to-reach and path-length maps of two gain sets on one colour scale, side by side:
    <A>_vs_<B>_time_to_reach.png and <A>_vs_<B>_path_length.png."""
    sets = [[r for r in rows if r["gain_set"] == name] for name in names]
    if any(not mine or not is_grid(mine) for mine in sets):
        raise PlotError(f"--side-by-side: {', '.join(names)} must be gain sets of a grid sweep")
    for column, title, cmap in [("time_to_reach", "time to reach [s]", "viridis"),
                                ("path_length", "path length [m]", "magma")]:
        values = [r[column] for mine in sets for r in mine if r["reached"]]
        vrange = (min(values), max(values)) if values else None
        images = []
        for name, mine in zip(names, sets):
            path = os.path.join(sweep_dir, f"{name}_{column}.png")
            grid_map(mine, name, title, lambda r, c=column: r[c] if r["reached"] else None, path, marks, cmap=cmap,
                     vrange=vrange)
            images.append(plt.imread(path))
        height = max(image.shape[0] for image in images)
        padded = [np.vstack([image, np.ones((height - image.shape[0],) + image.shape[1:], image.dtype)])
                  for image in images]
        out = os.path.join(sweep_dir, f"{names[0]}_vs_{names[1]}_{column}.png")
        plt.imsave(out, np.hstack(padded))
        print(f"plot_sweep: wrote {out}", file=sys.stderr)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("sweep_dir")
    parser.add_argument("--mark", help="a scenario file whose starts are marked on the grid maps")
    parser.add_argument("--side-by-side", metavar="A,B",
                        help="also the maps of gain sets A and B on one colour scale, side by side")
    args = parser.parse_args()
    names = args.side_by_side.split(",") if args.side_by_side else []
    if args.side_by_side and len(names) != 2:
        print(f"plot_sweep: --side-by-side '{args.side_by_side}' must name two gain sets, A,B", file=sys.stderr)
        return 1
    try:
        rows = parse_sweep(os.path.join(args.sweep_dir, "sweep.csv"))
        paths_csv = os.path.join(args.sweep_dir, "paths.csv")
        paths = read_rows(paths_csv, ["gain_set", "run", "x", "y"]) if os.path.exists(paths_csv) else []
        for name in dict.fromkeys(r["gain_set"] for r in rows):
            mine = [r for r in rows if r["gain_set"] == name]
            out = os.path.join(args.sweep_dir, name)
            if is_grid(mine):
                goal = (mine[0]["goal_x"], mine[0]["goal_y"], mine[0]["goal_yaw"])
                marks = scenario_marks(args.mark, goal) if args.mark else []
                grid_map(mine, name, "time to reach [s]", lambda r: r["time_to_reach"] if r["reached"] else None,
                         out + "_time_to_reach.png", marks)
                grid_map(mine, name, "path length [m]", lambda r: r["path_length"] if r["reached"] else None,
                         out + "_path_length.png", marks, cmap="magma")
                grid_map(mine, name, "first command", lambda r: 1.0 if r["started_in_reverse"] else 0.0,
                         out + "_reverse.png", marks, discrete=["forward", "reverse"])
                grid_map(mine, name, "result", lambda r: 0.0 if r["reached"] else 1.0,
                         out + "_failed.png", marks, discrete=["reached", "not reached"])
            if paths:
                paths_figure(mine, [p for p in paths if p["gain_set"] == name], name, out + "_paths.png")
            if not is_grid(mine) and not paths:
                print(f"plot_sweep: gain set {name}: not a grid and no paths.csv (sweep --paths): nothing to draw",
                      file=sys.stderr)
        if names:
            goal = (rows[0]["goal_x"], rows[0]["goal_y"], rows[0]["goal_yaw"])
            side_by_side(rows, names, args.sweep_dir, scenario_marks(args.mark, goal) if args.mark else [])
    except PlotError as e:
        print(f"plot_sweep: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
