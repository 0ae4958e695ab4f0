#!/usr/bin/python3
"""The sensitivity study's paired Hodges–Lehmann shifts: each arm against `default`, with the exact
distribution-free interval, for the final distance and the median success margin.

    /usr/bin/python3 science/sensitivity/paired_shift.py --db study.db [--confidence 0.95]

Prints a Markdown table (docs/results.md, "The sensitivity study", quotes it). The runs are paired by
run index as analysis/sensitivity_study.py pairs them (its run_rows and paired; distances are
run_state.target_cm, whole cm). For the n paired differences d (arm minus default):

- the shift is the one-sample Hodges–Lehmann estimate, the median of the n(n + 1)/2 Walsh averages
  (d_i + d_j) / 2, i <= j: the estimate that goes with the Wilcoxon signed-rank test the study ran;
- its interval is [W_(c), W_(M + 1 - c)] of the sorted Walsh averages W (M = n(n + 1)/2), c the
  largest count with P(T+ <= c - 1) <= (1 - confidence) / 2 under the signed-rank statistic's exact
  null distribution (2^n equally likely sign patterns of the ranks 1..n): the set of shifts the
  exact two-sided signed-rank test does not reject. Its actual level, 1 - 2 P(T+ <= c - 1), is at
  least `confidence` and is printed beside it (8 pairs: 96.1 %).

Reads the database only. Exit status 0, 2 for a database that is not a finished campaign with
variants. Needs Debian's python3 (numpy, scipy through analysis/)."""

import argparse
import os
import sqlite3
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "analysis"))

import campaign_db  # noqa: E402
import sensitivity_study  # noqa: E402


def signed_rank_counts(n):
    """counts[t] = how many of the 2^n sign patterns of the ranks 1..n give T+ = t (t = 0..M)."""
    counts = [1]
    for rank in range(1, n + 1):
        longer = counts + [0] * rank
        for t, c in enumerate(counts):
            longer[t + rank] += c
        counts = longer
    return counts


def walsh_averages(differences):
    """The n(n + 1)/2 averages (d_i + d_j) / 2, i <= j, sorted."""
    d = list(differences)
    return sorted((d[i] + d[j]) / 2 for i in range(len(d)) for j in range(i, len(d)))


def paired_shift(differences, confidence=0.95):
    """(shift, low, high, level) of the paired differences: the Hodges–Lehmann estimate and its exact
    interval at level >= confidence (module docstring). low and high are None when no interval at
    that confidence exists (n too small: 2 / 2^n > 1 - confidence); all None for no differences."""
    n = len(differences)
    if n == 0:
        return None, None, None, None
    walsh = walsh_averages(differences)
    m = len(walsh)
    middle = m // 2
    shift = walsh[middle] if m % 2 else (walsh[middle - 1] + walsh[middle]) / 2
    counts = signed_rank_counts(n)
    total = 2 ** n
    tail = (1 - confidence) / 2
    c, below = 0, 0  # below: how many patterns give T+ <= c - 1
    while c < len(counts) and (below + counts[c]) / total <= tail:
        below += counts[c]
        c += 1
    if c == 0:
        return shift, None, None, None
    return shift, walsh[c - 1], walsh[m - c], 1 - 2 * below / total


def rows(runs, variants, confidence):
    """The table's rows: per arm other than variant 0, each measure's differences, shift, interval."""
    arms = {}
    for r in runs:
        arms.setdefault(r["variant"], {})[r["run_index"]] = r
    out = []
    for v in variants[1:]:
        for key, label, scale, digits, unit in (("target_cm", "final distance", 0.01, 2, "m"),
                                                ("median_margin", "median success margin", 1, 4, "")):
            indices, a, b = sensitivity_study.paired(arms, v["variant"], key)
            d = [(y - x) * scale for x, y in zip(a, b)]
            shift, low, high, level = paired_shift(d, confidence)
            f = lambda x: "–" if x is None else f"{x:+.{digits}f}"  # noqa: E731
            out.append([v["name"], label + (f" ({unit})" if unit else ""), len(d), " ".join(f(x) for x in d),
                        f(shift), f"{f(low)} to {f(high)}",
                        "–" if low is None else f"{high - low:.{digits}f}",
                        "–" if level is None else f"{100 * level:.1f} %"])
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--db", required=True)
    ap.add_argument("--confidence", type=float, default=0.95)
    args = ap.parse_args(argv)
    if not 0 < args.confidence < 1:
        print(f"paired_shift: --confidence {args.confidence}: must be between 0 and 1", file=sys.stderr)
        return 2
    try:
        conn = campaign_db.open_campaign(args.db)
        variants, runs = campaign_db.variants(conn), sensitivity_study.run_rows(conn)
        conn.close()
    except (campaign_db.CampaignDbError, sqlite3.Error) as e:
        print(f"paired_shift: {e}", file=sys.stderr)
        return 2
    if len(variants) < 2:
        print(f"paired_shift: {args.db}: no variants to compare with variant 0", file=sys.stderr)
        return 2
    unfinished = [r["run_id"] for r in runs if r["status"] != "done"]
    if unfinished:
        print(f"paired_shift: {args.db}: {len(unfinished)} of {len(runs)} runs are not done", file=sys.stderr)
        return 2
    header = ["arm (minus default)", "measure", "pairs", "differences, by run index", "Hodges–Lehmann shift",
              f"interval (≥ {100 * args.confidence:g} %)", "width", "its level"]
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header))
    for row in rows(runs, variants, args.confidence):
        print("| " + " | ".join(str(x) for x in row) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
