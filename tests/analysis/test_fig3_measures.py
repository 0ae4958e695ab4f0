#!/usr/bin/python3
"""science/fig3/fig3_measures.py, Fig. 3's numbers in the paper's form: the claw-swing count and the
lift-offs on hand-made series, the mutations between marks under both readings on a hand-made
lineage (against campaign_stats, the report's own count), and its refusals. No campaign is run (the
replays it makes are the report's, tested in test_report.py).

  /usr/bin/python3 -m unittest discover -s tests/analysis -p 'test_fig3_measures.py' -v
"""

import os
import sqlite3
import sys
import tempfile
import unittest

import analysis_path  # noqa: F401  (puts analysis/ on sys.path)
import campaign_stats  # noqa: E402

sys.path.insert(0, os.path.join(analysis_path.ROOT, "science", "fig3"))
import fig3_measures as fm  # noqa: E402


class ClawSwings(unittest.TestCase):
    def test_one_lift_from_horizontal_is_one_swing(self):
        self.assertEqual(fm.claw_swings([0.0, 0.1, 0.3, 0.6, 0.9, 0.95]), 1)

    def test_each_rise_past_the_high_level_after_the_low_one_counts(self):
        cycle = [0.0, 0.3, 0.8, 0.9, 0.4, 0.1]
        self.assertEqual(fm.claw_swings(cycle * 4 + [0.0, 0.9]), 5)

    def test_a_wobble_that_does_not_go_back_below_the_low_level_is_not_a_swing(self):
        # Up once, then between 0.3 and 0.9 (never below 0.25): one swing only.
        self.assertEqual(fm.claw_swings([0.0, 0.9, 0.3, 0.9, 0.3, 0.9]), 1)

    def test_a_claw_that_starts_up_and_stays_up_has_none(self):
        self.assertEqual(fm.claw_swings([0.9, 0.8, 0.95, 0.9]), 0)


class LiftOffs(unittest.TestCase):
    def test_count_transitions_from_the_ground_summed_over_feet(self):
        feet = [("front_left", [1, 1, 0, 0, 1, 0]), ("back_right", [0, 1, 0, 1, 1, 1])]
        self.assertEqual(fm.lift_offs(feet), 2 + 1)


def entry(ordinal, generation, replaced, steps):
    return {"ordinal": ordinal, "generation": generation, "replaced": replaced, "steps_spent": steps}


# Adopted parents: the initial one (ordinal 0, counts none), then children adopted at these
# generations with these genes replaced.
LINEAGE = [entry(0, 0, 209, 0), entry(1, 3, 12, 300), entry(2, 7, 9, 700), entry(3, 20, 8, 2000),
           entry(4, 21, 11, 2100), entry(5, 40, 10, 4000)]
SUCCESSES = [{"seq": 0, "target_distance": 0.0, "generation": 3, "steps_spent": 300},
             {"seq": 1, "target_distance": 0.2, "generation": 7, "steps_spent": 700},
             {"seq": 2, "target_distance": 0.4, "generation": 21, "steps_spent": 2100},
             {"seq": 3, "target_distance": 0.6, "generation": 40, "steps_spent": 4000}]


class Mutations(unittest.TestCase):
    def setUp(self):
        self.marks = campaign_stats.marked_successes(SUCCESSES, 0.0)
        self.rows = fm.mark_rows(LINEAGE, self.marks, 10.0)

    def test_adopted_is_the_reports_count_and_tried_is_generations_times_the_expected_replacements(self):
        self.assertEqual([r[1] for r in self.rows], [12, 21, 40, 50])
        for (s, adopted, _, _) in self.rows:
            self.assertEqual(adopted, campaign_stats.cumulative_mutations(LINEAGE, s["steps_spent"]))
        self.assertEqual([r[2] for r in self.rows], [None, 9, 19, 10])
        self.assertEqual([r[3] for r in self.rows], [None, 40.0, 140.0, 190.0])

    def test_per_step_up_to_a_distance_and_over_all(self):
        upto = fm.per_step(self.rows, 0.4)
        self.assertEqual((upto["steps"], upto["adopted"], upto["adopted_mean"], upto["adopted_median"],
                          upto["tried_mean"]), (2, [9, 19], 14, 14, 90))
        every = fm.per_step(self.rows)
        self.assertEqual((every["steps"], every["adopted_median"], every["tried_mean"]), (3, 10, 370 / 3))
        self.assertIsNone(fm.per_step(self.rows[:1]))


class Refusals(unittest.TestCase):
    def test_a_file_that_is_not_a_campaign_exits_2(self):
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "other.db")
            conn = sqlite3.connect(path)
            conn.execute("CREATE TABLE t (x)")
            conn.commit()
            conn.close()
            self.assertEqual(fm.main(["--db", path, "--run", "0"]), 2)
            self.assertEqual(fm.main(["--db", os.path.join(tmp, "missing.db"), "--run", "0"]), 2)


if __name__ == "__main__":
    unittest.main()
