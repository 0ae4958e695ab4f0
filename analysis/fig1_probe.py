#!/usr/bin/python3
"""The Fig. 1 probe per arm (docs/sensitivity-plan.md, issue 28): the scripted Fig. 1 manoeuvre
(`chainlab eval --scripted fig1`, worker/scripted_fig1.h) run with every parameter set of a fixed
grid at every distance of the grid, in each variant (arm) of a campaign's model.

    /usr/bin/python3 analysis/fig1_probe.py --grid science/sensitivity/fig1-probe-grid.json \\
        --db study.db --out probe/ [--variant NAME ...] [-j 2] [--chainlab PATH] [--filmstrip]

Writes into --out: evaluations.jsonl (one JSON object per evaluation: arm, parameters, distance,
success, fitness, first success step, where the walk stopped, the trace's grip measures), probe.md
(per arm and distance: how many parameter sets succeed and the best D_back margin; per arm the
parameter set that succeeds at 2.8 m and at the most other distances, and the plan's outcome), and
with --filmstrip fig1-probe-ARM.png (that set's evaluation at 2.8 m as a filmstrip of seven frames,
drawn by render_robot.py). Without --db, the one arm "default" (today's model).

The plan's rule: an arm's outcome at a distance is whether some parameter set succeeds there; the
probe succeeds in an arm if one parameter set succeeds at d = 2.8 m and at at least four of the
other six distances. Exit status 0 when written, 2 for bad arguments or an unreadable grid, 1 if an
evaluation failed.
"""

import argparse
import concurrent.futures
import itertools
import json
import os
import sqlite3
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import campaign_db  # noqa: E402
from render_robot import filmstrip_steps, find_chainlab  # noqa: E402

FIG1_DISTANCE = 2.8          # the paper's Fig. 1a-g
OTHER_DISTANCES_NEEDED = 4   # of the other six distances (the plan)


def load_grid(path):
    """The grid file's distances, steps, ODE seed and parameter sets (a list of dicts, fixed values
    included, in the grid's order). Raises ValueError naming what is wrong."""
    with open(path) as f:
        g = json.load(f)
    for key in ("distances", "steps", "ode_seed", "fixed", "grid"):
        if key not in g:
            raise ValueError(f"{path}: no '{key}'")
    if FIG1_DISTANCE not in g["distances"]:
        raise ValueError(f"{path}: the distances must include {FIG1_DISTANCE} m (Fig. 1a-g)")
    names = list(g["grid"])
    sets = []
    for values in itertools.product(*(g["grid"][n] for n in names)):
        p = dict(g["fixed"])
        p.update(zip(names, values))
        sets.append(p)
    return g["distances"], int(g["steps"]), int(g["ode_seed"]), sets


def arms_of(db, wanted):
    """{variant name: its settings as NAME=VALUE strings} of a campaign database, in variant order
    (all, or those in `wanted`, which must exist). Without a database: {"default": []}."""
    if db is None:
        if wanted and wanted != ["default"]:
            raise ValueError("without --db the only arm is 'default'")
        return {"default": []}
    con = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
    try:
        rows = con.execute("SELECT name, settings FROM variants ORDER BY variant").fetchall()
    finally:
        con.close()
    arms = {name: [line.replace(" = ", "=", 1) for line in settings.splitlines() if line.strip()]
            for name, settings in rows} or {"default": []}
    for w in wanted or []:
        if w not in arms:
            raise ValueError(f"{db} has no variant '{w}' (it has: {', '.join(arms)})")
    return {n: s for n, s in arms.items() if not wanted or n in wanted}


def eval_command(chainlab, db, arm, params, distance, steps, seed, trace=None):
    cmd = [chainlab, "eval", "--scripted", "fig1", "--json", "--distance", repr(distance),
           "--steps", str(steps), "--ode-seed", str(seed)]
    if db is not None:
        cmd += ["--db", db, "--variant", arm]
    for name, value in params.items():
        cmd += ["--probe", f"{name}={value}"]
    if trace:
        cmd += ["--trace", trace]
    return cmd


