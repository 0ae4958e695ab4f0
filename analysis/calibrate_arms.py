#!/usr/bin/env python3
"""The levels of the sensitivity study's arms (docs/sensitivity-plan.md, "The arms"), by the plan's
rules on the standing scripted lift, and the study's config with them.

    analysis/calibrate_arms.py [--chainlab PATH] [--out science/sensitivity/study.toml]

The standing scripted lift is `chainlab eval --scripted lift` at d = 0 (400 steps): its reading is the
highest D_back on a step where both claw tips touch the target (from its trace). Each rule:

- sensor_091: model.back_sensor_x in [-1.5, 1.5] such that the lift reads 0.91 (bisection to 1 mm; the
  reading grows with x over the range where the lift succeeds);
- mount_centre: model.claw_base_z = 0.7 - 1.5 = -0.80 (the pincers at the target's centre height), and
  model.back_sensor_x such that the lift reads today's 0.879, or the place closest to it in range;
- rolling_min: the smallest model.claw_rolling_friction of 0, 0.01, 0.03, 0.1, 0.3 with which the lift
  still succeeds (else today's 1.0).

Prints each rule's measurements and writes the config. Deterministic: the same chainlab gives the same
levels."""
import argparse
import csv
import json
import os
import subprocess
import sys
import tempfile

TODAY = 0.879          # the standing lift's reading with today's model (docs/model.md)
CENTRE_Z = 0.7 - 1.5   # the target's centre height minus the body centre's: -0.80 m
ROLLING = [0.0, 0.01, 0.03, 0.1, 0.3]
X_RANGE = (-1.5, 1.5)  # model.back_sensor_x's range (campaign/open_choices.h)


def lift(chainlab, sets):
    """(reading, success) of the standing scripted lift with the open choices `sets` (NAME=VALUE)."""
    with tempfile.TemporaryDirectory() as tmp:
        trace = os.path.join(tmp, "lift.csv")
        args = [chainlab, "eval", "--scripted", "lift", "--trace", trace, "--json"]
        for s in sets:
            args += ["--set", s]
        out = subprocess.run(args, capture_output=True, text=True, check=True).stdout
        with open(trace) as f:
            rows = list(csv.DictReader(f))
    gripping = [float(r["distance_back"]) for r in rows if float(r["touch_left"]) > 0.5 and float(r["touch_right"]) > 0.5]
    return (max(gripping) if gripping else 0.0), json.loads(out)["success"]


def sensor_for(chainlab, reading, extra=()):
    """The back sensor's x (to 1 mm) whose lift reads `reading`, or the end of its range closest to it;
    with the reading it gives."""
    def at(x):
        return lift(chainlab, list(extra) + [f"model.back_sensor_x={x:.3f}"])[0]
    lo, hi = X_RANGE
    if at(hi) <= reading:
        return hi, at(hi)
    if at(lo) >= reading:
        return lo, at(lo)
    while hi - lo > 0.001:
        mid = (lo + hi) / 2
        if at(mid) < reading:
            lo = mid
        else:
            hi = mid
    best = min((lo, hi), key=lambda x: abs(at(x) - reading))
    best = round(best, 3)
    return best, at(best)


def main(argv=None):
    here = os.path.dirname(os.path.abspath(__file__))
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--chainlab", default=os.environ.get("CHAINLAB", "chainlab"))
    parser.add_argument("--out", default=os.path.join(here, "..", "science", "sensitivity", "study.toml"))
    args = parser.parse_args(argv)

    today, ok = lift(args.chainlab, [])
    print(f"today's model: the standing lift reads {today:.4f} (success {ok})")
    x091, r091 = sensor_for(args.chainlab, 0.91)
    print(f"sensor_091: model.back_sensor_x = {x091} reads {r091:.4f}")
    xc, rc = sensor_for(args.chainlab, TODAY, [f"model.claw_base_z={CENTRE_Z:.2f}"])
    note = "" if abs(rc - TODAY) <= 0.005 else f" (no place in range reads {TODAY} within 0.005: the closest)"
    print(f"mount_centre: model.claw_base_z = {CENTRE_Z:.2f}, model.back_sensor_x = {xc} reads {rc:.4f}{note}")
    rolling = next((r for r in ROLLING if lift(args.chainlab, [f"model.claw_rolling_friction={r}"])[1]), 1.0)
    print(f"rolling_min: model.claw_rolling_friction = {rolling}")

    text = f"""# The sensitivity study of docs/sensitivity-plan.md: its campaign, with the arms' levels computed by
# analysis/calibrate_arms.py from the standing scripted lift (today's model reads {today:.4f}):
#   sensor_091    back sensor at x = {x091} m: the lift reads {r091:.4f}
#   mount_centre  claw base at z = {CENTRE_Z:.2f} m, back sensor at x = {xc} m: the lift reads {rc:.4f}{note}
#   rolling_min   the smallest claw rolling friction of {ROLLING} that still lifts: {rolling}
# Run it with `chainlab run --config science/sensitivity/study.toml --db study.db -j 2 --verify none`.
[campaign]
name = "sensitivity"
seed = 2028
regimes = ["quadruped"]
initial_distances = [0.0]
runs_per_trial = 8

[budget]
unit = "steps"
per_run = 12000000

[[variants]]
name = "default"

[[variants]]
name = "mount_centre"
model.claw_base_z = {CENTRE_Z:.2f}
model.back_sensor_x = {xc}

[[variants]]
name = "sensor_091"
model.back_sensor_x = {x091}

[[variants]]
name = "rolling_min"
model.claw_rolling_friction = {rolling}

[[variants]]
name = "eqn3"
model.fitness_form = "eqn3"
"""
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    with open(args.out, "w") as f:
        f.write(text)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
