#!/usr/bin/python3
"""Fig. 4's tests (analysis/fig4_stats.py) and their families (analysis/report_fig4.py) against scipy,
against enumerations written out here and against the numbers docs/fig4-plan.md quotes, on fixture
samples of 3 to 60 runs; no campaign needed (standard library unittest, Debian's python3 with numpy
and scipy).

  /usr/bin/python3 -m unittest discover -s tests/analysis -p 'test_fig4_stats.py' -v

Tolerances: p-values equal scipy's (and the enumerations) to 1e-12; t and df to 1e-9.
"""

import itertools
import math
import unittest

import numpy as np
from scipy import stats
from scipy.stats.contingency import odds_ratio

import analysis_path  # noqa: F401  (puts analysis/ on sys.path)
import fig4_stats as fs  # noqa: E402
import report_fig4  # noqa: E402
import variant_stats as vs  # noqa: E402
from report_fixture import tables  # noqa: E402

# Final distances (cm) of two trials of 10 runs: no ties between or within them; then with ties (the
# zeros of runs that never moved, equal distances across the trials).
NO_TIES_A = [312, 250, 187, 301, 275, 199, 260, 243, 230, 305]
NO_TIES_B = [212, 150, 87, 201, 175, 99, 160, 143, 330, 205]
TIES_A = [0, 0, 35, 120, 120, 250, 301, 0, 64, 120]
TIES_B = [0, 0, 0, 0, 35, 64, 64, 120, 300, 0]


def enumerated_rank_sum_p(a, b):
    """The two-sided permutation p of a's mid-rank sum over every assignment of the pooled values to a
    sample of len(a): twice the smaller tail, at most 1."""
    pooled = list(a) + list(b)
    ranks = stats.rankdata(pooled)
    observed = ranks[:len(a)].sum()
    sums = ranks[np.array(list(itertools.combinations(range(len(pooled)), len(a))))].sum(axis=1)
    low = np.mean(sums <= observed + 1e-9)
    high = np.mean(sums >= observed - 1e-9)
    return min(1.0, 2 * min(low, high))


def enumerated_k(n_a, n_b, confidence=fs.CONFIDENCE):
    """The Hodges–Lehmann interval's k by enumerating the U distribution without ties (every subset of
    ranks 1..N): the largest k with P(U <= k - 1) <= (1 - confidence) / 2."""
    us = np.array(list(itertools.combinations(range(1, n_a + n_b + 1), n_a))).sum(axis=1) - n_a * (n_a + 1) // 2
    k = 0
    while np.mean(us <= k) <= (1 - confidence) / 2:
        k += 1
    return k


class Welch(unittest.TestCase):
    def test_equals_scipy_and_the_welch_interval_written_out(self):
        for a, b in ((NO_TIES_A, NO_TIES_B), ([2.51, 3.02, 2.97], [3.01, 3.33, 3.05]), ([0.2, 0.4], [0.1, 0.1, 0.3])):
            test = fs.welch(a, b)
            scipy = stats.ttest_ind(a, b, equal_var=False)
            self.assertAlmostEqual(test.t, scipy.statistic, delta=1e-9)
            self.assertAlmostEqual(test.p, scipy.pvalue, delta=1e-12)
            va, vb = np.var(a, ddof=1) / len(a), np.var(b, ddof=1) / len(b)
            df = (va + vb) ** 2 / (va ** 2 / (len(a) - 1) + vb ** 2 / (len(b) - 1))
            self.assertAlmostEqual(test.df, df, delta=1e-9)
            half = stats.t.ppf(0.975, df) * math.sqrt(va + vb)
            self.assertAlmostEqual(test.difference, np.mean(a) - np.mean(b), delta=1e-12)
            self.assertAlmostEqual(test.low, test.difference - half, delta=1e-9)
            self.assertAlmostEqual(test.high, test.difference + half, delta=1e-9)
            # The interval excludes 0 exactly when p < 0.05 (the same t distribution).
            self.assertEqual(test.low > 0 or test.high < 0, test.p < 0.05, (a, b))

    def test_undefined_tests_say_why(self):
        self.assertIn("at least 2 runs", fs.welch([1.0], [2.0, 3.0]).note)
        self.assertIsNone(fs.welch([1.0], [2.0, 3.0]).p)
        same = fs.welch([3.0, 3.0, 3.0], [3.0, 3.0, 3.0])
        self.assertIsNone(same.p)
        self.assertEqual(same.note, "not defined: no variance in either group (equal means)")
        self.assertEqual(fs.welch([], [1.0]).mean_a, None)


