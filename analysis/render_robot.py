#!/usr/bin/python3
"""Draw the chainlab robot (quadruped or hexapod, with its claw) and the
target box from a per-step trace written by `chainlab eval --trace`, as PNG.

Regenerate the pictures in docs/ (from the repository root):

  build/cli/chainlab eval --scripted lift --trace /tmp/lift.csv && /usr/bin/python3 analysis/render_robot.py --trace /tmp/lift.csv --steps 0,110,300 --out docs/robot.png

  build/cli/chainlab eval --scripted walk --morphology hexapod --steps 800 --trace /tmp/walk-hexapod.csv && /usr/bin/python3 analysis/render_robot.py --trace /tmp/walk-hexapod.csv --steps 0,400 --out docs/robot-hexapod.png

  build/cli/chainlab eval --scripted lift --trace /tmp/lift.csv && /usr/bin/python3 analysis/render_robot.py --trace /tmp/lift.csv --steps 0 --labels --azim 70 --elev 30 --out docs/robot-labels.png

Uses only the standard library plus Debian's python3-numpy and
python3-matplotlib (Agg backend), hence /usr/bin/python3: a pyenv
`python3` does not see Debian's packages.

Inputs
  --trace FILE.csv   columns step,time, the sensors, desired_<joint>, then per
                     body (robot parts in model order, then "target")
                     <name>_x,_y,_z,_qw,_qx,_qy,_qz: world centre and ODE
                     orientation quaternion (body frame -> world).
  --model FILE.json  the robot model (`chainlab model --morphology M`); if
                     omitted the script runs `chainlab model` itself
                     (--chainlab PATH, default `chainlab` on PATH, else
                     ../build/cli/chainlab next to this script).
                     The morphology is read from the CSV header unless
                     --morphology is given.

Output
  --steps 0,110,300  one 3D panel per listed step, side by side (a filmstrip);
                     also accepts ranges START:STOP[:STEP] (STOP exclusive).
  --out FILE.png     the filmstrip;  --frames DIR  one frame_NNNNN.png per
                     step (same size and view in all frames unless --follow,
                     for a video).
  --labels           annotate part names (single panel).
  --dpi, --elev, --azim, --panel-size, --zoom (default: fit), --axes
                     (ticks), --follow (per-panel view limits).

This file is the command line only: the arguments, finding the chainlab
binary, loading the model JSON.  The trace is read by trace_csv.py, the
meshes are built by robot_geometry.py and drawn by robot_drawing.py (which
is imported only to draw, so that this module imports under any Python 3).
"""

import argparse
import json
import os
import shutil
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import trace_csv  # noqa: E402


def parse_steps(text):
    """'0,110,300' or '0:400:50' (stop exclusive) or a mix -> list of ints."""
    out = []
    for item in text.split(","):
        item = item.strip()
        if not item:
            continue
        if ":" in item:
            parts = [int(p) for p in item.split(":")]
            if len(parts) == 2:
                parts.append(1)
            if len(parts) != 3 or parts[2] <= 0:
                raise ValueError("bad step range %r" % item)
            out.extend(range(parts[0], parts[1], parts[2]))
        else:
            out.append(int(item))
    if not out:
        raise ValueError("no steps in %r" % text)
    return out


FIG1_FRAMES = 7  # the paper's Fig. 1a-g


def filmstrip_steps(last, frames=FIG1_FRAMES):
    """`frames` steps from 0 to `last` (>= 0), evenly spaced, distinct and in order: a filmstrip's."""
    return sorted({round(last * k / (frames - 1)) for k in range(frames)})


def find_chainlab(explicit):
    """The chainlab executable: `explicit` if given, else `chainlab` on PATH,
    else ../build/cli/chainlab next to this script (which may not exist)."""
    if explicit:
        return explicit
    on_path = shutil.which("chainlab")
    if on_path:
        return on_path
    here = os.path.dirname(os.path.abspath(__file__))
    return os.path.normpath(os.path.join(here, "..", "build", "cli",
                                         "chainlab"))


