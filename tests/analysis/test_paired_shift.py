#!/usr/bin/python3
"""science/sensitivity/paired_shift.py, the paired Hodges–Lehmann shift and its exact interval:
against the enumeration of every sign pattern and against scipy's exact signed-rank test inverted
(the interval is the set of shifts that test does not reject), on fixture differences; and its
refusals of files that are not finished campaigns with variants. No campaign is run.

  /usr/bin/python3 -m unittest discover -s tests/analysis -p 'test_paired_shift.py' -v
"""

import itertools
import os
import sqlite3
import statistics
import sys
import tempfile
import unittest

from scipy import stats

import analysis_path  # noqa: F401  (puts analysis/ on sys.path)

sys.path.insert(0, os.path.join(analysis_path.ROOT, "science", "sensitivity"))
import paired_shift  # noqa: E402

# Paired differences (m) without ties among the values or their magnitudes: the study's mount_centre
# distances (8 pairs) and a 10-pair set with both signs.
STUDY_LIKE = [1.19, 1.88, 0.81, -2.99, 0.14, 0.22, 0.23, -1.71]
TEN = [0.31, -0.12, 0.57, 1.44, -0.83, 0.26, 0.95, 0.08, -0.41, 1.12]
ALPHA = 0.05


def enumerated_counts(n):
    counts = [0] * (n * (n + 1) // 2 + 1)
    for signs in itertools.product((0, 1), repeat=n):
        counts[sum(rank for rank, s in zip(range(1, n + 1), signs) if s)] += 1
    return counts


class SignedRankCounts(unittest.TestCase):
    def test_equal_the_enumeration_of_every_sign_pattern(self):
        for n in range(1, 11):
            self.assertEqual(paired_shift.signed_rank_counts(n), enumerated_counts(n), n)


class PairedShift(unittest.TestCase):
    def test_the_shift_is_the_median_of_the_walsh_averages(self):
        d = [1.0, 2.0, 4.0]  # Walsh averages 1, 1.5, 2, 2.5, 3, 4
        self.assertEqual(paired_shift.walsh_averages(d), [1.0, 1.5, 2.0, 2.5, 3.0, 4.0])
        shift, low, high, level = paired_shift.paired_shift(d)
        self.assertEqual(shift, 2.25)
        # 3 pairs: the smallest two-sided p is 2/8, so no 95 % interval exists.
        self.assertEqual((low, high, level), (None, None, None))
        for d in (STUDY_LIKE, TEN):
            self.assertAlmostEqual(paired_shift.paired_shift(d)[0],
                                   statistics.median(paired_shift.walsh_averages(d)), places=12)

    def test_eight_pairs_give_the_4th_and_33rd_walsh_averages_at_96_1_percent(self):
        walsh = paired_shift.walsh_averages(STUDY_LIKE)
        shift, low, high, level = paired_shift.paired_shift(STUDY_LIKE)
        self.assertEqual((low, high), (walsh[3], walsh[32]))  # P(T+ <= 3) = 5/256 <= 0.025 < 7/256
        self.assertAlmostEqual(level, 1 - 2 * 5 / 256, places=12)

    def test_the_interval_is_the_set_of_shifts_the_exact_signed_rank_test_keeps(self):
        for d in (STUDY_LIKE, TEN):
            shift, low, high, level = paired_shift.paired_shift(d, 1 - ALPHA)
            walsh = paired_shift.walsh_averages(d)
            # Between consecutive Walsh averages (and beyond both ends) no d_i - theta is zero and no two
            # |d_i - theta| tie, so scipy's exact p is the exact one there.
            probes = ([walsh[0] - 1] + [(a + b) / 2 for a, b in zip(walsh, walsh[1:]) if a != b] + [walsh[-1] + 1])
            kept = []
            for theta in probes:
                p = stats.wilcoxon([x - theta for x in d], method="exact").pvalue
                inside = low < theta < high
                self.assertEqual(p > ALPHA, inside, f"theta {theta}: p {p}, interval {low} to {high}")
                kept.append(inside)
            self.assertTrue(any(kept) and not all(kept))

    def test_a_shifted_sample_shifts_its_estimate_and_interval(self):
        a = paired_shift.paired_shift(TEN)
        b = paired_shift.paired_shift([x + 0.5 for x in TEN])
        for x, y in zip(a[:3], b[:3]):
            self.assertAlmostEqual(y - x, 0.5, places=12)
        self.assertEqual(a[3], b[3])


class Refusals(unittest.TestCase):
    def test_a_file_that_is_not_a_campaign_exits_2(self):
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "other.db")
            with sqlite3.connect(path) as conn:
                conn.execute("CREATE TABLE t (x)")
            conn.close()
            self.assertEqual(paired_shift.main(["--db", path]), 2)
            self.assertEqual(paired_shift.main(["--db", os.path.join(tmp, "missing.db")]), 2)

    def test_a_confidence_outside_0_1_exits_2(self):
        self.assertEqual(paired_shift.main(["--db", "unused.db", "--confidence", "1.5"]), 2)


if __name__ == "__main__":
    unittest.main()
