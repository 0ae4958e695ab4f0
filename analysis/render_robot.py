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

Geometry: boxes use the body frame axes with the model's full lengths;
capsules (ODE) have their long axis along body-frame z, so the world axis
is R(q)*(0,0,1); the back sensor is drawn at the main body's pose applied
to its rest offset (back_sensor - main_body rest centre).
"""

import argparse
import csv
import json
import math
import os
import shutil
import subprocess
import sys

# numpy and matplotlib are imported lazily (see _np / _plt) so that the pure
# geometry helpers below can be imported and unit-tested by any Python 3.
_NP = None
_PLT = None


def _np():
    global _NP
    if _NP is None:
        import numpy
        _NP = numpy
    return _NP


def _plt():
    global _PLT
    if _PLT is None:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        from mpl_toolkits.mplot3d import Axes3D  # noqa: F401 (registers 3d)
        _PLT = plt
    return _PLT


# ---------------------------------------------------------------- geometry --

def quat_to_rot(q):
    """Rotation matrix (3x3 nested lists) of an ODE quaternion (w, x, y, z).

    The matrix rotates body-frame vectors to the world frame, as dBodyGetRotation
    does.  The quaternion is normalised first; a zero quaternion gives identity.
    """
    w, x, y, z = (float(c) for c in q)
    n = math.sqrt(w * w + x * x + y * y + z * z)
    if n == 0.0:
        return [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    w, x, y, z = w / n, x / n, y / n, z / n
    return [
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ]


def rotate(r, v):
    """r (3x3 nested lists) times vector v."""
    return [sum(r[i][j] * v[j] for j in range(3)) for i in range(3)]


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


# ------------------------------------------------------------------ inputs --

def find_chainlab(explicit):
    if explicit:
        return explicit
    on_path = shutil.which("chainlab")
    if on_path:
        return on_path
    here = os.path.dirname(os.path.abspath(__file__))
    return os.path.normpath(os.path.join(here, "..", "build", "master",
                                         "chainlab"))


def load_model(model_file, chainlab, morphology):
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


def read_trace(path):
    """-> (header list, {step: row dict of floats})"""
    rows = {}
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
            rows[int(round(row["step"]))] = row
    if not rows:
        sys.exit("render_robot: %s has no rows" % path)
    return header, rows


def infer_morphology(header):
    return "hexapod" if "upper_leg_middle_left_x" in header else "quadruped"


def body_pose(row, name):
    pos = [row[name + "_x"], row[name + "_y"], row[name + "_z"]]
    q = [row[name + "_qw"], row[name + "_qx"], row[name + "_qy"],
         row[name + "_qz"]]
    return pos, quat_to_rot(q)


# ------------------------------------------------------------------ meshes --
# Each mesh is a list of quads/triangles (lists of 3D points) with one outward
# normal per face, used for flat Lambert shading.

def _box_faces(centre, rot, size):
    np = _np()
    r = np.asarray(rot)
    h = np.asarray(size, dtype=float) / 2.0
    c = np.asarray(centre, dtype=float)
    corners = {}
    for sx in (-1, 1):
        for sy in (-1, 1):
            for sz in (-1, 1):
                corners[(sx, sy, sz)] = c + r @ (h * np.array([sx, sy, sz]))
    faces, normals = [], []
    for axis in range(3):
        for s in (-1, 1):
            # four corners with coordinate `axis` == s, in cyclic order
            others = [a for a in range(3) if a != axis]
            quad = []
            for u, v in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
                key = [0, 0, 0]
                key[axis] = s
                key[others[0]] = u
                key[others[1]] = v
                quad.append(corners[tuple(key)])
            n = np.zeros(3)
            n[axis] = s
            faces.append(np.array(quad))
            normals.append(r @ n)
    return faces, normals


def _frame(axis):
    """Two unit vectors orthogonal to axis (and to each other)."""
    np = _np()
    a = np.asarray(axis, dtype=float)
    a = a / np.linalg.norm(a)
    helper = np.array([1.0, 0, 0]) if abs(a[0]) < 0.9 else np.array([0, 1.0, 0])
    u = np.cross(a, helper)
    u /= np.linalg.norm(u)
    v = np.cross(a, u)
    return a, u, v


def _grid_faces(points, centre):
    """points: (n_rows, n_cols, 3) grid -> quads; normals point away from
    `centre` (a point or, for tubes, per-row centres of shape (n_rows, 3))."""
    np = _np()
    faces, normals = [], []
    rows, cols = points.shape[0], points.shape[1]
    centre = np.asarray(centre, dtype=float)
    for i in range(rows - 1):
        for j in range(cols - 1):
            quad = np.array([points[i, j], points[i, j + 1],
                             points[i + 1, j + 1], points[i + 1, j]])
            mid = quad.mean(axis=0)
            c = centre if centre.ndim == 1 else 0.5 * (centre[i] + centre[i + 1])
            n = mid - c
            norm = np.linalg.norm(n)
            if norm < 1e-12:
                continue
            faces.append(quad)
            normals.append(n / norm)
    return faces, normals


def _capsule_faces(centre, axis, radius, length, n_around=18, n_cap=5):
    """Cylinder of `length` along `axis` plus hemispherical caps."""
    np = _np()
    a, u, v = _frame(axis)
    c = np.asarray(centre, dtype=float)
    phi = np.linspace(0, 2 * np.pi, n_around + 1)
    ring = np.cos(phi)[:, None] * u + np.sin(phi)[:, None] * v  # (n, 3)
    faces, normals = [], []
    # tube
    ends = [c - a * length / 2, c + a * length / 2]
    pts = np.array([e + radius * ring for e in ends])
    f, n = _grid_faces(pts, np.array(ends))
    faces += f
    normals += n
    # caps: latitude theta from the equator (0) to the pole (pi/2)
    theta = np.linspace(0, np.pi / 2, n_cap + 1)
    for sign, e in ((1, ends[1]), (-1, ends[0])):
        pts = np.array([e + radius * (np.cos(t) * ring + sign * np.sin(t) * a)
                        for t in theta])
        f, n = _grid_faces(pts, e)
        faces += f
        normals += n
    return faces, normals


def _sphere_faces(centre, radius, n_lon=18, n_lat=10):
    np = _np()
    c = np.asarray(centre, dtype=float)
    lon = np.linspace(0, 2 * np.pi, n_lon + 1)
    lat = np.linspace(-np.pi / 2, np.pi / 2, n_lat + 1)
    pts = np.array([[c + radius * np.array([np.cos(la) * np.cos(lo),
                                            np.cos(la) * np.sin(lo),
                                            np.sin(la)])
                     for lo in lon] for la in lat])
    return _grid_faces(pts, c)


# ------------------------------------------------------------------ colours --

COLOURS = {
    "main_body": "#4a78b5",
    "upper_leg": "#6b9bd1",
    "lower_leg": "#3f5f8f",
    "claw_base": "#404040",
    "claw_arm": "#e08a1e",
    "claw_tip": "#f2b134",
    "target": "#c9302c",
    "sensor": "#9a9a9a",
}


def part_colour(name):
    for prefix in ("upper_leg", "lower_leg", "claw_arm", "claw_tip"):
        if name.startswith(prefix):
            return COLOURS[prefix]
    return COLOURS.get(name, "#888888")


LIGHT = (-0.35, 0.45, 0.82)  # from above, front-left


def _shade(colour, normal):
    import matplotlib.colors as mcolors
    np = _np()
    rgb = np.array(mcolors.to_rgb(colour))
    lv = np.asarray(LIGHT) / np.linalg.norm(LIGHT)
    lam = max(0.0, float(np.dot(normal, lv)))
    k = 0.45 + 0.55 * lam
    return tuple(np.clip(rgb * k, 0, 1)) + (1.0,)


# ----------------------------------------------------------------- the pose --

def robot_meshes(model, row):
    """-> list of (name, faces, normals, colour, label_point) for one step."""
    np = _np()
    items = []
    parts = model["parts"]
    rest = {p["name"]: p for p in parts}
    for p in parts:
        name = p["name"]
        if name + "_x" not in row:
            continue
        pos, rot = body_pose(row, name)
        label_at = None
        if p["shape"] == "box":
            f, n = _box_faces(pos, rot, p["size"])
        elif p["shape"] == "sphere":
            f, n = _sphere_faces(pos, p["radius"])
        elif p["shape"] == "capsule":
            axis = rotate(rot, [0.0, 0.0, 1.0])
            f, n = _capsule_faces(pos, axis, p["radius"], p["length"])
            if "leg" in name:  # label the lower part: hips hide under the body
                down = -1.0 if axis[2] > 0 else 1.0
                label_at = np.asarray(pos) + down * 0.3 * p["length"] * \
                    np.asarray(axis)
        else:
            continue
        point = label_at if label_at is not None else np.asarray(pos)
        if p["shape"] == "box":  # a visible point: the top face, rear half
            h = np.asarray(p["size"]) / 2
            point = point + np.asarray(rotate(rot, [-0.4 * h[0], 0, h[2]]))
        items.append((name, f, n, part_colour(name), point))
    # back sensor: main body pose applied to its body-frame rest offset
    if "back_sensor" in model and "main_body" in rest and "main_body_x" in row:
        pos, rot = body_pose(row, "main_body")
        offset = np.asarray(model["back_sensor"]) - \
            np.asarray(rest["main_body"]["centre"])
        # rest orientation of the main body is identity, so the rest world
        # offset is the body-frame offset
        world = np.asarray(pos) + np.asarray(rotate(rot, list(offset)))
        f, n = _sphere_faces(world, 0.07, n_lon=12, n_lat=8)
        items.append(("back_sensor", f, n, COLOURS["sensor"], world))
    if "target" in model and "target_x" in row:
        pos, rot = body_pose(row, "target")
        f, n = _box_faces(pos, rot, model["target"]["size"])
        # label point: halfway down the box's long axis, below the claw
        h = np.asarray(model["target"]["size"]) / 2
        point = np.asarray(pos) + np.asarray(rotate(rot, [0, 0, -0.5 * h[2]]))
        items.append(("target", f, n, COLOURS["target"], point))
    return items


def mesh_bounds(items):
    np = _np()
    pts = np.concatenate([np.concatenate(f).reshape(-1, 3)
                          for _, f, _, _, _ in items])
    return pts.min(axis=0), pts.max(axis=0)


def view_limits(lo, hi, margin=0.35):
    np = _np()
    lo = np.array(lo, dtype=float) - margin
    hi = np.array(hi, dtype=float) + margin
    lo[2] = 0.0  # the ground
    hi[2] = max(hi[2], 0.5)
    return lo, hi


# ----------------------------------------------------------------- drawing --

def draw_panel(ax, items, lo, hi, elev, azim, show_axes=False):
    """Draw ground, shadows and the bodies; the zoom, title and labels are
    set afterwards by finish_figure (they need the final projection)."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection, Line3DCollection
    np = _np()
    ax.computed_zorder = False  # ground < shadow < robot (sorted per face)

    # ground: a light plane with a 0.5 m grid
    g0, g1 = lo[:2], hi[:2]
    ground = Poly3DCollection([[(g0[0], g0[1], 0), (g1[0], g0[1], 0),
                                (g1[0], g1[1], 0), (g0[0], g1[1], 0)]],
                              facecolors="#eeeeea", edgecolors="none")
    ground.set_zorder(0)
    ax.add_collection3d(ground)
    step = 0.5
    lines = []
    for x in np.arange(math.ceil(g0[0] / step) * step, g1[0] + 1e-9, step):
        lines.append([(x, g0[1], 0), (x, g1[1], 0)])
    for y in np.arange(math.ceil(g0[1] / step) * step, g1[1] + 1e-9, step):
        lines.append([(g0[0], y, 0), (g1[0], y, 0)])
    grid = Line3DCollection(lines, colors="#c8c8c0", linewidths=0.5)
    grid.set_zorder(1)
    ax.add_collection3d(grid)

    # shadows: every face projected straight down onto the ground
    shadow_faces = []
    all_faces, all_colours = [], []
    for name, faces, normals, colour, _ in items:
        for f, n in zip(faces, normals):
            all_faces.append(f)
            all_colours.append(_shade(colour, n))
            if n[2] < 0:  # downward faces are enough for the silhouette
                s = np.array(f, dtype=float)
                s[:, 2] = 0.002
                shadow_faces.append(s)
    if shadow_faces:
        shadow = Poly3DCollection(shadow_faces, facecolors="#c2c2bc",
                                  edgecolors="none")
        shadow.set_zorder(2)
        ax.add_collection3d(shadow)

    robot = Poly3DCollection(all_faces, facecolors=all_colours,
                             edgecolors="none", linewidths=0)
    robot.set_zorder(3)
    ax.add_collection3d(robot)

    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_zlim(lo[2], hi[2])
    ax.set_box_aspect(tuple(hi - lo))
    ax.view_init(elev=elev, azim=azim)
    if show_axes:
        from matplotlib.ticker import MaxNLocator
        ax.set_xlabel("x (m)", labelpad=-8, fontsize=7)
        ax.set_ylabel("y (m)", labelpad=-8, fontsize=7)
        ax.set_zlabel("z (m)", labelpad=-8, fontsize=7)
        ax.tick_params(labelsize=6, pad=-3)
        for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
            axis.set_major_locator(MaxNLocator(nbins=4, steps=[1, 2, 5, 10]))
            axis.pane.set_alpha(0.0)
            axis.pane.set_edgecolor("#dddddd")
        ax.grid(False)
    else:
        ax.set_axis_off()


