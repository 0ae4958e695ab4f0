"""The report's Fig. 4 under each reading of performance, and its tests: per regime, a reference trial
(the paper's trial 1) against the others, and the runs that succeeded 3.0 m away or further.

The measures (docs/fig4-plan.md, "The measures"; store/fig4.sql's fig4_ranked_runs holds them per run):
P, the furthest target (the ruled performance: the target distance at the end); G, the distance
gained (P minus the trial's initial distance); S3, whether the run ever succeeded with the target at
fig4_layout.far_target_cm (3.0 m) or further. The tests (fig4_stats.py): Welch's t on the best 30 %
of runs (the paper's comparison), the Mann–Whitney U test over every run (in whole cm), Fisher's
exact test on the counts with S3; each family of comparisons gets Holm's step-down correction
(variant_stats.holm_of_tests), and each family is named where its table is written.

Built for reuse: a family is made of explicit Comparisons (regime, reference trial, other trial,
measure), so the report's families (the reference against every other trial) and the plan's (trial
1 against trials 3, 5 and 7; Fisher's test of trial 1 against 7 alone) are the same functions over
different lists. Values come from campaign_db.fig4_ranked_runs: {(regime, trial): [run, ...]}.
"""

import collections
import math

import fig4_stats as fs
import variant_stats as vs
from report_markdown import fmt, fmt_p, table

Measure = collections.namedtuple("Measure", "key name metres cm")
Measure.__doc__ = """A reading of performance: its letter (P, G), its name, and the keys of a
campaign_db.fig4_ranked_runs run holding it in metres and in whole cm."""
MEASURES = (Measure("P", "furthest target", "target_distance", "target_cm"),
            Measure("G", "distance gained", "gained", "gained_cm"))

# A distance is a sum of harden steps (0.01 m by default, any size above 0): 2.5 m may be stored as
# 2.4999999999999907. Welch's t takes distances rounded to a nanometre, far below any step, so that
# equal distances are equal numbers (two best runs at 2.5 m have no variance, not 1e-31 of it).
DISTANCE_DIGITS = 9

Comparison = collections.namedtuple("Comparison", "regime reference other measure")
Comparison.__doc__ = """One test's groups: trial `reference` against trial `other` (0-based positions in
the config) of `regime`, under `measure` (a Measure; None for S3, which has one reading)."""

Family = collections.namedtuple("Family", "name comparisons tests adjusted")
Family.__doc__ = """A named family of tests: its comparisons, the test of each (fig4_stats' WelchTest,
ShiftTest or FisherTest) and each one's Holm-adjusted p over the tests of the family that have a p
(None in the place of one without)."""


def fig4_rows(cells, best, regime, trials, trial_no, initial_distances, measure, points):
    """Fig. 4 of `regime` under `measure` (a Measure), from campaign_db.fig4_cells and fig4_best_runs
    (of one variant, or of every run): (the figure's trials [(label, trial number, means, ses)] for
    report_figures.fig4, the table's rows [trial, d, best runs, run ids, one "mean ± se" per point]),
    the trials in the order given (campaign_db.trial_order: by distance); `points` cells each (a group
    without runs has none in the views: n/a everywhere)."""
    mean_key, se_key = ("mean", "se") if measure.key == "P" else ("gained_mean", "gained_se")
    no_cells = [{"n": 0, mean_key: math.nan, se_key: math.nan, "runs": 0, "best_runs": 0, "not_done": 0}] * points
    trials_plot, rows = [], []
    for t in trials:
        group_cells = cells.get((regime, t), no_cells)
        group_best = best.get((regime, t), [])
        means, ses, texts = [], [], []
        for cell in group_cells:
            means.append(cell[mean_key])
            ses.append(0.0 if math.isnan(cell[se_key]) else cell[se_key])
            text = f"{fmt(cell[mean_key])} ± {fmt(cell[se_key])}"
            if cell["n"] != cell["best_runs"]:
                text += f" (n={cell['n']})"
            if cell["not_done"]:
                text += f" ({cell['not_done']} not done)"
            texts.append(text)
        d0 = initial_distances[t]
        trials_plot.append((f"trial {trial_no[t]} (d = {d0:.1f} m)", trial_no[t], means, ses))
        rows.append([trial_no[t], fmt(d0, 2), f"{len(group_best)} of {group_cells[0]['runs']}",
                     " ".join(str(r["run_id"]) for r in group_best)] + texts)
    return trials_plot, rows


def comparisons(regime, reference, others, measures=MEASURES):
    """The comparisons of trial `reference` against each of `others` under each of `measures`,
    measure by measure (every trial under P, then under G); measures=(None,) for S3."""
    return [Comparison(regime, reference, other, m) for m in measures for other in others]


def best_values(ranked, regime, trial, measure):
    """The group's best runs' values of `measure` in metres, best first (what Welch's t compares),
    rounded to DISTANCE_DIGITS decimals."""
    return [round(r[measure.metres], DISTANCE_DIGITS) for r in ranked.get((regime, trial), []) if r["best"]]


