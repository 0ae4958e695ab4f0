"""The tests of the paper's Fig. 4 (docs/fig4-plan.md, "The tests"), as pure functions of plain values:
two samples in, a test and its interval out. Which runs and which measure each sample holds is
report_fig4.py's (the report's Fig. 4 section, and the plan's analysis, reuse it).

- welch: Welch's unequal-variance t-test (scipy.stats.ttest_ind, equal_var=False), two-sided, with the
  difference of the means and its Welch (Welch–Satterthwaite) confidence interval: the paper's
  comparison of the best 30 % of runs.
- mann_whitney: the two-sided Mann–Whitney U test of every run, exact (mid-ranks where values tie),
  with the Hodges–Lehmann shift and its distribution-free confidence interval.
- fisher: Fisher's exact test (scipy.stats.fisher_exact), two-sided, of two counts of runs with a
  property (S3: a success at 3.0 m or further), with the conditional maximum-likelihood odds ratio
  and its exact interval (scipy.stats.contingency.odds_ratio).
- rank_sum_counts: the exact null distribution of a rank sum, which mann_whitney's p and interval
  read.
Holm's step-down correction over a family of these is variant_stats.holm_of_tests (every test here
has a `p`, None where the test is not defined).

Directions: every difference is the first sample's minus the second's (the reference trial's minus the
other's), so a positive difference, t or shift means the first is higher.
"""

import collections
import math

import numpy as np

CONFIDENCE = 0.95       # the intervals beside every test (docs/fig4-plan.md: "95 %")
EXACT_MAX_RUNS = 50     # mann_whitney's p and interval are exact up to this many runs in each sample

WelchTest = collections.namedtuple("WelchTest", "n_a n_b mean_a mean_b difference low high t df p note")
WelchTest.__doc__ = """Welch's t-test of samples a and b: their sizes and means, the difference of the
means (a − b) and its confidence interval (low, high), t, the Welch–Satterthwaite degrees of freedom
df and the two-sided p. t, df, p, low and high are None, and note says why, when the test is not
defined (fewer than two values in a sample, or no variance in either); the means are None for an
empty sample."""

ShiftTest = collections.namedtuple("ShiftTest", "n_a n_b u p method ties shift low high note")
ShiftTest.__doc__ = """A Mann–Whitney U test of samples a and b with its Hodges–Lehmann shift: the
sizes, U (of a: the pairs (a_i, b_j) with a_i > b_j, plus half those with a_i = b_j; scipy's U1), the
two-sided p and how it was computed (method: 'exact', 'exact, mid-ranks' where values tie, or
'approx'; None without a test), ties (whether any two of the values are equal), shift (the median of
every a_i − b_j) and its confidence interval (low, high: None where the samples are too small for
one at the level asked, note saying so). u, p and shift are None, and note says why, for an empty
sample."""

FisherTest = collections.namedtuple("FisherTest", "yes_a n_a yes_b n_b odds_ratio low high p note")
FisherTest.__doc__ = """Fisher's exact test of yes_a of n_a against yes_b of n_b: the conditional
maximum-likelihood odds ratio (of a against b: above 1, a's share is higher; 0 or inf where a cell is
empty) and its exact confidence interval (low, high), and the two-sided p. None, and note says why,
for an empty sample."""


def _mean(values):
    return sum(values) / len(values) if values else None


def welch(a, b, confidence=CONFIDENCE):
    """Welch's t-test of samples a and b (lists of floats) as a WelchTest: t and p are
    scipy.stats.ttest_ind(a, b, equal_var=False)'s; the interval is difference ± t_{df, (1 + confidence) / 2}
    × sqrt(var_a / n_a + var_b / n_b), the sample variances with n − 1."""
    n_a, n_b = len(a), len(b)
    mean_a, mean_b = _mean(a), _mean(b)
    difference = None if mean_a is None or mean_b is None else mean_a - mean_b
    if n_a < 2 or n_b < 2:
        return WelchTest(n_a, n_b, mean_a, mean_b, difference, None, None, None, None, None,
                         f"needs at least 2 runs per group (have {n_a} and {n_b})")
    var_a = sum((x - mean_a) ** 2 for x in a) / (n_a - 1)
    var_b = sum((x - mean_b) ** 2 for x in b) / (n_b - 1)
    if var_a == 0 and var_b == 0:
        return WelchTest(n_a, n_b, mean_a, mean_b, difference, None, None, None, None, None,
                         "not defined: no variance in either group" + (" (equal means)" if mean_a == mean_b else ""))
    from scipy import stats  # here, so that the rest is usable without scipy
    result = stats.ttest_ind(a, b, equal_var=False)
    se2 = var_a / n_a + var_b / n_b
    df = se2 ** 2 / ((var_a / n_a) ** 2 / (n_a - 1) + (var_b / n_b) ** 2 / (n_b - 1))
    half = float(stats.t.ppf((1 + confidence) / 2, df)) * math.sqrt(se2)
    return WelchTest(n_a, n_b, mean_a, mean_b, difference, difference - half, difference + half,
                     float(result.statistic), float(df), float(result.pvalue), "")


def rank_sum_counts(doubled_ranks, m):
    """How many of the m-element subsets of `doubled_ranks` (twice the mid-ranks of every value: whole
    numbers) have each doubled rank sum: a numpy array, index s the count of subsets summing to s. Under
    the null hypothesis every subset is equally likely to be the first sample's. Counted by dynamic
    programming over the values (exact while the counts stay below 2^53; beyond, to float precision)."""
    doubled = [int(r) for r in doubled_ranks]
    total = sum(doubled)
    counts = np.zeros((m + 1, total + 1))  # counts[k, s]: subsets of k of the values seen, summing to s
    counts[0, 0] = 1.0
    for r in doubled:
        counts[1:, r:] += counts[:-1, :total + 1 - r].copy()
    return counts[m]


