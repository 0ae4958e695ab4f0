"""The statistics of the paper's Fig. 3, as pure functions of plain values.

Fig. 4's are not here: store/fig4.sql defines its best 30 % of runs, their means ± standard errors
and its measures once, as views (campaign_db.fig4_* read them), and fig4_stats.py holds its tests
(Welch's t, Mann–Whitney, Fisher).

- marked_successes: Fig. 3's successful controllers at each 0.2 m step of target distance.
- cumulative_mutations: Fig. 3b's x axis, the genes replaced along the lineage.
"""

MARK_STEP = 0.2      # m: Fig. 3 marks the first success at 0.0, 0.2, ... m beyond the initial distance
EPSILON = 1e-6       # m: distances are sums of 0.01 m steps, compared with this tolerance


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
