#!/usr/bin/python3
"""Offline test of scripts/plot_results.py (no ROS master): JUnit XML through rosunit.unitrun.

The fixture is made here, not committed: a kinematic unicycle under the paper's posture law
(eq 17-24 with atan2, K1 = 1, K2 = 3, K3 = 2, goal orientation 0) from (0, 0, 0) to the four
points A-D, written in the scenario runner's format.

  plot_results_test.py                          run the tests (text or --gtest_output=xml:FILE)
  plot_results_test.py --make-fixture DIR       only write the fixture CSVs into DIR
"""

import csv
import math
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.join(HERE, "..", "scripts", "plot_results.py")

GOALS = (("A", -0.1, 0.1), ("B", 0.1, 0.1), ("C", 0.1, -0.1), ("D", -0.1, -0.1))
GOAL_HEADER = ("t", "x", "y", "phi", "v", "omega", "wheel_ref_right", "wheel_ref_left",
               "wheel_right", "wheel_left", "rho", "alpha", "delta")
SUMMARY_HEADER = ("goal", "goal_x", "goal_y", "goal_yaw", "reached", "time_to_reach",
                  "position_error", "yaw_error", "path_length", "min_v")
K1, K2, K3 = 1.0, 3.0, 2.0
WHEEL_RADIUS, WHEEL_SEPARATION = 0.033, 0.160
DT = 0.02          # sample period of the fixture [s]
DURATION = 12.0    # simulated time per goal [s]
WHEEL_LAG = 0.01   # first-order lag of the wheels behind their references [s]


def wrap(angle):
    return math.atan2(math.sin(angle), math.cos(angle))


def posture_law(x, y, phi, x_ref, y_ref):
    rho = math.hypot(x_ref - x, y_ref - y)
    delta = math.atan2(y_ref - y, x_ref - x) if rho > 1e-9 else 0.0
    alpha = wrap(delta - phi)
    sinc = 1.0 if abs(alpha) < 1e-9 else math.cos(alpha) * math.sin(alpha) / alpha
    v = K1 * rho * math.cos(alpha)
    omega = K2 * alpha + K1 * sinc * (alpha + K3 * delta)
    return rho, alpha, delta, v, omega


def simulate(x_ref, y_ref):
    """Rows of one goal CSV, and the summary values (reached, time, errors, length, min v)."""
    x = y = phi = 0.0
    wheel_r = wheel_l = 0.0
    rows, length, reached_at = [], 0.0, None
    steps = int(round(DURATION / DT))
    substeps = 20
    for k in range(steps + 1):
        t = k * DT
        rho, alpha, delta, v, omega = posture_law(x, y, phi, x_ref, y_ref)
        ref_r = (v + omega * WHEEL_SEPARATION / 2.0) / WHEEL_RADIUS
        ref_l = (v - omega * WHEEL_SEPARATION / 2.0) / WHEEL_RADIUS
        v_meas = WHEEL_RADIUS * (wheel_r + wheel_l) / 2.0
        w_meas = WHEEL_RADIUS * (wheel_r - wheel_l) / WHEEL_SEPARATION
        rows.append((t, x, y, phi, v_meas, w_meas, ref_r, ref_l, wheel_r, wheel_l, rho, alpha, delta))
        if reached_at is None and rho < 0.005 and abs(phi) < 0.02:
            reached_at = t
        h = DT / substeps
        for _ in range(substeps):
            gain = 1.0 - math.exp(-h / WHEEL_LAG)
            wheel_r += gain * (ref_r - wheel_r)
            wheel_l += gain * (ref_l - wheel_l)
            vv = WHEEL_RADIUS * (wheel_r + wheel_l) / 2.0
            ww = WHEEL_RADIUS * (wheel_r - wheel_l) / WHEEL_SEPARATION
            x += vv * math.cos(phi) * h
            y += vv * math.sin(phi) * h
            phi = wrap(phi + ww * h)
            length += abs(vv) * h
    summary = (reached_at is not None, reached_at if reached_at is not None else float("nan"),
               math.hypot(x_ref - x, y_ref - y), wrap(-phi), length, min(r[4] for r in rows))
    return rows, summary


