#!/usr/bin/python3
"""The pre-registered sensitivity study's measures and tests (docs/sensitivity-plan.md, issue 28),
for every run of every arm of a campaign of variants (one regime, one trial).

    /usr/bin/python3 analysis/sensitivity_study.py --db study.db --out study/ [--count 200] [-j 2]
        [--chainlab PATH] [--allow-unfinished]

Per run, as the plan's "The measures" defines them:
- the final distance: run_state.target_cm (whole centimetres on the scaffold's grid), and whether it
  reached 2.5 m and 3.0 m;
- the success margins: each success's fitness minus 1.825 (campaign_db.SUCCESS_FITNESS), their
  median (under `model.fitness_form = "eqn3"` the fitness is 1 + the evaluation's highest D_back once
  the tips touched, so the same number there is that D_back's margin);
- the share of first grips of an upright target: `chainlab children --count N --forced-lift` of the
  run's final parent, and of the children that grip (first_grip_step >= 0) those whose target was
  tilted at most 45 degrees up to that step (target_tilt_before_grip). The children's files are
  kept in --out as children-run-R.jsonl and reused when present with N children (they are a
  deterministic function of the database: delete them to re-measure).

The tests, as the plan's "The tests": each arm against variant 0, the paired two-sided Wilcoxon
signed-rank test (analysis/variant_stats.py: exact, with mid-ranks where |differences| tie), Holm's
correction over the arms; once on the final distances, once on the runs' median margins (a second
family; a pair is left out when either run has no success).

Writes --out/study.md (tables with id comments: study-runs, study-arms, study-tests-distance,
study-tests-margin) and --out/study.png (the paired final distances and median margins). Refuses a
campaign whose runs are not all done unless --allow-unfinished (the plan measures finished runs).
Exit status 0 when written, 2 for a database it cannot analyse, 1 if `chainlab children` failed.
"""

import argparse
import concurrent.futures
import os
import sqlite3
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import campaign_db  # noqa: E402
import plateau  # noqa: E402
import report_comparison  # noqa: E402
import report_figures  # noqa: E402
import variant_stats as vs  # noqa: E402
from render_robot import find_chainlab  # noqa: E402
from report_markdown import fmt, fmt_p, table  # noqa: E402

THRESHOLDS_CM = report_comparison.THRESHOLDS_CM  # the plan: runs past 2.5 m and past 3.0 m
CHILDREN = 200               # the plan's count per run
FIGURE = "study.png"


def children_path(out_dir, run_id):
    return os.path.join(out_dir, f"children-run-{run_id}.jsonl")


def measure_children(chainlab, db, run_ids, out_dir, count, jobs):
    """Makes out_dir/children-run-R.jsonl for each run of run_ids that lacks one of `count` children,
    `jobs` runs at a time (each `chainlab children` is one process); returns {run_id: children}.
    Raises campaign_db.CampaignDbError when chainlab children fails."""
    def have(run_id):
        path = children_path(out_dir, run_id)
        return os.path.exists(path) and len(plateau.read_children(path)) == count

    missing = [r for r in run_ids if not have(r)]
    if missing:
        print(f"sensitivity_study: chainlab children --count {count} --forced-lift for {len(missing)} run(s), "
              f"{jobs} at a time", file=sys.stderr)
    with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
        futures = {r: pool.submit(plateau.run_children, chainlab, db, r, count, None, children_path(out_dir, r))
                   for r in missing}
        for done, (r, f) in enumerate(futures.items(), 1):
            f.result()
            print(f"sensitivity_study: run {r}'s children measured ({done} of {len(missing)})", file=sys.stderr)
    return {r: plateau.read_children(children_path(out_dir, r)) for r in run_ids}


def upright_grips(children):
    """(children that grip, of those the ones whose target was upright before the grip): plateau.grips'
    split by the tilt up to the first grip."""
    toppled, upright = plateau.grips(children)
    return toppled[1] + upright[1], upright[1]


