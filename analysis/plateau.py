#!/usr/bin/env python3
"""Where and how a run stops progressing (issue 19, "why runs stop near 2.5 m"), from its database.

    plateau.py --db F --run R --out DIR [--children N [--generation G]] [--chainlab BIN]

writes DIR/plateau-run<R>.png (three panels over the run's simulated steps: the parent's fitness
after every adoption and re-evaluation with the success threshold 1.825; the target distance; the
evaluation time, which each easing lengthens by 10 steps) and DIR/plateau-run<R>.md: the run's
longest stretch without a success (from the success before it to the next one or the run's end),
what the parent's fitness was there, how often the scaffold eased in it and how long evaluations
grew, and the run's successes per 0.5 m of target distance. Read-only; any schema.

With --children N it also asks `chainlab children` (cli/children_command.cc) to re-evaluate the next
N children the run draws from its current parent (or the parent after generation G) and writes
DIR/plateau-children-run<R>.jsonl (one measured child per line), DIR/plateau-children-run<R>.png (the
children's fitness, and how high each lifted while gripping against how far it pushed the target)
and a table of their phases: touch (a claw tip on the target at one step), grip (both tips on it at
one step), lift (D_back above the success threshold 0.825 while gripping), the target pushed
(> 5 cm) or tipped (> 20 degrees), an early stop.
"""

import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import campaign_db  # noqa: E402

SUCCESS_FITNESS = campaign_db.SUCCESS_FITNESS


def history(conn, run_id):
    """{'run', 'curve': [(steps_spent, fitness)] in evaluation order, 'successes', 'events'}."""
    runs = {r["run_id"]: r for r in campaign_db.runs(conn)}
    if run_id not in runs:
        raise campaign_db.CampaignDbError(f"no run {run_id}: the campaign has runs 0 to {len(runs) - 1}")
    points = [(r["steps_spent"], r["ordinal"], r["fitness"]) for r in campaign_db.lineage(conn, run_id)]
    points += [(r["steps_spent"], r["ordinal"], r["fitness"]) for r in campaign_db.reevaluations(conn, run_id)]
    points.sort(key=lambda p: (p[0], p[1]))
    return {"run": runs[run_id], "curve": [(s, f) for s, _, f in points],
            "successes": campaign_db.successes(conn, run_id), "events": campaign_db.scaffold_events(conn, run_id)}


def longest_stretch(h):
    """The longest stretch of simulated steps without a success: dict with start and end (steps
    spent), start_distance (the target then), the easings in it, the evaluation time at its start and
    end, the parent's best and last fitness in it, and whether it lasts to the run's end."""
    run = h["run"]
    marks = [0] + [s["steps_spent"] for s in h["successes"]] + [run["steps_spent"]]
    best = max(range(len(marks) - 1), key=lambda i: (marks[i + 1] - marks[i], -i))
    start, end = marks[best], marks[best + 1]
    eases = [e for e in h["events"] if e["kind"] == "ease" and start < e["steps_spent"] <= end]
    # After the success that opens it, before the one that closes it (if one does).
    inside = [f for s, f in h["curve"] if start < s and (s < end or best == len(marks) - 2)]
    before = [e for e in h["events"] if e["steps_spent"] <= start]
    steps_at_start = before[-1]["steps_after"] if before else run["evaluation_steps"] if not h["events"] else \
        h["events"][0]["steps_before"]
    return {"start": start, "end": end, "to_the_end": best == len(marks) - 2,
            "start_distance": h["successes"][best - 1]["target_distance"] + 0.0 if best > 0 else run["initial_distance"],
            "easings": len(eases), "steps_at_start": steps_at_start,
            "steps_at_end": eases[-1]["steps_after"] if eases else steps_at_start,
            "best_fitness": max(inside) if inside else float("nan"),
            "last_fitness": inside[-1] if inside else float("nan")}


