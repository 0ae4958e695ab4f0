"""analysis/fig1_probe.py: the plan's outcome rule on hand-made evaluations, the grid file's checks,
and one real probe evaluation end to end (the scripted Fig. 1 manoeuvre succeeding at 2.8 m in
today's model)."""

import json
import os
import subprocess
import sys
import tempfile
import unittest

from analysis_path import ANALYSIS, ROOT  # (and analysis/ on sys.path)
import fig1_probe  # noqa: E402

DISTANCES = [0.5, 1.0, 1.5, 2.0, 2.5, 2.8, 3.0]


def rows(successes_by_set):
    """Evaluations of sets named by their 'near', succeeding at the given distances."""
    out = []
    for near, won in successes_by_set.items():
        for d in DISTANCES:
            out.append({"parameters": {"near": near}, "distance": d, "success": d in won})
    return out


class OutcomeRule(unittest.TestCase):
    def test_one_set_at_fig1_distance_and_four_others_succeeds(self):
        ok, best, won = fig1_probe.arm_outcome(rows({0.6: [2.8, 0.5, 1.0, 1.5, 2.0]}), DISTANCES)
        self.assertTrue(ok)
        self.assertEqual(best, {"near": 0.6})
        self.assertEqual(won, [0.5, 1.0, 1.5, 2.0, 2.8])

    def test_three_others_are_not_enough(self):
        ok, _, _ = fig1_probe.arm_outcome(rows({0.6: [2.8, 0.5, 1.0, 1.5]}), DISTANCES)
        self.assertFalse(ok)

    def test_distances_split_between_sets_do_not_add_up(self):
        # Every distance succeeds with some set, but no one set has 2.8 m and four others.
        ok, _, _ = fig1_probe.arm_outcome(rows({0.6: [2.8, 0.5, 1.0], 0.7: [1.5, 2.0, 2.5, 3.0]}), DISTANCES)
        self.assertFalse(ok)

    def test_without_fig1_distance_all_six_others_do_not_succeed(self):
        ok, best, _ = fig1_probe.arm_outcome(rows({0.6: [0.5, 1.0, 1.5, 2.0, 2.5, 3.0], 0.7: [2.8]}), DISTANCES)
        self.assertFalse(ok)
        self.assertEqual(best, {"near": 0.7}, "the best set is the one that succeeds at 2.8 m")


class GridFile(unittest.TestCase):
    def write(self, grid):
        f = tempfile.NamedTemporaryFile("w", suffix=".json", delete=False)
        json.dump(grid, f)
        f.close()
        self.addCleanup(os.unlink, f.name)
        return f.name

    def test_the_studys_grid_has_51_sets_and_the_fig1_distance(self):
        distances, steps, seed, sets = fig1_probe.load_grid(
            os.path.join(ROOT, "science", "sensitivity", "fig1-probe-grid.json"))
        self.assertEqual(len(sets), 51)
        self.assertIn(2.8, distances)
        self.assertEqual(steps, 3000)
        self.assertTrue(all(s["claw_up"] == 0.791 for s in sets))

    def test_a_grid_without_the_fig1_distance_or_a_key_is_refused_naming_it(self):
        base = {"distances": [1.0], "steps": 10, "ode_seed": 0, "fixed": {}, "grid": {"near": [0.6]}}
        with self.assertRaisesRegex(ValueError, "2.8"):
            fig1_probe.load_grid(self.write(base))
        del base["steps"]
        base["distances"] = [2.8]
        with self.assertRaisesRegex(ValueError, "steps"):
            fig1_probe.load_grid(self.write(base))


class EndToEnd(unittest.TestCase):
    def test_the_manoeuvre_succeeds_at_fig1_distance_in_todays_model(self):
        chainlab = os.environ.get("CHAINLAB_BINARY") or fig1_probe.find_chainlab(None)
        grid = {"distances": [2.8], "steps": 3000, "ode_seed": 0,
                "fixed": {"lower_steps": 300}, "grid": {"near": [0.62]}}
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "grid.json")
            with open(path, "w") as f:
                json.dump(grid, f)
            r = subprocess.run([sys.executable, os.path.join(ANALYSIS, "fig1_probe.py"), "--grid", path,
                                "--out", tmp, "--chainlab", chainlab, "-j", "1"], capture_output=True, text=True)
            self.assertEqual(r.returncode, 0, r.stderr)
            with open(os.path.join(tmp, "evaluations.jsonl")) as f:
                (row,) = [json.loads(line) for line in f]
            self.assertTrue(row["success"])
            self.assertGreater(row["margin"], 0)
            self.assertLess(row["target_tilt_before_grip"], 5)
            with open(os.path.join(tmp, "probe.md")) as f:
                md = f.read()
            self.assertIn("| default | 1/1 (+", md)


if __name__ == "__main__":
    unittest.main()