class MannWhitney(unittest.TestCase):
    def test_without_ties_equals_scipys_exact_test(self):
        for a, b in ((NO_TIES_A, NO_TIES_B), (NO_TIES_A[:3], NO_TIES_B[:4]), (NO_TIES_B[:7], NO_TIES_A[:6])):
            test = fs.mann_whitney(a, b)
            scipy = stats.mannwhitneyu(a, b, alternative="two-sided", method="exact")
            self.assertEqual((test.method, test.ties), ("exact", False))
            self.assertEqual(test.u, scipy.statistic)
            self.assertAlmostEqual(test.p, scipy.pvalue, delta=1e-12)

    def test_with_ties_equals_the_permutation_test(self):
        for a, b in ((TIES_A, TIES_B), (TIES_A[:6], TIES_B[:7]), ([0, 0, 0], [0, 0, 5])):
            test = fs.mann_whitney(a, b)
            self.assertEqual((test.method, test.ties), ("exact, mid-ranks", True))
            self.assertAlmostEqual(test.p, enumerated_rank_sum_p(a, b), delta=1e-12, msg=(a, b))
            scipy = stats.permutation_test(  # every assignment (n_resamples=inf), a's mid-rank sum
                (np.asarray(a, float), np.asarray(b, float)),
                lambda x, y, axis: stats.rankdata(np.concatenate([x, y], axis=axis), axis=axis)[..., :x.shape[axis]].sum(axis=-1),
                permutation_type="independent", n_resamples=np.inf, vectorized=True, alternative="two-sided")
            self.assertAlmostEqual(test.p, scipy.pvalue, delta=1e-12, msg=(a, b))
            self.assertEqual(test.u, stats.mannwhitneyu(a, b).statistic)

    def test_beyond_the_exact_limit_it_is_scipys_normal_approximation(self):
        rng = np.random.default_rng(35)
        a = list(rng.integers(0, 300, fs.EXACT_MAX_RUNS + 10))
        b = list(rng.integers(20, 320, fs.EXACT_MAX_RUNS + 5))
        test = fs.mann_whitney(a, b)
        self.assertEqual(test.method, "approx")
        self.assertAlmostEqual(test.p, stats.mannwhitneyu(a, b, method="asymptotic").pvalue, delta=1e-12)
        self.assertEqual(test.u, stats.mannwhitneyu(a, b).statistic)
        # Its interval's k from the normal approximation, close to the exact one of smaller samples.
        self.assertLess(test.low, test.shift)
        self.assertGreater(test.high, test.shift)

    def test_rank_sum_counts_equal_an_enumeration(self):
        values = [0, 0, 35, 64, 64, 64, 120, 300]
        doubled = np.rint(2 * stats.rankdata(values)).astype(int)
        for m in (1, 3, 4):
            counts = fs.rank_sum_counts(doubled, m)
            enumerated = np.zeros_like(counts)
            for chosen in itertools.combinations(doubled, m):
                enumerated[sum(chosen)] += 1
            self.assertEqual(counts.tolist(), enumerated.tolist(), m)
            self.assertEqual(counts.sum(), math.comb(len(values), m))

    def test_the_hodges_lehmann_shift_and_its_interval_equal_the_order_statistics(self):
        for a, b in ((NO_TIES_A, NO_TIES_B), (TIES_A, TIES_B), (TIES_A[:5], TIES_B[:6]), (NO_TIES_A[:4], NO_TIES_B[:4])):
            test = fs.mann_whitney(a, b)
            differences = sorted(x - y for x in a for y in b)
            self.assertEqual(test.shift, float(np.median(differences)))
            k = enumerated_k(len(a), len(b))
            self.assertGreater(k, 0)
            self.assertEqual((test.low, test.high), (differences[k - 1], differences[len(differences) - k]), (a, b))
        # 3 against 3: P(U = 0) = 1/20 > 0.025, so no 95 % interval exists.
        small = fs.mann_whitney([1, 2, 3], [4, 5, 6])
        self.assertEqual(enumerated_k(3, 3), 0)
        self.assertEqual((small.low, small.high), (None, None))
        self.assertIn("too few runs", small.note)
        self.assertAlmostEqual(small.p, 0.1, delta=1e-12)  # 2 / 20

    def test_an_empty_sample_has_no_test(self):
        test = fs.mann_whitney([], [1, 2])
        self.assertIsNone(test.p)
        self.assertIn("both groups", test.note)