def _segments_cross(p1, p2, p3, p4):
    """Whether segments p1-p2 and p3-p4 properly intersect (2D)."""
    def orient(a, b, c):
        return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
    d1, d2 = orient(p3, p4, p1), orient(p3, p4, p2)
    d3, d4 = orient(p1, p2, p3), orient(p1, p2, p4)
    return d1 * d2 < 0 and d3 * d4 < 0


def annotate_parts(fig, ax, items, fontsize=7.0):
    """Name each body with a leader line.  The names stand in two columns,
    left and right of the panel's view box (the figure leaves room there),
    each sorted by the height of its anchor so that the lines do not cross."""
    from matplotlib.lines import Line2D
    np = _np()
    inv = fig.transFigure.inverted()
    names = [it[0] for it in items]
    anchors = inv.transform(_projected(ax, [it[4] for it in items]))
    bb = ax.get_position()
    order = list(np.argsort(anchors[:, 0], kind="stable"))
    half = (len(order) + 1) // 2
    fig_h = fig.get_size_inches()[1]
    gap = 1.9 * fontsize / 72.0 / fig_h  # one label height, figure fraction
    for side, idx in (("left", order[:half]), ("right", order[half:])):
        idx = sorted(idx, key=lambda i: -anchors[i, 1])
        ys = [anchors[i, 1] for i in idx]
        for k in range(1, len(ys)):  # push down to keep them apart
            ys[k] = min(ys[k], ys[k - 1] - gap)
        lowest = 0.03 + gap / 2
        if ys and ys[-1] < lowest:  # then push back up from the bottom
            ys[-1] = lowest
            for k in range(len(ys) - 2, -1, -1):
                ys[k] = max(ys[k], ys[k + 1] + gap)
        x = bb.x0 - 0.01 if side == "left" else bb.x1 + 0.01
        # swap slots while two leader lines cross (bounded passes)
        for _ in range(100):
            swapped = False
            for p in range(len(idx)):
                for q in range(p + 1, len(idx)):
                    if _segments_cross((x, ys[p]), anchors[idx[p]],
                                       (x, ys[q]), anchors[idx[q]]):
                        idx[p], idx[q] = idx[q], idx[p]
                        swapped = True
            if not swapped:
                break
        for i, y in zip(idx, ys):
            ax.annotate(names[i].replace("_", " "), xy=anchors[i], xytext=(x, y),
                        xycoords="figure fraction",
                        textcoords="figure fraction", fontsize=fontsize,
                        ha="right" if side == "left" else "left",
                        va="center", zorder=10, annotation_clip=False,
                        bbox=dict(boxstyle="round,pad=0.2", fc="white",
                                  ec="#999999", lw=0.4),
                        arrowprops=dict(arrowstyle="-", color="#555555",
                                        lw=0.6, shrinkA=0, shrinkB=0,
                                        relpos=(1.0, 0.5) if side == "left"
                                        else (0.0, 0.5)))
        for i in idx:
            fig.add_artist(Line2D([anchors[i, 0]], [anchors[i, 1]],
                                  transform=fig.transFigure, marker="o",
                                  ms=2.2, color="#222222", zorder=11))


