"""The measured ZMP (centre of pressure) from contact points, and the support polygon."""
from __future__ import annotations

import math

import numpy as np


def foot_contact(contacts, foot_links):
    """One pass over PyBullet ground contacts (link id, world point (3,) [m], normal force [N]):

    Returns:
        (forces, cop, other): the normal force on each foot of ``foot_links`` [N] (list), the CoP [m] in
        the world ground plane (x, y) — the normal-force weighted mean of the foot contact points, None
        when no foot presses — and whether a link other than a foot touches the ground.
    """
    right, left = foot_links
    forces = [0.0, 0.0]
    total = x = y = 0.0
    other = False
    for link, point, force in contacts:
        if link == right:
            forces[0] += force
        elif link == left:
            forces[1] += force
        else:
            other = True
            continue
        if force > 0:
            total += force
            x += force * point[0]
            y += force * point[1]
    return forces, (np.array([x / total, y / total]) if total > 0 else None), other


def contact_cop(contacts, foot_links) -> np.ndarray | None:
    """CoP [m] in the world ground plane (x, y) from PyBullet contacts over the feet: the normal-force
    weighted mean of the contact points; None when no foot presses on the ground."""
    return foot_contact(contacts, foot_links)[1]


def convex_hull(points) -> np.ndarray:
    """Counter-clockwise convex hull (k, 2) of 2-D points (Andrew's monotone chain)."""
    return np.array(_hull(np.asarray(points, dtype=float)[:, :2].tolist()))


def _hull(pts):
    """Convex hull of a list of (x, y) Python floats, counter-clockwise (the env's fast path)."""
    pts = sorted(map(tuple, pts))
    if len(pts) <= 2:
        return pts

    def turn(o, a, b):  # z of (a - o) x (b - o)
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    def half(seq):
        out = []
        for p in seq:
            while len(out) >= 2 and turn(out[-2], out[-1], p) <= 0:
                out.pop()
            out.append(p)
        return out

    lower, upper = half(pts), half(reversed(pts))
    return lower[:-1] + upper[:-1]


def support_polygon(sole_corners_by_foot, in_contact) -> np.ndarray | None:
    """Convex hull (k, 2) of the soles in contact (world x, y), counter-clockwise; None with no foot
    down. ``sole_corners_by_foot``: per foot, its (4, 2 or 3) corners in order around the sole (an array,
    or a list of (x, y) pairs)."""
    points = support_polygon_points(sole_corners_by_foot, in_contact)
    return None if points is None else np.array(points)


def support_polygon_points(sole_corners_by_foot, in_contact) -> list | None:
    """:func:`support_polygon` as a list of (x, y) pairs of plain floats (the env's per-step form)."""
    pts = [[(p[0], p[1]) for p in c] if isinstance(c, list) else np.asarray(c, dtype=float)[:, :2].tolist()
           for c, down in zip(sole_corners_by_foot, in_contact) if down]
    if not pts:
        return None
    if len(pts) == 1:
        # one sole: its corners, in order around it, project to a convex quadrilateral; orient it
        (ax, ay), (bx, by), (cx, cy) = pts[0][:3]
        turn = (bx - ax) * (cy - by) - (by - ay) * (cx - bx)
        if turn > 1e-12:
            return pts[0]
        if turn < -1e-12:
            return pts[0][::-1]
    return _hull([p for foot in pts for p in foot])


