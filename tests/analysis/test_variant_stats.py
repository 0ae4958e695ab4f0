#!/usr/bin/python3
"""The statistics of the report's comparison of variants (variant_stats.py, report_comparison.py)
against scipy and against rules written out here, on fixture arrays of 8 to 12 runs per arm; no
campaign needed (standard library unittest, Debian's python3 with numpy, scipy and matplotlib).

  /usr/bin/python3 -m unittest discover -s tests/analysis -p 'test_variant_stats.py' -v

Tolerances: the bootstrap interval with the same seed equals scipy.stats.bootstrap's
(method='percentile', the same 10,000 resamples) to 1e-12 m (the same draws, so any difference is a
bug); with another seed it stays within BOOTSTRAP_TOLERANCE_M of it (Monte Carlo error). p-values
equal scipy's (scipy.stats.wilcoxon; scipy.stats.permutation_test where the |differences| tie) and
the enumeration of every sign pattern to 1e-12.
"""

import itertools
import math
import unittest

import numpy as np
from scipy import stats

import analysis_path  # noqa: F401  (puts analysis/ on sys.path)
import report_comparison  # noqa: E402
import variant_stats as vs  # noqa: E402
from report_fixture import tables  # noqa: E402  (the report tests' reader of the report's tables)

BOOTSTRAP_TOLERANCE_M = 0.02  # another seed's interval: within 2 cm (a grid step or two) of ours

# Final distances in cm of three arms of 12 runs paired by index: B - A has one zero and no ties among
# the |differences|; C - A has two zeros and ties.
ARM_A = [212, 250, 187, 301, 275, 199, 260, 243, 230, 305, 221, 268]
B_MINUS_A = [18, 0, 17, -5, 36, 27, -3, 11, 35, 7, 28, 10]
C_MINUS_A = [10, 0, 10, 0, -10, 10, 10, 10, -4, 10, 10, -10]
ARM_B = [a + d for a, d in zip(ARM_A, B_MINUS_A)]
ARM_C = [a + d for a, d in zip(ARM_A, C_MINUS_A)]

def scipy_interval(values, seed, resamples=vs.BOOTSTRAP_RESAMPLES):
    result = stats.bootstrap((np.asarray(values, dtype=float),), np.median, n_resamples=resamples,
                             confidence_level=vs.CONFIDENCE, method="percentile", vectorized=True,
                             random_state=np.random.default_rng(seed))
    return result.confidence_interval.low, result.confidence_interval.high


def permutation_p(nonzero):
    """scipy.stats.permutation_test's two-sided p of W+ over the pairs' sign flips (exhaustive: its
    9,999 resamples exceed the 2^n patterns of n <= 13 pairs)."""
    assert len(nonzero) <= 13

    def w_plus(x, y, axis=-1):
        d = x - y
        return np.sum(stats.rankdata(np.abs(d), axis=-1) * (d > 0), axis=-1)

    nonzero = np.asarray(nonzero, dtype=float)
    return stats.permutation_test((nonzero, np.zeros_like(nonzero)), w_plus, permutation_type="samples",
                                  vectorized=True, alternative="two-sided").pvalue


def enumerated_p(differences):
    """The exact two-sided p of the signed-rank statistic by enumerating all 2^n sign patterns of the
    nonzero differences' ranks (mid-ranks for ties): the share of patterns whose W+ is at least as far
    from its mean n(n+1)/4 as the observed one."""
    d = [x for x in differences if x != 0]
    ranks = stats.rankdata(np.abs(d))
    mean = ranks.sum() / 2
    observed = abs(sum(r for r, x in zip(ranks, d) if x > 0) - mean)
    extreme = sum(1 for signs in itertools.product((0, 1), repeat=len(d))
                  if abs(sum(r for r, s in zip(ranks, signs) if s) - mean) >= observed - 1e-9)
    return extreme / 2 ** len(d)


