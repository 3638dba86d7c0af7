#!/usr/bin/python3
"""Figures 6-8 of Cerkala, Jadlovska, Klein (2015), section III.A, from a scenario results directory.

Usage: plot_results.py <results_dir> [--goal A]

Reads, as written by the scenario runner:
  summary.csv      goal,goal_x,goal_y,goal_yaw,reached,time_to_reach,position_error,yaw_error,
                   path_length,min_v
  goal_<NAME>.csv  t,x,y,phi,v,omega,wheel_ref_right,wheel_ref_left,wheel_right,wheel_left,rho,alpha,delta
                   (s, m, m, rad, m/s, rad/s, rad/s x4, m, rad, rad), one per goal of summary.csv
Writes into the same directory and prints the paths of:
  fig6_paths.png             every path in the x-y plane with the robot's heading along it (Fig. 6)
  fig7_pose_<GOAL>.png       x, y, phi over time for one goal, goal values dashed (Fig. 7)
  fig8_velocities_<GOAL>.png v, omega over time for the same goal (Fig. 8)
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
from matplotlib.patches import Polygon  # noqa: E402

GOAL_COLUMNS = ("t", "x", "y", "phi", "v", "omega", "wheel_ref_right", "wheel_ref_left",
                "wheel_right", "wheel_left", "rho", "alpha", "delta")
SUMMARY_COLUMNS = ("goal", "goal_x", "goal_y", "goal_yaw", "reached", "time_to_reach",
                   "position_error", "yaw_error", "path_length", "min_v")
SUMMARY_NUMBERS = ("goal_x", "goal_y", "goal_yaw", "time_to_reach", "position_error",
                   "yaw_error", "path_length", "min_v")

#: Number of heading triangles drawn along each path in Fig. 6 (equally spaced in time).
HEADING_MARKERS = 10
#: Weight of turning against driving when spacing the heading triangles [m/rad], so that turns on
#: the spot get triangles too.
HEADING_TURN_WEIGHT = 0.02
#: Length of a heading triangle as a fraction of the larger side of the Fig. 6 plot area.
HEADING_SIZE = 0.045
#: Resolution of the PNGs [dots per inch].
DPI = 130
#: One colour per goal, cycled.
COLOURS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown",
           "tab:pink", "tab:olive", "tab:cyan")


class ResultsError(Exception):
    """A missing or malformed results file; the message names it."""


def read_csv(path, columns):
    """Reads a CSV file with a header; returns its rows as dicts after checking the columns."""
    if not os.path.isfile(path):
        raise ResultsError("missing file: %s" % path)
    try:
        with open(path, newline="") as stream:
            reader = csv.DictReader(stream)
            header = [name.strip() for name in (reader.fieldnames or [])]
            missing = [c for c in columns if c not in header]
            if missing:
                raise ResultsError("%s: missing column(s) %s (header: %s)"
                                   % (path, ", ".join(missing), ",".join(header) or "<empty>"))
            rows = [{k.strip(): (v.strip() if isinstance(v, str) else v)
                     for k, v in row.items() if k is not None} for row in reader]
    except (OSError, csv.Error, UnicodeDecodeError) as error:
        raise ResultsError("%s: cannot read: %s" % (path, error))
    return rows


def to_float(path, line, column, text):
    try:
        return float(text)
    except (TypeError, ValueError):
        raise ResultsError("%s line %d: column %s is not a number: %r" % (path, line, column, text))


def to_bool(text):
    return str(text).strip().lower() in ("1", "true", "yes", "y", "reached")


def read_summary(results_dir):
    """Returns the goals of summary.csv in file order, each a dict with numbers converted."""
    path = os.path.join(results_dir, "summary.csv")
    rows = read_csv(path, SUMMARY_COLUMNS)
    if not rows:
        raise ResultsError("%s: no goals" % path)
    goals = []
    for line, row in enumerate(rows, start=2):
        goal = {"goal": row["goal"], "reached": to_bool(row["reached"])}
        if not goal["goal"]:
            raise ResultsError("%s line %d: empty goal name" % (path, line))
        for column in SUMMARY_NUMBERS:
            text = row[column]
            # time_to_reach and the errors may be empty (or nan) when the goal was not reached
            goal[column] = math.nan if text in ("", None) else to_float(path, line, column, text)
        for column in ("goal_x", "goal_y", "goal_yaw"):
            if not math.isfinite(goal[column]):
                raise ResultsError("%s line %d: %s must be a finite number" % (path, line, column))
        goals.append(goal)
    return goals


def read_trajectory(results_dir, name):
    """Returns the columns of goal_<name>.csv as numpy arrays, sorted by time."""
    path = os.path.join(results_dir, "goal_%s.csv" % name)
    rows = read_csv(path, GOAL_COLUMNS)
    if not rows:
        raise ResultsError("%s: no samples" % path)
    data = {c: np.array([to_float(path, line, c, row[c]) for line, row in enumerate(rows, start=2)])
            for c in GOAL_COLUMNS}
    order = np.argsort(data["t"], kind="stable")
    return {c: values[order] for c, values in data.items()}


def goal_label(goal):
    return "%s = [%g, %g]" % (goal["goal"], goal["goal_x"], goal["goal_y"])


def heading_triangle(x, y, phi, length):
    """Vertices of an isosceles triangle at (x, y) pointing along phi (a robot silhouette)."""
    local = np.array([[0.6 * length, 0.0], [-0.4 * length, 0.3 * length], [-0.4 * length, -0.3 * length]])
    c, s = math.cos(phi), math.sin(phi)
    rotation = np.array([[c, -s], [s, c]])
    return local @ rotation.T + np.array([x, y])


def path_progress(traj):
    """Cumulative arc length plus HEADING_TURN_WEIGHT x cumulative turning, per sample [m]."""
    steps = np.hypot(np.diff(traj["x"]), np.diff(traj["y"]))
    turns = np.abs(np.diff(np.unwrap(traj["phi"])))
    return np.concatenate(([0.0], np.cumsum(steps + HEADING_TURN_WEIGHT * turns)))


def plot_paths(goals, trajectories, out_path):
    """Fig. 6: every path in the x-y plane, headings along them, goals and start marked."""
    fig, ax = plt.subplots(figsize=(7.5, 7.0))
    xs = [0.0] + [g["goal_x"] for g in goals]
    ys = [0.0] + [g["goal_y"] for g in goals]
    for traj in trajectories.values():
        xs.extend(traj["x"])
        ys.extend(traj["y"])
    span = max(max(xs) - min(xs), max(ys) - min(ys), 1e-3)
    size = HEADING_SIZE * span

    for index, goal in enumerate(goals):
        colour = COLOURS[index % len(COLOURS)]
        traj = trajectories[goal["goal"]]
        status = ("reached in %.2f s" % goal["time_to_reach"]
                  if goal["reached"] and math.isfinite(goal["time_to_reach"]) else
                  "reached" if goal["reached"] else "NOT reached")
        ax.plot(traj["x"], traj["y"], "-", color=colour, linewidth=1.6,
                label="path to %s (%s)" % (goal_label(goal), status))
        # heading triangles at equal steps of progress (arc length plus turning), the final pose filled
        progress = path_progress(traj)
        marks = np.linspace(0.0, progress[-1], HEADING_MARKERS + 1)
        indices = sorted(set(int(np.clip(np.searchsorted(progress, m, side="left"), 0, len(progress) - 1))
                             for m in marks) | {len(progress) - 1})
        for i in indices:
            final = i == indices[-1]
            ax.add_patch(Polygon(heading_triangle(traj["x"][i], traj["y"][i], traj["phi"][i], size),
                                 closed=True, facecolor=colour if final else "none", edgecolor=colour,
                                 linewidth=1.0, alpha=0.9, zorder=5 if final else 3))
        # the goal: position and required orientation
        ax.plot(goal["goal_x"], goal["goal_y"], marker="o", markersize=16, markerfacecolor="none",
                markeredgecolor=colour, markeredgewidth=2.0, linestyle="none", zorder=4)
        ax.annotate("", xy=(goal["goal_x"] + 1.2 * size * math.cos(goal["goal_yaw"]),
                            goal["goal_y"] + 1.2 * size * math.sin(goal["goal_yaw"])),
                    xytext=(goal["goal_x"], goal["goal_y"]),
                    arrowprops=dict(arrowstyle="->", color="black", linewidth=1.0), zorder=4)
        ax.annotate(goal_label(goal), (goal["goal_x"], goal["goal_y"]), textcoords="offset points",
                    xytext=(12 if goal["goal_x"] >= 0 else -12, 10 if goal["goal_y"] >= 0 else -18),
                    ha="left" if goal["goal_x"] >= 0 else "right", fontsize=10, fontweight="bold",
                    color=colour)

    starts = {(float(tr["x"][0]), float(tr["y"][0])) for tr in trajectories.values()}
    for k, (sx, sy) in enumerate(sorted(starts)):
        ax.plot(sx, sy, marker="o", markersize=9, color="black", linestyle="none", zorder=5,
                label="start" if k == 0 else None)
    ax.plot([], [], marker=(3, 0, -90), markersize=9, markerfacecolor="none", markeredgecolor="grey",
            linestyle="none", label="heading (filled: final pose)")
    ax.plot([], [], marker="o", markersize=11, markerfacecolor="none", markeredgecolor="grey",
            markeredgewidth=2.0, linestyle="none", label="goal (arrow: goal orientation)")

    ax.set_aspect("equal", adjustable="datalim")
    margin = 0.12 * span
    ax.set_xlim(min(xs) - margin, max(xs) + margin)
    ax.set_ylim(min(ys) - margin, max(ys) + margin)
    ax.grid(True, linestyle=":", linewidth=0.7)
    ax.axhline(0.0, color="grey", linewidth=0.6)
    ax.axvline(0.0, color="grey", linewidth=0.6)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("Fig. 6: behaviour of the mobile robot in control to the four different points")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=2, fontsize=8, frameon=False)
    fig.tight_layout()
    fig.savefig(out_path, dpi=DPI, bbox_inches="tight")  # whole axis labels, whatever their length
    plt.close(fig)


def mark_reached(ax, goal):
    if goal["reached"] and math.isfinite(goal["time_to_reach"]):
        ax.axvline(goal["time_to_reach"], color="grey", linestyle=":", linewidth=1.0)


def plot_pose(goal, traj, out_path):
    """Fig. 7: x, y, phi over time for one goal, with the goal values dashed."""
    fig, axes = plt.subplots(3, 1, sharex=True, figsize=(8.0, 7.5))
    t = traj["t"]
    # phi continuous across +-pi, shifted by whole turns so that it ends next to the goal yaw
    phi = np.unwrap(traj["phi"])
    phi += 2.0 * math.pi * round((goal["goal_yaw"] - phi[-1]) / (2.0 * math.pi))
    series = (("x", traj["x"], goal["goal_x"], "x [m]", "tab:blue"),
              ("y", traj["y"], goal["goal_y"], "y [m]", "tab:orange"),
              ("\u03c6", phi, goal["goal_yaw"], "\u03c6 [rad]", "tab:green"))
    for ax, (name, values, target, label, colour) in zip(axes, series):
        ax.plot(t, values, "-", color=colour, linewidth=1.6, label=name)
        ax.axhline(target, color="black", linestyle="--", linewidth=1.2,
                   label="%s goal = %g" % (name, target))
        mark_reached(ax, goal)
        ax.set_ylabel(label)
        ax.grid(True, linestyle=":", linewidth=0.7)
        ax.legend(loc="best", fontsize=9)
    if goal["reached"] and math.isfinite(goal["time_to_reach"]):
        axes[0].plot([], [], color="grey", linestyle=":", label="goal reached (%.2f s)" % goal["time_to_reach"])
        axes[0].legend(loc="best", fontsize=9)
    axes[-1].set_xlabel("t [s]")
    fig.suptitle("Fig. 7: experiment in detail \u2013 control of the mobile robot to the point %s"
                 % goal_label(goal))
    fig.tight_layout()
    fig.savefig(out_path, dpi=DPI, bbox_inches="tight")  # whole axis labels, whatever their length
    plt.close(fig)


def plot_velocities(goal, traj, out_path):
    """Fig. 8: linear and angular velocity over time for one goal, reversing shaded."""
    fig, axes = plt.subplots(2, 1, sharex=True, figsize=(8.0, 6.0))
    t, v, omega = traj["t"], traj["v"], traj["omega"]

    ax = axes[0]
    ax.plot(t, v, "-", color="tab:blue", linewidth=1.6, label="v")
    ax.axhline(0.0, color="black", linewidth=0.9, label="zero")
    reverse = v < 0.0
    if np.any(reverse):
        ax.fill_between(t, v, 0.0, where=reverse, color="tab:red", alpha=0.25, interpolate=True,
                        label="v < 0: reversing (min %.3f m/s)" % float(np.min(v)))
    mark_reached(ax, goal)
    ax.set_ylabel("v [m/s]")
    ax.grid(True, linestyle=":", linewidth=0.7)
    ax.legend(loc="best", fontsize=9)

    ax = axes[1]
    ax.plot(t, omega, "-", color="tab:green", linewidth=1.6, label="\u03c9")
    ax.axhline(0.0, color="black", linewidth=0.9, label="zero")
    mark_reached(ax, goal)
    ax.set_ylabel("\u03c9 [rad/s]")
    ax.set_xlabel("t [s]")
    ax.grid(True, linestyle=":", linewidth=0.7)
    ax.legend(loc="best", fontsize=9)

    fig.suptitle("Fig. 8: experiment in detail \u2013 linear and angular velocities, point %s"
                 % goal_label(goal))
    fig.align_ylabels(axes)
    fig.tight_layout()
    fig.savefig(out_path, dpi=DPI, bbox_inches="tight")  # whole axis labels, whatever their length
    plt.close(fig)


def main(argv=None):
    parser = argparse.ArgumentParser(
        description="Draws Fig. 6-8 of Cerkala et al. (2015) from a scenario results directory.")
    parser.add_argument("results_dir", help="directory with summary.csv and goal_<NAME>.csv")
    parser.add_argument("--goal", default="A", help="goal shown in detail in Fig. 7 and 8 (default A)")
    args = parser.parse_args(argv)

    try:
        if not os.path.isdir(args.results_dir):
            raise ResultsError("not a directory: %s" % args.results_dir)
        goals = read_summary(args.results_dir)
        names = [g["goal"] for g in goals]
        if args.goal not in names:
            raise ResultsError("goal %s is not in %s (goals: %s)"
                               % (args.goal, os.path.join(args.results_dir, "summary.csv"), ", ".join(names)))
        trajectories = {g["goal"]: read_trajectory(args.results_dir, g["goal"]) for g in goals}
        detail = goals[names.index(args.goal)]

        outputs = [os.path.join(args.results_dir, "fig6_paths.png"),
                   os.path.join(args.results_dir, "fig7_pose_%s.png" % args.goal),
                   os.path.join(args.results_dir, "fig8_velocities_%s.png" % args.goal)]
        plot_paths(goals, trajectories, outputs[0])
        plot_pose(detail, trajectories[args.goal], outputs[1])
        plot_velocities(detail, trajectories[args.goal], outputs[2])
    except ResultsError as error:
        print("plot_results.py: error: %s" % error, file=sys.stderr)
        return 1
    except OSError as error:
        print("plot_results.py: error: cannot write a figure: %s" % error, file=sys.stderr)
        return 1
    for path in outputs:
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