def successes_per_half_metre(h):
    """[(from m, to m, successes, simulated steps they took)] for each 0.5 m of target distance."""
    rows, previous = [], 0
    band = {}
    for s in h["successes"]:
        k = int(s["target_distance"] // 0.5)
        n, first, last = band.get(k, (0, previous, s["steps_spent"]))
        band[k] = (n + 1, first, s["steps_spent"])
        previous = s["steps_spent"]
    for k in sorted(band):
        n, first, last = band[k]
        rows.append((0.5 * k, 0.5 * (k + 1), n, last - first))
    return rows


def draw(path, h, stretch):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (a, b, c) = plt.subplots(3, 1, figsize=(9, 7.5), sharex=True)
    millions = lambda steps: steps / 1e6  # noqa: E731
    a.step([millions(s) for s, _ in h["curve"]], [f for _, f in h["curve"]], where="post", color="black", linewidth=0.8)
    a.axhline(SUCCESS_FITNESS, color="#c0392b", linewidth=0.8, linestyle="--", label="success (1.825)")
    a.set_ylabel("parent fitness")
    a.set_ylim(0, 2.05)
    a.legend(fontsize=7, loc="lower right")
    dist = [(0, h["run"]["initial_distance"])] + [(s["steps_spent"], s["target_distance"] + 0.01) for s in h["successes"]]
    dist.append((h["run"]["steps_spent"], h["run"]["target_distance"]))
    b.step([millions(s) for s, _ in dist], [d for _, d in dist], where="post", color="#1f5fbf")
    b.set_ylabel("target distance (m)")
    times = [(0, h["events"][0]["steps_before"] if h["events"] else h["run"]["evaluation_steps"])]
    times += [(e["steps_spent"], e["steps_after"]) for e in h["events"]]
    times.append((h["run"]["steps_spent"], h["run"]["evaluation_steps"]))
    c.step([millions(s) for s, _ in times], [t for _, t in times], where="post", color="#e08a1e")
    c.set_ylabel("evaluation time (steps)")
    c.set_xlabel("simulated steps spent (millions)")
    for ax in (a, b, c):
        ax.axvspan(millions(stretch["start"]), millions(stretch["end"]), color="grey", alpha=0.15)
        ax.grid(alpha=0.3)
    a.set_title(f"run {h['run']['run_id']} ({h['run']['morphology']}, d0 = {h['run']['initial_distance']:.1f} m): "
                "the longest stretch without a success shaded", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def write(out_dir, run_id, h, stretch):
    r = h["run"]
    lines = [f"# Run {run_id}: where it stops", "",
             f"{r['morphology']}, trial starting at {r['initial_distance']:.1f} m; {r['steps_spent']:,} simulated "
             f"steps, {len(h['successes'])} successes, {r['easings']} easings, target now {r['target_distance']:.2f} m, "
             f"evaluation time {r['evaluation_steps']} steps, parent fitness {r['parent_fitness']:.4f}.", "",
             "<!-- table: stretch -->",
             "| from (steps) | to (steps) | length | to the run's end | target (m) | easings | evaluation time | "
             "best parent fitness | last parent fitness |", "|---|---|---|---|---|---|---|---|---|",
             f"| {stretch['start']:,} | {stretch['end']:,} | {stretch['end'] - stretch['start']:,} | "
             f"{'yes' if stretch['to_the_end'] else 'no'} | {stretch['start_distance']:.2f} | {stretch['easings']} | "
             f"{stretch['steps_at_start']} -> {stretch['steps_at_end']} | {stretch['best_fitness']:.4f} | "
             f"{stretch['last_fitness']:.4f} |", "",
             "<!-- table: bands -->", "| target from (m) | to (m) | successes | simulated steps |", "|---|---|---|---|"]
    for lo, hi, n, steps in successes_per_half_metre(h):
        lines.append(f"| {lo:.1f} | {hi:.1f} | {n} | {steps:,} |")
    lines += ["", f"![the run over its steps](plateau-run{run_id}.png)", ""]
    with open(os.path.join(out_dir, f"plateau-run{run_id}.md"), "w") as f:
        f.write("\n".join(lines))


PUSHED_M = 0.05
TIPPED_DEG = 20.0
SUCCESS_BACK = campaign_db.SUCCESS_BACK_DISTANCE


def run_children(chainlab, db, run_id, count, generation, path):
    import subprocess
    command = [chainlab, "children", "--db", db, "--run", str(run_id), "--count", str(count), "--out", path,
               "--forced-lift"]
    if generation is not None:
        command += ["--generation", str(generation)]
    done = subprocess.run(command, capture_output=True, text=True, timeout=3600)
    if done.returncode != 0:
        raise campaign_db.CampaignDbError(f"chainlab children failed (exit status {done.returncode}): "
                                          f"{done.stderr.strip()}")
    return done.stdout.strip()


def read_children(path):
    import json
    with open(path) as f:
        return [json.loads(line) for line in f if line.strip()]


def phases(children):
    """[(phase, how many children, share)] of the measured children."""
    n = len(children)
    rows = [("touch (a tip on the target at one step)", sum(c["touch_steps"] > 0 for c in children)),
            ("grip (both tips on the target)", sum(c["grip_steps"] > 0 for c in children)),
            ("lift to D_back > 0.825 while gripping (a success)", sum(c["max_back_gripping"] > SUCCESS_BACK
                                                                     for c in children)),
            ("target pushed > 5 cm", sum(c["target_moved"] > PUSHED_M for c in children)),
            ("target tipped > 20 degrees", sum(c["target_tilt"] > TIPPED_DEG for c in children)),
            ("stopped early", sum(bool(c["early_stopped"]) for c in children))]
    return [(name, k, k / n if n else float("nan")) for name, k in rows]


TOPPLED_DEG = 45.0  # a target tilted further than this at some step lies on its side (or is falling)


def grips(children, tilt="target_tilt_before_grip"):
    """[(group, children, succeeded, their own highest lift, the forced lift's highest, forced lifts that
    succeed)] of the children that grip, by whether the target was toppled: by default as measured up
    to the first grip (`target_tilt_before_grip`: the target the grip found), or with
    tilt="target_tilt" over the whole evaluation (which counts every real lift as a topple: a full
    swing turns a gripped target by about 105 degrees). The forced lift (`chainlab children
    --forced-lift`) swings each grip to the top of the claw's range with the pincers closed."""
    rows = []
    for name, keep in (("target toppled (> 45 degrees)", lambda c: c[tilt] > TOPPLED_DEG),
                       ("target upright", lambda c: c[tilt] <= TOPPLED_DEG)):
        group = [c for c in children if c["grip_steps"] > 0 and keep(c)]
        forced = [c["forced_lift"] for c in group if "forced_lift" in c]
        rows.append((name, len(group), sum(bool(c["success"]) for c in group),
                     max((c["max_back_gripping"] for c in group), default=float("nan")),
                     max((f["max_back_gripping"] for f in forced), default=float("nan")),
                     sum(bool(f["success"]) for f in forced)))
    return rows


def draw_children(path, children, title):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 3.8))
    a.hist([c["fitness"] for c in children], bins=40, range=(0, 2), color="#1f5fbf")
    a.axvline(SUCCESS_FITNESS, color="#c0392b", linestyle="--", linewidth=0.8)
    a.set_xlabel("child's fitness")
    a.set_ylabel("children")
    gripping = [c for c in children if c["grip_steps"] > 0]
    b.scatter([c["target_moved"] for c in gripping], [c["max_back_gripping"] for c in gripping], s=8, color="#2c3e50")
    b.axhline(SUCCESS_BACK, color="#c0392b", linestyle="--", linewidth=0.8)
    b.set_xlabel("target pushed (m, the most during the evaluation)")
    b.set_ylabel("highest D_back while gripping")
    b.set_title(f"{len(gripping)} of {len(children)} children grip", fontsize=8)
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def children_section(out_dir, run_id, children, said):
    lines = ["", "## The children it tries there", "", said, "", "<!-- table: children -->",
             "| phase | children | share |", "|---|---|---|"]
    for name, k, share in phases(children):
        lines.append(f"| {name} | {k} | {100 * share:.1f}% |")
    header = ["| grips | children | succeed | their highest D_back | forced lift: highest D_back | forced lift: "
              "succeed |", "|---|---|---|---|---|---|"]
    lines += ["", "The children that grip, by whether the target was toppled when they first gripped it (its "
              "tilt up to that step), and the same grips lifted fully (the pincers closed and the claw base "
              "swung to the top of its range from the first grip: `--forced-lift`):", "", "<!-- table: grips -->"]
    lines += header
    for name, k, ok, own, forced, forced_ok in grips(children):
        lines.append(f"| {name} | {k} | {ok} | {own:.4f} | {forced:.4f} | {forced_ok} |")
    lines += ["", "The same grips split by the target's tilt over the whole evaluation (the lift included: every "
              "real lift turns the target past 45 degrees, so this measure counts a lifted upright target as "
              "toppled):", "", "<!-- table: grips_whole -->"]
    lines += header
    for name, k, ok, own, forced, forced_ok in grips(children, tilt="target_tilt"):
        lines.append(f"| {name} | {k} | {ok} | {own:.4f} | {forced:.4f} | {forced_ok} |")
    gripping = [c for c in children if c["grip_steps"] > 0]
    if gripping:
        best = max(gripping, key=lambda c: c["max_back_gripping"])
        lines += ["", f"The highest lift while gripping: D_back {best['max_back_gripping']:.4f} (generation "
                  f"{best['generation']}, claw rotation {best['claw_at_max_back']:.3f}, body tilt "
                  f"{best['body_tilt_at_max_back']:.1f} degrees, walked {best['walked_before_grip']:.2f} m before it "
                  f"gripped, target pushed {best['target_moved']:.3f} m)."]
    lines += ["", f"![the children](plateau-children-run{run_id}.png)", ""]
    with open(os.path.join(out_dir, f"plateau-run{run_id}.md"), "a") as f:
        f.write("\n".join(lines))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--db", required=True)
    parser.add_argument("--run", type=int, default=0)
    parser.add_argument("--out", required=True)
    parser.add_argument("--children", type=int, default=0, help="re-evaluate this many of the run's next children")
    parser.add_argument("--generation", type=int, help="their parent: the one after this generation")
    parser.add_argument("--chainlab", help="the chainlab executable (default: found as render_robot.py finds it)")
    args = parser.parse_args(argv)
    try:
        conn = campaign_db.open_campaign(args.db)
        h = history(conn, args.run)
    except campaign_db.CampaignDbError as e:
        print(f"plateau.py: {e}", file=sys.stderr)
        return 2
    os.makedirs(args.out, exist_ok=True)
    stretch = longest_stretch(h)
    draw(os.path.join(args.out, f"plateau-run{args.run}.png"), h, stretch)
    write(args.out, args.run, h, stretch)
    if args.children > 0:
        from render_robot import find_chainlab
        jsonl = os.path.join(args.out, f"plateau-children-run{args.run}.jsonl")
        try:
            said = run_children(args.chainlab or find_chainlab(None), args.db, args.run, args.children,
                                args.generation, jsonl)
        except (campaign_db.CampaignDbError, OSError) as e:
            print(f"plateau.py: {e}", file=sys.stderr)
            return 2
        children = read_children(jsonl)
        draw_children(os.path.join(args.out, f"plateau-children-run{args.run}.png"), children, said)
        children_section(args.out, args.run, children, said)
    print(f"plateau.py: run {args.run}: longest stretch without a success {stretch['start']:,} -> {stretch['end']:,} "
          f"steps at {stretch['start_distance']:.2f} m; wrote {args.out}/plateau-run{args.run}.md and .png")
    return 0


if __name__ == "__main__":
    sys.exit(main())
