#!/usr/bin/python3
"""analysis/campaign_db.py's reading of store/fig4.sql's views and its trial numbers, on databases
made here with the schema of store/schema.cc (standard library unittest; no chainlab needed).

  /usr/bin/python3 -m unittest discover -s tests/analysis -p 'test_campaign_db.py' -v
"""

import math
import os
import random
import re
import shutil
import sqlite3
import tempfile
import unittest

from analysis_path import ROOT  # (and analysis/ on sys.path)
import campaign_db  # noqa: E402
from report_fixture import mean_se_formula  # noqa: E402


# What store/fig4.sql reads: the schema of version 1 (the campaign, runs and scaffold_events tables
# and the two run_performance_* views have not changed since), read from store/schema.cc's
# kSchemaV1 so that the schema is written once.
def schema_v1_ddl():
    source = os.path.join(ROOT, "store", "schema.cc")
    with open(source, encoding="utf-8") as f:
        match = re.search(r'kSchemaV1 = R"sql\((.*?)\)sql"', f.read(), re.S)
    if match is None:
        raise AssertionError(f"{source}: no kSchemaV1 raw string")
    return match.group(1)


FIG4_DDL = schema_v1_ddl()


class Fig4OfAHandMadeDatabase(unittest.TestCase):
    """campaign_db's fig4_* functions (store/fig4.sql's views) against the rules written out here:
    the best 30 % rounded half up, at least one, ties by run id; a run counts at a point once it has
    spent that much, with its target distance after the last harden at or under that spend."""

    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="chainlab-fig4-test-")

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)

    def database(self, unit, budget, runs, hardens=(), successes=()):
        """A database with `runs` (regime, trial, initial distance, target distance, status, steps
        spent, CPU s spent; run ids in order), `hardens` (run id, steps spent, CPU s spent, distance
        after) and `successes` (run id, target distance), opened read-only."""
        path = os.path.join(self.dir, f"fig4-{len(os.listdir(self.dir))}.db")
        with sqlite3.connect(path) as sql:
            sql.executescript(FIG4_DDL)
            sql.execute("INSERT INTO campaign VALUES (1, 'fig4-test', '', 1, ?, ?, ?, '', '', 1, '')",
                        (unit, budget, len(runs)))
            for run_id, (regime, trial, d0, distance, status, steps, cpu) in enumerate(runs):
                sql.execute("INSERT INTO runs VALUES (?, ?, 'quadruped', ?, ?, 0, 0, ?, NULL, 0, ?, 100, 0, 0, 0, "
                            "?, ?, 0, 0, 0, '', 0)", (run_id, regime, trial, d0, status, distance, steps, cpu))
            for seq, (run_id, steps, cpu, after) in enumerate(hardens):
                sql.execute("INSERT INTO scaffold_events VALUES (?, ?, 'harden', 0, 0, ?, 100, 100, 0, ?, ?)",
                            (run_id, seq, after, steps, cpu))
            for seq, (run_id, distance) in enumerate(successes):
                sql.execute("INSERT INTO successes VALUES (?, ?, ?, 0, 100, 2.0, 50, 0, 0.0, x'00')",
                            (run_id, seq, distance))
        conn = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
        self.addCleanup(conn.close)
        return conn

    def test_the_best_runs_are_30_percent_rounded_half_up_ties_by_run_id(self):
        runs = []
        for trial, n in enumerate(range(1, 8)):  # groups of 1 .. 7 runs, distances falling, two ties
            runs += [(0, trial, 0.0, [0.5, 0.7, 0.7, 0.2, 0.9, 0.1, 0.3][k], "done", 10, 1.0) for k in range(n)]
        conn = self.database("steps", 1800, runs)
        best = campaign_db.fig4_best_runs(conn)
        cells = campaign_db.fig4_cells(conn)
        first = 0
        for trial, n in enumerate(range(1, 8)):
            ids = list(range(first, first + n))
            first += n
            k = max(1, math.floor(0.3 * n + 0.5))
            expected = sorted(ids, key=lambda r: (-runs[r][3], r))[:k]
            self.assertEqual([r["run_id"] for r in best[(0, trial)]], expected, n)
            self.assertEqual([r["target_distance"] for r in best[(0, trial)]], [runs[r][3] for r in expected])
            self.assertEqual({(c["runs"], c["best_runs"]) for c in cells[(0, trial)]}, {(n, k)})
        self.assertEqual([len(best[(0, t)]) for t in range(7)], [1, 1, 1, 1, 2, 2, 2])
        self.assertEqual([r["run_id"] for r in best[(0, 6)]], [25, 22])  # 0.9, then the lower of the 0.7s

    def test_cells_of_a_step_budget_equal_the_rule(self):
        # Budget 1800 steps: share k is k * 100 steps. Group (0, 0): runs 0 and 1 are the best 2 of 5;
        # run 1 stopped at 1000 steps. Group (0, 1): run 5 alone, stopped at 50 steps.
        runs = [(0, 0, 1.0, 1.05, "done", 1800, 9.0), (0, 0, 1.0, 1.04, "running", 1000, 5.0),
                (0, 0, 1.0, 1.0, "done", 1800, 9.0), (0, 0, 1.0, 1.01, "done", 1800, 9.0),
                (0, 0, 1.0, 1.0, "done", 1800, 9.0), (0, 1, 2.0, 2.0, "running", 50, 0.1)]
        hardens = [(0, 150, 1.0, 1.01), (1, 300, 2.0, 1.02), (3, 400, 2.0, 1.01), (1, 900, 4.0, 1.04),
                   (0, 950, 5.0, 1.03), (0, 1750, 8.0, 1.05)]
        conn = self.database("steps", 1800, runs, hardens)
        layout = campaign_db.fig4_layout(conn)
        self.assertEqual((layout["best_fraction"], layout["hourly"], layout["points"]), (0.3, False, 18))
        self.assertEqual(layout["labels"], [f"{k}/18" for k in range(18)] + ["end"])
        cells = campaign_db.fig4_cells(conn)

        def value(run_id, steps):
            after = [a for r, s, _, a in hardens if r == run_id and s <= steps]
            return after[-1] if after else runs[run_id][2]

        for k in range(18):
            values = [value(r, k * 100) for r in (0, 1) if k * 100 <= runs[r][5]]
            cell = cells[(0, 0)][k]
            self.assertEqual((cell["label"], cell["n"], cell["not_done"]), (f"{k}/18", len(values), 0))
            mean, se = mean_se_formula(values)
            self.assertAlmostEqual(cell["mean"], mean, places=12)
            if math.isnan(se):
                self.assertTrue(math.isnan(cell["se"]), (k, cell))
            else:
                self.assertAlmostEqual(cell["se"], se, places=12)
            lone = cells[(0, 1)][k]
            self.assertEqual(lone["n"], 1 if k == 0 else 0)
            self.assertTrue(math.isnan(lone["se"]))
            if k == 0:
                self.assertEqual(lone["mean"], 2.0)
            else:
                self.assertTrue(math.isnan(lone["mean"]), (k, lone))
        end = cells[(0, 0)][18]
        self.assertEqual((end["label"], end["n"], end["not_done"]), ("end", 2, 1))
        self.assertAlmostEqual(end["mean"], (1.05 + 1.04) / 2, places=12)
        self.assertAlmostEqual(end["se"], mean_se_formula([1.05, 1.04])[1], places=12)
        self.assertEqual((cells[(0, 1)][18]["n"], cells[(0, 1)][18]["mean"], cells[(0, 1)][18]["not_done"]),
                         (1, 2.0, 1))
        self.assertNotIn((0, 2), cells)  # no runs, no cells

    def test_hourly_points_of_a_cpu_budget_of_2_hours_or_more(self):
        runs = [(0, 0, 0.0, 0.03, "done", 100, 3.5 * 3600), (0, 0, 0.0, 0.02, "done", 100, 1.5 * 3600)] + [
            (0, 0, 0.0, 0.0, "done", 100, 3.5 * 3600)] * 3
        hardens = [(0, 10, 1800.0, 0.01), (1, 20, 3600.0, 0.02), (0, 30, 7300.0, 0.03)]
        conn = self.database("cpu_seconds", 3.5 * 3600, runs, hardens)
        layout = campaign_db.fig4_layout(conn)
        self.assertEqual((layout["hourly"], layout["points"]), (True, 4))
        self.assertEqual(layout["labels"], ["start", "1 h", "2 h", "3 h", "end"])
        cells = campaign_db.fig4_cells(conn)[(0, 0)]
        # Best runs: 0 (0.03) and 1 (0.02); run 1 spent 1.5 h, so it counts at the start and 1 h only.
        self.assertEqual([c["n"] for c in cells], [2, 2, 1, 1, 2])
        for got, want in zip([c["mean"] for c in cells], [0.0, (0.01 + 0.02) / 2, 0.01, 0.03, 0.025]):
            self.assertAlmostEqual(got, want, places=12)
        for budget, hourly in ((7200.0, True), (7199.5, False)):
            conn = self.database("cpu_seconds", budget, runs)
            layout = campaign_db.fig4_layout(conn)
            self.assertEqual(layout["hourly"], hourly, budget)
            self.assertEqual(layout["labels"], ["start", "1 h", "end"] if hourly else
                             [f"{k}/18" for k in range(18)] + ["end"])

    def test_paper_sized_groups_sum_in_rank_order_bit_for_bit(self):
        """100 runs per group (30 best), many hardens: every cell equals, to the bit, the rule
        written out in Python: sums over the best runs best first, mean = sum / n, se =
        sqrt(squares / (n - 1) / n), as the dashboard's C++ computed it before the views."""
        rnd = random.Random(2008)
        for unit, budget in (("steps", 1800000.0), ("cpu_seconds", 18 * 3600.0), ("cpu_seconds", 5000.0)):
            runs, hardens = [], []
            for trial in range(2):
                for _ in range(100):
                    steps = rnd.randint(0, int(budget * 1.1)) if unit == "steps" else 1000
                    cpu = rnd.uniform(0, budget * 1.1) if unit == "cpu_seconds" else 1.0
                    d, own = 0.5 * trial, []
                    for _ in range(rnd.randint(0, 40)):
                        d = round(d + 0.01, 10) + rnd.choice([0.0, 1e-15, -1e-15])
                        own.append((len(runs), rnd.randint(0, steps), rnd.uniform(0, cpu), d))
                    own.sort(key=lambda h: h[1] if unit == "steps" else h[2])
                    hardens += own
                    runs.append((0, trial, 0.5 * trial, own[-1][3] if own else 0.5 * trial, "done", steps, cpu))
            conn = self.database(unit, budget, runs, hardens)
            layout = campaign_db.fig4_layout(conn)
            cells = campaign_db.fig4_cells(conn)
            for trial in range(2):
                group = sorted((run_id for run_id, r in enumerate(runs) if r[1] == trial),
                               key=lambda run_id: (-runs[run_id][3], run_id))[:30]
                for point, cell in enumerate(cells[(0, trial)]):
                    values = []
                    for run_id in group:
                        r = runs[run_id]
                        limit = point * 3600.0 if layout["hourly"] else point * budget / 18
                        spent = r[6] if unit == "cpu_seconds" else float(r[5])
                        if point == layout["points"]:
                            values.append(r[3])
                        elif (r[6] >= limit if layout["hourly"] else limit <= spent + 1e-9):
                            at = [h[3] for h in hardens if h[0] == run_id and (h[2] if unit == "cpu_seconds"
                                                                               else float(h[1])) <= limit]
                            values.append(at[-1] if at else r[2])
                    self.assertEqual(cell["n"], len(values), (unit, trial, point))
                    if not values:
                        continue
                    # P, and G: each value minus the trial's initial distance, summed the same way.
                    for key, numbers in (("", values), ("gained_", [v - 0.5 * trial for v in values])):
                        total = 0.0
                        for v in numbers:
                            total += v
                        mean = total / len(numbers)
                        self.assertEqual(cell[key + "mean"], mean, (unit, trial, point, key))
                        if len(numbers) > 1:
                            squares = 0.0
                            for v in numbers:
                                squares += (v - mean) * (v - mean)
                            self.assertEqual(cell[key + "se"], math.sqrt(squares / (len(numbers) - 1) / len(numbers)),
                                             (unit, trial, point, key))

    def test_the_views_need_their_sql_file(self):
        conn = self.database("steps", 1800, [(0, 0, 0.0, 0.0, "done", 10, 1.0)])
        campaign_db.create_fig4_views(conn)  # read-only: TEMP views only
        campaign_db.create_fig4_views(conn)  # again: replaced
        self.assertEqual(campaign_db.fig4_best_runs(conn), {(0, 0): [{"run_id": 0, "target_distance": 0.0,
                                                                       "gained": 0.0, "initial_distance": 0.0,
                                                                       "status": "done"}]})
        missing = os.path.join(self.dir, "store", "fig4.sql")
        with self.assertRaises(campaign_db.CampaignDbError) as raised:
            campaign_db.create_fig4_views(conn, missing)
        self.assertIn(missing, str(raised.exception))
        self.assertTrue(os.path.isfile(campaign_db.FIG4_SQL), campaign_db.FIG4_SQL)


    def test_measures_of_every_run_and_groups_by_distance(self):
        """fig4_ranked_runs and fig4_groups (P, G and S3 per run) and the order campaign_db lists
        groups in, against the rules written out here."""
        # Trial 0 at d = 1.0 m and trial 1 at d = 0.0 m (a config listing them out of order), 4 runs
        # each. Successes: at 3.0 m as a sum of steps (2.9999999999999996: 300 cm, S3), at 2.994 m
        # (299 cm: not), at 3.004 m (300 cm) twice, at 0.5 m.
        summed = 0.0
        for _ in range(300):
            summed += 0.01
        self.assertNotEqual(summed, 3.0)
        runs = [(0, 0, 1.0, 3.01, "done", 10, 1.0), (0, 0, 1.0, 1.2, "child", 5, 1.0),
                (0, 0, 1.0, 3.0, "done", 10, 1.0), (0, 0, 1.0, 1.0, "done", 10, 1.0),
                (0, 1, 0.0, 0.51, "done", 10, 1.0), (0, 1, 0.0, 3.005, "done", 10, 1.0),
                (0, 1, 0.0, 0.0, "done", 10, 1.0), (0, 1, 0.0, 0.2, "done", 10, 1.0)]
        successes = [(0, summed), (1, 1.19), (2, 2.994), (5, 3.004), (5, 3.004), (4, 0.5)]
        conn = self.database("steps", 1800, runs, successes=successes)
        ranked = campaign_db.fig4_ranked_runs(conn)
        self.assertEqual(list(ranked), [(0, 1), (0, 0)])  # by distance: trial 1 (d = 0.0) first
        far_cm = campaign_db.fig4_layout(conn)["far_target_cm"]
        self.assertEqual(far_cm, 300)
        for (regime, trial), group in ranked.items():
            ids = [i for i, r in enumerate(runs) if r[1] == trial]
            order = sorted(ids, key=lambda i: (-runs[i][3], i))
            self.assertEqual([r["run_id"] for r in group], order)
            self.assertEqual([r["rank"] for r in group], [1, 2, 3, 4])
            self.assertEqual([r["best"] for r in group], [True, False, False, False])  # 30 % of 4: 1
            for r in group:
                d0, distance = runs[r["run_id"]][2], runs[r["run_id"]][3]
                self.assertEqual((r["initial_distance"], r["target_distance"], r["gained"]), (d0, distance, distance - d0))
                self.assertEqual(r["target_cm"], math.floor(distance * 100 + 0.5))
                self.assertEqual(r["gained_cm"], math.floor(distance * 100 + 0.5) - math.floor(d0 * 100 + 0.5))
                far = [d for i, d in successes if i == r["run_id"] and math.floor(d * 100 + 0.5) >= far_cm]
                self.assertEqual((r["far_success"], r["far_successes"]), (bool(far), len(far)), r)
        self.assertEqual([r["far_successes"] for r in ranked[(0, 0)]], [1, 0, 0, 0])  # 3.0 m summed: 300 cm
        self.assertEqual([r["far_successes"] for r in ranked[(0, 1)]], [2, 0, 0, 0])
        groups = conn.execute("SELECT regime, trial, initial_distance, runs, best_runs, not_done, far_runs "
                              "FROM fig4_groups ORDER BY trial").fetchall()
        self.assertEqual(groups, [(0, 0, 1.0, 4, 1, 0, 1), (0, 1, 0.0, 4, 1, 0, 1)])
        # The other readers list the groups in the same order, and G's cells are P's minus d.
        self.assertEqual(list(campaign_db.fig4_cells(conn)), [(0, 1), (0, 0)])
        self.assertEqual(list(campaign_db.fig4_best_runs(conn)), [(0, 1), (0, 0)])
        for (regime, trial), cells in campaign_db.fig4_cells(conn).items():
            d0 = runs[ranked[(regime, trial)][0]["run_id"]][2]
            self.assertEqual(cells[-1]["initial_distance"], d0)
            self.assertEqual(cells[-1]["gained_mean"], ranked[(regime, trial)][0]["target_distance"] - d0)
            self.assertTrue(math.isnan(cells[-1]["gained_se"]))  # one best run