class BootstrapMedianInterval(unittest.TestCase):
    def test_equals_scipy_percentile_bootstrap_with_the_same_draws(self):
        for values in (ARM_A, ARM_B, ARM_C[:8], ARM_B[:9]):  # 8 to 12 runs, odd and even counts
            metres = [v / 100 for v in values]
            for seed in (vs.BOOTSTRAP_SEED, 1, 2008):
                median, low, high = vs.median_interval(metres, np.random.default_rng(seed))
                self.assertEqual(median, float(np.median(metres)))
                want_low, want_high = scipy_interval(metres, seed)
                self.assertAlmostEqual(low, want_low, delta=1e-12, msg=(values, seed))
                self.assertAlmostEqual(high, want_high, delta=1e-12, msg=(values, seed))
                self.assertLessEqual(low, median)
                self.assertLessEqual(median, high)

    def test_another_seed_stays_within_the_stated_tolerance(self):
        for values in (ARM_A, ARM_B, ARM_C[:8], ARM_B[:9]):
            metres = [v / 100 for v in values]
            _, low, high = vs.median_interval(metres, vs.bootstrap_rng(0, 0, 0))
            for seed in (11, 12, 13):
                want_low, want_high = scipy_interval(metres, seed)
                self.assertLessEqual(abs(low - want_low), BOOTSTRAP_TOLERANCE_M, (values, seed))
                self.assertLessEqual(abs(high - want_high), BOOTSTRAP_TOLERANCE_M, (values, seed))

    def test_the_seed_is_fixed_and_each_group_has_its_own_stream(self):
        metres = [v / 100 for v in ARM_B[:10]]  # even: bootstrap medians between the data
        first = vs.median_interval(metres, vs.bootstrap_rng(0, 1, 2))
        self.assertEqual(first, vs.median_interval(metres, vs.bootstrap_rng(0, 1, 2)))
        self.assertEqual(first[1:], scipy_interval(metres, [vs.BOOTSTRAP_SEED, 0, 1, 2]))
        streams = {tuple(vs.bootstrap_rng(0, t, v).integers(0, 10**9, 4)) for t in range(3) for v in range(3)}
        self.assertEqual(len(streams), 9)

    def test_too_few_values(self):
        self.assertEqual(vs.median_interval([], np.random.default_rng(0)), (None, None, None))
        self.assertEqual(vs.median_interval([1.25], np.random.default_rng(0)), (1.25, None, None))

    def test_count_at_least(self):
        self.assertEqual(vs.count_at_least(ARM_A, 250), 6)
        self.assertEqual(vs.count_at_least(ARM_A, 300), 2)
        self.assertEqual(vs.count_at_least([249, 250, 299, 300], 250), 3)


