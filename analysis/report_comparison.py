"""The report's comparison of a campaign's variants: per regime and trial, each variant's final
distances, their median with a bootstrap interval and the runs past 2.5 m and 3.0 m, and each
variant's paired Wilcoxon signed-rank test against variant 0 (the default) with Holm's correction;
and comparison.png, the paired distributions. The statistics are analysis/variant_stats.py's.

A run's final distance is its current target distance in whole centimetres (run_state.target_cm),
shown in metres. Runs pair by (regime, trial, index): the runs at one place of every variant drew the
same random numbers (docs/config.md, "Variants"), so their difference is the variants'.
"""

import os

import report_figures
import variant_stats as vs
from report_markdown import fmt, fmt_p, table

THRESHOLDS_CM = (250, 300)  # "runs past 2.5 m and 3.0 m": target_cm at least these
FIGURE = "comparison.png"


def arms(runs, regime, trial):
    """The runs of one regime x trial as {variant: {run_index: run}} (run: a campaign_db.runs dict)."""
    result = {}
    for r in runs:
        if r["regime"] == regime and r["trial"] == trial:
            result.setdefault(r["variant"], {})[r["run_index"]] = r
    return result


def paired_cm(reference, other):
    """The target_cm of the run indices both arms ({run_index: run}) hold, in index order:
    (reference's, other's)."""
    indices = sorted(set(reference) & set(other))
    return [reference[i]["target_cm"] for i in indices], [other[i]["target_cm"] for i in indices]


def summary(arm, regime, trial, variant):
    """(run indices, distances in cm, median m, low m, high m) of one arm ({run_index: run}): the
    median and its bootstrap interval from variant_stats.bootstrap_rng(regime, trial, variant)."""
    indices = sorted(arm)
    cm = [arm[i]["target_cm"] for i in indices]
    median, low, high = vs.median_interval([c / 100 for c in cm], vs.bootstrap_rng(regime, trial, variant))
    return indices, cm, median, low, high


def verdict(test, holm_p):
    """The Wilcoxon table's verdict of one PairedTest and its Holm-adjusted p (None without a test)."""
    if test.n == 0:
        return "every pair equal: no test"
    if vs.smallest_exact_p(test.n) >= vs.ALPHA:
        return (f"n = {test.n} too small for any p below {vs.ALPHA:g} (an exact test's smallest is "
                f"2/2^{test.n} = {vs.smallest_exact_p(test.n):.4g})")
    direction = ("higher" if test.w_plus > test.w_minus else "lower" if test.w_plus < test.w_minus
                 else "neither higher nor lower")
    if holm_p < vs.ALPHA:
        return f"{direction}, significant (Holm p < {vs.ALPHA:g})"
    return f"{direction}, not significant (Holm p ≥ {vs.ALPHA:g})"


def holm_bound(tests):
    """'' or, when Holm's correction over the defined exact tests leaves none a chance, why: the
    smallest Holm p is at least m times the smallest p, 2/2^n for the largest n."""
    exact = [t for t in tests if t.p is not None]
    if not exact or any(t.method == "approx" for t in exact):
        return ""
    m, n = len(exact), max(t.n for t in exact)
    bound = m * vs.smallest_exact_p(n)
    if m < 2 or vs.smallest_exact_p(n) >= vs.ALPHA or bound < vs.ALPHA:
        return ""  # one test, or each verdict says n is too small, or a Holm p below 0.05 is possible
    return (f" (with at most n = {n} pairs no Holm p can be below {m} × 2/2^{n} = {bound:.4g}: none can reach "
            f"{vs.ALPHA:g})")


def intro(lines, variants):
    """The section's heading and its statement of the statistics."""
    lines.append("## Variants compared")
    lines.append("")
    lines.append(
        f"Each run's final distance is its current target distance (`run_state.target_cm` / 100, m). Per regime "
        f"and trial, each variant's runs: their distances in run-index order, the median with its "
        f"{vs.CONFIDENCE:.0%} percentile-bootstrap interval ({vs.BOOTSTRAP_RESAMPLES:,} resamples of the runs "
        f"with replacement, drawn by numpy's `default_rng([{vs.BOOTSTRAP_SEED}, regime, trial, variant])`: seed "
        f"{vs.BOOTSTRAP_SEED}, analysis/variant_stats.py), and the runs that reached "
        + " and ".join(f"{t / 100:.1f} m" for t in THRESHOLDS_CM) + ".")
    lines.append("")
    lines.append(
        f"Each variant against variant 0 ({variants[0]['name']}): the two-sided Wilcoxon signed-rank test "
        "(`scipy.stats.wilcoxon`) of the paired differences (variant − variant 0), the runs paired by (regime, "
        "trial, index), which drew the same random numbers. Pairs of equal distances are dropped (zero_method "
        "'wilcox'; the table says how many), leaving n pairs; W+ and W− are the rank sums of the positive and "
        f"negative differences. For n ≤ {vs.EXACT_MAX_PAIRS} the p is exact: scipy's exact null distribution "
        "(method 'exact'), or where |differences| tie, the exact distribution of W+ over the 2^n equally likely "
        "sign patterns of the mid-ranks ('exact, mid-ranks': scipy 1.10's exact distribution assumes no ties); "
        "beyond, scipy's normal approximation with the tie correction and no continuity correction ('approx'). "
        "Holm's step-down correction runs over the variants compared with variant 0 in that regime and trial. "
        "An exact two-sided test of n pairs cannot give p below 2/2^n: for n ≤ 5 (at least 0.0625) no difference "
        f"can reach p < {vs.ALPHA:g}, and the verdict says so; over m tests no Holm p can be below m·2/2^n.")
    lines.append("")


