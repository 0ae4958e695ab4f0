"""The statistics of the paper's Fig. 4 and Fig. 3, as pure functions of plain values.

- best_count / best_runs: the paper keeps, per regime and trial, the 30 of 100 runs with the best
  final performance; for another number of runs the same 30 %, rounded half up, at least one.
  Ties are broken by run id (the lower first), so the choice is deterministic.
- mean_se: the mean and the standard error of the mean (sample standard deviation / sqrt(n)).
- welch: Welch's unequal-variance t-test (scipy.stats.ttest_ind, equal_var=False), two-sided.
- marked_successes: Fig. 3's successful controllers at each 0.2 m step of target distance.
- cumulative_mutations: Fig. 3b's x axis, the genes replaced along the lineage.
"""

import math

BEST_FRACTION = 0.3  # the paper's 30 of 100
MARK_STEP = 0.2      # m: Fig. 3 marks the first success at 0.0, 0.2, ... m beyond the initial distance
EPSILON = 1e-6       # m: distances are sums of 0.01 m steps, compared with this tolerance


def best_count(n):
    """How many of n runs the Fig. 4 groups keep: 30 % rounded half up, at least 1 (0 for none)."""
    if n <= 0:
        return 0
    return max(1, math.floor(BEST_FRACTION * n + 0.5))


def best_runs(runs):
    """The best best_count(len(runs)) of `runs` (dicts with run_id and target_distance) by final
    performance, best first; ties by run_id."""
    ranked = sorted(runs, key=lambda r: (-r["target_distance"], r["run_id"]))
    return ranked[:best_count(len(runs))]


def mean_se(values):
    """(mean, standard error) of `values`; the standard error is nan for fewer than two values,
    both are nan for none."""
    n = len(values)
    if n == 0:
        return math.nan, math.nan
    mean = sum(values) / n
    if n < 2:
        return mean, math.nan
    variance = sum((v - mean) ** 2 for v in values) / (n - 1)
    return mean, math.sqrt(variance / n)


def welch(a, b):
    """Welch's t-test of samples a and b: (t, p, note). t and p are None, and note says why, when the
    test is not defined (fewer than two values in a sample, or no variance in either)."""
    if len(a) < 2 or len(b) < 2:
        return None, None, f"needs at least 2 runs per group (have {len(a)} and {len(b)})"
    if _variance(a) == 0 and _variance(b) == 0:
        return None, None, "not defined: no variance in either group" + (
            " (equal means)" if sum(a) / len(a) == sum(b) / len(b) else "")
    from scipy import stats  # imported here so that the rest is usable without scipy
    result = stats.ttest_ind(a, b, equal_var=False)
    return float(result.statistic), float(result.pvalue), ""


def _variance(values):
    mean = sum(values) / len(values)
    return sum((v - mean) ** 2 for v in values)


def marked_successes(successes, initial_distance, step=MARK_STEP):
    """The first success at or beyond each initial_distance + k * step (k = 0, 1, ...), in order; a
    success marks at most one step (the one it reached first). `successes` are dicts in seq order
    with target_distance."""
    marked = []
    k = 0
    for s in successes:
        if s["target_distance"] + EPSILON >= initial_distance + k * step:
            marked.append(dict(s, mark_distance=round(initial_distance + k * step, 6)))
            # Skip the steps this success jumped past (it cannot: distances grow by 0.01 m, but a
            # campaign's harden_distance is configurable).
            while s["target_distance"] + EPSILON >= initial_distance + k * step:
                k += 1
    return marked


def cumulative_mutations(lineage, steps_spent):
    """The genes replaced along the lineage up to the last parent adopted at or before the run had
    spent `steps_spent` steps (the parent in charge then). `lineage` is in ordinal order with
    replaced and steps_spent; ordinal 0 (the random initial parent) counts none."""
    total = 0
    for entry in lineage:
        if entry["steps_spent"] > steps_spent:
            break
        if entry["ordinal"] > 0:
            total += entry["replaced"]
    return total