def run_rows(conn):
    """Every run with its measures from SQL: dicts of campaign_db.runs plus `margins` (each success's
    fitness - 1.825, in order)."""
    rows = campaign_db.runs(conn)
    for r in rows:
        r["margins"] = [s["fitness"] - campaign_db.SUCCESS_FITNESS for s in campaign_db.successes(conn, r["run_id"])]
        r["median_margin"] = statistics.median(r["margins"]) if r["margins"] else None
    return rows


def paired(arms, variant, key):
    """(run indices, variant 0's values, this variant's values) of `key` over the run indices where both
    arms have a value (not None)."""
    reference, other = arms.get(0, {}), arms.get(variant, {})
    indices = [i for i in sorted(set(reference) & set(other))
               if reference[i][key] is not None and other[i][key] is not None]
    return indices, [reference[i][key] for i in indices], [other[i][key] for i in indices]


def family(arms, variants, key):
    """The paired tests of `key` of each arm against variant 0 with Holm's correction: a list of
    (variant, indices, reference values, values, PairedTest, Holm p or None)."""
    results = []
    for v in variants[1:]:
        indices, a, b = paired(arms, v["variant"], key)
        results.append((v, indices, a, b, vs.paired_wilcoxon(a, b)))
    return [r + (p,) for r, p in zip(results, vs.holm_of_tests([r[4] for r in results]))]


def test_rows(tests, scale, digits):
    """The rows of one family's table (differences times `scale`, with `digits` decimals)."""
    rows = []
    for v, indices, a, b, t, holm_p in tests:
        differences = " ".join(f"{i}: {(y - x) * scale:+.{digits}f}" for i, x, y in zip(indices, a, b))
        rows.append([v["name"], t.pairs, t.dropped, t.n, differences,
                     fmt(None if t.median_difference is None else t.median_difference * scale, digits),
                     fmt(t.w_plus, 1), fmt(t.w_minus, 1), t.method or "n/a", fmt_p(t.p), fmt_p(holm_p),
                     report_comparison.verdict(t, holm_p) if t.pairs else "no pairs: no test"])
    return rows


def draw(path, arms, variants):
    """study.png: report_figures.comparison's paired columns, one panel of the final distances and one
    of the median success margins (a run without a success is left out of the second)."""
    panels = []
    for key, scale, title in (("target_cm", 0.01, "each run's final distance"),
                              ("median_margin", 1.0, "each run's median success margin")):
        columns = []
        for v in variants:
            runs = [(i, r[key] * scale) for i, r in sorted(arms.get(v["variant"], {}).items()) if r[key] is not None]
            values = [value for _, value in runs]
            columns.append((v["name"], [i for i, _ in runs], values, statistics.median(values) if values else None,
                            None, None))
        panels.append((title + "; grey joins one run index across the arms", columns))
    report_figures.comparison(path, panels, ["final distance (m)", "median success margin (D_back − 0.825)"])


