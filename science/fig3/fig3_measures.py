#!/usr/bin/python3
"""Fig. 3's numbers for runs of a campaign, in the paper's form: the mutations that separate the
first success at each 0.2 m from the next, and what the sensor traces of those controllers do.

    /usr/bin/python3 science/fig3/fig3_measures.py --db study.db --run 3 --run 6 --run 7 \
        [--chainlab build/cli/chainlab] [--up-to 3.0]

Prints Markdown (docs/results.md, "Fig. 3 in the paper's form", quotes it): per run, one row per
mark (campaign_stats.marked_successes: the report's fig3-marks) with

- the mutations since the previous mark under two readings of the paper's Fig. 3b axis:
  "adopted", the genes replaced in the children the run adopted (campaign_stats.cumulative_mutations,
  the report's count: a rejected child leaves no trace in the controller), and "tried", the
  generations (children evaluated) between the two marks times rules.expected_replacements (the
  mutations drawn in every child tried, adopted or not: an expectation, as the database keeps no
  rejected child's count);
- from the controller's re-evaluation (`chainlab replay --success SEQ --trace`): its evaluation
  length, the claw base's upward swings (SWING_HIGH/SWING_LOW below: the rotation sensor rising past
  0.5 after having been below 0.25; the final lift is one) and the feet's lift-offs (as the report's
  gait table counts them);

then per run the mutations per 0.2 m up to --up-to metres (the paper's Fig. 3 ends at 3.0 m) and over
all marks: under the adopted reading their mean, median, range and how many steps fall within the
paper's 50 to 100; under the tried reading their mean.

Reads the database only. Exit status 0; 2 for a database or run that cannot be read; 1 if a replay
fails. Needs Debian's python3 (analysis/'s modules)."""

import argparse
import os
import sqlite3
import statistics
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "analysis"))

import campaign_db  # noqa: E402
import campaign_stats  # noqa: E402
import trace_csv  # noqa: E402
from render_robot import find_chainlab  # noqa: E402

SWING_HIGH = 0.5    # claw_rotation (0 = claw horizontal, 1 = the top of its range): a swing reaches this
SWING_LOW = 0.25    # ... after having been below this (so that a wobble near one level is not a swing)
REPLAY_TIMEOUT_S = 900


def claw_swings(rotation, high=SWING_HIGH, low=SWING_LOW):
    """How many times the series rises past `high` after having been below `low` (the first rise
    counts only if the series started below `low` or went there)."""
    swings, armed = 0, False
    for value in rotation:
        if armed and value > high:
            swings, armed = swings + 1, False
        if value < low:
            armed = True
    return swings


def lift_offs(feet):
    """The feet's lift-offs: transitions from on the ground to off it, summed over trace_csv.foot_contacts."""
    return sum(sum(1 for a, b in zip(down, down[1:]) if a and not b) for _, down in feet)


def mark_rows(lineage, marks, expected_replacements):
    """Per mark: (mark, cumulative adopted mutations, adopted since the previous mark or None, tried
    since the previous mark or None)."""
    rows, previous = [], None
    for s in marks:
        adopted = campaign_stats.cumulative_mutations(lineage, s["steps_spent"])
        rows.append((s, adopted,
                     None if previous is None else adopted - previous[1],
                     None if previous is None else (s["generation"] - previous[0]["generation"]) * expected_replacements))
        previous = (s, adopted)
    return rows


def per_step(rows, up_to=None):
    """The mutations between consecutive marks whose later mark is at most `up_to` m (all when None):
    a dict with steps (how many), adopted (their list), adopted_mean, adopted_median and tried_mean;
    None without a step."""
    gaps = [(a, t) for s, _, a, t in rows if a is not None and
            (up_to is None or s["mark_distance"] <= up_to + campaign_stats.EPSILON)]
    if not gaps:
        return None
    adopted = [a for a, _ in gaps]
    return {"steps": len(gaps), "adopted": adopted, "adopted_mean": statistics.mean(adopted),
            "adopted_median": statistics.median(adopted), "tried_mean": statistics.mean(t for _, t in gaps)}