def save_cropped(fig, path, dpi, pad_px=8):
    """Render fig at dpi and write it as PNG without its empty (white)
    margins, which equal-aspect 3D scenes leave.  The crop is done on the
    pixels, so that nothing placed in figure coordinates moves."""
    import matplotlib.image as mimage
    np = _np()
    fig.set_dpi(dpi)
    fig.canvas.draw()
    img = np.array(fig.canvas.buffer_rgba())
    ink = (img[:, :, :3] < 250).any(axis=2)
    if ink.any():
        rows = np.nonzero(ink.any(axis=1))[0]
        cols = np.nonzero(ink.any(axis=0))[0]
        r0, r1 = max(0, rows[0] - pad_px), min(img.shape[0], rows[-1] + 1 + pad_px)
        c0, c1 = max(0, cols[0] - pad_px), min(img.shape[1], cols[-1] + 1 + pad_px)
        img = np.ascontiguousarray(img[r0:r1, c0:c1])
    mimage.imsave(path, img, format="png", dpi=dpi)


def _box_corners(lo, hi):
    return [(x, y, z) for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
            for z in (lo[2], hi[2])]


def _projected(ax, points):
    """Display coordinates (pixels) of 3D points under ax's projection."""
    from mpl_toolkits.mplot3d import proj3d
    np = _np()
    p = np.asarray(points, dtype=float)
    x2, y2, _ = proj3d.proj_transform(p[:, 0], p[:, 1], p[:, 2], ax.get_proj())
    return ax.transData.transform(np.column_stack([x2, y2]))


