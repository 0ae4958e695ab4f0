#!/usr/bin/env python3
"""What speculative evaluation (docs/speculation.md) would give a finished run, from its record.

Reads a run's evaluations from the campaign database (schema 2 or later: lineage and success
evaluation ordinals, re-evaluations, scaffold events) and replays the master's rule for a window of
K evaluations, in unit time (every evaluation takes as long as any other):

- the run's evaluations form segments, each ending at an evaluation that voids the predictions made
  after it: an adoption (the initial parent included), a success that hardens (a child's, or a
  re-evaluation's), an easing (Failure(): known in advance, so nothing is predicted past it), and
  the end of the budget;
- a segment of L evaluations takes ceil(L / K) rounds of K in flight; the slots of its last round
  beyond its end are wasted, unless it ends in an easing (the window stops there);
- the initial parent is evaluated alone (nothing can be predicted before it).

Prints, for each K, the share of dispatched evaluations wasted and the single-run speedup (the
run's evaluations / its rounds), per run and as the mean over the runs chosen.

Usage:
  /usr/bin/python3 analysis/speculation_speedup.py --db DEMO.db [--trial 1] [--regime 1] [--run ID]
      [--k 2,4,8,16,32,64] [--generations N]
"""

import argparse
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import campaign_db  # noqa: E402

DEFAULT_KS = (2, 4, 8, 16, 32, 64)


def run_events(conn, run_id, generations=None):
    """(evaluations, {ordinal: kind}) for a run: kind 'void' (adoption, success) or 'ease'. With
    `generations`, only the evaluations up to the child of that generation."""
    total = conn.execute("SELECT evaluations FROM runs WHERE run_id = ?", (run_id,)).fetchone()[0]
    reevaluations = {r[0]: r[1] for r in conn.execute(
        "SELECT ordinal, success FROM reevaluations WHERE run_id = ?", (run_id,))}
    # Ordinal of the child of each generation: the evaluations that are neither the initial parent
    # nor a re-evaluation, in order.
    child_ordinal = {}
    generation = 0
    for ordinal in range(1, total):
        if ordinal not in reevaluations:
            generation += 1
            child_ordinal[generation] = ordinal
    events = {0: "void"}  # the initial parent is always adopted
    for (ordinal,) in conn.execute(
            "SELECT evaluation_ordinal FROM lineage WHERE run_id = ? AND evaluation_ordinal IS NOT NULL", (run_id,)):
        events[ordinal] = "void"
    for ordinal, success in reevaluations.items():
        if success:
            events[ordinal] = "void"
    for (g,) in conn.execute("SELECT generation FROM scaffold_events WHERE run_id = ? AND kind = 'ease'", (run_id,)):
        if g in child_ordinal:
            events.setdefault(child_ordinal[g], "ease")
    if generations is not None and generations in child_ordinal:
        total = child_ordinal[generations] + 1
        events = {o: k for o, k in events.items() if o < total}
    return total, events


def replay(total, events, k):
    """(rounds, dispatched) of a run of `total` evaluations with window k."""
    rounds = dispatched = 0
    start = 0
    ends = sorted(o for o in events if o < total) + [total - 1]
    for end in ends:
        if end < start:
            continue
        length = end - start + 1
        if start == 0 and end == 0:  # the initial parent, alone
            rounds += 1
            dispatched += 1
        else:
            r = math.ceil(length / k)
            rounds += r
            stops_there = events.get(end) == "ease"
            dispatched += length if stops_there else r * k
        start = end + 1
    return rounds, dispatched


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--db", required=True)
    parser.add_argument("--regime", type=int, help="1-based regime (default: all)")
    parser.add_argument("--trial", type=int, help="1-based trial (default: all)")
    parser.add_argument("--run", type=int, help="one run_id")
    parser.add_argument("--k", default=",".join(map(str, DEFAULT_KS)), help="windows, comma-separated")
    parser.add_argument("--generations", type=int, help="only the first N generations of each run")
    args = parser.parse_args(argv)
    try:
        conn = campaign_db.open_campaign(args.db)
    except campaign_db.CampaignDbError as e:
        print(f"speculation_speedup.py: error: {e}", file=sys.stderr)
        return 2
    if campaign_db.schema_version(conn) < 2:
        print(f"speculation_speedup.py: error: {args.db}: schema {campaign_db.schema_version(conn)} records no "
              "evaluation ordinals (schema 2 or later needed)", file=sys.stderr)
        return 2
    ks = [int(k) for k in args.k.split(",")]
    where, params = ["1 = 1"], []
    if args.run is not None:
        where.append("run_id = ?")
        params.append(args.run)
    if args.regime is not None:
        where.append("regime = ?")
        params.append(args.regime - 1)
    if args.trial is not None:
        where.append("trial = ?")
        params.append(args.trial - 1)
    runs = conn.execute(f"SELECT run_id, morphology, trial, evaluations FROM runs WHERE {' AND '.join(where)} "
                        "ORDER BY run_id", params).fetchall()
    if not runs:
        print("speculation_speedup.py: error: no run matches", file=sys.stderr)
        return 2
    header = "run  robot      trial  evaluations  " + "  ".join(f"K={k:<2} waste  speedup" for k in ks)
    print(header)
    sums = {k: [0.0, 0.0] for k in ks}
    for run_id, morphology, trial, _ in runs:
        total, events = run_events(conn, run_id, args.generations)
        cells = []
        for k in ks:
            rounds, dispatched = replay(total, events, k)
            waste = 1 - total / dispatched
            speedup = total / rounds
            sums[k][0] += waste
            sums[k][1] += speedup
            cells.append(f"     {100 * waste:4.0f}%  {speedup:6.2f}")
        print(f"{run_id:<4} {morphology:<10} {trial + 1:<6} {total:<11}  " + "  ".join(cells))
    n = len(runs)
    print(f"mean over {n} run(s){' ' * 19}" + "  ".join(
        f"     {100 * sums[k][0] / n:4.0f}%  {sums[k][1] / n:6.2f}" for k in ks))
    return 0


if __name__ == "__main__":
    sys.exit(main())