def write(out_dir, db, campaign, runs, variants, children, count):
    arms = {}
    for r in runs:
        arms.setdefault(r["variant"], {})[r["run_index"]] = r
    names = {v["variant"]: v["name"] for v in variants}
    lines = ["# The sensitivity study: every run of every arm", "",
             f"Campaign '{campaign['name']}' ({os.path.basename(db)}), {len(runs)} runs, "
             f"{len(variants)} arms. Written by analysis/sensitivity_study.py; the measures and tests are "
             "docs/sensitivity-plan.md's.", ""]
    rows = []
    for r in runs:
        gripping, upright = upright_grips(children[r["run_id"]])
        r["gripping"], r["upright"] = gripping, upright
        rows.append([names[r["variant"]], r["run_index"], r["run_id"], r["status"], f"{r['target_cm'] / 100:.2f}",
                     "yes" if r["target_cm"] >= THRESHOLDS_CM[0] else "no",
                     "yes" if r["target_cm"] >= THRESHOLDS_CM[1] else "no", len(r["margins"]),
                     fmt(r["median_margin"], 4), f"{gripping} of {count}",
                     f"{upright} of {gripping}" if gripping else "no grip"])
    table(lines, "study-runs", ["arm", "run index", "run_id", "status", "final distance (m)", "≥ 2.5 m", "≥ 3.0 m",
                                "successes", "median margin", "children that grip", "upright before the grip"], rows)
    rows = []
    for v in variants:
        arm = [arms[v["variant"]][i] for i in sorted(arms.get(v["variant"], {}))]
        cm = [r["target_cm"] for r in arm]
        margins = [r["median_margin"] for r in arm if r["median_margin"] is not None]
        gripping, upright = sum(r["gripping"] for r in arm), sum(r["upright"] for r in arm)
        rows.append([v["name"], v["settings"].replace("\n", "; ") or "today's model", len(arm),
                     fmt(statistics.median(cm) / 100 if cm else None, 3),
                     " ".join(f"{c / 100:.2f}" for c in cm)] +
                    [vs.count_at_least(cm, t) for t in THRESHOLDS_CM] +
                    [fmt(statistics.median(margins) if margins else None, 4),
                     f"{upright} of {gripping}" + (f" ({upright / gripping:.0%})" if gripping else "")])
    table(lines, "study-arms", ["arm", "settings", "runs", "median final distance (m)",
                                "final distances (m), by run index", "runs ≥ 2.5 m", "runs ≥ 3.0 m",
                                "median of the runs' median margins", "first grips of an upright target"], rows)
    header = ["arm (against variant 0)", "pairs", "equal pairs dropped", "n", "differences, by run index",
              "median difference", "W+", "W−", "method", "p", "Holm p", "verdict"]
    lines += ["Final distance (m), each arm minus variant 0, Holm over the arms:", ""]
    table(lines, "study-tests-distance", header, test_rows(family(arms, variants, "target_cm"), 0.01, 2))
    lines += ["Median success margin, each arm minus variant 0, Holm over the arms (a pair is left out where "
              "either run has no success):", ""]
    table(lines, "study-tests-margin", header, test_rows(family(arms, variants, "median_margin"), 1.0, 4))
    n = len(arms.get(0, {}))
    lines += [f"With {n} pairs the exact two-sided test's smallest p is 2/2^{n} = {vs.smallest_exact_p(n):.4g}; "
              f"one opposite sign among them gives 4/2^{n} = {min(1.0, 4 / 2 ** n):.4g}.", ""]
    draw(os.path.join(out_dir, FIGURE), arms, variants)
    lines += [f"![the paired final distances and median margins]({FIGURE})", ""]
    with open(os.path.join(out_dir, "study.md"), "w") as f:
        f.write("\n".join(lines))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--db", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--count", type=int, default=CHILDREN)
    ap.add_argument("-j", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--chainlab")
    ap.add_argument("--allow-unfinished", action="store_true")
    args = ap.parse_args(argv)
    try:
        conn = campaign_db.open_campaign(args.db)
        campaign, variants, runs = campaign_db.campaign(conn), campaign_db.variants(conn), run_rows(conn)
        conn.close()
    except (campaign_db.CampaignDbError, sqlite3.Error) as e:
        print(f"sensitivity_study: {e}", file=sys.stderr)
        return 2
    if len(campaign["regimes"]) != 1 or len(campaign["initial_distances"]) != 1:
        print(f"sensitivity_study: {args.db}: the study is one regime and one trial, this campaign has "
              f"{len(campaign['regimes'])} and {len(campaign['initial_distances'])}", file=sys.stderr)
        return 2
    unfinished = [r["run_id"] for r in runs if r["status"] != "done"]
    if unfinished and not args.allow_unfinished:
        print(f"sensitivity_study: {args.db}: {len(unfinished)} of {len(runs)} runs are not done (the plan measures "
              "finished runs; --allow-unfinished to measure them anyway)", file=sys.stderr)
        return 2
    os.makedirs(args.out, exist_ok=True)
    try:
        children = measure_children(find_chainlab(args.chainlab), args.db, [r["run_id"] for r in runs], args.out,
                                    args.count, args.j)
    except campaign_db.CampaignDbError as e:
        print(f"sensitivity_study: {e}", file=sys.stderr)
        return 1
    write(args.out, args.db, campaign, runs, variants, children, args.count)
    print(f"sensitivity_study: wrote {args.out}/study.md", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