def all_cm(ranked, regime, trial, measure):
    """Every run's value of `measure` in whole cm, in rank order (what the Mann–Whitney test compares)."""
    return [r[measure.cm] for r in ranked.get((regime, trial), [])]


def far_count(ranked, regime, trial):
    """(runs with S3, runs) of the group."""
    group = ranked.get((regime, trial), [])
    return sum(1 for r in group if r["far_success"]), len(group)


def _family(name, chosen, tests):
    return Family(name, list(chosen), tests, vs.holm_of_tests(tests))


def welch_family(name, ranked, chosen):
    """Welch's t-test of the best runs of each comparison's two trials, Holm over them."""
    return _family(name, chosen, [fs.welch(best_values(ranked, c.regime, c.reference, c.measure),
                                           best_values(ranked, c.regime, c.other, c.measure)) for c in chosen])


def mann_whitney_family(name, ranked, chosen):
    """The Mann–Whitney U test of every run of each comparison's two trials (whole cm), Holm over them."""
    return _family(name, chosen, [fs.mann_whitney(all_cm(ranked, c.regime, c.reference, c.measure),
                                                  all_cm(ranked, c.regime, c.other, c.measure)) for c in chosen])


def fisher_family(name, ranked, chosen):
    """Fisher's exact test of the runs with S3 of each comparison's two trials, Holm over them."""
    return _family(name, chosen, [fs.fisher(*far_count(ranked, c.regime, c.reference),
                                            *far_count(ranked, c.regime, c.other)) for c in chosen])


def verdict(sign, p, adjusted, reference_label, note=""):
    """'trial 1 higher, significant (Holm p < 0.05)' and the like: `sign` > 0 when the reference is
    higher; `note` when the test has no p."""
    if p is None:
        return note or "no test"
    direction = (f"{reference_label} higher" if sign > 0 else f"{reference_label} lower" if sign < 0
                 else "neither higher nor lower")
    return direction + (f", significant (Holm p < {vs.ALPHA:g})" if adjusted < vs.ALPHA else
                        f", not significant (Holm p ≥ {vs.ALPHA:g})")


def _interval(low, high, scale=1.0, digits=4):
    return "n/a" if low is None else f"{fmt(low / scale, digits)} to {fmt(high / scale, digits)}"


def _pair(c, trial_no):
    return f"{trial_no[c.reference]} vs {trial_no[c.other]}"


def _measure(m):
    return f"{m.key} ({m.name})"


def holm_caption(family):
    """The family's name and how many tests Holm's correction ran over."""
    m = sum(1 for t in family.tests if t.p is not None)
    return (f"Holm's correction over the family \"{family.name}\": {m} test{'s' if m != 1 else ''} with a p"
            + (f" (of {len(family.tests)})" if m != len(family.tests) else ""))


def welch_table(lines, table_id, family, trial_no):
    """The Welch family's table: per comparison the best runs' means, their difference with its 95 %
    interval, t, df, p, Holm p and the verdict."""
    rows = []
    for c, t, adjusted in zip(family.comparisons, family.tests, family.adjusted):
        rows.append([_pair(c, trial_no), _measure(c.measure), f"{t.n_a} vs {t.n_b}", fmt(t.mean_a), fmt(t.mean_b),
                     fmt(t.difference), _interval(t.low, t.high), fmt(t.t, 3), fmt(t.df, 2), fmt_p(t.p),
                     fmt_p(adjusted), verdict(t.t or 0, t.p, adjusted, f"trial {trial_no[c.reference]}", t.note)])
    table(lines, table_id, ["trials", "measure", "best runs", "mean reference (m)", "mean other (m)",
                            "difference (m)", f"{fs.CONFIDENCE:.0%} interval (m)", "t", "df", "p", "Holm p", "verdict"],
          rows)


def mann_whitney_table(lines, table_id, family, trial_no):
    """The Mann–Whitney family's table: per comparison U, how p was computed, p, Holm p, the
    Hodges–Lehmann shift with its 95 % interval (m) and the verdict."""
    rows = []
    for c, t, adjusted in zip(family.comparisons, family.tests, family.adjusted):
        sign = 0 if t.u is None else t.u - t.n_a * t.n_b / 2
        rows.append([_pair(c, trial_no), _measure(c.measure), f"{t.n_a} vs {t.n_b}", fmt(t.u, 1), t.method or "n/a",
                     fmt_p(t.p), fmt_p(adjusted), fmt(None if t.shift is None else t.shift / 100, 2),
                     _interval(t.low, t.high, 100.0, 2) + (f" ({t.note})" if t.note and t.p is not None else ""),
                     verdict(sign, t.p, adjusted, f"trial {trial_no[c.reference]}", t.note)])
    table(lines, table_id, ["trials", "measure", "runs", "U", "method", "p", "Holm p", "Hodges–Lehmann shift (m)",
                            f"{fs.CONFIDENCE:.0%} interval (m)", "verdict"], rows)