class TrialOrder(unittest.TestCase):
    """campaign_db.trial_order: by distance, whatever the config's order (campaign_config.h TrialOrder)."""

    def test_trials_are_listed_by_distance(self):
        self.assertEqual(campaign_db.trial_order([0.0, 3.0, 1.0, 2.0]), [0, 2, 3, 1])
        self.assertEqual(campaign_db.trial_order([1.0, 0.0]), [1, 0])
        self.assertEqual(campaign_db.trial_order([0.0, 0.5]), [0, 1])
        self.assertEqual(campaign_db.trial_order([]), [])
        self.assertEqual(campaign_db.trial_numbers([0.0, 3.0, 1.0, 2.0]), [1, 7, 3, 5])  # numbers stay


class TrialNumbers(unittest.TestCase):
    """campaign_db.trial_numbers: the paper's numbers where every distance is one of its seven."""

    def test_the_papers_distances_get_the_papers_numbers(self):
        self.assertEqual(campaign_db.trial_numbers([0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0]), [1, 2, 3, 4, 5, 6, 7])
        self.assertEqual(campaign_db.trial_numbers([0.0, 1.0, 2.0, 3.0]), [1, 3, 5, 7])
        self.assertEqual(campaign_db.trial_numbers([3.0]), [7])

    def test_any_other_distance_numbers_them_in_order(self):
        self.assertEqual(campaign_db.trial_numbers([0.0, 0.25]), [1, 2])
        self.assertEqual(campaign_db.trial_numbers([1.0, 3.5]), [1, 2])


if __name__ == "__main__":
    unittest.main()
