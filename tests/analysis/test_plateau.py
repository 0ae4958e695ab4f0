"""Tests of analysis/plateau.py on a real one-run campaign (made with CHAINLAB_BINARY): the longest
stretch without a success, its easings and the successes per 0.5 m equal what SQL says; a run the
campaign lacks is a clear error.

  CHAINLAB_BINARY=build/cli/chainlab /usr/bin/python3 -m unittest discover -s tests/analysis -p 'test_plateau.py' -v
"""

import os
import sqlite3
import subprocess
import sys
import tempfile
import unittest

import analysis_path  # noqa: F401  (puts analysis/ on sys.path)
import plateau  # noqa: E402

# One quadruped run from d = 0 (the demo's seed), 60,000 steps: a few dozen successes, then easings.
CAMPAIGN = """
[campaign]
name = "plateau"
seed = 1729
regimes = ["quadruped"]
initial_distances = [0.0]
runs_per_trial = 1
[budget]
unit = "steps"
per_run = 60000
[scaffold]
failure_generations = 20
"""


def tables(markdown):
    out, name = {}, None
    for line in markdown.splitlines():
        if line.startswith("<!-- table: "):
            name = line[len("<!-- table: "):-len(" -->")]
            out[name] = []
        elif name and line.startswith("|") and not line.startswith("|---"):
            out[name].append([c.strip() for c in line.strip("|").split("|")])
        elif not line.strip():
            name = None
    return {k: v[1:] for k, v in out.items()}  # without the header rows


