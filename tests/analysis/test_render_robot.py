#!/usr/bin/python3
"""Self-test of analysis/render_robot.py and the modules it uses,
robot_geometry.py and trace_csv.py (standard library unittest).

  CHAINLAB_BINARY=build/cli/chainlab python3 -m unittest discover -s tests/analysis -p 'test_render_robot.py' -v

The geometry and parsing tests run under any Python 3 (robot_geometry
imports numpy lazily, render_robot imports robot_drawing only to draw).  The
rendering tests need CHAINLAB_BINARY (a built chainlab, to write a short
trace) and an interpreter with Debian's numpy and matplotlib: this one if it
has them, else /usr/bin/python3; they are skipped, with the reason, when
either is missing.
"""

import math
import os
import subprocess
import sys
import tempfile
import unittest

from analysis_path import ANALYSIS  # (and analysis/ on sys.path)

SCRIPT = os.path.join(ANALYSIS, "render_robot.py")
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


import render_robot  # noqa: E402
import robot_geometry  # noqa: E402
import trace_csv  # noqa: E402


def apply(r, v):
    return [sum(r[i][j] * v[j] for j in range(3)) for i in range(3)]


def plotting_python():
    """An interpreter that can import numpy and matplotlib, or None."""
    for exe in (sys.executable, "/usr/bin/python3"):
        if exe and os.path.exists(exe):
            ok = subprocess.run([exe, "-c", "import numpy, matplotlib"],
                                capture_output=True).returncode == 0
            if ok:
                return exe
    return None


class QuaternionTest(unittest.TestCase):
    def assertVec(self, got, want, places=9):
        for g, w in zip(got, want):
            self.assertAlmostEqual(g, w, places=places)

    def test_identity(self):
        r = robot_geometry.quat_to_rot([1, 0, 0, 0])
        for i in range(3):
            for j in range(3):
                self.assertAlmostEqual(r[i][j], 1.0 if i == j else 0.0)

    def test_90_degrees_about_z_maps_x_to_y(self):
        h = math.radians(90) / 2
        r = robot_geometry.quat_to_rot([math.cos(h), 0, 0, math.sin(h)])
        self.assertVec(apply(r, [1, 0, 0]), [0, 1, 0])
        self.assertVec(apply(r, [0, 1, 0]), [-1, 0, 0])
        self.assertVec(apply(r, [0, 0, 1]), [0, 0, 1])

    def test_180_degrees_about_x(self):
        r = robot_geometry.quat_to_rot([0, 1, 0, 0])
        self.assertVec(apply(r, [0, 1, 0]), [0, -1, 0])
        self.assertVec(apply(r, [0, 0, 1]), [0, 0, -1])

    def test_capsule_axis_at_rest(self):
        # claw_tip_left's quaternion at step 0 of a trace is (.5,.5,.5,.5):
        # its local z (the ODE capsule axis) must be the model's rest axis x
        r = robot_geometry.quat_to_rot([0.5, 0.5, 0.5, 0.5])
        self.assertVec(apply(r, [0, 0, 1]), [1, 0, 0])

    def test_unnormalised_and_orthonormal(self):
        r = robot_geometry.quat_to_rot([2.0, 0.4, -1.0, 0.6])
        for i in range(3):
            for j in range(3):
                dot = sum(r[k][i] * r[k][j] for k in range(3))
                self.assertAlmostEqual(dot, 1.0 if i == j else 0.0)
        det = (r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1])
               - r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0])
               + r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0]))
        self.assertAlmostEqual(det, 1.0)


class ParsingTest(unittest.TestCase):
    def test_steps(self):
        self.assertEqual(render_robot.parse_steps("0,110,300"), [0, 110, 300])
        self.assertEqual(render_robot.parse_steps("0:10:5,12"), [0, 5, 12])
        self.assertRaises(ValueError, render_robot.parse_steps, "")

    def test_morphology_from_header(self):
        self.assertEqual(trace_csv.infer_morphology(["step", "main_body_x"]),
                         "quadruped")
        self.assertEqual(
            trace_csv.infer_morphology(["upper_leg_middle_left_x"]), "hexapod")

    def test_trace_rows_and_series(self):
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "t.csv")
            with open(path, "w") as f:
                f.write("step,time,claw_rotation\n0,0,0.5\n1,0.005,x\n")
            header, rows = trace_csv.read_trace(path)
        self.assertEqual(header, ["step", "time", "claw_rotation"])
        self.assertEqual(sorted(trace_csv.rows_by_step(rows)), [0, 1])
        times, series = trace_csv.time_series(rows, ["claw_rotation"])
        self.assertEqual(times, [0.0, 0.005])
        self.assertEqual(series["claw_rotation"][0], 0.5)
        self.assertTrue(math.isnan(series["claw_rotation"][1]))


class RenderTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.binary = os.environ.get("CHAINLAB_BINARY")
        if not cls.binary:
            raise unittest.SkipTest(
                "CHAINLAB_BINARY is not set: set it to a built chainlab "
                "(e.g. build/cli/chainlab) to run the rendering tests")
        if not os.access(cls.binary, os.X_OK):
            raise unittest.SkipTest("CHAINLAB_BINARY=%s is not an executable"
                                    % cls.binary)
        cls.python = plotting_python()
        if not cls.python:
            raise unittest.SkipTest("no interpreter with numpy and matplotlib "
                                    "(apt-get install python3-numpy "
                                    "python3-matplotlib)")
        cls.tmp = tempfile.TemporaryDirectory()

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def trace(self, name, *args):
        path = os.path.join(self.tmp.name, name)
        subprocess.run([self.binary, "eval", *args, "--trace", path],
                       check=True, capture_output=True)
        return path

    def render(self, *args):
        proc = subprocess.run([self.python, SCRIPT, "--chainlab", self.binary,
                               *args], capture_output=True, text=True)
        self.assertEqual(proc.returncode, 0, proc.stderr)
        return proc

    def assertPng(self, path, min_bytes=10 * 1024):
        self.assertTrue(os.path.isfile(path), path)
        with open(path, "rb") as f:
            self.assertEqual(f.read(8), PNG_MAGIC, path)
        self.assertGreater(os.path.getsize(path), min_bytes, path)

    def test_quadruped_filmstrip_and_frames(self):
        trace = self.trace("lift.csv", "--scripted", "lift", "--steps", "30")
        out = os.path.join(self.tmp.name, "strip.png")
        frames = os.path.join(self.tmp.name, "frames")
        self.render("--trace", trace, "--steps", "0,29", "--out", out,
                    "--frames", frames, "--dpi", "80")
        self.assertPng(out)
        for step in (0, 29):
            self.assertPng(os.path.join(frames, "frame_%05d.png" % step))

    def test_hexapod_labels(self):
        trace = self.trace("walk.csv", "--scripted", "walk", "--morphology",
                           "hexapod", "--steps", "20")
        out = os.path.join(self.tmp.name, "labels.png")
        self.render("--trace", trace, "--steps", "19", "--labels", "--out",
                    out, "--dpi", "80")
        self.assertPng(out)

    def test_missing_step_fails(self):
        trace = self.trace("short.csv", "--scripted", "lift", "--steps", "5")
        proc = subprocess.run([self.python, SCRIPT, "--chainlab", self.binary,
                               "--trace", trace, "--steps", "50", "--out",
                               os.path.join(self.tmp.name, "x.png")],
                              capture_output=True, text=True)
        self.assertNotEqual(proc.returncode, 0)
        self.assertIn("not in trace", proc.stderr)


if __name__ == "__main__":
    unittest.main()
