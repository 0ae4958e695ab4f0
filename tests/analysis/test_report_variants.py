#!/usr/bin/python3
"""End-to-end test of `chainlab report` on a real campaign with variants (standard library unittest).

  CHAINLAB_BINARY=build/cli/chainlab /usr/bin/python3 -m unittest discover -s tests/analysis -p 'test_report_variants.py' -v

Runs one small real campaign of 3 variants x 2 trials x 8 runs with `chainlab run`, writes its report
and checks the per-variant Fig. 4 and Fig. 3 tables and the comparison section against direct SQL on
the database and scipy (the bootstrap to the interval's printed 0.01 m: test_variant_stats.py checks
it against scipy.stats.bootstrap to 1e-12). Then the same on a copy of the database whose distances
are moved past 2.5 m and 3.0 m, so that the thresholds count runs and the tests have differences.
Needs Debian's python3 with numpy, scipy and matplotlib, and CHAINLAB_BINARY (ctest sets it;
without it the tests are skipped, saying so).
"""

import math
import os
import shutil
import sqlite3
import tempfile
import unittest

import numpy as np
from scipy import stats

import analysis_path  # noqa: F401  (puts analysis/ on sys.path)
import variant_stats as vs  # noqa: E402
from report_fixture import (PNG_MAGIC, SHARES, close_report, mean_se_formula, open_report,  # noqa: E402
                         parse_mean_se, report, run_campaign)
from test_variant_stats import permutation_p  # noqa: E402

# Trial 1 succeeds within the budget for the default and eqn3 variants, the back sensor moved back
# does not; trial 2 (0.5 m) does not succeed at all: every pair equal.
CAMPAIGN = """
[campaign]
name = "report-variants-test"
seed = 7
regimes = ["quadruped"]
initial_distances = [0.0, 0.5]
runs_per_trial = 8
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
VARIANTS, TRIALS, RUNS = 3, 2, 8
CAMPAIGN_DIR = None  # setUpModule's: the campaign is run once for both test classes


def setUpModule():
    global CAMPAIGN_DIR
    CAMPAIGN_DIR = tempfile.mkdtemp(prefix="chainlab-report-variants-test-")


def tearDownModule():
    shutil.rmtree(CAMPAIGN_DIR, ignore_errors=True)


def campaign_db():
    """The campaign's database, run on first use."""
    db = os.path.join(CAMPAIGN_DIR, "variants.db")
    return db if os.path.exists(db) else run_campaign(CAMPAIGN_DIR, "variants", CAMPAIGN)


def moved_copy(db, path):
    """A copy of `db` with every run's target distance moved by 2.2 m plus 0.1 m times (7 run_id mod
    11): the runs spread past 2.5 m and 3.0 m, and the pairs of one index differ."""
    shutil.copy(db, path)
    with sqlite3.connect(path) as sql:
        sql.execute("UPDATE runs SET target_distance = target_distance + 2.2 + 0.1 * ((7 * run_id) % 11)")
    return path