def zmp_margin(cop, polygon) -> float:
    """Signed distance [m] of the CoP (2,) to the edge of the convex support polygon (k, 2), counter-
    clockwise: positive inside (distance to the nearest edge), negative outside (distance to the polygon).

    The same quantity as :func:`reference.dynamics.signed_distance_to_polygon`, for one point in plain
    float arithmetic (the env computes it every step; the tests hold the two together). ``polygon`` may
    be an array or a list of (x, y) pairs.
    """
    px, py = float(cop[0]), float(cop[1])
    pts = polygon if isinstance(polygon, list) else np.asarray(polygon, dtype=float).tolist()
    edges = list(zip(pts, pts[1:] + pts[:1]))
    nearest_edge = math.inf
    for (ax, ay), (bx, by) in edges:
        ex, ey = bx - ax, by - ay
        nearest_edge = min(nearest_edge, (ex * (py - ay) - ey * (px - ax)) / math.sqrt(ex * ex + ey * ey))
    if nearest_edge >= 0:  # left of every edge: inside
        return nearest_edge
    nearest_segment = math.inf
    for (ax, ay), (bx, by) in edges:
        ex, ey = bx - ax, by - ay
        rx, ry = px - ax, py - ay
        s = min(max((rx * ex + ry * ey) / (ex * ex + ey * ey), 0.0), 1.0)
        nearest_segment = min(nearest_segment, math.hypot(rx - s * ex, ry - s * ey))
    return -nearest_segment


# ---------------------------------------------------------------------------------------------------
# The same over a batch of robots, as array code (the batched task: no Python loop over robots)

MAX_POLYGON_VERTICES = 8
"""A support polygon's rows: the hull of two soles has at most 8 vertices."""


def support_polygons(corners_xy, down):
    """The support polygons of a batch of robots, as :func:`support_polygon_points` makes each one.

    Args:
        corners_xy: (N, 2, 4, 2) [m] world (x, y) of each robot's right and left sole corners, in order
            around each sole.
        down: (N, 2) whether each foot presses on the ground.

    Returns:
        (polygons (N, 8, 2) [m], sizes (N,)): each polygon's ``size`` vertices counter-clockwise — one
        sole down: its corners in their own order (reversed if clockwise); both: their convex hull from the
        lowest (x, y) — padded by repeating the first vertex; zeros and size 0 with no foot down.
    """
    corners_xy = np.asarray(corners_xy, dtype=float)
    down = np.asarray(down, dtype=bool)
    count = len(corners_xy)
    polygons = np.zeros((count, MAX_POLYGON_VERTICES, 2))
    sizes = np.zeros(count, dtype=np.int64)
    one = down[:, 0] != down[:, 1]
    # one sole: its corners, oriented counter-clockwise by the turn of the first three
    sole = corners_xy[np.flatnonzero(one), np.where(down[one, 0], 0, 1)]  # (M, 4, 2)
    (ax, ay), (bx, by), (cx, cy) = sole[:, 0].T, sole[:, 1].T, sole[:, 2].T
    turn = (bx - ax) * (cy - by) - (by - ay) * (cx - bx)
    clear = np.abs(turn) > 1e-12
    sole = np.where((turn < -1e-12)[:, None, None], sole[:, ::-1], sole)
    rows = np.flatnonzero(one)[clear]
    polygons[rows, :4] = sole[clear]
    polygons[rows, 4:] = sole[clear, :1]
    sizes[rows] = 4
    # both soles, or a degenerate one: the convex hull of the corners down
    hull_rows = np.concatenate([np.flatnonzero(down[:, 0] & down[:, 1]), np.flatnonzero(one)[~clear]])
    if len(hull_rows):
        points = corners_xy[hull_rows].reshape(-1, 8, 2)
        valid = np.repeat(down[hull_rows], 4, axis=1)
        polygons[hull_rows], sizes[hull_rows] = _hulls(points, valid)
    return polygons, sizes


