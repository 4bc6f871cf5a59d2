"""The measured ZMP (centre of pressure) from contact points, and the support polygon."""
from __future__ import annotations

import numpy as np

from reference.dynamics import signed_distance_to_polygon


def contact_cop(contacts, foot_links) -> np.ndarray | None:
    """CoP [m] in the world ground plane (x, y) from PyBullet contacts over the feet: the normal-force
    weighted mean of the contact points; None when no foot presses on the ground."""
    total, acc = 0.0, np.zeros(2)
    for link, point, force in contacts:
        if link in foot_links and force > 0:
            total += force
            acc += force * point[:2]
    return acc / total if total > 0 else None


def convex_hull(points) -> np.ndarray:
    """Counter-clockwise convex hull (k, 2) of 2-D points (Andrew's monotone chain)."""
    pts = sorted(map(tuple, np.asarray(points, dtype=float)))
    if len(pts) <= 2:
        return np.array(pts)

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
    return np.array(lower[:-1] + upper[:-1])


def support_polygon(sole_corners_by_foot, in_contact) -> np.ndarray | None:
    """Convex hull (k, 2) of the soles in contact (world x, y); None with no foot down."""
    pts = [c[:, :2] for c, down in zip(sole_corners_by_foot, in_contact) if down]
    if not pts:
        return None
    return convex_hull(np.concatenate(pts))


def zmp_margin(cop, polygon) -> float:
    """Signed distance [m] of the CoP to the support polygon's edge, positive inside."""
    return float(signed_distance_to_polygon(np.asarray(cop), polygon))
