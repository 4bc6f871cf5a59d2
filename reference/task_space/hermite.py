"""C2 quintic Hermite interpolation of a joint-motion table: the task-space gaits' q, qd, qdd between
the knots where the inverse kinematics solved them exactly."""
from __future__ import annotations

import numpy as np


def quintic_hermite(t, knots, Q, QD, QDD):
    """C2 quintic Hermite interpolation of (q, qd, qdd) tabulated at uniform ``knots`` [s]: q [rad],
    qd [rad/s], qdd [rad/s^2] (each t.shape + (n,)) at times ``t`` [s], from the tables Q, QD, QDD
    (len(knots), n). Each piece matches value, rate and acceleration at both of its knots."""
    h = knots[1] - knots[0]
    flat = np.ravel(t)
    i = np.clip(((flat - knots[0]) / h).astype(np.int64), 0, len(knots) - 2)
    s = ((flat - knots[i]) / h)[:, None]
    p0, v0, a0 = Q[i], QD[i] * h, QDD[i] * h * h
    p1, v1, a1 = Q[i + 1], QD[i + 1] * h, QDD[i + 1] * h * h
    # p(s) = sum c_j s^j with p, p', p'' matching both ends
    c0, c1, c2 = p0, v0, a0 / 2
    c3 = 10 * (p1 - p0) - 6 * v0 - 4 * v1 - 1.5 * a0 + 0.5 * a1
    c4 = -15 * (p1 - p0) + 8 * v0 + 7 * v1 + 1.5 * a0 - a1
    c5 = 6 * (p1 - p0) - 3 * v0 - 3 * v1 - 0.5 * a0 + 0.5 * a1
    q = c0 + s * (c1 + s * (c2 + s * (c3 + s * (c4 + s * c5))))
    qd = (c1 + s * (2 * c2 + s * (3 * c3 + s * (4 * c4 + s * 5 * c5)))) / h
    qdd = (2 * c2 + s * (6 * c3 + s * (12 * c4 + s * 20 * c5))) / (h * h)
    shape = np.shape(t) + (Q.shape[1],)
    return q.reshape(shape), qd.reshape(shape), qdd.reshape(shape)