def finish_figure(fig, panels, zoom=None, titles=None, labels=False,
                  fill=0.97, title_over_scene=True, fit_height=None):
    """panels: list of (ax, lo, hi, items).  Sets one zoom for all panels so
    that the view box of the largest fills `fill` of its axes (unless `zoom`
    is given), then puts the titles just above the view boxes, and the part
    labels if asked.  title_over_scene: titles just above the drawn bodies
    (else above the view box, the same place in every frame).
    fit_height: if given (inches of room for the title), the figure's height
    is cut to the projected view box, which depends on the view only, so
    that frames with the same limits get the same size."""
    np = _np()
    if zoom is None:
        zoom = 1.0
        for _ in range(3):  # perspective: converge in a few passes
            for ax, lo, hi, _ in panels:
                ax.set_box_aspect(tuple(hi - lo), zoom=zoom)
            fig.canvas.draw()
            worst = 0.0
            for ax, lo, hi, _ in panels:
                bb = ax.bbox
                c = np.array([(bb.x0 + bb.x1) / 2, (bb.y0 + bb.y1) / 2])
                half = np.array([bb.width / 2, bb.height / 2])
                d = np.abs(_projected(ax, _box_corners(lo, hi)) - c) / half
                worst = max(worst, d.max())
            if worst <= 0:
                break
            zoom *= fill / worst
    for ax, lo, hi, _ in panels:
        ax.set_box_aspect(tuple(hi - lo), zoom=zoom)
    fig.canvas.draw()
    if fit_height is not None:
        pad = 0.08
        fw, fh = fig.get_size_inches()
        ys = np.concatenate([_projected(ax, _box_corners(lo, hi))[:, 1]
                             for ax, lo, hi, _ in panels]) / fig.dpi
        new_h = ys.max() - ys.min() + 2 * pad + fit_height
        shift = pad - ys.min()
        for ax, _, _, _ in panels:
            p = ax.get_position()
            ax.set_position([p.x0, (p.y0 * fh + shift) / new_h, p.width,
                             p.height * fh / new_h])
        fig.set_size_inches(fw, new_h)
        fig.canvas.draw()
    if titles:
        inv = fig.transFigure.inverted()
        def top_of(ax, lo, hi, items):
            pts = _box_corners(lo, hi)
            if title_over_scene:
                pts = [p for p in pts if p[2] == lo[2]]  # the ground corners
                for _, faces, _, _, _ in items:
                    pts.extend(np.concatenate(faces).reshape(-1, 3))
            return inv.transform(_projected(ax, pts))[:, 1].max()
        top = max(top_of(*p) for p in panels)
        for (ax, _, _, _), title in zip(panels, titles):
            bb = ax.get_position()
            fig.text((bb.x0 + bb.x1) / 2, min(top + 0.01, 0.99), title,
                     ha="center", va="bottom", fontsize=11)
    if labels:
        for ax, _, _, items in panels:
            annotate_parts(fig, ax, items)
    return zoom