class Fisher(unittest.TestCase):
    def test_equals_scipy(self):
        for counts in ((5, 10, 0, 10), (2, 4, 0, 4), (7, 10, 1, 10), (3, 7, 4, 7), (0, 10, 4, 10)):
            test = fs.fisher(*counts)
            yes_a, n_a, yes_b, n_b = counts
            table = [[yes_a, n_a - yes_a], [yes_b, n_b - yes_b]]
            self.assertAlmostEqual(test.p, stats.fisher_exact(table)[1], delta=1e-12)
            ratio = odds_ratio(table, kind="conditional")
            interval = ratio.confidence_interval(confidence_level=0.95)
            self.assertEqual((test.odds_ratio, test.low, test.high), (ratio.statistic, interval.low, interval.high))

    def test_the_plans_least_lopsided_significant_counts(self):
        # docs/fig4-plan.md, "What 10 runs per trial can detect".
        for counts, p in (((5, 10, 0, 10), 0.033), ((7, 10, 1, 10), 0.020), ((8, 10, 2, 10), 0.023),
                          ((4, 10, 0, 10), 0.087)):
            self.assertAlmostEqual(fs.fisher(*counts).p, p, delta=0.0005, msg=counts)

    def test_no_run_or_every_run_with_it_has_p_1_and_no_odds_ratio(self):
        for counts, note in (((0, 10, 0, 10), "no run has it"), ((4, 4, 6, 6), "every run has it")):
            test = fs.fisher(*counts)
            self.assertEqual((test.p, test.odds_ratio, test.note), (1.0, None, note))
        self.assertIsNone(fs.fisher(0, 0, 1, 3).p)


def fixture_ranked():
    """campaign_db.fig4_ranked_runs' shape for one regime of three trials (positions 0: d = 0.0,
    1: d = 3.0, 2: d = 1.0, as a grown campaign lists them) of 10 runs each."""
    rng = np.random.default_rng(2035)
    ranked = {}
    for trial, d0 in ((0, 0.0), (1, 3.0), (2, 1.0)):
        cm = sorted((int(x) for x in rng.integers(int(d0 * 100), int(d0 * 100) + 400, 10)), reverse=True)
        ranked[(0, trial)] = [{"run_id": 10 * trial + k, "rank": k + 1, "best": k < 3, "status": "done",
                               "initial_distance": d0, "target_distance": c / 100, "gained": c / 100 - d0,
                               "target_cm": c, "gained_cm": c - int(d0 * 100), "far_success": c >= 300 and k % 2 == 0,
                               "far_successes": 1 if c >= 300 and k % 2 == 0 else 0} for k, c in enumerate(cm)]
    return ranked