class PairedWilcoxon(unittest.TestCase):
    def test_without_ties_exact_equals_scipy_and_the_enumeration(self):
        t = vs.paired_wilcoxon(ARM_A, ARM_B)
        d = np.subtract(ARM_B, ARM_A)
        self.assertEqual((t.pairs, t.dropped, t.n, t.ties, t.method), (12, 1, 11, False, "exact"))
        want = stats.wilcoxon(d[d != 0], method="exact")
        self.assertAlmostEqual(t.p, want.pvalue, delta=1e-12)
        self.assertAlmostEqual(t.p, enumerated_p(d), delta=1e-12)
        self.assertEqual(t.statistic, want.statistic)
        self.assertEqual(t.statistic, min(t.w_plus, t.w_minus))
        self.assertEqual(t.w_plus + t.w_minus, 11 * 12 / 2)
        self.assertEqual(t.median_difference, float(np.median(d)))
        self.assertLess(t.p, 0.05)  # B is higher on 10 of the 11 pairs

    def test_with_ties_the_exact_p_equals_the_permutation_test_and_the_enumeration(self):
        t = vs.paired_wilcoxon(ARM_A, ARM_C)
        d = np.subtract(ARM_C, ARM_A)
        self.assertEqual((t.pairs, t.dropped, t.n, t.ties, t.method), (12, 2, 10, True, "exact, mid-ranks"))
        self.assertAlmostEqual(t.p, permutation_p(d[d != 0]), delta=1e-12)
        self.assertAlmostEqual(t.p, enumerated_p(d), delta=1e-12)
        self.assertEqual(t.w_plus + t.w_minus, 10 * 11 / 2)

    def test_the_exact_p_with_ties_is_scipys_exact_p_without(self):
        rng = np.random.default_rng(26)
        for _ in range(100):
            n = int(rng.integers(1, 16))
            d = rng.permutation(np.arange(1, 40))[:n] * rng.choice([-1, 1], n)  # distinct |d|
            self.assertAlmostEqual(vs.exact_p_with_ties(d), stats.wilcoxon(d, method="exact").pvalue,
                                   delta=1e-12, msg=d)

    def test_zero_differences_are_dropped_before_an_exact_test(self):
        # scipy.stats.wilcoxon itself would switch to the normal approximation on seeing the zeros.
        a, b = ARM_A[:9], [x + dx for x, dx in zip(ARM_A[:9], [0, 0, 0, 3, -1, 7, 12, 5, 9])]
        t = vs.paired_wilcoxon(a, b)
        self.assertEqual((t.pairs, t.dropped, t.n, t.method), (9, 3, 6, "exact"))
        self.assertAlmostEqual(t.p, stats.wilcoxon([3, -1, 7, 12, 5, 9], method="exact").pvalue, delta=1e-12)
        self.assertAlmostEqual(t.p, enumerated_p(np.subtract(b, a)), delta=1e-12)

    def test_more_than_50_pairs_use_the_normal_approximation(self):
        rng = np.random.default_rng(4)
        a = rng.integers(0, 300, 80)
        b = a + rng.permutation(np.arange(1, 81)) * rng.choice([-1, 1], 80)  # 80 distinct |differences|
        t = vs.paired_wilcoxon(a, b)
        self.assertEqual((t.n, t.ties, t.method), (80, False, "approx"))
        self.assertAlmostEqual(t.p, stats.wilcoxon(b - a, method="approx").pvalue, delta=1e-12)
        # With ties: written out, z of min(W+, W-) with the tie-corrected variance, no continuity
        # correction.
        nonzero = (rng.integers(1, 12, 60) * rng.choice([-1, 1], 60)).astype(float)
        t = vs.paired_wilcoxon(np.zeros(60), nonzero)
        self.assertEqual((t.n, t.ties, t.method), (60, True, "approx"))
        ranks = stats.rankdata(np.abs(nonzero))
        n = len(nonzero)
        _, counts = np.unique(ranks, return_counts=True)
        variance = (n * (n + 1) * (2 * n + 1) - 0.5 * sum(c ** 3 - c for c in counts)) / 24
        z = (min(ranks[nonzero > 0].sum(), ranks[nonzero < 0].sum()) - n * (n + 1) / 4) / math.sqrt(variance)
        self.assertAlmostEqual(t.p, 2 * stats.norm.sf(abs(z)), delta=1e-12)
        self.assertAlmostEqual(t.p, stats.wilcoxon(nonzero, method="approx").pvalue, delta=1e-12)

    def test_all_pairs_equal_and_unequal_lengths(self):
        t = vs.paired_wilcoxon(ARM_A, ARM_A)
        self.assertEqual((t.pairs, t.dropped, t.n, t.method, t.p, t.median_difference), (12, 12, 0, None, None, 0.0))
        with self.assertRaises(ValueError):
            vs.paired_wilcoxon([1, 2], [1])