def _exact_p(doubled, m, observed):
    """The two-sided p of a doubled rank sum `observed` of m of the `doubled` ranks: twice the smaller
    tail (at most 1), as scipy's exact Mann–Whitney p (its distribution is symmetric without ties) and
    scipy.stats.permutation_test's two-sided p."""
    counts = rank_sum_counts(doubled, m)
    whole = counts.sum()
    low = counts[:observed + 1].sum() / whole
    high = counts[observed:].sum() / whole
    return min(1.0, 2.0 * min(low, high))


def _shift_interval(differences, n_a, n_b, confidence):
    """(low, high) of the Hodges–Lehmann shift: the k-th smallest and k-th largest of the n_a × n_b
    differences, k the largest whole number with P(U <= k − 1) <= (1 − confidence) / 2 under the null
    distribution of U without ties (exact up to EXACT_MAX_RUNS per sample, else its normal
    approximation); (None, None) when even k = 1 is too wide (too few runs)."""
    mn = n_a * n_b
    tail = (1 - confidence) / 2
    if max(n_a, n_b) <= EXACT_MAX_RUNS:
        # U = (rank sum of a) − n_a (n_a + 1) / 2 over the ranks 1 .. N (no ties): doubled, 2 .. 2N.
        counts = rank_sum_counts(range(2, 2 * (n_a + n_b) + 1, 2), n_a)
        offset = n_a * (n_a + 1)  # the smallest doubled rank sum, U = 0
        cdf = np.cumsum(counts[offset::2]) / counts.sum()  # P(U <= u), u = 0 .. mn
        k = int(np.searchsorted(cdf, tail, side="right"))  # how many u have P(U <= u) <= tail
    else:
        from scipy import stats
        z = float(stats.norm.ppf(1 - tail))
        k = int(math.floor(mn / 2 - z * math.sqrt(mn * (n_a + n_b + 1) / 12)))
    if k < 1:
        return None, None
    ordered = np.sort(differences)
    return float(ordered[k - 1]), float(ordered[mn - k])


def mann_whitney(a, b, confidence=CONFIDENCE):
    """The two-sided Mann–Whitney U test of samples a and b (lists of numbers: whole cm, so that equal
    distances tie) as a ShiftTest. With at most EXACT_MAX_RUNS values in each sample, p is exact: the
    share of the equally likely assignments of the values' mid-ranks to the samples whose rank sum of a
    lies in a tail at least as extreme as the observed one, twice the smaller tail (scipy.stats.
    mannwhitneyu(method='exact') without ties; the exact permutation distribution with them, which
    scipy 1.10's 'exact' does not handle); beyond, scipy's normal approximation with the tie and
    continuity corrections ('approx'). The shift is the Hodges–Lehmann estimate, the median of every
    a_i − b_j, and its interval the order statistics of those differences that the U distribution
    without ties gives (Lehmann 1975; conservative where values tie)."""
    n_a, n_b = len(a), len(b)
    if n_a == 0 or n_b == 0:
        return ShiftTest(n_a, n_b, None, None, None, False, None, None, None,
                         f"needs runs in both groups (have {n_a} and {n_b})")
    from scipy import stats
    values = np.asarray(list(a) + list(b), dtype=float)
    ties = len(np.unique(values)) < len(values)
    doubled = np.rint(2 * stats.rankdata(values)).astype(int)
    observed = int(doubled[:n_a].sum())
    u = observed / 2 - n_a * (n_a + 1) / 2
    if max(n_a, n_b) <= EXACT_MAX_RUNS:
        method, p = ("exact, mid-ranks" if ties else "exact"), _exact_p(doubled, n_a, observed)
    else:
        method = "approx"
        p = float(stats.mannwhitneyu(a, b, alternative="two-sided", method="asymptotic").pvalue)
    differences = (np.asarray(a, dtype=float)[:, None] - np.asarray(b, dtype=float)[None, :]).ravel()
    low, high = _shift_interval(differences, n_a, n_b, confidence)
    note = "" if low is not None else f"too few runs for a {confidence:.0%} interval"
    return ShiftTest(n_a, n_b, float(u), float(p), method, bool(ties), float(np.median(differences)), low, high, note)


def fisher(yes_a, n_a, yes_b, n_b, confidence=CONFIDENCE):
    """Fisher's exact test, two-sided, of the 2 × 2 table [[yes_a, n_a − yes_a], [yes_b, n_b − yes_b]]
    as a FisherTest: p is scipy.stats.fisher_exact's (the tables at most as likely as the observed
    one); the odds ratio and its interval scipy.stats.contingency.odds_ratio(kind='conditional')'s
    (exact). A table where no run, or every run, has the property has p 1 and no odds ratio."""
    if n_a == 0 or n_b == 0:
        return FisherTest(yes_a, n_a, yes_b, n_b, None, None, None, None,
                          f"needs runs in both groups (have {n_a} and {n_b})")
    from scipy import stats
    from scipy.stats.contingency import odds_ratio
    table = [[yes_a, n_a - yes_a], [yes_b, n_b - yes_b]]
    p = float(stats.fisher_exact(table, alternative="two-sided")[1])
    if yes_a + yes_b == 0 or yes_a + yes_b == n_a + n_b:
        return FisherTest(yes_a, n_a, yes_b, n_b, None, None, None, p,
                          "no run has it" if yes_a + yes_b == 0 else "every run has it")
    ratio = odds_ratio(table, kind="conditional")
    interval = ratio.confidence_interval(confidence_level=confidence)
    return FisherTest(yes_a, n_a, yes_b, n_b, float(ratio.statistic), float(interval.low), float(interval.high), p, "")
