#!/usr/bin/python3
"""End-to-end test of what `chainlab report` says when it cannot draw a figure (a campaign without
successes), and of its errors: an --out it cannot write, a file that is not a campaign (standard
library unittest).

  CHAINLAB_BINARY=build/cli/chainlab /usr/bin/python3 -m unittest discover -s tests/analysis -p 'test_report_errors.py' -v

Runs one tiny real campaign (3 runs, a CPU budget of 0.2 s each) with `chainlab run`. Needs Debian's
python3 with numpy, scipy and matplotlib, and CHAINLAB_BINARY (ctest sets it; without it the tests
are skipped, saying so).
"""

import os
import shutil
import sqlite3
import tempfile
import unittest

from report_fixture import PNG_MAGIC, SHARES, report, run_campaign, tables

# One regime, one trial far away, a CPU budget too small for any success (and under 2 hours, so
# Fig. 4 uses 18ths of it).
NO_SUCCESS = """
[campaign]
name = "report-no-success"
seed = 6
regimes = ["hexapod"]
initial_distances = [3.0]
runs_per_trial = 3
[budget]
unit = "cpu_seconds"
per_run = 0.2
"""


class ReportOfACampaignWithoutSuccesses(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="chainlab-report-test-")
        cls.db = run_campaign(cls.dir, "none", NO_SUCCESS)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir, ignore_errors=True)

    def test_the_report_says_what_it_cannot_draw(self):
        with sqlite3.connect(self.db) as sql:
            self.assertEqual(sql.execute("SELECT count(*) FROM successes").fetchone()[0], 0)
        out = os.path.join(self.dir, "report")
        os.makedirs(out)
        with open(os.path.join(out, "fig1.png"), "wb") as f:  # an earlier report's figure
            f.write(PNG_MAGIC)
        result = report(self.db, out)
        self.assertEqual(result.returncode, 0, result.stderr)
        with open(os.path.join(out, "report.md")) as f:
            markdown = f.read()
        self.assertIn("no successes yet", markdown)
        self.assertIn("Only one trial: no test of trial 1 against the others", markdown)
        self.assertIn("Regime II (hexapod)", markdown)  # the paper's numbering, whatever the campaign's order
        self.assertIn("this campaign having no quadruped trial at d = 0.0 m", markdown)
        self.assertIn("lacks regime 'quadruped'", markdown)
        self.assertIn("the trials at 0.0, 0.5, 1.0, 1.5, 2.0, 2.5 m", markdown)
        self.assertIn("The budget is in CPU seconds, under 2 hours", markdown)
        (row,) = tables(markdown)["fig4-regime-0"]
        self.assertEqual(len(row), 4 + SHARES + 1)
        self.assertTrue(all(cell.startswith("3.0000 ± ") for cell in row[4:]), row)
        self.assertTrue(row[-1].startswith("3.0000 ± "), row)
        self.assertTrue(os.path.exists(os.path.join(out, "fig4.png")))
        self.assertTrue(os.path.exists(os.path.join(out, "fig3ab.png")))
        self.assertFalse(os.path.exists(os.path.join(out, "fig1.png")))
        self.assertFalse(os.path.exists(os.path.join(out, "fig3-sensors.png")))


    def test_unwritable_out_is_a_clear_error(self):
        db = self.db
        with tempfile.TemporaryDirectory() as d:
            blocker = os.path.join(d, "a-file")
            with open(blocker, "w") as f:
                f.write("x")
            result = report(db, os.path.join(blocker, "out"))
            self.assertEqual(result.returncode, 2, result.stderr)
            self.assertIn("a-file", result.stderr)

    def test_a_path_with_uri_characters_is_opened_read_only(self):
        db = self.db
        with tempfile.TemporaryDirectory() as d:
            odd = os.path.join(d, "odd#name?x=1%.db")
            shutil.copy(db, odd)
            result = report(odd, os.path.join(d, "out"))
            self.assertEqual(result.returncode, 0, result.stderr)
            # Nothing was made under a name cut at '#' or '?' (SQLite's own -wal/-shm files aside).
            self.assertEqual([n for n in os.listdir(d) if not n.startswith(os.path.basename(odd))], ["out"])


class ReportRefusesWhatIsNotACampaign(unittest.TestCase):
    def test_foreign_and_corrupt_files(self):
        with tempfile.TemporaryDirectory() as d:
            foreign = os.path.join(d, "foreign.db")
            with sqlite3.connect(foreign) as sql:
                sql.execute("CREATE TABLE t (x)")
            garbage = os.path.join(d, "garbage.db")
            with open(garbage, "wb") as f:
                f.write(os.urandom(4096))
            for path, words in ((foreign, "another application"), (garbage, "not an SQLite database"),
                                (os.path.join(d, "missing.db"), "no such file")):
                result = report(path, os.path.join(d, "out"))
                self.assertEqual(result.returncode, 2, path)
                self.assertIn(path, result.stderr)
                self.assertIn(words, result.stderr)
            self.assertFalse(os.path.exists(os.path.join(d, "out", "report.md")))


if __name__ == "__main__":
    unittest.main()
