"""C^2 piecewise cubic splines with clamped ends (Tlalolini et al. 2008, §4.1, eqs 38–39).

Over [0, T] with ``segments`` equal segments, a joint's spline is fixed by its knot values
y_0..y_m and its end velocities v_0, v_m; C^2 continuity at the interior knots gives the interior
slopes (the tridiagonal system s_{i-1} + 4 s_i + s_{i+1} = 3 (y_{i+1} - y_{i-1}) / h). Values, rates
and accelerations at any fixed times are therefore *linear* in the nodes
[y_0, ..., y_m, v_0, v_m]: :class:`SplineBasis` precomputes those linear maps once per time grid, so
sampling a whole batch of splines is three matrix products.
"""
from __future__ import annotations

import numpy as np


class SplineBasis:
    """Linear maps from spline nodes to q, qd, qdd at ``times`` for a clamped C^2 cubic spline.

    Args:
        duration: T [s].
        segments: number of cubic pieces m (the paper's n = 3).
        times: (N,) sample times in [0, T] [s].
    """

    def __init__(self, duration: float, segments: int, times):
        if not np.isfinite(duration) or duration <= 0:
            raise ValueError(f"duration must be a positive number of seconds, got {duration!r}")
        if int(segments) != segments or segments < 1:
            raise ValueError(f"segments must be a positive integer, got {segments!r}")
        times = np.asarray(times, dtype=float)
        if np.any(times < -1e-12) or np.any(times > duration + 1e-12):
            raise ValueError(f"times must lie in [0, {duration}], got [{times.min()}, {times.max()}]")
        self.duration, self.segments, self.times = float(duration), int(segments), times
        m = self.segments
        h = duration / m
        n_nodes = m + 3  # y_0..y_m, v_0, v_m
        # slopes at all knots as a linear map of the nodes: S (m+1, n_nodes)
        S = np.zeros((m + 1, n_nodes))
        S[0, m + 1] = 1.0
        S[m, m + 2] = 1.0
        if m > 1:
            A = np.zeros((m - 1, m - 1))
            rhs = np.zeros((m - 1, n_nodes))
            for i in range(1, m):
                A[i - 1, i - 1] = 4.0
                if i > 1:
                    A[i - 1, i - 2] = 1.0
                if i < m - 1:
                    A[i - 1, i] = 1.0
                rhs[i - 1, i + 1] += 3.0 / h
                rhs[i - 1, i - 1] -= 3.0 / h
                if i == 1:
                    rhs[i - 1, m + 1] -= 1.0
                if i == m - 1:
                    rhs[i - 1, m + 2] -= 1.0
            S[1:m] = np.linalg.solve(A, rhs)
        k = np.minimum((times / h).astype(int), m - 1)  # segment of each sample
        u = times / h - k
        Y = np.eye(n_nodes)[:m + 1]  # knot values as maps of the nodes
        y0, y1, s0, s1 = Y[k], Y[k + 1], S[k], S[k + 1]
        u = u[:, None]
        h00, h10, h01, h11 = 2 * u**3 - 3 * u**2 + 1, u**3 - 2 * u**2 + u, -2 * u**3 + 3 * u**2, u**3 - u**2
        d00, d10, d01, d11 = 6 * u**2 - 6 * u, 3 * u**2 - 4 * u + 1, -6 * u**2 + 6 * u, 3 * u**2 - 2 * u
        a00, a10, a01, a11 = 12 * u - 6, 6 * u - 4, -12 * u + 6, 6 * u - 2
        self.position = h00 * y0 + h10 * h * s0 + h01 * y1 + h11 * h * s1
        """(N, m+3) map to q."""
        self.velocity = (d00 * y0 + d10 * h * s0 + d01 * y1 + d11 * h * s1) / h
        """(N, m+3) map to qd."""
        self.acceleration = (a00 * y0 + a10 * h * s0 + a01 * y1 + a11 * h * s1) / h**2
        """(N, m+3) map to qdd."""

    def evaluate(self, nodes):
        """q, qd, qdd at the basis times for nodes of shape (m+3, ...) -> each (N, ...)."""
        nodes = np.asarray(nodes, dtype=float)
        flat = nodes.reshape(nodes.shape[0], -1)
        out = [(M @ flat).reshape((M.shape[0],) + nodes.shape[1:]) for M in
               (self.position, self.velocity, self.acceleration)]
        return tuple(out)


def _piece_coefficients(duration: float, segments: int, nodes):
    """Per piece, q(u) = q_k + h (a u + b u^2 / 2 + c u^3 / 3) and qd(u) = a + b u + c u^2 on u in [0, 1]:
    (h, q at the knots (m + 1, ...), a, b, c (m, ...)), all linear in the nodes (m + 3, ...)."""
    m = int(segments)
    h = duration / m
    knots = np.linspace(0.0, duration, m + 1)
    mids = knots[:-1] + 0.5 * h
    basis = SplineBasis(duration, m, np.concatenate([knots, mids]))
    q, qd, _ = basis.evaluate(nodes)
    q_knots, qd_knots, qd_mid = q[:m + 1], qd[:m + 1], qd[m + 1:]
    a = qd_knots[:-1]
    b = -3.0 * qd_knots[:-1] + 4.0 * qd_mid - qd_knots[1:]
    c = 2.0 * qd_knots[:-1] - 4.0 * qd_mid + 2.0 * qd_knots[1:]
    return h, q_knots, qd_knots, a, b, c