def evaluate(chainlab, db, arm, params, distance, steps, seed):
    """One probe evaluation as a flat dict (raises RuntimeError with chainlab's message on failure)."""
    r = subprocess.run(eval_command(chainlab, db, arm, params, distance, steps, seed),
                       capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"chainlab eval failed ({arm}, d = {distance}, {params}): {r.stderr.strip()}")
    j = json.loads(r.stdout)
    m = j["probe"]["measures"]
    return {"arm": arm, "distance": distance, "parameters": params,
            "success": j["success"], "fitness": j["fitness"], "first_success_step": j["first_success_step"],
            "stop_step": j["probe"]["stop_step"], "final_phase": j["probe"]["final_phase"],
            "first_grip_step": m["first_grip_step"], "walked_before_grip": m["walked_before_grip"],
            "max_back_gripping": m["max_back_gripping"],
            "margin": m["max_back_gripping"] - campaign_db.SUCCESS_BACK_DISTANCE,
            "target_tilt_before_grip": m["target_tilt_before_grip"],
            "target_moved_before_grip": m["target_moved_before_grip"],
            "model_fingerprint": j["model_fingerprint"]}


def set_key(params):
    return json.dumps(params, sort_keys=True)


def arm_outcome(rows, distances):
    """Per the plan: (succeeds, best set, the distances it succeeds at). The best set succeeds at
    2.8 m and at the most other distances (ties: the first in grid order); if no set succeeds at
    2.8 m, the set with the most distances overall."""
    by_set = {}
    order = []
    for r in rows:
        k = set_key(r["parameters"])
        if k not in by_set:
            by_set[k] = set()
            order.append(k)
        if r["success"]:
            by_set[k].add(r["distance"])
    def score(k):
        won = by_set[k]
        return (FIG1_DISTANCE in won, len(won))
    best = max(order, key=lambda k: (score(k), -order.index(k))) if order else None
    if best is None:
        return False, None, []
    won = sorted(by_set[best])
    others = [d for d in won if d != FIG1_DISTANCE]
    succeeds = FIG1_DISTANCE in won and len(others) >= OTHER_DISTANCES_NEEDED
    return succeeds, json.loads(best), won