class Holm(unittest.TestCase):
    def test_a_hand_computed_family(self):
        # Sorted: 0.005 x 4 = 0.02; 0.01 x 3 = 0.03; 0.03 x 2 = 0.06; 0.04 x 1 = 0.04, raised to 0.06.
        for got, want in zip(vs.holm([0.01, 0.04, 0.03, 0.005]), [0.03, 0.06, 0.06, 0.02]):
            self.assertAlmostEqual(got, want, places=15)

    def test_capped_at_one_ties_and_small_families(self):
        self.assertEqual(vs.holm([0.5, 0.6]), [1.0, 1.0])
        self.assertEqual(vs.holm([0.02, 0.02]), [0.04, 0.04])
        self.assertEqual(vs.holm([0.3]), [0.3])
        self.assertEqual(vs.holm([]), [])


class TooFewPairs(unittest.TestCase):
    def test_the_smallest_exact_p_is_2_over_2_to_the_n(self):
        for n in range(1, 9):
            self.assertEqual(vs.smallest_exact_p(n), 2 / 2 ** n)
            # Every difference of one sign: scipy's exact p is that bound.
            self.assertAlmostEqual(stats.wilcoxon(np.arange(1, n + 1), method="exact").pvalue,
                                   min(1.0, 2 / 2 ** n), delta=1e-12)
        self.assertEqual(vs.smallest_exact_p(0), 1.0)
        self.assertGreaterEqual(vs.smallest_exact_p(5), 0.05)
        self.assertLess(vs.smallest_exact_p(6), 0.05)

    def test_the_verdict_says_when_n_is_too_small(self):
        five = vs.paired_wilcoxon([0] * 8, [0, 0, 0, 1, 2, 3, 4, 5])  # 8 pairs, 3 equal: n = 5
        self.assertEqual((five.n, five.dropped), (5, 3))
        self.assertEqual(report_comparison.verdict(five, vs.holm([five.p])[0]),
                         "n = 5 too small for any p below 0.05 (an exact test's smallest is 2/2^5 = 0.0625)")
        six = vs.paired_wilcoxon([0] * 8, [0, 0, 1, 2, 3, 4, 5, 6])
        self.assertAlmostEqual(six.p, 0.03125, delta=1e-12)
        self.assertEqual(report_comparison.verdict(six, six.p), "higher, significant (Holm p < 0.05)")
        self.assertEqual(report_comparison.verdict(six, 0.0625), "higher, not significant (Holm p ≥ 0.05)")
        self.assertEqual(report_comparison.verdict(vs.paired_wilcoxon([3] * 8, [3] * 8), None),
                         "every pair equal: no test")


def fixture_runs(arms_cm, regime=0, trial=0):
    """campaign_db.runs-like dicts of one regime x trial: arms_cm[variant][index] in cm."""
    return [{"regime": regime, "trial": trial, "variant": v, "run_index": i, "target_cm": cm, "status": "done"}
            for v, arm in enumerate(arms_cm) for i, cm in enumerate(arm)]