def _hulls(points, valid):
    """Counter-clockwise convex hulls of (M, k, 2) points (those where ``valid`` (M, k)), each from its
    lowest (x, y), without collinear vertices (the vertex sequence of :func:`_hull`'s monotone chain):
    (hulls (M, k, 2) padded by the first vertex, sizes (M,)). Array code over the batch: an edge a -> b
    is the hull's when every other point lies left of it, or on its segment; the hull's vertices (those
    with such an edge, a repeated point once) are then ordered by their turn about the lowest one."""
    count, k, _ = points.shape
    rows = np.arange(count)
    x, y = points[..., 0], points[..., 1]
    dx, dy = x[:, None, :] - x[:, :, None], y[:, None, :] - y[:, :, None]  # b - a and p - a, (M, a, b)
    cross = dx[..., None] * dy[:, :, None, :] - dy[..., None] * dx[:, :, None, :]  # (M, a, b, p)
    along = dx[..., None] * dx[:, :, None, :] + dy[..., None] * dy[:, :, None, :]
    length_square = (dx * dx + dy * dy)[..., None]
    on_segment = (cross == 0) & (along >= 0) & (along <= length_square)
    left = (cross > 0) | on_segment | ~valid[:, None, None, :]
    edge = left.all(axis=3) & (length_square[..., 0] > 0) & valid[:, :, None] & valid[:, None, :]
    same = (dx == 0) & (dy == 0)
    earlier = np.tril(np.ones((k, k), dtype=bool), -1)  # b < a
    repeated = (same & earlier & valid[:, None, :]).any(axis=2)  # a repeats an earlier valid point
    vertex = edge.any(axis=2) & ~repeated
    start = np.lexsort((np.where(valid, y, np.inf), np.where(valid, x, np.inf)), axis=-1)[:, 0]
    # counter-clockwise from the lowest point: the other vertices by the angle of their direction from it
    # (all within [-pi/2, pi/2]: the lowest x is leftmost), the start itself first
    sx, sy = x[rows, start][:, None], y[rows, start][:, None]
    angle = np.arctan2(y - sy, x - sx)
    angle[rows, start] = -np.inf
    order = np.argsort(np.where(vertex, angle, np.inf), axis=1, kind="stable")
    sizes = vertex.sum(axis=1)
    sizes[sizes == 0] = 1  # a point alone (or repeated): its hull is itself
    ordered = points[rows[:, None], order]
    slot = np.arange(k)[None, :]
    hulls = np.where((slot < sizes[:, None])[..., None], ordered, points[rows, start][:, None])
    return hulls, sizes


def zmp_margins(cops, polygons, sizes, planar: bool = False) -> np.ndarray:
    """:func:`zmp_margin` over a batch: (N,) [m], the signed distance of each CoP (N, 2) [m] (NaN where no
    foot presses) to the edge of its polygon (:func:`support_polygons`), positive inside; NaN where it is
    undefined (no CoP, fewer than 3 vertices). ``planar``: the forward margin along x only (a planar
    robot's rig carries the roll moment, so its lateral CoP is arbitrary)."""
    cops = np.asarray(cops, dtype=float)
    count, k, _ = polygons.shape
    vertex = np.arange(k)
    in_polygon = vertex[None, :] < sizes[:, None]
    px, py = cops[:, 0:1], cops[:, 1:2]
    defined = (sizes >= 3) & np.isfinite(px[:, 0])
    if planar:
        xs = polygons[..., 0]
        low = np.where(in_polygon, xs, np.inf).min(axis=1)
        high = np.where(in_polygon, xs, -np.inf).max(axis=1)
        margin = np.minimum(px[:, 0] - low, high - px[:, 0])
        return np.where(defined, margin, np.nan)
    following = np.where(vertex[None, :] + 1 < sizes[:, None], vertex[None, :] + 1, 0)
    ax, ay = polygons[..., 0], polygons[..., 1]
    rows = np.arange(count)[:, None]
    bx, by = ax[rows, following], ay[rows, following]
    ex, ey = bx - ax, by - ay
    length_square = np.where(in_polygon, ex * ex + ey * ey, 1.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        to_line = (ex * (py - ay) - ey * (px - ax)) / np.sqrt(length_square)
        nearest_edge = np.where(in_polygon, to_line, np.inf).min(axis=1)
        rx, ry = px - ax, py - ay
        s = np.minimum(np.maximum((rx * ex + ry * ey) / length_square, 0.0), 1.0)
        to_segment = np.where(in_polygon, np.hypot(rx - s * ex, ry - s * ey), np.inf).min(axis=1)
    margin = np.where(nearest_edge >= 0, nearest_edge, -to_segment)
    return np.where(defined, margin, np.nan)