def far_table(lines, table_id, ranked, regime, trials, trial_no, initial_distances):
    """Per trial (in the order given) of `regime`: its runs, those with S3 and their successes at the
    far target or beyond."""
    rows = []
    for t in trials:
        group = ranked.get((regime, t), [])
        yes, n = far_count(ranked, regime, t)
        rows.append([trial_no[t], fmt(initial_distances[t], 2), n, yes, sum(r["far_successes"] for r in group)])
    table(lines, table_id, ["trial", "d (m)", "runs", "runs with S3", "their successes at the far target or beyond"],
          rows)


def fisher_table(lines, table_id, family, trial_no):
    """The Fisher family's table: per comparison the counts, the odds ratio with its 95 % interval, p,
    Holm p and the verdict."""
    rows = []
    for c, t, adjusted in zip(family.comparisons, family.tests, family.adjusted):
        sign = 0 if not t.n_a or not t.n_b else t.yes_a / t.n_a - t.yes_b / t.n_b
        rows.append([_pair(c, trial_no), f"{t.yes_a} of {t.n_a} vs {t.yes_b} of {t.n_b}",
                     fmt(t.odds_ratio, 3), _interval(t.low, t.high, 1.0, 3), fmt_p(t.p), fmt_p(adjusted),
                     verdict(sign, t.p, adjusted, f"trial {trial_no[c.reference]}", t.note)
                     + (f" ({t.note})" if t.note and t.p is not None else "")])
    table(lines, table_id, ["trials", "runs with S3", "odds ratio", f"{fs.CONFIDENCE:.0%} interval", "p", "Holm p",
                            "verdict"], rows)


def trials_text(numbers):
    """'trial 3', 'trials 3 and 5', 'trials 3, 5 and 7'."""
    names = [str(n) for n in numbers]
    if len(names) == 1:
        return "trial " + names[0]
    return "trials " + ", ".join(names[:-1]) + " and " + names[-1]


def tests_section(lines, ranked, regime, reference, others, trial_no, initial_distances, regime_label, far_cm,
                  table_id):
    """The report's tests of regime `regime`: trial `reference` against each of `others` (in their
    order) under P and G by Welch's t on the best runs and by the Mann–Whitney test over all runs, and
    the runs with S3 per trial with Fisher's test of the same pairs; three named families, Holm's
    correction over each. table_id(name) gives a table's id (the report's variant suffix)."""
    trials = trials_text([trial_no[t] for t in others])
    reference_label = f"trial {trial_no[reference]} (d = {initial_distances[reference]:.1f} m)"
    welch = welch_family(f"{regime_label}: Welch, trial {trial_no[reference]} against {trials} under P and G",
                         ranked, comparisons(regime, reference, others))
    lines.append(f"Welch's t-test (two-sided) of {reference_label} against each other trial, final performance of "
                 "the best runs, under each reading of performance: P, the furthest target (the target distance at "
                 "the end), and G, the distance gained (P minus the trial's initial distance); the difference of the "
                 f"means (reference − other) with its {fs.CONFIDENCE:.0%} Welch interval. {holm_caption(welch)}.")
    lines.append("")
    welch_table(lines, table_id(f"welch-regime-{regime}"), welch, trial_no)
    mann_whitney = mann_whitney_family(
        f"{regime_label}: Mann–Whitney, trial {trial_no[reference]} against {trials} under P and G",
        ranked, comparisons(regime, reference, others))
    lines.append("The Mann–Whitney U test (two-sided) of every run of the same trials, their distances in whole cm "
                 "(so that equal distances tie); U counts the pairs where the reference run is further (ties half); "
                 f"the p is exact up to {fs.EXACT_MAX_RUNS} runs a trial (over the mid-ranks where distances tie: "
                 "'exact, mid-ranks'), else scipy's normal approximation ('approx'); the Hodges–Lehmann shift (the "
                 f"median of every reference − other difference) with its distribution-free {fs.CONFIDENCE:.0%} "
                 f"interval. {holm_caption(mann_whitney)}.")
    lines.append("")
    mann_whitney_table(lines, table_id(f"mann-whitney-regime-{regime}"), mann_whitney, trial_no)
    lines.append(f"S3: the runs with any success at a target {far_cm / 100:.1f} m away or further (a success's target "
                 "distance rounded to the cm), a measure that does not depend on how performance is read:")
    lines.append("")
    far_table(lines, table_id(f"far-regime-{regime}"), ranked, regime, [reference] + list(others), trial_no,
              initial_distances)
    fisher = fisher_family(f"{regime_label}: Fisher on S3, trial {trial_no[reference]} against {trials}",
                           ranked, comparisons(regime, reference, others, (None,)))
    lines.append(f"Fisher's exact test (two-sided) of the runs with S3, {reference_label} against each other trial; "
                 f"the conditional maximum-likelihood odds ratio (reference against other) with its exact "
                 f"{fs.CONFIDENCE:.0%} interval. {holm_caption(fisher)}.")
    lines.append("")
    fisher_table(lines, table_id(f"fisher-regime-{regime}"), fisher, trial_no)
    return welch, mann_whitney, fisher