class Families(unittest.TestCase):
    """report_fig4's families: which values each test takes, Holm over the family, the tables."""

    def test_each_comparison_takes_its_trials_values_and_holm_runs_over_the_family(self):
        ranked = fixture_ranked()
        chosen = report_fig4.comparisons(0, 0, [2, 1])
        self.assertEqual([(c.other, c.measure.key) for c in chosen], [(2, "P"), (1, "P"), (2, "G"), (1, "G")])
        welch = report_fig4.welch_family("the family", ranked, chosen)
        mann_whitney = report_fig4.mann_whitney_family("the family", ranked, chosen)
        for c, w, m in zip(chosen, welch.tests, mann_whitney.tests):
            best = lambda t: [round(r[c.measure.metres], 9) for r in ranked[(0, t)][:3]]  # noqa: E731
            every = lambda t: [r[c.measure.cm] for r in ranked[(0, t)]]  # noqa: E731
            self.assertEqual(w, fs.welch(best(0), best(c.other)))
            self.assertEqual(m, fs.mann_whitney(every(0), every(c.other)))
        self.assertEqual(welch.adjusted, vs.holm([t.p for t in welch.tests]))
        self.assertEqual(mann_whitney.adjusted, vs.holm([t.p for t in mann_whitney.tests]))
        fisher = report_fig4.fisher_family("S3", ranked, report_fig4.comparisons(0, 0, [1], (None,)))
        yes = lambda t: sum(r["far_success"] for r in ranked[(0, t)])  # noqa: E731
        self.assertEqual(fisher.tests, [fs.fisher(yes(0), 10, yes(1), 10)])
        self.assertEqual(fisher.adjusted, [fisher.tests[0].p])  # a family of one: Holm changes nothing

    def test_welch_takes_equal_distances_as_equal_numbers(self):
        # Two best runs at 2.5 m, one of them summed from 250 steps of 0.01 m: no variance, no test.
        summed = 0.0
        for _ in range(250):
            summed += 0.01
        self.assertNotEqual(summed, 2.5)
        ranked = fixture_ranked()
        for trial in (0, 2):
            for r, d in zip(ranked[(0, trial)][:3], (2.5, summed, 2.5)):
                r["target_distance"] = d
        (test,) = report_fig4.welch_family("f", ranked, report_fig4.comparisons(0, 0, [2], report_fig4.MEASURES[:1])).tests
        self.assertIsNone(test.p)
        self.assertEqual(test.note, "not defined: no variance in either group (equal means)")

    def test_a_test_without_p_is_left_out_of_holm(self):
        ranked = fixture_ranked()
        ranked[(0, 2)] = ranked[(0, 2)][:1]  # one run: Welch undefined
        family = report_fig4.welch_family("f", ranked, report_fig4.comparisons(0, 0, [2, 1]))
        self.assertEqual([t.p is None for t in family.tests], [True, False, True, False])
        defined = [t.p for t in family.tests if t.p is not None]
        self.assertEqual([a for a in family.adjusted if a is not None], vs.holm(defined))
        self.assertIn("2 tests with a p (of 4)", report_fig4.holm_caption(family))

    def test_the_tables_write_each_test(self):
        ranked = fixture_ranked()
        trial_no = [1, 7, 3]
        lines = []
        families = report_fig4.tests_section(lines, ranked, 0, 0, [2, 1], trial_no, [0.0, 3.0, 1.0], "regime I", 300,
                                             lambda name: name)
        written = tables("\n".join(lines))
        welch, mann_whitney, fisher = families
        self.assertEqual([r[0] for r in written["welch-regime-0"]], ["1 vs 3", "1 vs 7", "1 vs 3", "1 vs 7"])
        self.assertEqual([r[1] for r in written["welch-regime-0"]], ["P (furthest target)"] * 2 + ["G (distance gained)"] * 2)
        for row, t, adjusted in zip(written["welch-regime-0"], welch.tests, welch.adjusted):
            self.assertEqual(float(row[5]), round(t.difference, 4))
            self.assertEqual(row[6], f"{t.low:.4f} to {t.high:.4f}")
            self.assertEqual((row[9], row[10]), (f"{t.p:.4g}", f"{adjusted:.4g}"))
        for row, t in zip(written["mann-whitney-regime-0"], mann_whitney.tests):
            self.assertEqual((float(row[3]), row[5]), (t.u, f"{t.p:.4g}"))
            self.assertEqual(float(row[7]), round(t.shift / 100, 2))
        self.assertEqual([r[:4] for r in written["far-regime-0"]],
                         [[str(n), f"{d:.2f}", "10", str(sum(r["far_success"] for r in ranked[(0, t)]))]
                          for t, n, d in ((0, 1, 0.0), (2, 3, 1.0), (1, 7, 3.0))])
        (row,) = written["fisher-regime-0"][1:]  # 1 vs 7
        t = fisher.tests[1]
        self.assertEqual(row[1], f"{t.yes_a} of 10 vs {t.yes_b} of 10")
        self.assertEqual(row[4], f"{t.p:.4g}")
        self.assertIn('"regime I: Welch, trial 1 against trials 3 and 7 under P and G"', "\n".join(lines))


if __name__ == "__main__":
    unittest.main()
