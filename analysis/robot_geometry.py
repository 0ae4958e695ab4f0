"""The robot's geometry for render_robot.py: rotations from ODE quaternions, the
pose of a body in a trace row, and the world-frame mesh of every part of the
robot (boxes, capsules, spheres) and of the target box at one step.

Boxes use the body frame axes with the model's full lengths; capsules (ODE)
have their long axis along body-frame z, so the world axis is R(q)*(0,0,1);
the back sensor is drawn at the main body's pose applied to its rest offset
(back_sensor - main_body rest centre).

numpy is imported lazily (see _np) so that the quaternion helpers can be
imported and unit-tested by any Python 3.
"""

import collections
import math

_NP = None


def _np():
    global _NP
    if _NP is None:
        import numpy
        _NP = numpy
    return _NP


# One body at one step: its faces (arrays of 3D points: quads, in world
# coordinates) with one outward unit normal per face, for flat shading, and
# the point its label points at.
PartMesh = collections.namedtuple("PartMesh", "name faces normals anchor")


# ------------------------------------------------------------- rotations --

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
    """r (3x3 nested lists) times vector v, as a list."""
    return [sum(r[i][j] * v[j] for j in range(3)) for i in range(3)]


def body_pose(row, name):
    """(world centre [x, y, z], rotation matrix body -> world) of body `name`
    in a trace row (a dict with its <name>_x,_y,_z,_qw,_qx,_qy,_qz columns)."""
    pos = [row[name + "_x"], row[name + "_y"], row[name + "_z"]]
    q = [row[name + "_qw"], row[name + "_qx"], row[name + "_qy"],
         row[name + "_qz"]]
    return pos, quat_to_rot(q)


# ---------------------------------------------------------------- shapes --
# Each shape is a list of quads (arrays of 3D points) with one outward unit
# normal per face.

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


# -------------------------------------------------------------- the pose --

def robot_meshes(model, row):
    """The PartMesh of every body at one step: the model's parts (those the
    row has columns for), in model order, then "back_sensor" and "target"
    when the model and the row have them.  model: the JSON of `chainlab
    model`; row: one trace row (see body_pose).  Anchors: a box's top face
    (rear half), a leg's lower part, otherwise the body's centre."""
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
        items.append(PartMesh(name, f, n, point))
    # back sensor: main body pose applied to its body-frame rest offset
    if "back_sensor" in model and "main_body" in rest and "main_body_x" in row:
        pos, rot = body_pose(row, "main_body")
        offset = np.asarray(model["back_sensor"]) - \
            np.asarray(rest["main_body"]["centre"])
        # rest orientation of the main body is identity, so the rest world
        # offset is the body-frame offset
        world = np.asarray(pos) + np.asarray(rotate(rot, list(offset)))
        f, n = _sphere_faces(world, 0.07, n_lon=12, n_lat=8)
        items.append(PartMesh("back_sensor", f, n, world))
    if "target" in model and "target_x" in row:
        pos, rot = body_pose(row, "target")
        f, n = _box_faces(pos, rot, model["target"]["size"])
        # label point: halfway down the box's long axis, below the claw
        h = np.asarray(model["target"]["size"]) / 2
        point = np.asarray(pos) + np.asarray(rotate(rot, [0, 0, -0.5 * h[2]]))
        items.append(PartMesh("target", f, n, point))
    return items


def mesh_points(items):
    """Every vertex of the PartMeshes `items`, as an (n, 3) array."""
    np = _np()
    return np.concatenate([np.concatenate(m.faces).reshape(-1, 3)
                           for m in items])


def mesh_bounds(items):
    """(lowest x, y, z; highest x, y, z) over the PartMeshes `items`."""
    pts = mesh_points(items)
    return pts.min(axis=0), pts.max(axis=0)