def write_markdown(path, arms, distances, sets, rows, grid_path):
    lines = ["# The Fig. 1 probe per arm", "",
             f"Grid: `{grid_path}`, {len(sets)} parameter sets x {len(distances)} distances per arm. "
             "Made by `analysis/fig1_probe.py`. An arm's outcome at a distance: whether some set "
             f"succeeds there; the probe succeeds in an arm if one set succeeds at {FIG1_DISTANCE} m and "
             f"at >= {OTHER_DISTANCES_NEEDED} of the other distances.", "",
             "<!-- table: probe_by_distance -->",
             "| arm | " + " | ".join(f"{d} m: sets ok (best margin)" for d in distances) + " |",
             "|---|" + "---|" * len(distances)]
    for arm in arms:
        cells = []
        for d in distances:
            here = [r for r in rows if r["arm"] == arm and r["distance"] == d]
            ok = sum(r["success"] for r in here)
            best = max((r["margin"] for r in here), default=float("nan"))
            cells.append(f"{ok}/{len(here)} ({best:+.3f})")
        lines.append(f"| {arm} | " + " | ".join(cells) + " |")
    lines += ["", "<!-- table: probe_outcome -->",
              "| arm | probe succeeds | best set | its distances | its margins | target tilt before grip (max, deg) |",
              "|---|---|---|---|---|---|"]
    for arm in arms:
        mine = [r for r in rows if r["arm"] == arm]
        succeeds, best, won = arm_outcome(mine, distances)
        if best is None:
            continue
        of_best = sorted((r for r in mine if set_key(r["parameters"]) == set_key(best)), key=lambda r: r["distance"])
        margins = ", ".join(f"{r['distance']}: {r['margin']:+.3f}" for r in of_best)
        tilt = max(r["target_tilt_before_grip"] for r in of_best)
        varied = {k: v for k, v in best.items() if any(s[k] != best[k] for s in sets)}
        lines.append(f"| {arm} | {'yes' if succeeds else 'no'} | {json.dumps(varied)} | "
                     f"{', '.join(str(d) for d in won) or 'none'} | {margins} | {tilt:.1f} |")
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def filmstrip(chainlab, db, arm, settings, params, steps, seed, out_png):
    """Renders the set's evaluation at 2.8 m in the arm's model (its settings, NAME=VALUE): frames
    from the start to its first success (or its end)."""
    with tempfile.TemporaryDirectory() as tmp:
        trace = os.path.join(tmp, "trace.csv")
        model = os.path.join(tmp, "model.json")
        cmd = [chainlab, "model"] + [a for s in settings for a in ("--set", s)]
        with open(model, "w") as f:
            r = subprocess.run(cmd, stdout=f, stderr=subprocess.PIPE, text=True)
        if r.returncode != 0:
            raise RuntimeError(f"chainlab model for {arm}: {r.stderr.strip()}")
        r = subprocess.run(eval_command(chainlab, db, arm, params, FIG1_DISTANCE, steps, seed, trace),
                           capture_output=True, text=True)
        if r.returncode != 0:
            raise RuntimeError(f"filmstrip of {arm}: {r.stderr.strip()}")
        j = json.loads(r.stdout)
        last = j["first_success_step"] if j["success"] else j["steps"] - 1
        frames = filmstrip_steps(last)
        render = os.path.join(os.path.dirname(os.path.abspath(__file__)), "render_robot.py")
        r = subprocess.run([sys.executable, render, "--trace", trace, "--steps", ",".join(map(str, frames)),
                            "--out", out_png, "--model", model], capture_output=True, text=True)
        if r.returncode != 0:
            raise RuntimeError(f"render_robot failed for {arm}: {r.stderr.strip()}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--grid", required=True)
    ap.add_argument("--db")
    ap.add_argument("--variant", action="append")
    ap.add_argument("--out", required=True)
    ap.add_argument("-j", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--chainlab")
    ap.add_argument("--filmstrip", action="store_true")
    args = ap.parse_args()
    try:
        distances, steps, seed, sets = load_grid(args.grid)
        arms = arms_of(args.db, args.variant)
    except (OSError, ValueError, sqlite3.Error) as e:
        print(f"fig1_probe: {e}", file=sys.stderr)
        return 2
    chainlab = find_chainlab(args.chainlab)
    os.makedirs(args.out, exist_ok=True)
    jobs = [(arm, p, d) for arm in arms for p in sets for d in distances]
    print(f"fig1_probe: {len(arms)} arm(s) x {len(sets)} sets x {len(distances)} distances = {len(jobs)} "
          f"evaluations on {args.j} process(es)", file=sys.stderr)
    rows = []
    try:
        with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, args.j)) as pool:
            futures = [pool.submit(evaluate, chainlab, args.db, arm, p, d, steps, seed) for arm, p, d in jobs]
            for i, f in enumerate(futures):
                rows.append(f.result())
                if (i + 1) % 100 == 0:
                    print(f"fig1_probe: {i + 1} of {len(jobs)}", file=sys.stderr)
    except RuntimeError as e:
        print(f"fig1_probe: {e}", file=sys.stderr)
        return 1
    with open(os.path.join(args.out, "evaluations.jsonl"), "w") as f:
        for r in rows:
            f.write(json.dumps(r) + "\n")
    write_markdown(os.path.join(args.out, "probe.md"), arms, distances, sets, rows, args.grid)
    if args.filmstrip:
        try:
            for arm, settings in arms.items():
                _, best, _ = arm_outcome([r for r in rows if r["arm"] == arm], distances)
                filmstrip(chainlab, args.db, arm, settings, best, steps, seed,
                          os.path.join(args.out, f"fig1-probe-{arm}.png"))
        except RuntimeError as e:
            print(f"fig1_probe: {e}", file=sys.stderr)
            return 1
    print(f"fig1_probe: wrote {args.out}/probe.md", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