@unittest.skipUnless(os.environ.get("CHAINLAB_BINARY"), "set CHAINLAB_BINARY to the built chainlab")
class PlateauOfARealRun(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="chainlab-plateau-")
        config = os.path.join(cls.dir, "c.toml")
        with open(config, "w") as f:
            f.write(CAMPAIGN)
        cls.db = os.path.join(cls.dir, "c.db")
        subprocess.run([os.environ["CHAINLAB_BINARY"], "run", "--db", cls.db, "--config", config, "-j", "2", "-q"],
                       check=True, timeout=600, stdout=subprocess.DEVNULL)
        cls.out = os.path.join(cls.dir, "out")
        cls.result = subprocess.run([sys.executable, plateau.__file__, "--db", cls.db, "--run", "0", "--out", cls.out,
                                     "--children", "12", "--chainlab", os.environ["CHAINLAB_BINARY"]],
                                    capture_output=True, text=True, timeout=600)
        with open(os.path.join(cls.out, "plateau-run0.md")) as f:
            cls.tables = tables(f.read())
        cls.sql = sqlite3.connect(f"file:{cls.db}?mode=ro", uri=True)

    def q(self, query, *args):
        return self.sql.execute(query, args).fetchall()

    def test_it_writes_the_picture_and_the_summary(self):
        self.assertEqual(self.result.returncode, 0, self.result.stderr)
        with open(os.path.join(self.out, "plateau-run0.png"), "rb") as f:
            self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n")

    def test_the_longest_stretch_without_a_success_equals_sql(self):
        marks = [0] + [s for (s,) in self.q("SELECT steps_spent FROM successes WHERE run_id = 0 ORDER BY seq")]
        marks.append(self.q("SELECT steps_spent FROM runs WHERE run_id = 0")[0][0])
        self.assertGreater(len(marks), 3, "the test run should succeed a few times")
        gaps = [(marks[i + 1] - marks[i], i) for i in range(len(marks) - 1)]
        length, i = max(gaps, key=lambda g: (g[0], -g[1]))
        (row,) = self.tables["stretch"]
        self.assertEqual(int(row[0].replace(",", "")), marks[i])
        self.assertEqual(int(row[1].replace(",", "")), marks[i + 1])
        self.assertEqual(int(row[2].replace(",", "")), length)
        easings = self.q("SELECT count(*) FROM scaffold_events WHERE run_id = 0 AND kind = 'ease' AND steps_spent > ? "
                         "AND steps_spent <= ?", marks[i], marks[i + 1])[0][0]
        self.assertEqual(int(row[5]), easings)

    def test_the_successes_per_half_metre_add_up_to_the_runs(self):
        total = self.q("SELECT count(*) FROM successes WHERE run_id = 0")[0][0]
        self.assertEqual(sum(int(r[2]) for r in self.tables["bands"]), total)
        for r in self.tables["bands"]:
            n = self.q("SELECT count(*) FROM successes WHERE run_id = 0 AND target_distance >= ? AND target_distance < ?",
                       float(r[0]), float(r[1]))[0][0]
            self.assertEqual(int(r[2]), n, r)

    def test_the_childrens_phases_count_the_measured_children(self):
        self.assertEqual(self.result.returncode, 0, self.result.stderr)
        children = plateau.read_children(os.path.join(self.out, "plateau-children-run0.jsonl"))
        self.assertEqual(len(children), 12)
        # The children are the run's next ones: generations g+1 .. g+12 of its current parent.
        generation = self.q("SELECT generation FROM runs WHERE run_id = 0")[0][0]
        self.assertEqual([c["generation"] for c in children], list(range(generation + 1, generation + 13)))
        grips = {r[0]: r for r in self.tables["grips"]}
        gripping = [c for c in children if c["grip_steps"] > 0]
        self.assertEqual(sum(int(r[1]) for r in grips.values()), len(gripping))
        for c in gripping:  # every grip was lifted again, and the forced lift swung the claw
            self.assertIn("forced_lift", c)
            self.assertGreaterEqual(c["forced_lift"]["grip_steps"], 1)
        self.assertEqual(sum(int(r[5]) for r in grips.values()), sum(bool(c["forced_lift"]["success"]) for c in gripping))
        self.assertTrue(all("forced_lift" not in c for c in children if c["grip_steps"] == 0))
        # The target before the grip: up to the first grip, never more than over the whole evaluation;
        # at the grip only for a child that grips.
        for c in children:
            self.assertLessEqual(c["target_tilt_before_grip"], c["target_tilt"] + 1e-9)
            self.assertLessEqual(c["target_moved_before_grip"], c["target_moved"] + 1e-12)
            self.assertEqual(c["target_tilt_at_grip"] is None, c["grip_steps"] == 0)
            if c["target_tilt_at_grip"] is not None:
                self.assertLessEqual(c["target_tilt_at_grip"], c["target_tilt_before_grip"] + 1e-9)
        whole = {r[0]: r for r in self.tables["grips_whole"]}
        self.assertEqual(sum(int(r[1]) for r in whole.values()), len(gripping))
        self.assertEqual(int(grips["target toppled (> 45 degrees)"][1]),
                         sum(c["target_tilt_before_grip"] > plateau.TOPPLED_DEG for c in gripping))
        self.assertEqual(int(whole["target toppled (> 45 degrees)"][1]),
                         sum(c["target_tilt"] > plateau.TOPPLED_DEG for c in gripping))
        rows = {r[0]: int(r[1]) for r in self.tables["children"]}
        self.assertEqual(rows["grip (both tips on the target)"], sum(c["grip_steps"] > 0 for c in children))
        self.assertEqual(rows["stopped early"], sum(bool(c["early_stopped"]) for c in children))
        for c in children:
            self.assertLessEqual(c["grip_steps"], c["touch_steps"])
            self.assertTrue(0 <= c["fitness"] <= 2)
            self.assertEqual(c["success"], c["max_back_gripping"] > plateau.SUCCESS_BACK)

    def test_chainlab_children_is_deterministic_and_says_what_is_wrong(self):
        first, second = (os.path.join(self.dir, f"children-{k}.jsonl") for k in (1, 2))
        for path in (first, second):
            subprocess.run([os.environ["CHAINLAB_BINARY"], "children", "--db", self.db, "--run", "0", "--count", "5",
                            "--out", path], check=True, capture_output=True, timeout=300)
        with open(first) as a, open(second) as b:
            self.assertEqual(a.read(), b.read())
        bad = subprocess.run([os.environ["CHAINLAB_BINARY"], "children", "--db", self.db, "--run", "3"],
                             capture_output=True, text=True, timeout=60)
        self.assertEqual(bad.returncode, 2)
        self.assertIn("no run 3", bad.stderr)

    def test_a_run_the_campaign_lacks_is_a_clear_error(self):
        bad = subprocess.run([sys.executable, plateau.__file__, "--db", self.db, "--run", "5", "--out", self.out],
                             capture_output=True, text=True, timeout=60)
        self.assertEqual(bad.returncode, 2)
        self.assertIn("no run 5: the campaign has runs 0 to 0", bad.stderr)


if __name__ == "__main__":
    unittest.main()
