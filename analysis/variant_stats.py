"""The statistics of the report's comparison of variants, as pure functions of plain values.

A campaign's variants run the same runs (regime, trial, index) with the same random numbers, so an
arm's runs are paired with the default's; these functions compare them (analysis/report_comparison.py
writes the tables). Distances are whole centimetres (run_state.target_cm), so that equal distances
are equal numbers: a pair that differs by 1e-14 m of rounding is a tie, not a difference.

- median_interval: the median and its percentile-bootstrap interval, from a generator passed in.
- bootstrap_rng: that generator for one regime x trial x variant, seeded from BOOTSTRAP_SEED.
- count_at_least: how many distances reach a threshold.
- paired_wilcoxon: the two-sided Wilcoxon signed-rank test of paired distances (scipy.stats.wilcoxon;
  exact with ties too, which scipy 1.10 cannot: exact_p_with_ties).
- exact_p_with_ties: the exact two-sided p of the signed-rank statistic over mid-ranks.
- holm: Holm's step-down adjustment of a family of p-values.
- holm_of_tests: the same over a family of PairedTests, None where a test has no p.
- smallest_exact_p: the smallest two-sided p an exact signed-rank test of n pairs can give.
"""

import collections
import warnings

import numpy as np

BOOTSTRAP_SEED = 26          # issue 26; with (regime, trial, variant): bootstrap_rng
BOOTSTRAP_RESAMPLES = 10_000
CONFIDENCE = 0.95
EXACT_MAX_PAIRS = 50         # scipy.stats.wilcoxon's own limit for its exact distribution ('auto')
ALPHA = 0.05                 # the level the report's verdicts use

PairedTest = collections.namedtuple(
    "PairedTest", "pairs dropped n ties method w_plus w_minus statistic p median_difference")
PairedTest.__doc__ = """One paired signed-rank test: pairs (given), dropped (pairs with a zero
difference, left out: zero_method 'wilcox'), n (the pairs tested), ties (whether two nonzero
|differences| are equal), method ('exact': scipy's exact distribution; 'exact, mid-ranks': with ties,
exact_p_with_ties; 'approx': scipy's normal approximation; None when n = 0), w_plus and w_minus (the
sums of the ranks of the positive and negative differences), statistic (min(w_plus, w_minus),
scipy's two-sided statistic; None when n = 0), p (two-sided; None when n = 0) and median_difference
(of all pairs, zeros included, in the unit given; None without pairs)."""


def bootstrap_rng(regime, trial, variant, seed=BOOTSTRAP_SEED):
    """numpy.random.default_rng seeded with [seed, regime, trial, variant]: each group's interval
    has its own stream, so it does not depend on which other groups or variants a campaign holds
    (a grown campaign keeps its intervals)."""
    return np.random.default_rng([seed, regime, trial, variant])


def median_interval(values, rng, resamples=BOOTSTRAP_RESAMPLES, confidence=CONFIDENCE):
    """(median, low, high) of `values`: low and high bound the percentile bootstrap interval at
    `confidence`, from `resamples` resamples of len(values) values drawn with replacement by `rng`
    (a numpy Generator: rng.integers(0, n, (resamples, n)), the draws of scipy.stats.bootstrap with
    vectorized=True and batch=None), cut at np.percentile's linear interpolation. (None, None, None)
    for no values; low and high None for one value (nothing to resample)."""
    data = np.asarray(values, dtype=float)
    if data.size == 0:
        return None, None, None
    median = float(np.median(data))
    if data.size < 2:
        return median, None, None
    medians = np.median(data[rng.integers(0, data.size, (resamples, data.size))], axis=-1)
    tail = (1 - confidence) / 2 * 100
    low, high = np.percentile(medians, [tail, 100 - tail])
    return median, float(low), float(high)


def count_at_least(values, threshold):
    """How many of `values` are at least `threshold` (same unit: whole cm for distances)."""
    return sum(1 for v in values if v >= threshold)


