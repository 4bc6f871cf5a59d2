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
