#!/usr/bin/python3
"""Self-test of analysis/render_robot.py (standard library unittest).

  CHAINLAB_BINARY=build/cli/chainlab python3 -m unittest discover -s analysis -p 'test_render_robot.py' -v

The geometry tests run under any Python 3 (render_robot imports numpy and
matplotlib lazily).  The rendering tests need CHAINLAB_BINARY (a built
chainlab, to write a short trace) and an interpreter with Debian's numpy and
matplotlib: this one if it has them, else /usr/bin/python3; they are skipped,
with the reason, when either is missing.
"""

import importlib.util
import math
import os
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.join(HERE, "render_robot.py")
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def load_module():
    spec = importlib.util.spec_from_file_location("render_robot", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


rr = load_module()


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
        r = rr.quat_to_rot([1, 0, 0, 0])
        for i in range(3):
            for j in range(3):
                self.assertAlmostEqual(r[i][j], 1.0 if i == j else 0.0)

    def test_90_degrees_about_z_maps_x_to_y(self):
        h = math.radians(90) / 2
        r = rr.quat_to_rot([math.cos(h), 0, 0, math.sin(h)])
        self.assertVec(apply(r, [1, 0, 0]), [0, 1, 0])
        self.assertVec(apply(r, [0, 1, 0]), [-1, 0, 0])
        self.assertVec(apply(r, [0, 0, 1]), [0, 0, 1])

    def test_180_degrees_about_x(self):
        r = rr.quat_to_rot([0, 1, 0, 0])
        self.assertVec(apply(r, [0, 1, 0]), [0, -1, 0])
        self.assertVec(apply(r, [0, 0, 1]), [0, 0, -1])

    def test_capsule_axis_at_rest(self):
        # claw_tip_left's quaternion at step 0 of a trace is (.5,.5,.5,.5):
        # its local z (the ODE capsule axis) must be the model's rest axis x
        r = rr.quat_to_rot([0.5, 0.5, 0.5, 0.5])
        self.assertVec(apply(r, [0, 0, 1]), [1, 0, 0])

    def test_unnormalised_and_orthonormal(self):
        r = rr.quat_to_rot([2.0, 0.4, -1.0, 0.6])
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
        self.assertEqual(rr.parse_steps("0,110,300"), [0, 110, 300])
        self.assertEqual(rr.parse_steps("0:10:5,12"), [0, 5, 12])
        self.assertRaises(ValueError, rr.parse_steps, "")

    def test_morphology_from_header(self):
        self.assertEqual(rr.infer_morphology(["step", "main_body_x"]),
                         "quadruped")
        self.assertEqual(rr.infer_morphology(["upper_leg_middle_left_x"]),
                         "hexapod")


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
