"""Drawing the robot with matplotlib (Agg) for render_robot.py: the 3D panels
(ground, grid, shadows, flat-shaded bodies), the part labels, the zoom and
titles, the cropped PNG, and render(), which writes a filmstrip and/or one
frame per step.  The meshes come from robot_geometry.
"""

import math
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.colors as mcolors  # noqa: E402
import matplotlib.image as mimage  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.ticker import MaxNLocator  # noqa: E402
from mpl_toolkits.mplot3d import proj3d  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection  # noqa: E402

import robot_geometry  # noqa: E402

# ----------------------------------------------------------------- colours --

COLOURS = {  # by part name, or by the prefix of the legs' and claw's names
    "main_body": "#4a78b5",
    "upper_leg": "#6b9bd1",
    "lower_leg": "#3f5f8f",
    "claw_base": "#404040",
    "claw_arm": "#e08a1e",
    "claw_tip": "#f2b134",
    "target": "#c9302c",
    "back_sensor": "#9a9a9a",
}


def part_colour(name):
    """The colour of a PartMesh's name (grey for names not in COLOURS)."""
    for prefix in ("upper_leg", "lower_leg", "claw_arm", "claw_tip"):
        if name.startswith(prefix):
            return COLOURS[prefix]
    return COLOURS.get(name, "#888888")


LIGHT = (-0.35, 0.45, 0.82)  # from above, front-left


def _shade(colour, normal):
    rgb = np.array(mcolors.to_rgb(colour))
    lv = np.asarray(LIGHT) / np.linalg.norm(LIGHT)
    lam = max(0.0, float(np.dot(normal, lv)))
    k = 0.45 + 0.55 * lam
    return tuple(np.clip(rgb * k, 0, 1)) + (1.0,)


# ------------------------------------------------------------------- panels --

def view_limits(lo, hi, margin=0.35):
    """(lo, hi) of a view box: the bounds lo, hi widened by `margin` (m), the
    bottom on the ground (z = 0) and the top at least 0.5 m high."""
    lo = np.array(lo, dtype=float) - margin
    hi = np.array(hi, dtype=float) + margin
    lo[2] = 0.0  # the ground
    hi[2] = max(hi[2], 0.5)
    return lo, hi


def draw_panel(ax, items, lo, hi, elev, azim, show_axes=False):
    """Draw ground, shadows and the bodies (PartMeshes `items`) in the 3D
    axes ax, view box lo..hi; the zoom, title and labels are set afterwards
    by finish_figure (they need the final projection)."""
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
    for mesh in items:
        colour = part_colour(mesh.name)
        for f, n in zip(mesh.faces, mesh.normals):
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


def _box_corners(lo, hi):
    return [(x, y, z) for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
            for z in (lo[2], hi[2])]


def _projected(ax, points):
    """Display coordinates (pixels) of 3D points under ax's projection."""
    p = np.asarray(points, dtype=float)
    x2, y2, _ = proj3d.proj_transform(p[:, 0], p[:, 1], p[:, 2], ax.get_proj())
    return ax.transData.transform(np.column_stack([x2, y2]))


# ------------------------------------------------------------------- labels --

def _segments_cross(p1, p2, p3, p4):
    """Whether segments p1-p2 and p3-p4 properly intersect (2D)."""
    def orient(a, b, c):
        return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
    d1, d2 = orient(p3, p4, p1), orient(p3, p4, p2)
    d3, d4 = orient(p1, p2, p3), orient(p1, p2, p4)
    return d1 * d2 < 0 and d3 * d4 < 0


def annotate_parts(fig, ax, items, fontsize=7.0):
    """Name each body (PartMeshes `items`) with a leader line to its anchor.
    The names stand in two columns, left and right of the panel's view box
    (the figure leaves room there), each sorted by the height of its anchor
    so that the lines do not cross."""
    inv = fig.transFigure.inverted()
    names = [m.name for m in items]
    anchors = inv.transform(_projected(ax, [m.anchor for m in items]))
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


# ------------------------------------------------------------------ figures --

def finish_figure(fig, panels, zoom=None, titles=None, labels=False,
                  fill=0.97, title_over_scene=True, fit_height=None):
    """panels: list of (ax, lo, hi, items).  Sets one zoom for all panels so
    that the view box of the largest fills `fill` of its axes (unless `zoom`
    is given), then puts the titles just above the view boxes, and the part
    labels if asked.  title_over_scene: titles just above the drawn bodies
    (else above the view box, the same place in every frame).
    fit_height: if given (inches of room for the title), the figure's height
    is cut to the projected view box, which depends on the view only, so
    that frames with the same limits get the same size.  Returns the zoom."""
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
                pts.extend(robot_geometry.mesh_points(items))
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


def save_cropped(fig, path, dpi, pad_px=8):
    """Render fig at dpi and write it as PNG without its empty (white)
    margins, which equal-aspect 3D scenes leave.  The crop is done on the
    pixels, so that nothing placed in figure coordinates moves."""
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


def render(model, rows, steps, out=None, frames=None, dpi=150, elev=25,
           azim=55, panel_size=4.2, labels=False, follow=False, zoom=None,
           show_axes=False):
    """Write the filmstrip (out: one panel per step, cropped) and/or one
    frame_NNNNN.png per step (frames: a folder, created if missing; every
    frame the same size and, unless follow, the same view box).  model: the
    JSON of `chainlab model`; rows: {step: trace row}, which must have every
    step of `steps`.  Returns the paths written."""
    poses = [(s, robot_geometry.robot_meshes(model, rows[s])) for s in steps]
    bounds = [robot_geometry.mesh_bounds(items) for _, items in poses]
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