def paired_wilcoxon(reference, other):
    """The two-sided Wilcoxon signed-rank test of other[i] - reference[i] (equal lengths, pairs by
    position), as a PairedTest. Zero differences are dropped first (zero_method 'wilcox'). Up to
    EXACT_MAX_PAIRS pairs the p is exact: scipy.stats.wilcoxon's exact distribution without ties among
    the |differences|, exact_p_with_ties with them (scipy 1.10's exact distribution assumes none and
    would truncate the mid-rank sum); beyond, scipy's normal approximation with the tie correction and
    no continuity correction. Raises ValueError for lengths that differ."""
    if len(reference) != len(other):
        raise ValueError(f"paired samples of different lengths ({len(reference)} and {len(other)})")
    differences = np.asarray(other, dtype=float) - np.asarray(reference, dtype=float)
    median_difference = float(np.median(differences)) if differences.size else None
    nonzero = differences[differences != 0]
    n = int(nonzero.size)
    dropped = int(differences.size) - n
    if n == 0:
        return PairedTest(len(differences), dropped, 0, False, None, 0.0, 0.0, None, None, median_difference)
    from scipy import stats  # here, so that the rest is usable without scipy
    ranks = stats.rankdata(np.abs(nonzero))
    w_plus, w_minus = float(ranks[nonzero > 0].sum()), float(ranks[nonzero < 0].sum())
    ties = len(np.unique(np.abs(nonzero))) < n
    if n <= EXACT_MAX_PAIRS and ties:
        method, p = "exact, mid-ranks", exact_p_with_ties(nonzero)
    else:
        method = "exact" if n <= EXACT_MAX_PAIRS else "approx"
        with warnings.catch_warnings():  # scipy's warnings about small samples: the report states n
            warnings.simplefilter("ignore")
            p = float(stats.wilcoxon(nonzero, zero_method="wilcox", correction=False, alternative="two-sided",
                                     method=method).pvalue)
    return PairedTest(len(differences), dropped, n, ties, method, w_plus, w_minus, min(w_plus, w_minus), p,
                      median_difference)


def exact_p_with_ties(nonzero):
    """The exact two-sided p of the signed-rank statistic of the nonzero differences `nonzero`: under
    the null hypothesis each of the 2^n sign patterns of their mid-ranks is equally likely, and p is
    the share of patterns whose W+ lies at least as far from its mean as the observed one (the
    distribution is symmetric: scipy's exact p where there are no ties). Counted by dynamic
    programming over the doubled mid-ranks, which are integers."""
    from scipy import stats
    doubled = np.rint(2 * stats.rankdata(np.abs(nonzero))).astype(int)
    total = int(doubled.sum())
    counts = np.zeros(total + 1)  # counts[s]: sign patterns whose doubled W+ is s (exact below 2^53)
    counts[0] = 1.0
    for r in doubled:
        shifted = np.zeros_like(counts)
        shifted[r:] = counts[:total + 1 - r]
        counts += shifted
    observed = abs(2 * int(doubled[np.asarray(nonzero) > 0].sum()) - total)
    extreme = np.abs(2 * np.arange(total + 1) - total) >= observed
    return min(1.0, float(counts[extreme].sum() / 2.0 ** len(doubled)))


def holm(pvalues):
    """Holm's step-down adjustment of the family `pvalues` (a list of floats), in their order: the
    k-th smallest p (k = 1..m) becomes max over j <= k of min(1, (m - j + 1) p_(j))."""
    adjusted = [0.0] * len(pvalues)
    running = 0.0
    for rank, i in enumerate(sorted(range(len(pvalues)), key=lambda i: pvalues[i])):
        running = max(running, min(1.0, (len(pvalues) - rank) * pvalues[i]))
        adjusted[i] = running
    return adjusted


def holm_of_tests(tests):
    """Holm's adjustment (holm) over the PairedTests of `tests` that have a p, in their order; None in
    the place of a test without one (no nonzero pair)."""
    defined = [i for i, t in enumerate(tests) if t.p is not None]
    adjusted = dict(zip(defined, holm([tests[i].p for i in defined])))
    return [adjusted.get(i) for i in range(len(tests))]


def smallest_exact_p(n):
    """The smallest two-sided p an exact signed-rank test of n nonzero pairs can give, with or
    without ties: 2 / 2^n (every difference of one sign is the most extreme of the 2^n equally likely
    sign patterns, once per side), capped at 1. n <= 5 gives at least 0.0625: no exact test of so few
    pairs can reach p < 0.05 (a normal approximation can, wrongly)."""
    return min(1.0, 2.0 / 2 ** n)
