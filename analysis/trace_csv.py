"""Reading the per-step trace CSV that `chainlab eval|replay --trace` writes
(worker/evaluate.cc WriteTraceCsv), for render_robot.py and report.py.

One row per simulated step; the columns are step, time (s), the sensors
(touch_left, touch_right, distance_left, distance_right, claw_rotation,
distance_back), desired_<joint> per joint (rad), then per body (the robot's
parts in model order, then "target") <name>_x,_y,_z (world centre, m) and
<name>_qw,_qx,_qy,_qz (ODE orientation quaternion, body frame -> world), then
contact_<lower leg> per foot in model order (1 while the foot is down: it
touched the ground in that step or the two before, worker/evaluate.h
kFootContactHoldSteps; traces written before chainlab 0.2 have none).
Standard library only.
"""

import csv


def read_trace(path):
    """(header, rows) of the trace CSV at `path`: the column names in file
    order, and one dict per data row, in file order, mapping every column to
    its value as a float (NaN where a field is empty or not a number).
    Opening errors (OSError) propagate."""
    rows = []
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        header = reader.fieldnames or []
        for raw in reader:
            row = {}
            for k, v in raw.items():
                try:
                    row[k] = float(v)
                except (TypeError, ValueError):
                    row[k] = float("nan")
            rows.append(row)
    return header, rows


def rows_by_step(rows):
    """{step number: row} of read_trace's rows (a repeated step keeps its
    last row)."""
    return {int(round(row["step"])): row for row in rows}


def time_series(rows, columns):
    """(times, {column: values}) of read_trace's rows: the time column and
    each of `columns`, as lists in row order."""
    return ([row["time"] for row in rows],
            {c: [row[c] for row in rows] for c in columns})


def foot_contacts(header, rows):
    """[(foot name, [0|1 per row])] of read_trace's header and rows, in model
    order, the name without its "contact_lower_leg_" prefix ("front_left");
    [] for a trace without contact columns."""
    prefix = "contact_lower_leg_"
    return [(c[len(prefix):], [int(row[c] > 0.5) for row in rows]) for c in header if c.startswith(prefix)]


def infer_morphology(header):
    """"hexapod" if the trace's columns name the hexapod's middle legs, else
    "quadruped"."""
    return "hexapod" if "upper_leg_middle_left_x" in header else "quadruped"