def make_fixture(directory, goals=GOALS):
    os.makedirs(directory, exist_ok=True)
    with open(os.path.join(directory, "summary.csv"), "w", newline="") as summary_file:
        summary = csv.writer(summary_file)
        summary.writerow(SUMMARY_HEADER)
        for name, x_ref, y_ref in goals:
            rows, (reached, t_reach, pos_err, yaw_err, length, min_v) = simulate(x_ref, y_ref)
            with open(os.path.join(directory, "goal_%s.csv" % name), "w", newline="") as goal_file:
                writer = csv.writer(goal_file)
                writer.writerow(GOAL_HEADER)
                writer.writerows(["%.6g" % value for value in row] for row in rows)
            summary.writerow([name, x_ref, y_ref, 0.0, "true" if reached else "false",
                              "" if math.isnan(t_reach) else "%.3f" % t_reach,
                              "%.6f" % pos_err, "%.6f" % yaw_err, "%.6f" % length, "%.6f" % min_v])


def run_plot(*args):
    return subprocess.run([sys.executable, SCRIPT] + list(args), stdout=subprocess.PIPE,
                          stderr=subprocess.PIPE, universal_newlines=True, timeout=120)


class PlotResultsTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.fixture = tempfile.mkdtemp(prefix="plot_results_fixture_")
        make_fixture(cls.fixture)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.fixture, ignore_errors=True)

    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="plot_results_test_")
        for name in os.listdir(self.fixture):
            shutil.copy(os.path.join(self.fixture, name), self.dir)

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)

    def test_fixture_is_the_paper_experiment(self):
        # Sanity of the fixture itself: every goal reached, A starts by reversing.
        with open(os.path.join(self.dir, "summary.csv")) as stream:
            rows = list(csv.DictReader(stream))
        self.assertEqual([r["goal"] for r in rows], ["A", "B", "C", "D"])
        self.assertTrue(all(r["reached"] == "true" for r in rows), rows)
        self.assertLess(float(rows[0]["min_v"]), 0.0)

    def test_writes_three_pngs_and_prints_them(self):
        result = run_plot(self.dir)
        self.assertEqual(result.returncode, 0, result.stderr)
        expected = [os.path.join(self.dir, n) for n in
                    ("fig6_paths.png", "fig7_pose_A.png", "fig8_velocities_A.png")]
        self.assertEqual(result.stdout.split(), expected)
        for path in expected:
            with open(path, "rb") as stream:
                self.assertEqual(stream.read(8), b"\x89PNG\r\n\x1a\n", path)
            self.assertGreater(os.path.getsize(path), 10000, path)

    def test_other_goal_in_detail(self):
        result = run_plot(self.dir, "--goal", "C")
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertTrue(os.path.isfile(os.path.join(self.dir, "fig7_pose_C.png")))
        self.assertTrue(os.path.isfile(os.path.join(self.dir, "fig8_velocities_C.png")))

    def test_unknown_goal_fails(self):
        result = run_plot(self.dir, "--goal", "Z")
        self.assertEqual(result.returncode, 1)
        self.assertIn("goal Z", result.stderr)

    def test_missing_summary_fails(self):
        os.remove(os.path.join(self.dir, "summary.csv"))
        result = run_plot(self.dir)
        self.assertEqual(result.returncode, 1)
        self.assertIn("summary.csv", result.stderr)

    def test_missing_goal_file_fails(self):
        os.remove(os.path.join(self.dir, "goal_B.csv"))
        result = run_plot(self.dir)
        self.assertEqual(result.returncode, 1)
        self.assertIn("goal_B.csv", result.stderr)

    def test_missing_column_fails(self):
        path = os.path.join(self.dir, "goal_A.csv")
        with open(path) as stream:
            lines = stream.read().splitlines()
        lines[0] = lines[0].replace("omega", "w")
        with open(path, "w") as stream:
            stream.write("\n".join(lines) + "\n")
        result = run_plot(self.dir)
        self.assertEqual(result.returncode, 1)
        self.assertIn("omega", result.stderr)
        self.assertIn("goal_A.csv", result.stderr)

    def test_not_a_number_fails(self):
        path = os.path.join(self.dir, "goal_D.csv")
        with open(path, "a") as stream:
            stream.write("9.0,oops,0,0,0,0,0,0,0,0,0,0,0\n")
        result = run_plot(self.dir)
        self.assertEqual(result.returncode, 1)
        self.assertIn("not a number", result.stderr)

    def test_missing_directory_fails(self):
        result = run_plot(os.path.join(self.dir, "nowhere"))
        self.assertEqual(result.returncode, 1)
        self.assertIn("not a directory", result.stderr)


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "--make-fixture":
        make_fixture(sys.argv[2])
        print(sys.argv[2])
        sys.exit(0)
    import rosunit
    rosunit.unitrun("diffbot_experiments", "plot_results", PlotResultsTest)