def replay(chainlab, db, run_id, seq, trace):
    what = f"chainlab replay --run {run_id} --success {seq}"
    try:
        out = subprocess.run([chainlab, "replay", "--db", db, "--run", str(run_id), "--success", str(seq),
                              "--trace", trace, "--json"], capture_output=True, text=True, timeout=REPLAY_TIMEOUT_S)
    except subprocess.TimeoutExpired as e:
        raise RuntimeError(f"{what} did not finish within {REPLAY_TIMEOUT_S} s") from e
    if out.returncode != 0:
        raise RuntimeError(f"{what} failed (exit status {out.returncode}): {out.stderr.strip()}")


def run_section(conn, db, chainlab, run, expected_replacements, up_to, scratch):
    lineage = campaign_db.lineage(conn, run["run_id"])
    marks = campaign_stats.marked_successes(campaign_db.successes(conn, run["run_id"]), run["initial_distance"])
    rows = mark_rows(lineage, marks, expected_replacements)
    lines = [f"### Run {run['run_id']} (index {run['run_index']}, variant {run['variant']}, "
             f"d = {run['initial_distance']:.1f} m, final target {run['target_distance']:.2f} m)", "",
             "| target (m) | success seq | generation | adopted mutations (cumulative) | adopted since previous | "
             "tried since previous (expected) | evaluation steps | claw swings | lift-offs |",
             "|---|---|---|---|---|---|---|---|---|"]
    for s, adopted, since, tried in rows:
        trace = os.path.join(scratch, f"run-{run['run_id']}-success-{s['seq']}.csv")
        replay(chainlab, db, run["run_id"], s["seq"], trace)
        header, trace_rows = trace_csv.read_trace(trace)
        lines.append(f"| {s['mark_distance']:.1f} | {s['seq']} | {s['generation']} | {adopted} | "
                     f"{'' if since is None else since} | {'' if tried is None else f'{tried:.0f}'} | "
                     f"{s['evaluation_steps']} | {claw_swings(row['claw_rotation'] for row in trace_rows)} | "
                     f"{lift_offs(trace_csv.foot_contacts(header, trace_rows))} |")
    lines.append("")
    for label, limit in ((f"up to {up_to:.1f} m", up_to), ("over all marks", None)):
        g = per_step(rows, limit)
        if g:
            lines.append(f"- mutations per 0.2 m, {label} ({g['steps']} steps): adopted mean {g['adopted_mean']:.1f}, "
                         f"median {g['adopted_median']:g}, from {min(g['adopted'])} to {max(g['adopted'])}, "
                         f"{sum(1 for a in g['adopted'] if 50 <= a <= 100)} of {g['steps']} from 50 to 100; "
                         f"tried mean {g['tried_mean']:.0f}")
    lines.append("")
    return lines


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--db", required=True)
    ap.add_argument("--run", type=int, action="append", required=True, help="a run id (repeatable)")
    ap.add_argument("--chainlab")
    ap.add_argument("--up-to", type=float, default=3.0)
    args = ap.parse_args(argv)
    try:
        conn = campaign_db.open_campaign(args.db)
        config = campaign_db.campaign(conn)["config"]
        runs = {r["run_id"]: r for r in campaign_db.runs(conn)}
    except (campaign_db.CampaignDbError, sqlite3.Error) as e:
        print(f"fig3_measures: {e}", file=sys.stderr)
        return 2
    missing = [r for r in args.run if r not in runs]
    if missing:
        print(f"fig3_measures: {args.db}: no run {missing[0]} (runs 0 to {len(runs) - 1})", file=sys.stderr)
        return 2
    expected = float(config["rules"]["expected_replacements"])
    lines = [f"Campaign '{config['campaign']['name']}' ({args.db}); rules.expected_replacements = {expected:g}; "
             f"claw swings: claw_rotation past {SWING_HIGH} after below {SWING_LOW}.", ""]
    try:
        with tempfile.TemporaryDirectory() as scratch:
            for run_id in args.run:
                lines += run_section(conn, args.db, find_chainlab(args.chainlab), runs[run_id], expected,
                                     args.up_to, scratch)
    except RuntimeError as e:
        print(f"fig3_measures: {e}", file=sys.stderr)
        return 1
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
