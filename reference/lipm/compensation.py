"""ZMP compensation (Al-Shuka et al. 2019, section 1.2.4, Fig. 1-6): tune the walking parameters until
the multibody ZMP of the planned joint motion stays in the support polygon and the knee is regular.

The pendulum model is only an approximation of the multibody robot, so the ZMP of the real joint
motion (Cuevas eqs 8-9, :func:`reference.dynamics.contact.multibody_zmp`) drifts from the pendulum's.
The flowchart of Fig. 1-6 is not reproduced in the text; our reading, which reproduces the steps of
the steps of Table 1-2 (H 0.88 -> 0.86 m is two steps of 0.01 m; T_s 0.5 -> 1.2 s seven steps of
0.1 s; T_d 0.125 -> 0.3 s seven of 0.025 s, i.e. T_d / T_s held at 1/4); our robot stops earlier
(H 0.86 m, T_s 0.7 s, T_d 0.175 s):

1. plan the gait for (H, T_d, T_s), rho following from eq 1-16;
2. if the knee is singular anywhere (eq 1-45 violated: the legs cannot reach), lower H by dH, go to 1;
3. compute the multibody ZMP over the half step; if it leaves the support polygon anywhere (eq 1-46:
   the stance sole in single support, the hull of both soles in double support), lengthen the phases,
   T_s += dT_s and T_d += dT_d ("increasing the phase times"), go to 1;
4. otherwise stop: the parameters are compensated.

Beyond the flowchart: a set whose ZMP is inside but whose torques, joint rates or joint angles exceed
the robot's limits also has its phases lengthened (slower motion needs less torque and rate); the
gait returned keeps every limit.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.spatial import ConvexHull

from ..dynamics.contact import signed_distance_to_polygon
from ..errors import InfeasibleGaitError
from ..validation import resolve_robot
from .planner import plan


@dataclass(frozen=True)
class ZmpCheck:
    """The multibody ZMP of a gait's half step against its support polygon (eq 1-46).

    Attributes: t_step (K,) [s]; zmp (K, 2) = (x, y) on the ground of the stance footprint's frame G (x
    forward, y left, origin under the flat stance ankle) [m]; margin (K,) signed distance to the
    polygon's edge [m], positive inside (planar robot: along x only); double_support (K,) bool.
    """

    t_step: np.ndarray
    zmp: np.ndarray
    margin: np.ndarray
    double_support: np.ndarray

    @property
    def worst(self) -> float:
        """The smallest margin [m] (negative: the ZMP leaves the polygon)."""
        return float(self.margin.min())

    @property
    def inside(self) -> bool:
        return self.worst >= 0.0

    @property
    def worst_time(self) -> float:
        return float(self.t_step[int(np.argmin(self.margin))])


def zmp_check(gait, count: int = 400) -> ZmpCheck:
    """The multibody ZMP of the planned joint motion (both feet's reaction together,
    :meth:`~reference.task_space.TaskSpaceGait.total_zmp`) at ``count`` instants of the half step, and
    its margin to the support polygon of eq 1-46: the hull of the sole corners on the ground — the
    stance sole in single support; in double support with the rear sole, or the heel and toe edges
    of the turning feet (patterns 2, 3)."""
    robot = gait.robot
    t_step = np.linspace(0.0, gait.half_period, count, endpoint=False)
    zmp = gait.total_zmp(t_step)
    contacts = gait.contact_points(t_step)
    margin = np.empty(count)
    for i, pts in enumerate(contacts):
        if robot.planar:
            margin[i] = min(zmp[i, 0] - pts[:, 0].min(), pts[:, 0].max() - zmp[i, 0])
        else:
            hull = pts[ConvexHull(pts).vertices]  # counter-clockwise
            margin[i] = float(signed_distance_to_polygon(zmp[i], hull))
    return ZmpCheck(t_step, zmp, margin, t_step < gait.double_support_duration)


@dataclass
class CompensationResult:
    """The outcome of :func:`compensate`: the final gait, its ZMP check and one row per iteration
    (H [m], rho, T_d [s], T_s [s], outcome, worst ZMP margin [m] or None)."""

    gait: object
    check: ZmpCheck
    history: list = field(default_factory=list)
    initial_check: ZmpCheck | None = None


def compensate(robot="planar7", H: float = 0.88, double_support: float = 0.125, single_support: float = 0.5,
               dH: float = 0.01, dTs: float = 0.1, dTd: float = 0.025, max_iter: int = 40, verbose: bool = True,
               **settings) -> CompensationResult:
    """Run the compensation of Fig. 1-6 (see the module docstring) from (H [m], T_d [s], T_s [s]);
    ``settings``: the other :class:`~.planner.LipmSettings` (step length, clearance, pattern, ...).
    Prints one line per iteration when ``verbose``.

    Raises:
        InfeasibleGaitError: no compensated set within ``max_iter`` iterations (the last violation named).
    """
    robot = resolve_robot(robot)
    if not (isinstance(max_iter, int) and max_iter >= 1):
        raise ValueError(f"max_iter must be a positive integer, got {max_iter!r}")
    for name, value in (("dH", dH), ("dTs", dTs), ("dTd", dTd)):
        if not (np.isfinite(value) and value > 0):
            raise ValueError(f"{name} must be a positive number, got {value!r}")
    history, first = [], None
    settings = dict(settings, check_limits=False)  # the flowchart's criteria first; the limits at the end
    for it in range(max_iter):
        try:
            gait = plan(robot, H=H, double_support=double_support, single_support=single_support, **settings)
        except InfeasibleGaitError as exc:
            if not any(v[0] == "knee_singularity" for v in exc.violations):
                raise
            history.append((H, None, double_support, single_support, "knee singular", None))
            if verbose:
                print(f"compensation {it:2d}: H = {H:.3f} m, T_d = {double_support:.3f} s, T_s = "
                      f"{single_support:.3f} s: knee singular (eq 1-45) -> H -= {dH}", flush=True)
            H = round(H - dH, 12)
            continue
        check = zmp_check(gait)
        first = first or check
        rho = gait.settings.rho
        limits = gait.limit_violations() if check.inside else []
        outcome = "inside" if check.inside and not limits else "ZMP outside" if not check.inside else \
            ", ".join(v[0] for v in limits)
        history.append((H, rho, double_support, single_support, outcome, check.worst))
        if verbose:
            then = "done" if outcome == "inside" else "lengthen the phases"
            extra = "" if not limits else "; beyond the " + ", ".join(f"{v[0]} ({v[3]}: {v[1]:.4g} against {v[2]:.4g})"
                                                                       for v in limits)
            print(f"compensation {it:2d}: H = {H:.3f} m, rho = {rho:.4f}, T_d = {double_support:.3f} s, "
                  f"T_s = {single_support:.3f} s: worst ZMP margin {1e3 * check.worst:+.1f} mm at t_step = "
                  f"{check.worst_time:.3f} s{extra} -> {then}", flush=True)
        if outcome == "inside":
            final = plan(robot, H=H, double_support=double_support, single_support=single_support,
                         **dict(settings, check_limits=True))
            return CompensationResult(final, check, history, first)
        single_support = round(single_support + dTs, 12)
        double_support = round(double_support + dTd, 12)
    last = history[-1]
    violation = (("zmp_support_polygon", last[5], 0.0, "multibody ZMP margin [m]") if last[4] == "ZMP outside"
                 else ("knee_singularity", None, -1.0, f"H = {last[0]} m") if last[4] == "knee singular"
                 else (last[4], None, None, "the robot's limits"))
    raise InfeasibleGaitError(f"ZMP compensation did not converge in {max_iter} iterations; the last one "
                              f"(H = {last[0]} m, T_d = {last[2]} s, T_s = {last[3]} s): {last[4]}", [violation])