class VariantsReport:
    """The checks of one report of a variants campaign against SQL on its database (a mixin)."""

    def q(self, query, *args):
        return self.sql.execute(query, args).fetchall()

    def cm(self, trial, variant):
        """{run_index: target_cm} of one arm, by SQL."""
        return dict(self.q("SELECT run_index, target_cm FROM run_state WHERE regime = 0 AND trial = ? AND "
                           "variant = ? ORDER BY run_index", trial, variant))

    def test_the_report_runs_and_writes_every_variants_figures(self):
        self.assertEqual(self.result.returncode, 0, self.result.stderr)
        names = ["fig4.png", "comparison.png"] + [f"fig4-variant-{v}.png" for v in (1, 2)]
        for name in names:
            with open(os.path.join(self.out, name), "rb") as f:
                self.assertEqual(f.read(8), PNG_MAGIC, name)
            self.assertIn(f"]({name})", self.markdown)

    def test_the_distances_medians_intervals_and_thresholds_equal_sql(self):
        for trial in range(TRIALS):
            rows = self.tables[f"variants-regime-0-trial-{trial}"]
            self.assertEqual([int(r[0]) for r in rows], list(range(VARIANTS)))
            for variant, row in enumerate(rows):
                arm = self.cm(trial, variant)
                self.assertEqual(len(arm), RUNS)
                metres = [arm[i] / 100 for i in sorted(arm)]
                self.assertEqual(row[4].split(), [f"{m:.2f}" for m in metres])
                self.assertAlmostEqual(float(row[5]), float(np.median(metres)), delta=0.0005)
                ci = stats.bootstrap((np.array(metres),), np.median, n_resamples=vs.BOOTSTRAP_RESAMPLES,
                                     method="percentile", vectorized=True,
                                     random_state=np.random.default_rng([vs.BOOTSTRAP_SEED, 0, trial, variant]))
                low, high = (float(x) for x in row[6].split(" – "))
                self.assertAlmostEqual(low, ci.confidence_interval.low, delta=0.005, msg=(trial, variant))
                self.assertAlmostEqual(high, ci.confidence_interval.high, delta=0.005, msg=(trial, variant))
                past = [self.q("SELECT count(*) FROM run_state WHERE regime = 0 AND trial = ? AND variant = ? "
                               "AND target_cm >= ?", trial, variant, cm)[0][0] for cm in (250, 300)]
                self.assertEqual([int(row[7]), int(row[8])], past)

    def wilcoxon_of(self, trial, variant):
        """(pairs, dropped, n, method, p) of variant against 0 by SQL and scipy."""
        a, b = self.cm(trial, 0), self.cm(trial, variant)
        d = np.array([b[i] - a[i] for i in sorted(a)])
        nonzero = d[d != 0]
        if nonzero.size == 0:
            return RUNS, RUNS, 0, None, None
        if len(set(np.abs(nonzero))) == nonzero.size:
            return RUNS, RUNS - nonzero.size, nonzero.size, "exact", stats.wilcoxon(nonzero, method="exact").pvalue
        return RUNS, RUNS - nonzero.size, nonzero.size, "exact, mid-ranks", permutation_p(nonzero)

    def test_the_wilcoxon_tests_and_holm_equal_scipy_on_sql(self):
        methods = set()
        for trial in range(TRIALS):
            rows = self.tables[f"wilcoxon-regime-0-trial-{trial}"]
            self.assertEqual([r[0] for r in rows], ["1 (sensor_back)", "2 (eqn3)"])
            expected = [self.wilcoxon_of(trial, v) for v in (1, 2)]
            defined = [e[4] for e in expected if e[4] is not None]
            holm = iter(vs.holm(defined))
            for row, (pairs, dropped, n, method, p) in zip(rows, expected):
                self.assertEqual([int(row[2]), int(row[3]), int(row[4])], [pairs, dropped, n], row)
                a, b = self.cm(trial, 0), self.cm(trial, int(row[0].split()[0]))
                self.assertEqual(row[5].split(), [f"{(b[i] - a[i]) / 100:+.2f}" for i in sorted(a)])
                if p is None:
                    self.assertEqual((row[9], row[10], row[11], row[12]), ("n/a", "n/a", "n/a",
                                                                           "every pair equal: no test"))
                    continue
                methods.add(method)
                self.assertEqual(row[9], method)
                self.assertAlmostEqual(float(row[10]), p, delta=5e-4 * p)
                self.assertAlmostEqual(float(row[11]), next(holm), delta=5e-4)
                if n <= 5:
                    self.assertIn(f"n = {n} too small for any p below 0.05", row[12])
        self.assertTrue(methods, "the test campaign should have at least one defined test")

    def best(self, trial, variant):
        n = self.q("SELECT count(*) FROM runs WHERE regime = 0 AND trial = ? AND variant = ?", trial, variant)[0][0]
        k = max(1, math.floor(0.3 * n + 0.5))
        return [r[0] for r in self.q("SELECT run_id FROM runs WHERE regime = 0 AND trial = ? AND variant = ? "
                                     "ORDER BY target_distance DESC, run_id LIMIT ?", trial, variant, k)]

    def test_each_variants_fig4_equals_sql(self):
        budget = self.q("SELECT budget_per_run FROM campaign")[0][0]
        for variant in range(VARIANTS):
            rows = self.tables["fig4-regime-0" + ("" if variant == 0 else f"-variant-{variant}")]
            self.assertEqual(len(rows), TRIALS)
            for trial, cells in enumerate(rows):
                best = self.best(trial, variant)
                self.assertEqual(len(best), 2)  # 30 % of 8, rounded half up
                self.assertEqual(cells[3].split(), [str(r) for r in best], (variant, trial))
                self.assertEqual(cells[2], f"2 of {RUNS}")
                for share in range(SHARES):
                    # From the successes (each moved the target one harden_distance, 0.01 m, further),
                    # not through the scaffold events the view reads.
                    values = []
                    for r in best:
                        initial = self.q("SELECT initial_distance FROM runs WHERE run_id = ?", r)[0][0]
                        n = self.q("SELECT count(*) FROM successes WHERE run_id = ? AND steps_spent <= ?", r,
                                   share * budget / SHARES)[0][0]
                        values.append(initial + 0.01 * n)
                    mean, se = mean_se_formula(values)
                    got_mean, got_se = parse_mean_se(cells[4 + share])
                    self.assertAlmostEqual(got_mean, mean, places=4, msg=(variant, trial, share))
                    self.assertAlmostEqual(got_se, se, places=4, msg=(variant, trial, share))
                finals = [self.q("SELECT target_distance FROM runs WHERE run_id = ?", r)[0][0] for r in best]
                mean, se = mean_se_formula(finals)
                self.assertAlmostEqual(parse_mean_se(cells[-1])[0], mean, places=4)
                self.assertAlmostEqual(parse_mean_se(cells[-1])[1], se, places=4)

    def test_each_variants_fig3_is_its_best_run_of_trial_1(self):
        for variant in range(VARIANTS):
            run_id = self.best(0, variant)[0]
            name = self.q("SELECT name FROM variants WHERE variant = ?", variant)[0][0]
            self.assertIn(f"## Fig. 3: the fitness progression of run {run_id}, the best run of variant {variant} "
                          f"({name}: ", self.markdown)
            successes = self.q("SELECT count(*) FROM successes WHERE run_id = ?", run_id)[0][0]
            marks = self.tables.get("fig3-marks" + ("" if variant == 0 else f"-variant-{variant}"))
            self.assertEqual(marks is not None, successes > 0, (variant, successes))
            if marks:
                seq = self.q("SELECT seq FROM successes WHERE run_id = ? ORDER BY seq LIMIT 1", run_id)[0][0]
                self.assertEqual(int(marks[0][2]), seq)