class ComparisonTables(unittest.TestCase):
    """report_comparison.group_tables on fixture runs: the numbers of the two tables."""

    def test_the_tables_of_one_trial(self):
        variants = [{"variant": v, "name": n, "settings": ""} for v, n in enumerate(["default", "b", "c"])]
        lines = []
        runs = fixture_runs([ARM_A, ARM_B, ARM_C])
        report_comparison.group_tables(lines, 0, 0, report_comparison.arms(runs, 0, 0), variants, "regime I")
        got = tables("\n".join(lines))
        distances = got["variants-regime-0-trial-0"]
        for v, arm in enumerate([ARM_A, ARM_B, ARM_C]):
            row = distances[v]
            self.assertEqual(row[4].split(), [f"{c / 100:.2f}" for c in arm])
            median, low, high = vs.median_interval([c / 100 for c in arm], vs.bootstrap_rng(0, 0, v))
            self.assertEqual(row[5], f"{median:.3f}")
            self.assertEqual(row[6], f"{low:.2f} – {high:.2f}")
            self.assertEqual([int(row[7]), int(row[8])], [vs.count_at_least(arm, 250), vs.count_at_least(arm, 300)])
        tests = got["wilcoxon-regime-0-trial-0"]
        p_b = stats.wilcoxon([d for d in np.subtract(ARM_B, ARM_A) if d], method="exact").pvalue
        p_c = permutation_p([d for d in np.subtract(ARM_C, ARM_A) if d])
        holm = vs.holm([p_b, p_c])
        self.assertEqual(tests[0][2:5], ["12", "1", "11"])
        self.assertEqual(tests[1][2:5], ["12", "2", "10"])
        self.assertEqual(tests[0][5].split(), [f"{d / 100:+.2f}" for d in B_MINUS_A])
        self.assertEqual(tests[1][5].split(), [f"{d / 100:+.2f}" for d in C_MINUS_A])
        self.assertEqual([tests[0][9], tests[1][9]], ["exact", "exact, mid-ranks"])
        self.assertEqual([float(tests[0][10]), float(tests[1][10])], [float(f"{p_b:.4g}"), float(f"{p_c:.4g}")])
        self.assertEqual([float(tests[0][11]), float(tests[1][11])], [float(f"{h:.4g}") for h in holm])
        self.assertEqual(tests[0][12], "higher, significant (Holm p < 0.05)")

    def test_too_few_runs_say_so_in_the_table(self):
        variants = [{"variant": v, "name": n, "settings": ""} for v, n in enumerate(["default", "b"])]
        lines = []
        runs = fixture_runs([[100, 120, 130, 150], [110, 125, 140, 150]])
        report_comparison.group_tables(lines, 0, 0, report_comparison.arms(runs, 0, 0), variants, "regime I")
        (row,) = tables("\n".join(lines))["wilcoxon-regime-0-trial-0"]
        self.assertEqual(row[2:5], ["4", "1", "3"])
        self.assertEqual(row[12], "n = 3 too small for any p below 0.05 (an exact test's smallest is 2/2^3 = 0.25)")

    def test_holm_over_many_variants_of_few_pairs_says_none_can_reach_005(self):
        # 4 variants against the default, 6 pairs each, every one higher: p = 2/2^6 = 0.03125 each, but
        # Holm's smallest is 4 x 0.03125 = 0.125.
        names = ["default", "b", "c", "d", "e"]
        variants = [{"variant": v, "name": n, "settings": ""} for v, n in enumerate(names)]
        base = [100, 120, 140, 160, 180, 200]
        arms = [base] + [[x + k * (i + 1) for i, x in enumerate(base)] for k in (1, 2, 3, 5)]
        lines = []
        runs = fixture_runs(arms)
        report_comparison.group_tables(lines, 0, 0, report_comparison.arms(runs, 0, 0), variants, "regime I")
        text = "\n".join(lines)
        self.assertIn("Holm over 4 tests (with at most n = 6 pairs no Holm p can be below 4 × 2/2^6 = 0.125: none "
                      "can reach 0.05):", text)
        rows = tables(text)["wilcoxon-regime-0-trial-0"]
        self.assertEqual([r[10] for r in rows], ["0.03125"] * 4)
        self.assertEqual([r[11] for r in rows], ["0.125"] * 4)
        self.assertEqual({r[12] for r in rows}, {"higher, not significant (Holm p ≥ 0.05)"})
        lines = []  # 8 pairs: 4 x 2/2^8 = 0.03125, so a Holm p below 0.05 is possible: no such sentence
        runs = fixture_runs([base + [220, 240]] + [[x + k * (i + 1) for i, x in enumerate(base + [220, 240])]
                                                   for k in (1, 2, 3, 5)])
        report_comparison.group_tables(lines, 0, 0, report_comparison.arms(runs, 0, 0), variants, "regime I")
        self.assertIn("Holm over 4 tests:", "\n".join(lines))


if __name__ == "__main__":
    unittest.main()
