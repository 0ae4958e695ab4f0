#!/usr/bin/python3
"""analysis/sensitivity_study.py (issue 28) on a real small campaign of variants (standard library
unittest).

  CHAINLAB_BINARY=build/cli/chainlab /usr/bin/python3 -m unittest discover -s tests/analysis -p 'test_sensitivity_study.py' -v

Runs 3 variants x 1 trial x 4 runs of 12,000 steps with `chainlab run`, then the script with 3 children
per run, and checks every table against direct SQL, the children's files and variant_stats; that the
children's files are reused; and that it refuses unfinished runs and campaigns of more than one trial.
"""

import json
import os
import shutil
import sqlite3
import statistics
import subprocess
import sys
import tempfile
import unittest

import analysis_path  # noqa: F401  (puts analysis/ on sys.path)
import variant_stats as vs  # noqa: E402
from report_fixture import chainlab, run_campaign  # noqa: E402

SCRIPT = os.path.join(analysis_path.ANALYSIS, "sensitivity_study.py")
CAMPAIGN = """
[campaign]
name = "sensitivity-study-test"
seed = 11
regimes = ["quadruped"]
initial_distances = [{distances}]
runs_per_trial = 4
[budget]
unit = "steps"
per_run = 12000
[[variants]]
name = "default"
[[variants]]
name = "sensor_back"
model.back_sensor_x = 0.9
[[variants]]
name = "eqn3"
model.fitness_form = "eqn3"
"""
RUNS, CHILDREN = 12, 3


def tables(markdown):
    """{table id: [{header: cell}]} of study.md's tables (each follows a '<!-- table: ID -->' line)."""
    result, current, header = {}, None, None
    for line in markdown.splitlines():
        if line.startswith("<!-- table: "):
            current, header = line.split()[2], None
            result[current] = []
        elif current is not None and line.startswith("|"):
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            if header is None:
                header = cells
            elif not all(set(c) <= {"-"} for c in cells):
                result[current].append(dict(zip(header, cells)))
        else:
            current = None
    return result


def study(db, out, *extra):
    return subprocess.run([sys.executable, SCRIPT, "--db", db, "--out", out, "--count", str(CHILDREN), "-j", "2",
                           "--chainlab", chainlab(), *extra], capture_output=True, text=True, timeout=600)


class SensitivityStudyTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="chainlab-sensitivity-study-test-")
        cls.db = run_campaign(cls.dir, "study", CAMPAIGN.format(distances="0.0"))
        cls.out = os.path.join(cls.dir, "out")
        cls.result = study(cls.db, cls.out)
        with open(os.path.join(cls.out, "study.md")) as f:
            cls.markdown = f.read()
        cls.tables = tables(cls.markdown)
        cls.sql = sqlite3.connect(cls.db)

    @classmethod
    def tearDownClass(cls):
        cls.sql.close()
        shutil.rmtree(cls.dir, ignore_errors=True)

    def children(self, run_id):
        with open(os.path.join(self.out, f"children-run-{run_id}.jsonl")) as f:
            return [json.loads(line) for line in f]

    def test_it_writes_the_tables_and_the_figure(self):
        self.assertEqual(self.result.returncode, 0, self.result.stderr)
        for t in ("study-runs", "study-arms", "study-tests-distance", "study-tests-margin"):
            self.assertIn(t, self.tables)
        with open(os.path.join(self.out, "study.png"), "rb") as f:
            self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n")

    def test_every_run_is_a_row_with_its_sql_distance_and_median_margin(self):
        rows = self.tables["study-runs"]
        self.assertEqual(len(rows), RUNS)
        for row in rows:
            run_id = int(row["run_id"])
            cm, = self.sql.execute("SELECT target_cm FROM run_state WHERE run_id = ?", (run_id,)).fetchone()
            self.assertEqual(row["final distance (m)"], f"{cm / 100:.2f}")
            self.assertEqual(row["≥ 2.5 m"], "yes" if cm >= 250 else "no")
            margins = [f - 1.825 for f, in self.sql.execute("SELECT fitness FROM successes WHERE run_id = ?", (run_id,))]
            self.assertEqual(row["successes"], str(len(margins)))
            self.assertEqual(row["median margin"], f"{statistics.median(margins):.4f}" if margins else "n/a")
        self.assertTrue(any(row["successes"] != "0" for row in rows), "the fixture should have successes")

    def test_the_upright_share_counts_the_childrens_first_grips(self):
        for row in self.tables["study-runs"]:
            children = self.children(int(row["run_id"]))
            self.assertEqual(len(children), CHILDREN)
            gripping = [c for c in children if c["first_grip_step"] >= 0]
            self.assertEqual(row["children that grip"], f"{len(gripping)} of {CHILDREN}")
            upright = sum(c["target_tilt_before_grip"] <= 45 for c in gripping)
            self.assertEqual(row["upright before the grip"], f"{upright} of {len(gripping)}" if gripping else "no grip")

    def test_the_distance_tests_are_variant_stats_on_the_sql_pairs(self):
        cm = {}
        for variant, index, c in self.sql.execute("SELECT variant, run_index, target_cm FROM run_state"):
            cm.setdefault(variant, {})[index] = c
        rows = self.tables["study-tests-distance"]
        self.assertEqual([r["arm (against variant 0)"] for r in rows], ["sensor_back", "eqn3"])
        tests = [vs.paired_wilcoxon([cm[0][i] for i in range(4)], [cm[v][i] for i in range(4)]) for v in (1, 2)]
        defined = [t.p for t in tests if t.p is not None]
        adjusted = iter(vs.holm(defined))
        for row, t in zip(rows, tests):
            self.assertEqual(row["n"], str(t.n))
            self.assertEqual(row["p"], "n/a" if t.p is None else f"{t.p:.4g}")
            self.assertEqual(row["Holm p"], "n/a" if t.p is None else f"{next(adjusted):.4g}")

    def test_the_childrens_files_are_reused(self):
        path = os.path.join(self.out, "children-run-0.jsonl")
        before = os.stat(path).st_mtime_ns
        again = study(self.db, self.out)
        self.assertEqual(again.returncode, 0, again.stderr)
        self.assertEqual(os.stat(path).st_mtime_ns, before)
        self.assertNotIn("chainlab children", again.stderr)


class SensitivityStudyRefusalsTest(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="chainlab-sensitivity-study-refusals-")

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)

    def test_unfinished_runs_are_refused(self):
        db = run_campaign(self.dir, "study", CAMPAIGN.format(distances="0.0").replace("per_run = 12000", "per_run = 1000"))
        with sqlite3.connect(db) as c:
            c.execute("UPDATE runs SET status = 'child' WHERE run_id = 0")
        result = study(db, os.path.join(self.dir, "out"))
        self.assertEqual(result.returncode, 2)
        self.assertIn("1 of 12 runs are not done", result.stderr)

    def test_two_trials_are_refused(self):
        db = run_campaign(self.dir, "two", CAMPAIGN.format(distances="0.0, 0.5").replace("per_run = 12000",
                                                                                       "per_run = 1000"))
        result = study(db, os.path.join(self.dir, "out"))
        self.assertEqual(result.returncode, 2)
        self.assertIn("one regime and one trial", result.stderr)

    def test_a_file_that_is_not_a_campaign_is_refused(self):
        path = os.path.join(self.dir, "not.db")
        with open(path, "w") as f:
            f.write("not a database")
        result = study(path, os.path.join(self.dir, "out"))
        self.assertEqual(result.returncode, 2)
        self.assertIn("not.db", result.stderr)


if __name__ == "__main__":
    unittest.main()
