"""The double-support load split: the planned ground reaction shared between the stance foot and the rear
foot (Al-Shuka et al. 2019, Remark 1-10), with both centres of pressure on their contacts where possible.
"""
from __future__ import annotations

import numpy as np


def zmp_on_ground(T, wrench):
    """(K, 2) ZMP on the ground z = 0 of G from the wrench (K, 6) at O_0 in R0 axes, R0 posed by T."""
    R, o = T[:, :3, :3], T[:, :3, 3]
    F = np.einsum("kab,kb->ka", R, wrench[:, :3])
    M = np.einsum("kab,kb->ka", R, wrench[:, 3:])
    # M_p = M + (o - p) x F with horizontal components zero, p = (px, py, 0)
    px = o[:, 0] - (M[:, 1] + o[:, 2] * F[:, 0]) / F[:, 2]
    py = o[:, 1] + (M[:, 0] - o[:, 2] * F[:, 1]) / F[:, 2]
    return np.stack([px, py], axis=-1)


SOLE_INSET = 0.25
"""Fraction of the sole's extent the double-support split keeps each CoP inside its edges, where it can."""


def _feasible_shares(p, rear, front, coords):
    """The interval [lo, hi] of rear shares r for which p = r p_r + (1 - r) p_f with p_r, p_f in their
    boxes (lo, hi) — per coordinate c: r lo_r + (1 - r) lo_f <= p_c <= r hi_r + (1 - r) hi_f, linear in r.
    Empty (lo > hi) where no share can do it."""
    K = len(p)
    lo, hi = np.zeros(K), np.ones(K)
    for c in coords:
        # r (lo_r - lo_f) <= p - lo_f   and   r (hi_r - hi_f) >= p - hi_f
        for a, b, upper_if_positive in ((rear[0][:, c] - front[0][:, c], p[:, c] - front[0][:, c], True),
                                        (rear[1][:, c] - front[1][:, c], p[:, c] - front[1][:, c], False)):
            flat = np.abs(a) < 1e-12
            with np.errstate(divide="ignore", invalid="ignore"):
                bound = np.where(flat, 0.0, b / np.where(flat, 1.0, a))
            as_upper = (a > 0) == upper_if_positive
            hi = np.where(~flat & as_upper, np.minimum(hi, bound), hi)
            lo = np.where(~flat & ~as_upper, np.maximum(lo, bound), lo)
            violated = flat & ((b < 0) if upper_if_positive else (b > 0))
            lo, hi = np.where(violated, 1.0, lo), np.where(violated, 0.0, hi)
    return lo, hi


def share_with_rear_foot(robot, motion, wrench, ramp, force, moment, T):
    """Link wrenches with the rear foot's ground reaction taken off the last link.

    The rear foot carries the share r of the total force F at a point p_r of its contact with the ground,
    the stance foot 1 - r at p_f of its own, r p_r + (1 - r) p_f being the total ZMP p (ground frame G).
    r follows the linear ramp of Remark 1-10 where both CoPs stay on their contacts, the stance foot's a
    quarter of its contact's extent inside the edges (a stance foot whose planned CoP sits on its heel
    turns over at the slightest error: its ankle is the compliant one); elsewhere r moves to the nearest
    share that allows it, or failing that the nearest that keeps both CoPs on their contacts at all.
    Where even that is impossible the ZMP is outside the support polygon — the plan cannot be executed
    there, which :func:`reference.lipm.compensation.zmp_check`
    reports — and the ramp is kept. p_r is the feasible point nearest p.
    """
    K = len(ramp)
    p = zmp_on_ground(T, wrench)
    corners = np.c_[np.asarray(robot.sole_corners(), dtype=float), np.ones(4)]
    R_last, O_last = motion.R[:, -1], motion.origin[:, -1]
    tip = np.zeros((K, 4, 4))
    tip[:, :3, :3], tip[:, :3, 3], tip[:, 3, 3] = R_last, O_last, 1.0
    tip = T @ tip @ robot.swing_foot_frame
    boxes = []
    for pose in (T, tip):
        pts = np.einsum("kab,cb->kca", pose, corners)[..., :3]
        on = np.abs(pts[..., 2]) <= 1e-6
        on |= ~on.any(axis=1, keepdims=True)  # a foot in the air (no share: ramp 0 there) keeps its sole
        xy = np.where(on[..., None], pts[..., :2], np.nan)
        boxes.append((np.nanmin(xy, axis=1), np.nanmax(xy, axis=1)))
    front, rear = boxes
    coords = (0,) if robot.planar else (0, 1)

    def shrunk(box):
        inset = SOLE_INSET * (box[1] - box[0])
        return box[0] + inset, box[1] - inset

    # the inset is asked of the stance foot only: its ankle is the compliant one, and the rear foot
    # carries everything at the start (as the stance foot did in single support, edge to edge)
    lo, hi = _feasible_shares(p, rear, shrunk(front), coords)
    inner = lo <= hi
    lo_full, hi_full = _feasible_shares(p, rear, front, coords)
    lo, hi = np.where(inner, lo, lo_full), np.where(inner, hi, hi_full)
    feasible = lo <= hi
    share = np.where((ramp > 0) & feasible, np.clip(ramp, lo, hi), ramp)
    r_box = rear
    f_box = tuple(np.where(inner[:, None], a, b) for a, b in zip(shrunk(front), front))
    point = np.zeros((K, 3))
    for c in coords:
        pr = np.clip(p[:, c], r_box[0][:, c], r_box[1][:, c])
        with np.errstate(divide="ignore", invalid="ignore"):
            a = (p[:, c] - (1 - share) * f_box[1][:, c]) / share  # p_f <= hi_f  <=>  p_r >= a
            b = (p[:, c] - (1 - share) * f_box[0][:, c]) / share  # p_f >= lo_f  <=>  p_r <= b
        use = (share > 0) & feasible
        pr = np.where(use, np.clip(np.clip(pr, np.where(use, a, -np.inf), np.where(use, b, np.inf)),
                                   r_box[0][:, c], r_box[1][:, c]), pr)
        point[:, c] = pr
    if robot.planar:
        point[:, 1] = tip[:, 1, 3]
    # to R0: the rear foot's force and its point
    RT = np.swapaxes(T[:, :3, :3], 1, 2)
    F_R0 = wrench[:, :3]
    point_R0 = np.einsum("kab,kb->ka", RT, point - T[:, :3, 3])
    f_rear = share[:, None] * F_R0
    force, moment = force.copy(), moment.copy()
    force[:, -1] -= f_rear
    moment[:, -1] -= np.cross(point_R0 - motion.com[:, -1], f_rear)
    return force, moment, share, f_rear, point_R0