def _extremum_points(a, b, c):
    """The u in [0, 1] of each piece's qd vertex and of the roots of qd (u1, u2; 0 where not real)."""
    small = np.abs(c) < 1e-12 * (np.abs(a) + np.abs(b) + 1.0)
    safe_c = np.where(small, 1.0, c)
    vertex = np.clip(np.where(small, 0.0, -b / (2.0 * safe_c)), 0.0, 1.0)
    disc = b * b - 4.0 * a * c
    root = np.sqrt(np.maximum(disc, 0.0))
    linear = np.where(np.abs(b) > 0, -a / np.where(np.abs(b) > 0, b, 1.0), 0.0)
    u1 = np.where(small, linear, (-b + root) / (2.0 * safe_c))
    u2 = np.where(small, linear, (-b - root) / (2.0 * safe_c))
    real = (disc >= 0) | small
    u1 = np.clip(np.where(real, u1, 0.0), 0.0, 1.0)
    u2 = np.clip(np.where(real, u2, 0.0), 0.0, 1.0)
    return vertex, u1, u2


def _candidates(h, q_knots, qd_knots, a, b, c, vertex, u1, u2):
    """Per piece, the values q can take at its extrema (both ends, both roots of qd) and qd can take at
    its extrema (both ends, the vertex): (4, m, ...) and (3, m, ...)."""
    def q_at(u):
        return q_knots[:-1] + h * (a * u + b * u ** 2 / 2.0 + c * u ** 3 / 3.0)

    position = np.stack([q_knots[:-1], q_knots[1:], q_at(u1), q_at(u2)])
    velocity = np.stack([qd_knots[:-1], qd_knots[1:], a + b * vertex + c * vertex ** 2])
    return position, velocity


def _largest_and_smallest(candidates):
    """(2 m, ...): each piece's largest candidate, then each piece's smallest; and the candidates' indices."""
    top, bottom = candidates.argmax(axis=0), candidates.argmin(axis=0)
    index = np.concatenate([top, bottom])
    return np.concatenate([candidates.max(axis=0), candidates.min(axis=0)]), index


def extreme_values(duration: float, segments: int, nodes):
    """Each cubic piece's largest and smallest q and qd, in closed form.

    On each piece qd is a quadratic in u = (t - t_k) / h, so its extrema over the piece are at its ends
    or at its vertex, and those of q at its ends or at the roots of qd. Returns (position, velocity), each
    (2 m, ...): the pieces' maxima, then their minima. Bounds imposed on them hold at every instant, not
    only on a time grid; and unlike the candidates themselves (a vertex that leaves the piece, a pair of
    roots that turns complex) they are continuous in the nodes.
    """
    h, q_knots, qd_knots, a, b, c = _piece_coefficients(duration, segments, np.asarray(nodes, dtype=float))
    position, velocity = _candidates(h, q_knots, qd_knots, a, b, c, *_extremum_points(a, b, c))
    return _largest_and_smallest(position)[0], _largest_and_smallest(velocity)[0]


def extreme_value_tangents(duration: float, segments: int, nodes, d_nodes):
    """The derivatives of :func:`extreme_values` along directions ``d_nodes`` (m + 3, ..., D) of the nodes
    (m + 3, ...): (2 m, ..., D) each.

    Each extreme is the spline at a u that is either fixed (a piece's end, a clipped or non-real point)
    or where the u-derivative vanishes (q at a root of qd, qd at its vertex); in both cases the
    derivative is the spline's at that u held fixed (the envelope theorem), linear in the nodes — that of
    the candidate that is largest (smallest).
    """
    nodes, d_nodes = np.asarray(nodes, dtype=float), np.asarray(d_nodes, dtype=float)
    h, q_knots, qd_knots, a, b, c = _piece_coefficients(duration, segments, nodes)
    points = _extremum_points(a, b, c)
    position, velocity = _candidates(h, q_knots, qd_knots, a, b, c, *points)
    d_position, d_velocity = _candidates(*_piece_coefficients(duration, segments, d_nodes),
                                         *[u[..., None] for u in points])
    out = []
    for values, tangents in ((position, d_position), (velocity, d_velocity)):
        index = _largest_and_smallest(values)[1]  # (2 m, ...): the candidate of each extreme
        out.append(np.take_along_axis(np.concatenate([tangents, tangents], axis=1), index[None, ..., None],
                                      axis=0)[0])
    return tuple(out)