def render(model, rows, steps, out=None, frames=None, dpi=150, elev=25,
           azim=55, panel_size=4.2, labels=False, follow=False, zoom=None,
           show_axes=False):
    """Write the filmstrip (out) and/or one frame per step (frames dir);
    returns the paths written."""
    plt = _plt()
    np = _np()
    missing = [s for s in steps if s not in rows]
    if missing:
        sys.exit("render_robot: steps not in trace: %s (trace has %d..%d)"
                 % (missing, min(rows), max(rows)))
    poses = [(s, robot_meshes(model, rows[s])) for s in steps]
    bounds = [mesh_bounds(items) for _, items in poses]
    common = view_limits(np.min([b[0] for b in bounds], axis=0),
                         np.max([b[1] for b in bounds], axis=0))

    def limits(k):
        return view_limits(*bounds[k]) if follow else common

    def title(s):
        return "t = %.2f s" % rows[s]["time"]

    # 3D axes are drawn square: square panels (plus room for the label
    # columns), the empty rows cropped at the end
    side = 0.42 * panel_size if labels else 0.0
    fill = 0.85 if show_axes else 0.97

    def new_figure(n, height):
        width = n * (panel_size + 2 * side)
        fig = plt.figure(figsize=(width, height))
        axes = []
        for k in range(n):
            left = (k * (panel_size + 2 * side) + side) / width
            axes.append(fig.add_axes([left, 0.0, panel_size / width,
                                      panel_size / height],
                                     projection="3d"))
        return fig, axes

    written = []
    if out:
        fig, axes = new_figure(len(poses), panel_size * 1.1)
        panels = []
        for k, ((s, items), ax) in enumerate(zip(poses, axes)):
            lo, hi = limits(k)
            draw_panel(ax, items, lo, hi, elev, azim, show_axes=show_axes)
            panels.append((ax, lo, hi, items))
        finish_figure(fig, panels, zoom=zoom,
                      titles=[title(s) for s, _ in poses], labels=labels,
                      fill=fill)
        save_cropped(fig, out, dpi)
        plt.close(fig)
        written.append(out)
    if frames:
        # every frame the same size and, unless --follow, the same view
        os.makedirs(frames, exist_ok=True)
        for k, (s, items) in enumerate(poses):
            fig, (ax,) = new_figure(1, panel_size)
            lo, hi = limits(k)
            draw_panel(ax, items, lo, hi, elev, azim, show_axes=show_axes)
            finish_figure(fig, [(ax, lo, hi, items)], zoom=zoom,
                          titles=[title(s)], labels=labels, fill=fill,
                          title_over_scene=False, fit_height=0.3)
            path = os.path.join(frames, "frame_%05d.png" % s)
            fig.savefig(path, dpi=dpi)
            plt.close(fig)
            written.append(path)
    return written


def main(argv=None):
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
    header, rows = read_trace(args.trace)
    morphology = args.morphology or infer_morphology(header)
    model = load_model(args.model, args.chainlab, morphology)
    if model.get("morphology", morphology) != morphology:
        sys.exit("render_robot: model is %s but trace is %s"
                 % (model.get("morphology"), morphology))
    if args.labels and len(steps) > 1:
        print("render_robot: --labels with %d panels; labels may crowd"
              % len(steps), file=sys.stderr)
    for path in render(model, rows, steps, out=args.out, frames=args.frames,
                       dpi=args.dpi, elev=args.elev, azim=args.azim,
                       panel_size=args.panel_size, labels=args.labels,
                       follow=args.follow, zoom=args.zoom,
                       show_axes=args.axes):
        print(path)


if __name__ == "__main__":
    main()
