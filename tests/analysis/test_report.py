#!/usr/bin/python3
"""End-to-end test of `chainlab report` and `chainlab replay` on a small real campaign (standard
library unittest).

  CHAINLAB_BINARY=build/cli/chainlab /usr/bin/python3 -m unittest discover -s tests/analysis -p 'test_report.py' -v

Runs a small real campaign with `chainlab run` (master and two local workers), writes its report,
and checks every number in the report's tables against the same quantity computed here by direct
SQL on the database (and, for the t-tests, by Welch's formula written out here). Needs Debian's
python3 with numpy, scipy and matplotlib, and CHAINLAB_BINARY (ctest sets it; without it the tests
are skipped, saying so). What the report says when it cannot draw or read: test_report_errors.py;
campaign_db's reading of Fig. 4's views on hand-made databases: test_campaign_db.py.
"""

import math
import os
import shutil
import sqlite3
import subprocess
import unittest

from report_fixture import (PNG_MAGIC, SHARES, chainlab, close_report, mean_se_formula, open_report,
                            parse_mean_se, report, run_campaign, tables)

# Both regimes, two trials, 7 runs each (so the best 30 % is 2 runs, and the t-test is defined);
# trial 1 reaches beyond 0.2 m within the budget (two marked successes), trial 2 does not succeed.
CAMPAIGN = """
[campaign]
name = "report-test"
seed = 5
regimes = ["quadruped", "hexapod"]
initial_distances = [0.0, 0.5]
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



class ReportOfASmallCampaign(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        open_report(cls, "chainlab-report-test-", lambda d: run_campaign(d, "small", CAMPAIGN))

    @classmethod
    def tearDownClass(cls):
        close_report(cls)

    def q(self, query, *args):
        return self.sql.execute(query, args).fetchall()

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
            trial = int(cells[1]) - 1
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
        for regime in (0, 1):
            rows = self.tables[f"fig4-regime-{regime}"]
            self.assertEqual(len(rows), 2)
            for cells in rows:
                trial = int(cells[0]) - 1
                best = self.best(regime, trial)
                self.assertEqual(len(best), 2)
                self.assertEqual(cells[3].split(), [str(r) for r in best])
                self.assertEqual(len(cells), 4 + SHARES + 1)  # shares 0..17, then the end
                for share in range(SHARES):
                    mean, se = mean_se_formula([self.performance_at_share(r, share) for r in best])
                    got_mean, got_se = parse_mean_se(cells[4 + share])
                    self.assertAlmostEqual(got_mean, mean, places=4, msg=(regime, trial, share))
                    self.assertAlmostEqual(got_se, se, places=4, msg=(regime, trial, share))
                # The end is the runs' final performance: every success counted.
                mean, se = mean_se_formula([self.performance_at_share(r, 10 ** 9) for r in best])
                self.assertAlmostEqual(parse_mean_se(cells[-1])[0], mean, places=4)
                self.assertAlmostEqual(parse_mean_se(cells[-1])[1], se, places=4)
                finals = [self.q("SELECT target_distance FROM runs WHERE run_id = ?", r)[0][0] for r in best]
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

    def test_welch_p_values_equal_the_formula_on_sql(self):
        defined = 0
        for regime in (0, 1):
            (cells,) = self.tables[f"welch-regime-{regime}"]
            a = [self.q("SELECT target_distance FROM runs WHERE run_id = ?", r)[0][0] for r in self.best(regime, 0)]
            b = [self.q("SELECT target_distance FROM runs WHERE run_id = ?", r)[0][0] for r in self.best(regime, 1)]
            self.assertAlmostEqual(float(cells[1]), sum(a) / len(a), places=4)
            self.assertAlmostEqual(float(cells[2]), sum(b) / len(b), places=4)
            if len(set(a)) == 1 and len(set(b)) == 1:
                self.assertEqual(cells[4], "n/a")
                continue
            t, p = welch_formula(a, b)
            self.assertAlmostEqual(float(cells[3]), t, places=3)
            self.assertAlmostEqual(float(cells[4]), p, delta=max(1e-12, 1e-3 * p))
            defined += 1
        self.assertGreater(defined, 0, "the test campaign should give at least one defined t-test")

    def test_fig3_marks_equal_sql(self):
        run_id = self.best(0, 0)[0]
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
        run_id = self.best(0, 0)[0]
        for cells in rows:
            fitness = self.q("SELECT fitness FROM successes WHERE run_id = ? AND seq = ?", run_id, int(cells[2]))[0][0]
            self.assertAlmostEqual(float(cells[3]), fitness, places=6)
            self.assertEqual(cells[4], cells[3])
            self.assertEqual(cells[5], "yes")

    def test_the_gait_table_is_one_row_per_fig3_controller_with_every_foot(self):
        rows = self.tables["gait"]
        self.assertEqual(len(rows), len(self.tables["fig3-marks"]))
        run_id = self.best(0, 0)[0]
        legs = 4 if self.q("SELECT morphology FROM runs WHERE run_id = ?", run_id)[0][0] == "quadruped" else 6
        for cells in rows:
            shares = cells[2].split(", ")
            self.assertEqual(len(shares), legs, cells)
            for share in shares:
                self.assertTrue(0 <= int(share.rsplit(" ", 1)[1].rstrip("%")) <= 100, share)

    def test_fig1_is_the_furthest_success(self):
        (cells,) = self.tables["fig1"]
        run_id = self.best(0, 0)[0]
        seq, distance = self.q("SELECT seq, target_distance FROM successes WHERE run_id = ? ORDER BY seq DESC LIMIT 1",
                               run_id)[0]
        self.assertEqual(int(cells[0]), run_id)
        self.assertEqual(int(cells[1]), seq)
        self.assertAlmostEqual(float(cells[2]), distance, places=2)
        self.assertEqual(len(cells[3].split()), 7)

    def test_another_run_can_be_chosen(self):
        run_id = self.best(1, 0)[0]
        out = os.path.join(self.dir, "report-run")
        result = report(self.db, out, "--run", str(run_id))
        self.assertEqual(result.returncode, 0, result.stderr)
        with open(os.path.join(out, "report.md")) as f:
            self.assertIn(f"run {run_id} (chosen with --run)", f.read())

    def test_replay_of_a_lineage_entry_with_frames(self):
        run_id = self.best(0, 0)[0]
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