def group_tables(lines, regime, trial, group, variants, label):
    """The distances and tests tables of one regime x trial; returns its panel for the figure:
    (title, [(variant name, run indices, metres, median, low, high)])."""
    rows, panel = [], []
    for v in variants:
        arm = group.get(v["variant"], {})
        indices, cm, median, low, high = summary(arm, regime, trial, v["variant"])
        interval = "n/a" if low is None else f"{low:.2f} – {high:.2f}"
        rows.append([v["variant"], v["name"], len(cm), sum(1 for i in indices if arm[i]["status"] != "done"),
                     " ".join(f"{c / 100:.2f}" for c in cm), fmt(median, 3), interval]
                    + [vs.count_at_least(cm, t) for t in THRESHOLDS_CM])
        panel.append((v["name"], indices, [c / 100 for c in cm], median, low, high))
    lines.append(f"### {label[0].upper() + label[1:]}")
    lines.append("")
    table(lines, f"variants-regime-{regime}-trial-{trial}",
          ["variant", "name", "runs", "not done", "final distances (m), by run index", "median (m)",
           f"{vs.CONFIDENCE:.0%} bootstrap interval (m)"] + [f"runs ≥ {t / 100:.1f} m" for t in THRESHOLDS_CM], rows)
    tests = [vs.paired_wilcoxon(*paired_cm(group.get(0, {}), group.get(v["variant"], {}))) for v in variants[1:]]
    adjusted = vs.holm_of_tests(tests)
    rows = []
    for i, (v, t) in enumerate(zip(variants[1:], tests)):
        reference, other = paired_cm(group.get(0, {}), group.get(v["variant"], {}))
        rows.append([f"{v['variant']} ({v['name']})", f"0 ({variants[0]['name']})", t.pairs, t.dropped, t.n,
                     " ".join(f"{(b - a) / 100:+.2f}" for a, b in zip(reference, other)),
                     fmt(None if t.median_difference is None else t.median_difference / 100, 3),
                     fmt(t.w_plus, 1), fmt(t.w_minus, 1), t.method or "n/a", fmt_p(t.p), fmt_p(adjusted[i]),
                     verdict(t, adjusted[i])])
    defined = sum(1 for t in tests if t.p is not None)
    lines.append(f"Wilcoxon signed-rank tests against variant 0, Holm over {defined} "
                 f"test{'s' if defined != 1 else ''}{holm_bound(tests)}:")
    lines.append("")
    table(lines, f"wilcoxon-regime-{regime}-trial-{trial}",
          ["variant", "against", "pairs", "equal pairs dropped", "n", "differences (m), by run index",
           "median difference (m)", "W+", "W−", "method", "p", "Holm p", "verdict"], rows)
    return label, panel


def section(lines, campaign, runs, variants, trial_no, trial_order, regime_label, out_dir):
    """Appends the comparison section for a campaign of two or more variants to `lines` and writes
    out_dir/comparison.png; returns the figure's path. campaign: campaign_db.campaign's dict; runs:
    campaign_db.runs (with target_cm: schema 6, as every campaign with variants); variants:
    campaign_db.variants; trial_no: the trials' numbers; trial_order: the trials in the order listed
    (campaign_db.trial_order: by initial distance); regime_label(g): 'regime I', ..."""
    intro(lines, variants)
    panels = []
    for g, morphology in enumerate(campaign["regimes"]):
        for t in trial_order:
            d0 = campaign["initial_distances"][t]
            label = f"{regime_label(g)} ({morphology}), trial {trial_no[t]} (d = {d0:.1f} m)"
            panels.append(group_tables(lines, g, t, arms(runs, g, t), variants, label))
    path = os.path.join(out_dir, FIGURE)
    report_figures.comparison(path, panels)
    lines.append("Each run's final distance, one column per variant; a grey line joins the runs of one (regime, "
                 f"trial, index) across the variants, black the median and its {vs.CONFIDENCE:.0%} bootstrap "
                 "interval.")
    lines.append("")
    lines.append(f"![Variants compared]({FIGURE})")
    lines.append("")
    return path
