"""Tests of analysis/speculation_speedup.py: the replay of the window rule on hand-made event lists,
and the events read from a real campaign (made with CHAINLAB_BINARY).

  CHAINLAB_BINARY=build/cli/chainlab /usr/bin/python3 -m unittest discover -s tests/analysis -p 'test_speculation_speedup.py' -v
"""

import os
import sqlite3
import subprocess
import sys
import tempfile
import unittest

from analysis_path import ANALYSIS  # noqa: E402  (and analysis/ on sys.path)
import speculation_speedup  # noqa: E402


class Replay(unittest.TestCase):
    def test_without_speculation_every_evaluation_is_a_round(self):
        self.assertEqual(speculation_speedup.replay(12, {0: "void", 5: "void"}, 1), (12, 12))

    def test_segments_end_at_voiding_evaluations_and_waste_the_rest_of_their_round(self):
        # Segments [0], [1..5] (an adoption at 5), [6..9] (an easing at 9), [10..11] (the budget).
        events = {0: "void", 5: "void", 9: "ease"}
        rounds, dispatched = speculation_speedup.replay(12, events, 2)
        self.assertEqual(rounds, 1 + 3 + 2 + 1)
        self.assertEqual(dispatched, 1 + 6 + 4 + 2)  # the adoption's round wastes one; the easing none
        rounds, dispatched = speculation_speedup.replay(12, events, 4)
        self.assertEqual(rounds, 1 + 2 + 1 + 1)
        self.assertEqual(dispatched, 1 + 8 + 4 + 4)

    def test_a_run_without_events_after_its_parent_speeds_up_k_times(self):
        rounds, dispatched = speculation_speedup.replay(1 + 64, {0: "void"}, 8)
        self.assertEqual(rounds, 1 + 8)
        self.assertEqual(dispatched, 65)


@unittest.skipUnless(os.environ.get("CHAINLAB_BINARY"), "set CHAINLAB_BINARY to the built chainlab")
class FromARealCampaign(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.TemporaryDirectory()
        config = os.path.join(cls.dir.name, "one.toml")
        with open(config, "w") as f:
            f.write('[campaign]\nname = "one"\nseed = 1729\nregimes = ["quadruped"]\ninitial_distances = [0.0]\n'
                    'runs_per_trial = 1\n[budget]\nunit = "steps"\nper_run = 20000\n[scaffold]\n'
                    'failure_generations = 15\n')
        cls.db = os.path.join(cls.dir.name, "one.db")
        subprocess.run([os.environ["CHAINLAB_BINARY"], "run", "--db", cls.db, "--config", config, "-j", "2", "-q"],
                       check=True, capture_output=True, timeout=300)

    @classmethod
    def tearDownClass(cls):
        cls.dir.cleanup()

    def test_the_events_are_the_adoptions_successful_reevaluations_and_easings(self):
        conn = speculation_speedup.campaign_db.open_campaign(self.db)
        total, events = speculation_speedup.run_events(conn, 0)
        raw = sqlite3.connect(self.db)
        self.assertEqual(total, raw.execute("SELECT evaluations FROM runs").fetchone()[0])
        adoptions = raw.execute("SELECT count(*) FROM lineage").fetchone()[0]
        easings = raw.execute("SELECT count(*) FROM scaffold_events WHERE kind = 'ease'").fetchone()[0]
        self.assertGreater(easings, 0)
        self.assertEqual(sum(1 for kind in events.values() if kind == "ease"), easings)
        repeated = raw.execute("SELECT count(*) FROM reevaluations WHERE success = 1").fetchone()[0]
        self.assertEqual(sum(1 for kind in events.values() if kind == "void"), adoptions + repeated)

    def test_the_table_prints_every_window(self):
        out = subprocess.run([sys.executable, os.path.join(ANALYSIS, "speculation_speedup.py"),
                              "--db", self.db, "--k", "2,8"], check=True, capture_output=True, text=True).stdout
        self.assertIn("K=2", out)
        self.assertIn("K=8", out)
        self.assertIn("mean over 1 run(s)", out)

    def test_a_missing_database_is_a_clear_error(self):
        r = subprocess.run([sys.executable, os.path.join(ANALYSIS, "speculation_speedup.py"),
                            "--db", os.path.join(self.dir.name, "none.db")], capture_output=True, text=True)
        self.assertEqual(r.returncode, 2)
        self.assertIn("no such file", r.stderr)


if __name__ == "__main__":
    unittest.main()
