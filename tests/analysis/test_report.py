#!/usr/bin/python3
"""End-to-end test of `chainlab report` and `chainlab replay` on a small real campaign (standard
library unittest).

  CHAINLAB_BINARY=build/cli/chainlab /usr/bin/python3 -m unittest discover -s tests/analysis -p 'test_report.py' -v

Runs a small real campaign with `chainlab run` (master and two local workers), writes its report,
and checks every number in the report's tables against the same quantity computed here by direct
SQL on the database (and, for the tests, by Welch's formula written out here, an enumeration of the
Mann–Whitney test's permutations and scipy's Fisher test). Its config lists its trials out of distance
order (0.5 m, then 0.0 m: the paper's trials 2 and 1), and the report lists them by distance. Needs Debian's
python3 with numpy, scipy and matplotlib, and CHAINLAB_BINARY (ctest sets it; without it the tests
are skipped, saying so). What the report says when it cannot draw or read: test_report_errors.py;
campaign_db's reading of Fig. 4's views on hand-made databases: test_campaign_db.py.
"""

import itertools
import math
import os
import shutil
import sqlite3
import subprocess
import unittest

from scipy import stats

from report_fixture import (PNG_MAGIC, SHARES, chainlab, close_report, mean_se_formula, open_report,
                            parse_mean_se, report, run_campaign, tables)

# Both regimes, two trials, 7 runs each (so the best 30 % is 2 runs, and the t-test is defined);
# trial 1 reaches beyond 0.2 m within the budget (two marked successes). The trials are listed out of
# distance order: trial 2 (d = 0.5 m) is the config's first, trial 1 (d = 0.0 m) its second.
CAMPAIGN = """
[campaign]
name = "report-test"
seed = 5
regimes = ["quadruped", "hexapod"]
initial_distances = [0.5, 0.0]
runs_per_trial = 7
[budget]
unit = "steps"
per_run = 14000
"""



def welch_formula(a, b):
    """Welch's t and two-sided p (Welch-Satterthwaite degrees of freedom), written out."""
    from scipy.stats import t as student_t
    ma, va = sum(a) / len(a), sum((x - sum(a) / len(a)) ** 2 for x in a) / (len(a) - 1)
    mb, vb = sum(b) / len(b), sum((x - sum(b) / len(b)) ** 2 for x in b) / (len(b) - 1)
    se2 = va / len(a) + vb / len(b)
    t = (ma - mb) / math.sqrt(se2)
    df = se2 ** 2 / ((va / len(a)) ** 2 / (len(a) - 1) + (vb / len(b)) ** 2 / (len(b) - 1))
    return t, 2 * student_t.sf(abs(t), df)


def welch_interval(a, b):
    """The difference of the means and its 95 % Welch interval, written out."""
    from scipy.stats import t as student_t
    ma, va = sum(a) / len(a), sum((x - sum(a) / len(a)) ** 2 for x in a) / (len(a) - 1)
    mb, vb = sum(b) / len(b), sum((x - sum(b) / len(b)) ** 2 for x in b) / (len(b) - 1)
    se2 = va / len(a) + vb / len(b)
    df = se2 ** 2 / ((va / len(a)) ** 2 / (len(a) - 1) + (vb / len(b)) ** 2 / (len(b) - 1))
    half = student_t.ppf(0.975, df) * math.sqrt(se2)
    return ma - mb, ma - mb - half, ma - mb + half


def holm_written_out(pvalues):
    """Holm's step-down adjustment: the k-th smallest p times (m - k + 1), made non-decreasing, at most 1."""
    order = sorted(range(len(pvalues)), key=lambda i: pvalues[i])
    adjusted, running = [0.0] * len(pvalues), 0.0
    for k, i in enumerate(order):
        running = max(running, min(1.0, (len(pvalues) - k) * pvalues[i]))
        adjusted[i] = running
    return adjusted