class ReportOfAVariantsCampaign(VariantsReport, unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        open_report(cls, "chainlab-report-variants-", lambda d: campaign_db())

    @classmethod
    def tearDownClass(cls):
        close_report(cls)

    def test_the_variants_table_and_the_trials_per_variant(self):
        rows = self.tables["variants"]
        self.assertEqual([r[:2] for r in rows], [["0", "default"], ["1", "sensor_back"], ["2", "eqn3"]])
        self.assertEqual(rows[1][2], "model.back_sensor_x = 0.9")
        trials = self.tables["trials"]
        self.assertEqual(len(trials), TRIALS * VARIANTS)
        for cells in trials:
            trial, variant = int(cells[1]) - 1, int(cells[2].split()[0])
            runs, successes = self.q("SELECT count(*), sum(successes) FROM runs WHERE trial = ? AND variant = ?",
                                     trial, variant)[0]
            self.assertEqual([int(cells[4]), int(cells[9])], [runs, successes], cells)

    def test_the_statistics_are_stated(self):
        self.assertIn("## Variants compared", self.markdown)
        self.assertIn(f"{vs.BOOTSTRAP_RESAMPLES:,} resamples", self.markdown)
        self.assertIn(f"default_rng([{vs.BOOTSTRAP_SEED}, regime, trial, variant])", self.markdown)
        self.assertIn("Holm", self.markdown)

    def test_an_earlier_reports_variant_figures_are_removed(self):
        out = os.path.join(self.dir, "report-again")
        os.makedirs(out)
        stale = ("fig4-variant-7.png", "gait-variant-3.png", "fig1-variant-2.png", "comparison.png")
        for name in stale + ("notes.txt",):
            with open(os.path.join(out, name), "wb") as f:
                f.write(b"stale")
        result = report(self.db, out)
        self.assertEqual(result.returncode, 0, result.stderr)
        for name in stale[:2]:  # not this campaign's: removed
            self.assertFalse(os.path.exists(os.path.join(out, name)), name)
        with open(os.path.join(out, "comparison.png"), "rb") as f:  # this report's
            self.assertEqual(f.read(8), PNG_MAGIC)
        # Variant 2's (eqn3) best run of trial 1 has successes: its Fig. 1 is this report's.
        with open(os.path.join(out, "fig1-variant-2.png"), "rb") as f:
            self.assertEqual(f.read(8), PNG_MAGIC)
        self.assertTrue(os.path.exists(os.path.join(out, "notes.txt")))


class ReportOfMovedDistances(VariantsReport, unittest.TestCase):
    """The same campaign with its distances moved past the thresholds (moved_copy)."""

    @classmethod
    def setUpClass(cls):
        open_report(cls, "chainlab-report-variants-moved-",
                    lambda d: moved_copy(campaign_db(), os.path.join(d, "moved.db")))

    @classmethod
    def tearDownClass(cls):
        close_report(cls)

    def test_both_methods_occur(self):
        methods = {r[9] for t in range(TRIALS) for r in self.tables[f"wilcoxon-regime-0-trial-{t}"]}
        self.assertEqual(methods, {"exact", "exact, mid-ranks"})

    def test_the_thresholds_count_runs(self):
        counted = [int(r[7]) + int(r[8]) for t in range(TRIALS) for r in self.tables[f"variants-regime-0-trial-{t}"]]
        self.assertGreater(sum(counted), 0)
        self.assertGreater(self.q("SELECT count(*) FROM run_state WHERE target_cm >= 300")[0][0], 0)