def load_model(model_file, chainlab, morphology):
    """The robot model (dict): model_file's JSON if given, else what
    `chainlab model --morphology M` prints (chainlab: see find_chainlab);
    exits with status 1 and a message if that command cannot be run."""
    if model_file:
        with open(model_file) as f:
            return json.load(f)
    exe = find_chainlab(chainlab)
    try:
        out = subprocess.run([exe, "model", "--morphology", morphology],
                             check=True, capture_output=True, text=True).stdout
    except (OSError, subprocess.CalledProcessError) as e:
        sys.exit("render_robot: cannot run %s model: %s" % (exe, e))
    return json.loads(out)


def main(argv=None):
    """The command line (see the module docstring): prints each PNG written;
    exits 2 for bad arguments, 1 for an unusable trace, model or step."""
    ap = argparse.ArgumentParser(
        description="Render the chainlab robot from a trace CSV as PNG.")
    ap.add_argument("--trace", required=True, help="CSV from chainlab eval --trace")
    ap.add_argument("--model", help="model JSON (else run chainlab model)")
    ap.add_argument("--chainlab", help="chainlab binary (default: on PATH, "
                    "else ../build/cli/chainlab next to this script)")
    ap.add_argument("--morphology", choices=("quadruped", "hexapod"),
                    help="default: inferred from the trace header")
    ap.add_argument("--steps", default="0",
                    help="comma-separated steps and/or START:STOP[:STEP]")
    ap.add_argument("--out", help="filmstrip PNG, one panel per step")
    ap.add_argument("--frames", help="directory for one frame_NNNNN.png per step")
    ap.add_argument("--dpi", type=int, default=150)
    ap.add_argument("--elev", type=float, default=25.0,
                    help="view elevation, degrees (default 25)")
    ap.add_argument("--azim", type=float, default=55.0,
                    help="view azimuth, degrees (default 55: from the "
                         "front-left, so the claw, the box and the back show)")
    ap.add_argument("--panel-size", type=float, default=4.2,
                    help="panel width in inches")
    ap.add_argument("--zoom", type=float, default=None,
                    help="3D zoom factor of the panels (default: fit the "
                         "view box to the panel)")
    ap.add_argument("--axes", action="store_true",
                    help="draw the x/y/z axes with ticks (default: off; the "
                         "ground grid has 0.5 m squares)")
    ap.add_argument("--labels", action="store_true",
                    help="annotate part names (meant for a single panel)")
    ap.add_argument("--follow", action="store_true",
                    help="per-panel view limits instead of common ones")
    args = ap.parse_args(argv)
    if not args.out and not args.frames:
        ap.error("give --out FILE.png and/or --frames DIR")
    try:
        steps = parse_steps(args.steps)
    except ValueError as e:
        ap.error(str(e))
    header, trace_rows = trace_csv.read_trace(args.trace)
    if not trace_rows:
        sys.exit("render_robot: %s has no rows" % args.trace)
    rows = trace_csv.rows_by_step(trace_rows)
    morphology = args.morphology or trace_csv.infer_morphology(header)
    model = load_model(args.model, args.chainlab, morphology)
    if model.get("morphology", morphology) != morphology:
        sys.exit("render_robot: model is %s but trace is %s"
                 % (model.get("morphology"), morphology))
    if args.labels and len(steps) > 1:
        print("render_robot: --labels with %d panels; labels may crowd"
              % len(steps), file=sys.stderr)
    missing = [s for s in steps if s not in rows]
    if missing:
        sys.exit("render_robot: steps not in trace: %s (trace has %d..%d)"
                 % (missing, min(rows), max(rows)))
    from robot_drawing import render  # numpy and matplotlib: only to draw
    for path in render(model, rows, steps, out=args.out, frames=args.frames,
                       dpi=args.dpi, elev=args.elev, azim=args.azim,
                       panel_size=args.panel_size, labels=args.labels,
                       follow=args.follow, zoom=args.zoom,
                       show_axes=args.axes):
        print(path)


if __name__ == "__main__":
    main()