def permutation_p(a, b):
    """The two-sided p of a's mid-rank sum over every assignment of the pooled values to a sample of
    len(a) (twice the smaller tail, at most 1), enumerated."""
    pooled = list(a) + list(b)
    ranks = stats.rankdata(pooled)
    observed = sum(ranks[:len(a)])
    sums = [sum(ranks[i] for i in chosen) for chosen in itertools.combinations(range(len(pooled)), len(a))]
    low = sum(1 for x in sums if x <= observed + 1e-9) / len(sums)
    high = sum(1 for x in sums if x >= observed - 1e-9) / len(sums)
    return min(1.0, 2 * min(low, high))



class ReportOfASmallCampaign(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        open_report(cls, "chainlab-report-test-", lambda d: run_campaign(d, "small", CAMPAIGN))

    @classmethod
    def tearDownClass(cls):
        close_report(cls)

    def q(self, query, *args):
        return self.sql.execute(query, args).fetchall()

    def position(self, number):
        """The config's position (0-based) of the trial the report numbers `number` (the paper's: trial
        k at d = 0.5 (k - 1) m)."""
        (trial,) = self.q("SELECT DISTINCT trial FROM runs WHERE initial_distance = ?", 0.5 * (number - 1))[0]
        return trial

    def test_trials_are_listed_by_distance_not_in_the_configs_order(self):
        self.assertEqual(self.q("SELECT DISTINCT trial, initial_distance FROM runs ORDER BY trial"), [(0, 0.5), (1, 0.0)])
        self.assertEqual([(r[0], r[1], r[2]) for r in self.tables["trials"]],
                         [("regime I (quadruped)", "1", "0.00"), ("regime I (quadruped)", "2", "0.50"),
                          ("regime II (hexapod)", "1", "0.00"), ("regime II (hexapod)", "2", "0.50")])
        for regime in (0, 1):
            for table in ("fig4-regime", "fig4-gained-regime", "far-regime"):
                self.assertEqual([r[:2] for r in self.tables[f"{table}-{regime}"]], [["1", "0.00"], ["2", "0.50"]])
            self.assertEqual([r[0] for r in self.tables[f"welch-regime-{regime}"]], ["1 vs 2", "1 vs 2"])

    def test_the_report_runs_and_writes_every_figure(self):
        self.assertEqual(self.result.returncode, 0, self.result.stderr)
        for name in ("fig4.png", "fig3ab.png", "fig3-sensors.png", "gait.png", "fig1.png"):
            path = os.path.join(self.out, name)
            with open(path, "rb") as f:
                self.assertEqual(f.read(8), PNG_MAGIC, name)
            self.assertGreater(os.path.getsize(path), 10000, name)
            self.assertIn(f"]({name})", self.markdown)
        # Without variants: nothing to compare, and no figure of a variant.
        self.assertNotIn("## Variants compared", self.markdown)
        self.assertEqual([n for n in os.listdir(self.out) if "variant" in n or n == "comparison.png"], [])

    def test_campaign_tables_equal_sql(self):
        (row,) = self.tables["campaign"]
        runs, evaluations, steps, successes = self.q(
            "SELECT count(*), sum(evaluations), sum(steps_spent), sum(successes) FROM runs")[0]
        self.assertEqual(int(row[3]), runs)
        self.assertEqual(int(row[5]), evaluations)
        self.assertEqual(int(row[7]), steps)
        self.assertEqual(int(row[8]), successes)
        self.assertEqual(int(row[4]), self.q("SELECT count(*) FROM runs WHERE status = 'done'")[0][0])
        confirmed, self_confirmed, unconfirmed = self.q(
            "SELECT sum(results_verified), sum(results_self_confirmed), sum(results_unconfirmed) FROM workers")[0]
        self.assertEqual([int(row[10]), int(row[11]), int(row[12])], [confirmed, self_confirmed, unconfirmed])
        self.assertGreater(self_confirmed + unconfirmed, 0, "the test campaign's verification counts are all 0")
        trials = self.tables["trials"]
        self.assertEqual(len(trials), 4)
        for cells in trials:
            regime = 0 if cells[0] == "regime I (quadruped)" else 1  # the campaign lists the quadruped first
            trial = self.position(int(cells[1]))
            n, ev, st, su, furthest = self.q(
                "SELECT count(*), sum(evaluations), sum(steps_spent), sum(successes), max(target_distance) "
                "FROM runs WHERE regime = ? AND trial = ?", regime, trial)[0]
            self.assertEqual([int(cells[3]), int(cells[5]), int(cells[7]), int(cells[8])], [n, ev, st, su], cells)
            self.assertAlmostEqual(float(cells[9]), furthest, places=2)
            ever, mean_gain, best_gain = self.q(
                "SELECT sum(successes > 0), avg(target_distance - initial_distance), "
                "max(target_distance - initial_distance) FROM runs WHERE regime = ? AND trial = ?", regime, trial)[0]
            self.assertEqual(int(cells[10]), ever, cells)
            self.assertAlmostEqual(float(cells[11]), mean_gain, places=2)
            self.assertAlmostEqual(float(cells[12]), best_gain, places=2)
        self.assertGreater(successes, 0, "the test campaign should have successes")

    def best(self, regime, trial):
        n = self.q("SELECT count(*) FROM runs WHERE regime = ? AND trial = ?", regime, trial)[0][0]
        k = max(1, math.floor(0.3 * n + 0.5))
        return [r[0] for r in self.q("SELECT run_id FROM runs WHERE regime = ? AND trial = ? "
                                     "ORDER BY target_distance DESC, run_id LIMIT ?", regime, trial, k)]

    def performance_at_share(self, run_id, share):
        """From the successes (each moved the target one harden_distance further), not through the
        scaffold events the report's view reads."""
        budget = self.q("SELECT budget_per_run FROM campaign")[0][0]
        initial, = self.q("SELECT initial_distance FROM runs WHERE run_id = ?", run_id)[0]
        successes = self.q("SELECT count(*) FROM successes WHERE run_id = ? AND steps_spent <= ?", run_id,
                           share * budget / SHARES)[0][0]
        return initial + 0.01 * successes

    def test_fig4_means_and_errors_equal_sql(self):
        # P (the target distance) in fig4-regime-G, G (the distance gained: P minus d) in fig4-gained-regime-G.
        for regime in (0, 1):
            for table, gained in (("fig4-regime", False), ("fig4-gained-regime", True)):
                rows = self.tables[f"{table}-{regime}"]
                self.assertEqual(len(rows), 2)
                for cells in rows:
                    trial = self.position(int(cells[0]))
                    d0 = float(cells[1]) if gained else 0.0
                    best = self.best(regime, trial)
                    self.assertEqual(len(best), 2)
                    self.assertEqual(cells[3].split(), [str(r) for r in best])
                    self.assertEqual(len(cells), 4 + SHARES + 1)  # shares 0..17, then the end
                    for share in range(SHARES):
                        mean, se = mean_se_formula([self.performance_at_share(r, share) - d0 for r in best])
                        got_mean, got_se = parse_mean_se(cells[4 + share])
                        self.assertAlmostEqual(got_mean, mean, places=4, msg=(table, regime, trial, share))
                        self.assertAlmostEqual(got_se, se, places=4, msg=(table, regime, trial, share))
                    # The end is the runs' final performance: every success counted.
                    mean, se = mean_se_formula([self.performance_at_share(r, 10 ** 9) - d0 for r in best])
                    self.assertAlmostEqual(parse_mean_se(cells[-1])[0], mean, places=4)
                    self.assertAlmostEqual(parse_mean_se(cells[-1])[1], se, places=4)
                    finals = [self.q("SELECT target_distance - ? FROM runs WHERE run_id = ?", d0, r)[0][0] for r in best]
                    self.assertAlmostEqual(parse_mean_se(cells[-1])[0], sum(finals) / len(finals), places=4)

    def test_fig4_hourly_points_of_a_cpu_budget_equal_sql(self):
        # The same campaign read as if it had a CPU-seconds budget of several hours: every CPU time
        # scaled so that the longest run spent about 5.5 h (the hourly path of the paper's preset).
        db = os.path.join(self.dir, "hourly.db")
        shutil.copy(self.db, db)
        with sqlite3.connect(db) as sql:
            longest = sql.execute("SELECT max(cpu_seconds_spent) FROM runs").fetchone()[0]
            scale = 5.5 * 3600 / longest
            for table in ("runs", "lineage", "scaffold_events", "successes", "reevaluations"):
                sql.execute(f"UPDATE {table} SET cpu_seconds_spent = cpu_seconds_spent * ?", (scale,))
            sql.execute("UPDATE campaign SET budget_unit = 'cpu_seconds', budget_per_run = ?", (5.0 * 3600,))
        out = os.path.join(self.dir, "report-hourly")
        result = report(db, out)
        self.assertEqual(result.returncode, 0, result.stderr)
        with open(os.path.join(out, "report.md")) as f:
            markdown = f.read()
        self.assertIn("each CPU hour of the run", markdown)
        sql = sqlite3.connect(db)
        try:
            for regime in (0, 1):
                for cells in tables(markdown)[f"fig4-regime-{regime}"]:
                    best = [int(r) for r in cells[3].split()]
                    self.assertEqual(len(cells), 4 + 5 + 1)  # start, 1 h .. 4 h, end
                    for hour in range(5):
                        values = []
                        for r in best:
                            initial, spent = sql.execute(
                                "SELECT initial_distance, cpu_seconds_spent FROM runs WHERE run_id = ?", (r,)).fetchone()
                            if spent < hour * 3600:
                                continue  # the run never reached this hour
                            n = sql.execute("SELECT count(*) FROM successes WHERE run_id = ? AND cpu_seconds_spent <= ?",
                                            (r, hour * 3600.0)).fetchone()[0]
                            values.append(initial + 0.01 * n)
                        if not values:
                            self.assertTrue(cells[4 + hour].startswith("n/a ± n/a (n=0)"), cells)
                            continue
                        mean, se = mean_se_formula(values)
                        got_mean, got_se = parse_mean_se(cells[4 + hour])
                        self.assertAlmostEqual(got_mean, mean, places=4, msg=(regime, cells[0], hour))
                        if not math.isnan(se):
                            self.assertAlmostEqual(got_se, se, places=4, msg=(regime, cells[0], hour))
                        self.assertEqual(f"(n={len(values)})" in cells[4 + hour], len(values) != len(best))
        finally:
            sql.close()

    def test_welch_tests_equal_the_formula_on_sql(self):
        # Trial 1 (d = 0.0 m) against trial 2 under P and G: the family of 2 tests, Holm over those with a p.
        defined = 0
        t1, t2 = self.position(1), self.position(2)
        for regime in (0, 1):
            rows = self.tables[f"welch-regime-{regime}"]
            self.assertEqual([r[1] for r in rows], ["P (furthest target)", "G (distance gained)"])
            pvalues = []
            for cells, d1, d2 in zip(rows, (0.0, 0.0), (0.0, 0.5)):
                # To a nanometre, so that equal distances are equal (2.5 m may be stored as 2.4999999999999907).
                a = [round(self.q("SELECT target_distance - ? FROM runs WHERE run_id = ?", d1, r)[0][0], 9)
                     for r in self.best(regime, t1)]
                b = [round(self.q("SELECT target_distance - ? FROM runs WHERE run_id = ?", d2, r)[0][0], 9)
                     for r in self.best(regime, t2)]
                self.assertEqual(cells[2], "2 vs 2")
                self.assertAlmostEqual(float(cells[3]), sum(a) / len(a), places=4)
                self.assertAlmostEqual(float(cells[4]), sum(b) / len(b), places=4)
                self.assertAlmostEqual(float(cells[5]), sum(a) / len(a) - sum(b) / len(b), places=4)
                if len(set(a)) == 1 and len(set(b)) == 1:
                    self.assertEqual((cells[7], cells[9], cells[10]), ("n/a", "n/a", "n/a"))
                    self.assertIn("no variance", cells[11])
                    continue
                t, p = welch_formula(a, b)
                self.assertAlmostEqual(float(cells[7]), t, places=3)
                self.assertAlmostEqual(float(cells[9]), p, delta=max(1e-12, 1e-3 * p))
                _, low, high = welch_interval(a, b)
                self.assertEqual(cells[6], f"{low:.4f} to {high:.4f}")
                pvalues.append((cells, p))
                defined += 1
            for (cells, _), adjusted in zip(pvalues, holm_written_out([p for _, p in pvalues])):
                self.assertAlmostEqual(float(cells[10]), adjusted, delta=max(1e-12, 1e-3 * adjusted))
                self.assertTrue(cells[11].endswith("not significant (Holm p ≥ 0.05)" if adjusted >= 0.05 else
                                                   "significant (Holm p < 0.05)"), cells)
            self.assertIn(f"Holm's correction over the family \"regime {'I' if regime == 0 else 'II'}: Welch, trial 1 "
                          f"against trial 2 under P and G\": {len(pvalues)} test", self.markdown)
        self.assertGreater(defined, 0, "the test campaign should give at least one defined t-test")

    def test_mann_whitney_tests_equal_an_enumeration_on_sql(self):
        # Every run of trial 1 against every run of trial 2, in whole cm, under P and G; exact over the
        # mid-ranks (the distances tie), the Hodges-Lehmann shift, Holm over the two.
        t1, t2 = self.position(1), self.position(2)
        for regime in (0, 1):
            rows = self.tables[f"mann-whitney-regime-{regime}"]
            pvalues = []
            for cells, gained in zip(rows, (False, True)):
                column = ("CAST(round(target_distance * 100) AS INTEGER)" +
                          (" - CAST(round(initial_distance * 100) AS INTEGER)" if gained else ""))
                a = [r[0] for r in self.q(f"SELECT {column} FROM runs WHERE regime = ? AND trial = ?", regime, t1)]
                b = [r[0] for r in self.q(f"SELECT {column} FROM runs WHERE regime = ? AND trial = ?", regime, t2)]
                self.assertEqual(cells[2], "7 vs 7")
                u = sum(1.0 if x > y else 0.5 if x == y else 0.0 for x in a for y in b)
                self.assertEqual(float(cells[3]), u)
                self.assertEqual(cells[4], "exact, mid-ranks" if len(set(a + b)) < 14 else "exact")
                p = permutation_p(a, b)
                self.assertAlmostEqual(float(cells[5]), p, delta=max(1e-12, 1e-3 * p))
                differences = sorted(x - y for x in a for y in b)
                self.assertAlmostEqual(float(cells[7]), differences[24] / 100, places=2)  # the median of 49: the 25th
                pvalues.append(p)
            for cells, adjusted in zip(rows, holm_written_out(pvalues)):
                self.assertAlmostEqual(float(cells[6]), adjusted, delta=max(1e-12, 1e-3 * adjusted))
            # Not vacuous: under P the trials differ (trial 2 starts 0.5 m further; trial 1 succeeds).
            self.assertLess(float(rows[0][3]), 24.5)

    def test_s3_and_fisher_equal_sql_on_the_campaign_read_with_far_successes(self):
        # The campaign's own runs never got 3.0 m away (S3 0 everywhere: Fisher's p 1); the same campaign
        # read as if the successes of trial 1's even runs had been 2.95 m further, a success at 0.05 m
        # then at 3.00 m (3.0000000000000004 or 2.9999999999999996: 300 cm counts).
        for regime in (0, 1):
            far = self.tables[f"far-regime-{regime}"]
            self.assertEqual([r[3] for r in far], ["0", "0"])
            (cells,) = self.tables[f"fisher-regime-{regime}"]
            self.assertEqual((cells[1], cells[4]), ("0 of 7 vs 0 of 7", "1"))
        db = os.path.join(self.dir, "far.db")
        shutil.copy(self.db, db)
        t1, t2 = self.position(1), self.position(2)
        with sqlite3.connect(db) as sql:
            sql.execute("UPDATE successes SET target_distance = target_distance + 2.95 WHERE run_id IN "
                        "(SELECT run_id FROM runs WHERE trial = ? AND run_index % 2 = 0)", (t1,))
            quiet = sql.execute("SELECT run_id FROM runs ORDER BY successes, run_id LIMIT 1").fetchone()[0]
        out = os.path.join(self.dir, "report-far")
        result = report(db, out, "--run", str(quiet))  # a run with the fewest successes: no replays to wait for
        self.assertEqual(result.returncode, 0, result.stderr)
        with open(os.path.join(out, "report.md")) as f:
            far_tables = tables(f.read())
        sql = sqlite3.connect(db)
        try:
            seen = 0
            for regime in (0, 1):
                counts = []
                for cells, trial in zip(far_tables[f"far-regime-{regime}"], (t1, t2)):
                    runs = [r[0] for r in sql.execute("SELECT run_id FROM runs WHERE regime = ? AND trial = ?",
                                                      (regime, trial))]
                    far_successes = {r: [d for (d,) in sql.execute("SELECT target_distance FROM successes WHERE run_id = ?",
                                                                    (r,)) if math.floor(d * 100 + 0.5) >= 300] for r in runs}
                    yes = sum(1 for r in runs if far_successes[r])
                    self.assertEqual([int(c) for c in cells[2:]],
                                     [len(runs), yes, sum(len(v) for v in far_successes.values())], cells)
                    counts.append((yes, len(runs)))
                    seen += yes
                (cells,) = far_tables[f"fisher-regime-{regime}"]
                (y1, n1), (y2, n2) = counts
                self.assertEqual(cells[1], f"{y1} of {n1} vs {y2} of {n2}")
                p = stats.fisher_exact([[y1, n1 - y1], [y2, n2 - y2]])[1]
                self.assertAlmostEqual(float(cells[4]), p, delta=max(1e-12, 1e-3 * p))
            self.assertGreater(seen, 0, "the shifted successes should give runs with S3")
        finally:
            sql.close()

    def test_fig3_marks_equal_sql(self):
        run_id = self.best(0, self.position(1))[0]
        self.assertIn(f"run {run_id}, the best run of regime I, trial 1 ", self.markdown)
        marks = self.tables["fig3-marks"]
        self.assertGreaterEqual(len(marks), 2, "the test campaign's best run should pass 0.2 m")
        for k, cells in enumerate(marks):
            # The first success at or beyond k * 0.2 m.
            seq, distance, generation, steps = self.q(
                "SELECT seq, target_distance, generation, steps_spent FROM successes WHERE run_id = ? AND "
                "target_distance >= ? - 1e-6 ORDER BY seq LIMIT 1", run_id, 0.2 * k)[0]
            self.assertEqual(int(cells[2]), seq)
            self.assertAlmostEqual(float(cells[1]), distance, places=2)
            self.assertEqual(int(cells[3]), generation)
            self.assertEqual(int(cells[5]), steps)
            mutations = self.q("SELECT coalesce(sum(replaced_tau + replaced_w + replaced_theta + replaced_n), 0) "
                               "FROM lineage WHERE run_id = ? AND ordinal > 0 AND steps_spent <= ?", run_id, steps)[0][0]
            self.assertEqual(int(cells[6]), mutations)

    def test_fig3_sensor_replays_reproduce_the_recorded_fitness(self):
        rows = self.tables["fig3-replays"]
        self.assertEqual(len(rows), len(self.tables["fig3-marks"]))
        run_id = self.best(0, self.position(1))[0]
        for cells in rows:
            fitness = self.q("SELECT fitness FROM successes WHERE run_id = ? AND seq = ?", run_id, int(cells[2]))[0][0]
            self.assertAlmostEqual(float(cells[3]), fitness, places=6)
            self.assertEqual(cells[4], cells[3])
            self.assertEqual(cells[5], "yes")

    def test_the_gait_table_is_one_row_per_fig3_controller_with_every_foot(self):
        rows = self.tables["gait"]
        self.assertEqual(len(rows), len(self.tables["fig3-marks"]))
        run_id = self.best(0, self.position(1))[0]
        legs = 4 if self.q("SELECT morphology FROM runs WHERE run_id = ?", run_id)[0][0] == "quadruped" else 6
        for cells in rows:
            shares = cells[2].split(", ")
            self.assertEqual(len(shares), legs, cells)
            for share in shares:
                self.assertTrue(0 <= int(share.rsplit(" ", 1)[1].rstrip("%")) <= 100, share)

    def test_fig1_is_the_furthest_success(self):
        (cells,) = self.tables["fig1"]
        run_id = self.best(0, self.position(1))[0]
        seq, distance = self.q("SELECT seq, target_distance FROM successes WHERE run_id = ? ORDER BY seq DESC LIMIT 1",
                               run_id)[0]
        self.assertEqual(int(cells[0]), run_id)
        self.assertEqual(int(cells[1]), seq)
        self.assertAlmostEqual(float(cells[2]), distance, places=2)
        self.assertEqual(len(cells[3].split()), 7)

    def test_another_run_can_be_chosen(self):
        run_id = self.best(1, self.position(1))[0]
        out = os.path.join(self.dir, "report-run")
        result = report(self.db, out, "--run", str(run_id))
        self.assertEqual(result.returncode, 0, result.stderr)
        with open(os.path.join(out, "report.md")) as f:
            self.assertIn(f"run {run_id} (chosen with --run)", f.read())

    def test_replay_of_a_lineage_entry_with_frames(self):
        run_id = self.best(0, self.position(1))[0]
        generation, ordinal, fitness = self.q(
            "SELECT generation, ordinal, fitness FROM lineage WHERE run_id = ? AND ordinal = 5", run_id)[0]
        trace = os.path.join(self.dir, "replay.csv")
        frames = os.path.join(self.dir, "frames")
        result = subprocess.run([chainlab(), "replay", "--db", self.db, "--run", str(run_id), "--generation",
                                 str(generation), "--trace", trace, "--frames", frames, "--frame-every", "50"],
                                capture_output=True, text=True, timeout=120)
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertIn(f"lineage entry {ordinal}", result.stdout)
        self.assertIn(f"recorded {fitness:.6f}: reproduced exactly", result.stdout)
        with open(trace) as f:
            self.assertTrue(f.readline().startswith("step,time,"))
        pngs = sorted(os.listdir(frames))
        self.assertGreaterEqual(len(pngs), 2)
        with open(os.path.join(frames, pngs[0]), "rb") as f:
            self.assertEqual(f.read(8), PNG_MAGIC)

    def test_replay_errors_name_what_is_missing(self):
        result = subprocess.run([chainlab(), "replay", "--db", self.db, "--run", "999"], capture_output=True,
                                text=True, timeout=60)
        self.assertEqual(result.returncode, 2)
        self.assertIn("no run 999", result.stderr)
        result = subprocess.run([chainlab(), "replay", "--db", self.db, "--run", "0", "--success", "100000"],
                                capture_output=True, text=True, timeout=60)
        self.assertEqual(result.returncode, 2)
        self.assertIn("no success 100000", result.stderr)


if __name__ == "__main__":
    unittest.main()
