"""N robots in MuJoCo stepped together: the batched physics of the vector env (``engine="mujoco"``).

Each robot is a simulation of one :class:`mujoco.batch.Batch` (MuJoCo's own batching: N simulations of
one model on a thread pool, their states as rows of one array), the template being the single env's
world (:class:`~biped_envs.mujoco_sim.MujocoSim`, with contact sensors). Why this and not one model of N
robots or a thread pool of our own (measured by ``benchmarks/bench_batch_physics.py``, SPEJBL, the PD
at every substep): 2.0-2.6 x a Python loop over N MjData at N = 8-128 on this machine's two cores,
where one model of N robots gives 0.75-1.1 x (its broadphase grows with the square of the robots
standing at one place) and mujoco.rollout 0.6-1.9 x; robot i steps bit for bit as a single MjData would
(one model of N robots drifts by its solver's tolerance); a robot's masses, inertias, centre of mass and
friction are its own (``expand``, ``set_const``) without touching the other robots.

Per physics substep: one batched PD evaluation in numpy over every robot, tau = clip(bias - G [q; qd])
(the PD's gains are coupled, so MuJoCo's actuators cannot hold it; :mod:`biped_envs.control`), then one
``Batch.step`` call for all robots. After a control step's last substep the batch computes the position
and velocity stages at the new state (the kinematics a read needs, at no extra cost for the next step),
and a read takes every robot's state from the batch's arrays: kinematics from the bodies' poses and
velocities, the feet's ground forces and the contact ZMP from contact sensors (the forces and points of
the last physics step, as the single env reads them from MuJoCo's contacts).
"""
from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from mujoco import batch as mjbatch

from reference.robots import Robot

from .config import _check, _spec
from .mujoco_sim import CONTACT_SLOTS, RESETTING_WARNINGS, MujocoSim

VEL = int(mujoco.mjtStage.mjSTAGE_VEL)
NONE = int(mujoco.mjtStage.mjSTAGE_NONE)


@dataclass
class BatchFrame:
    """What a control step reads of every robot (world frame: z up, x forward), arrays over robots."""

    q: np.ndarray
    """(N, n) joint positions [rad]."""
    qd: np.ndarray
    """(N, n) joint velocities [rad/s]."""
    torso_quaternion: np.ndarray
    """(N, 4) the torso link frame's orientation (x, y, z, w)."""
    torso_angular_velocity: np.ndarray
    """(N, 3) [rad/s], world axes."""
    hip: np.ndarray
    """(N, 3) hip-centre position [m]."""
    hip_velocity: np.ndarray
    """(N, 3) hip-centre velocity [m/s]."""
    torso_up: np.ndarray
    """(N, 3) the torso's upright axis, unit vectors."""
    base_velocity: np.ndarray
    """(N, 3) [m/s] the root link's (right foot's) centre-of-mass velocity, for the divergence check."""
    foot_forces: np.ndarray
    """(N, 2) normal ground force on the right and the left foot [N]."""
    cop: np.ndarray
    """(N, 2) [m] measured ZMP, world (x, y): the normal-force weighted mean of the feet's contact points;
    NaN where no foot presses."""
    ground_contact: np.ndarray
    """(N,) bool: a link other than a foot touches the ground."""
    sole_corners_xy: np.ndarray
    """(N, 2, 4, 2) [m] world (x, y) of the right and the left sole's corners."""
    engine_reset: np.ndarray
    """(N,) bool: MuJoCo reset the robot's simulation since the previous read (a state it cannot go on from,
    :attr:`biped_envs.simulation.Simulation.engine_reset`)."""


class MujocoBatch:
    """``count`` copies of a robot on a flat ground in MuJoCo, stepped together.

    Args:
        robot: the description. count: N, the robots (>= 1).
        timestep: physics step [s]. friction_combination: as :class:`~biped_envs.mujoco_sim.MujocoSim`.
        threads: the batch's threads (0: every core).
    """

    def __init__(self, robot: Robot, count: int, timestep: float = 0.001, friction_combination: str = "exact",
                 threads: int = 0):
        count, threads = _check("count", count, _spec("int", 1)), _check("threads", threads, _spec("int", 0))
        self.template = MujocoSim(robot, timestep, friction_combination=friction_combination, contact_sensors=True)
        """The single world every robot's simulation copies (its model, body ids and reads)."""
        t = self.template
        self.robot, self.timestep, self.count = robot, t.timestep, count
        self.batch = mjbatch.Batch(t.model, self.count, nthread=threads, persistent=True)
        b, m, n = self.batch, t.model, robot.n_joints
        self._q, self._qd = b.qpos[:, t._joint_qpos], b.qvel[:, t._joint_dofs]  # views of the state rows
        self._ctrl = b.ctrl
        self._xfrc = b.xfrc_applied
        self._nominal_limits = np.asarray(robot.torque_limits, dtype=float)
        self.torque_limits = np.tile(self._nominal_limits, (self.count, 1))
        """(N, n) [N m] each robot's torque limits (the clipping)."""
        self._stale = np.zeros(self.count, dtype=bool)  # model parameters changed: set_const before stepping
        self._x = np.empty((self.count, 2 * n))
        # reads: body poses and velocities (outputs, copied out after every call) and the contact sensors
        self._xpos, self._xmat, self._xquat = b.bind("xpos"), b.bind("xmat"), b.bind("xquat")
        self._cvel, self._subtree_com, self._xipos = b.bind("cvel"), b.bind("subtree_com"), b.bind("xipos")
        self._sensors = b.bind("sensordata")
        feet = [0, 1]  # world_mjcf's sensors: the feet first, then the other links
        if [int(m.sensor_objid[s]) for s in feet] != list(t.foot_bodies):
            raise RuntimeError("the template's first two sensors are not the feet's")
        self._foot_rows = np.stack([m.sensor_adr[s] + np.arange(CONTACT_SLOTS * 7) for s in feet])
        touch = [s for s in range(m.nsensor) if s not in feet]
        self._touch_rows = m.sensor_adr[touch]
        self._root_of = m.body_rootid
        corners = np.stack([np.asarray(c, dtype=float) for c in t._sole_corners])  # (2, 4, 3) in the foot frames
        self._corner_axes = (corners[..., 0].copy(), corners[..., 1].copy(), corners[..., 2].copy())
        self._geoms_of_feet = t._foot_geoms
        self.batch.forward()
        self._warnings_seen = self._resetting_warnings()
        self._closed = False

    # ------------------------------------------------------------------ lifecycle
    def _check_open(self) -> None:
        if self._closed:
            raise RuntimeError("this MujocoBatch is closed (its simulations are released): make a new one")

    def _ids(self, ids) -> np.ndarray:
        self._check_open()
        if ids is None:
            return np.arange(self.count)
        given = np.asarray(ids).reshape(-1)
        if given.size and given.dtype.kind not in "iu":  # a bool mask or floats are no ids
            raise ValueError(f"robot ids must be whole numbers in 0..{self.count - 1}, got {given.tolist()[:10]} "
                             f"(dtype {given.dtype})")
        ids = given.astype(np.int64)
        if ids.size and (ids.min() < 0 or ids.max() >= self.count):
            raise ValueError(f"robot ids must lie in 0..{self.count - 1}, got {ids.tolist()}")
        return ids

    def _per_robot(self, name: str, value, shape: tuple) -> np.ndarray:
        """``value`` as float64 of ``shape``, or ValueError naming the argument and the shapes."""
        array = np.asarray(value, dtype=float)
        if array.shape != shape:
            raise ValueError(f"{name} must have shape {shape}, got {array.shape}")
        return array

    def reset(self, ids, q, qd, root_pose, root_velocity=None) -> None:
        """Restore robots ``ids`` (M,) to the initial state (time, velocities, warm starts, applied forces),
        then place each: joints q (M, n) [rad], qd (M, n) [rad/s], the world pose (M, 4, 4) of its root link
        (the right foot), optionally its twist (M, 6) (v of the link origin [m/s], w [rad/s]); as
        :meth:`MujocoSim.reset` places one robot."""
        ids = self._ids(ids)
        n, m = self.robot.n_joints, len(ids)
        q, qd = self._per_robot("q", q, (m, n)), self._per_robot("qd", qd, (m, n))
        poses = self._per_robot("root_pose", root_pose, (m, 4, 4))
        twists = np.zeros((m, 6)) if root_velocity is None else self._per_robot("root_velocity", root_velocity, (m, 6))
        if self._stale[ids].any():
            self._refresh(ids[self._stale[ids]])
        self.batch.reset(ids, stage=NONE)
        qpos, qvel = self.batch.qpos, self.batch.qvel
        t = self.template
        for row, i in enumerate(ids):  # the root's coordinates of each pose (as MujocoSim.reset)
            t._place(poses[row], twists[row], qpos[i], qvel[i])
        self._q[ids] = q
        self._qd[ids] = qd
        self._xfrc[ids] = 0.0
        self.batch.forward(ids)
        self._warnings_seen[ids] = self._resetting_warnings()[ids]

    def close(self) -> None:
        """Release the batch's threads and simulations (idempotent): the batch and every array viewing its
        rows (a view keeps its batch alive, threads and all)."""
        if not self._closed:
            for name in ("batch", "_q", "_qd", "_ctrl", "_xfrc", "_xpos", "_xmat", "_xquat", "_cvel",
                         "_subtree_com", "_xipos", "_sensors"):
                setattr(self, name, None)
            self.template.close()
            self._closed = True

    @property
    def closed(self) -> bool:
        return self._closed

    # ------------------------------------------------------------------ stepping
    def step_pd(self, bias, gains, external=None) -> np.ndarray:
        """k physics steps of every robot, tau = clip(bias_k - G [q; qd]) evaluated at every step:
        ``bias`` (N, k, n) [N m], ``gains`` (N, n, 2n) or one per step (N, k, n, 2n) (None: no feedback,
        the torques clip(bias_k), as :meth:`MujocoSim.step`), ``external`` (N, k, 3) world forces [N] on
        each torso's centre of mass (or None); returns the torques (N, k, n)."""
        self._check_open()
        bias = np.asarray(bias, dtype=float)
        n = self.robot.n_joints
        if bias.ndim != 3 or bias.shape[0] != self.count or bias.shape[2] != n:
            raise ValueError(f"bias must have shape ({self.count}, k, {n}), got {bias.shape}")
        count, steps, _ = bias.shape
        if gains is not None:
            gains = np.asarray(gains, dtype=float)
            if gains.shape not in ((count, n, 2 * n), (count, steps, n, 2 * n)):
                raise ValueError(f"gains must have shape ({count}, {n}, {2 * n}) or ({count}, {steps}, {n}, {2 * n}), "
                                 f"got {gains.shape}")
        if external is not None:
            external = self._per_robot("external", external, (count, steps, 3))
        if self._stale.any():
            self._refresh(np.flatnonzero(self._stale))
        per_step = gains is not None and gains.ndim == 4
        taus = np.empty_like(bias)
        x, q, qd, high = self._x, self._q, self._qd, self.torque_limits
        low = -high
        torso = self.template.torso_body
        feedback = np.empty((count, n, 1))
        step, ctrl = self.batch.step, self._ctrl
        for k in range(steps):
            if external is not None:
                self._xfrc[:, torso, :3] = external[:, k]
            tau = taus[:, k]
            if gains is None:
                np.minimum(bias[:, k], high, out=tau)
            else:
                x[:, :n] = q
                x[:, n:] = qd
                np.matmul(gains[:, k] if per_step else gains, x[:, :, None], out=feedback)
                np.subtract(bias[:, k], feedback[:, :, 0], out=tau)
                np.minimum(tau, high, out=tau)
            np.maximum(tau, low, out=ctrl)
            tau[:] = ctrl
            step(nstep=1, stage=VEL if k == steps - 1 else NONE)
        if external is not None:  # MuJoCo keeps applied forces until changed: a push lasts its steps only
            self._xfrc[:, torso, :3] = 0.0
        return taus

    # ------------------------------------------------------------------ per-robot dynamics
    def _refresh(self, ids) -> None:
        """``mj_setConst`` of robots whose inertias changed (their constraint scalings depend on them)."""
        self.batch.set_const(ids)
        self._stale[ids] = False

    def set_mass_scales(self, ids, scales) -> None:
        """Robots ``ids``' link masses and inertias (same density) = nominal x ``scales`` (M, n_links)."""
        ids, bodies = self._ids(ids), self.template.bodies
        mass, inertia, _ = self.template._nominal
        scales = np.asarray(scales, dtype=float).reshape(len(ids), -1)
        self.batch.expand("body_mass")[ids[:, None], bodies] = mass[bodies] * scales
        self.batch.expand("body_inertia")[ids[:, None], bodies] = inertia[bodies] * scales[..., None]
        self._stale[ids] = True

    def set_com_offsets(self, ids, offsets) -> None:
        """Robots ``ids``' link centres of mass moved by ``offsets`` (M, n_links, 3) [m] in their frames."""
        ids, bodies = self._ids(ids), self.template.bodies
        self.batch.expand("body_ipos")[ids[:, None], bodies] = self.template._nominal[2][bodies] + \
            np.asarray(offsets, dtype=float).reshape(len(ids), len(bodies), 3)
        self._stale[ids] = True

    def set_friction_scales(self, ids, scales) -> None:
        """Robots ``ids``' sole friction coefficients = nominal x ``scales`` (M,)."""
        ids = self._ids(ids)
        friction = self.batch.expand("geom_friction")
        geoms = self._geoms_of_feet
        friction[ids[:, None], geoms, 0] = self.template.friction * np.asarray(scales, dtype=float).reshape(-1, 1)

    def set_torque_limit_scales(self, ids, scales) -> None:
        """Robots ``ids``' torque limits (the clipping) = the robot's x ``scales`` (M, n)."""
        ids = self._ids(ids)
        self.torque_limits[ids] = self._nominal_limits * np.asarray(scales, dtype=float).reshape(len(ids), -1)

    def total_masses(self) -> np.ndarray:
        """(N,) each simulated robot's mass [kg]."""
        masses = self.batch.expanded("body_mass")
        bodies = self.template.bodies
        if masses is None:
            return np.full(self.count, float(self.template.model.body_mass[bodies].sum()))
        return masses[:, bodies].sum(axis=1)

    # ------------------------------------------------------------------ what a control step reads
    def _resetting_warnings(self) -> np.ndarray:
        """(N,) how many times MuJoCo has warned of a state it resets on, per robot."""
        return self.batch.warning[:, RESETTING_WARNINGS, 1].sum(axis=1)

    def read(self) -> BatchFrame:
        """Every robot's :class:`BatchFrame` at the current state (kinematics of the state now; contacts
        and their forces those of the last physics step, as :meth:`MujocoSim.read`)."""
        self._check_open()
        warnings = self._resetting_warnings()
        engine_reset, self._warnings_seen = warnings > self._warnings_seen, warnings
        t = self.template
        b, root = t.torso_body, t.foot_bodies[0]
        xpos, xmat = self._xpos, self._xmat
        R = xmat[:, b].reshape(-1, 3, 3)
        w, v_origin = self._velocity_at(b, xpos[:, b])
        hip_offset = R @ t._hip_in_torso
        hip = xpos[:, b] + hip_offset
        _, v_root = self._velocity_at(root, self._xipos[:, root])
        quaternion = self._xquat[:, b]  # (w, x, y, z)
        sensors = self._sensors
        slots = sensors[:, self._foot_rows].reshape(self.count, 2, CONTACT_SLOTS, 7)
        normal, points = slots[..., 1], slots[..., 4:6]  # the contact frame's normal force, the point (x, y)
        counted = slots[..., 0] > 0
        normal = np.where(counted, normal, 0.0)
        pressing = np.where(normal > 0, normal, 0.0)
        total = pressing.sum(axis=(1, 2))
        with np.errstate(invalid="ignore", divide="ignore"):
            cop = (pressing[..., None] * points).sum(axis=(1, 2)) / total[:, None]
        cop[total <= 0] = np.nan
        corners = self._sole_corners_xy(np.array(t.foot_bodies))
        return BatchFrame(
            q=self._q.copy(), qd=self._qd.copy(), torso_quaternion=quaternion[:, [1, 2, 3, 0]],
            torso_angular_velocity=w.copy(), hip=hip, hip_velocity=v_origin + _cross(w, hip_offset),
            torso_up=R @ t._up_in_torso, base_velocity=v_root, foot_forces=normal.sum(axis=2), cop=cop,
            ground_contact=(sensors[:, self._touch_rows] > 0).any(axis=1), sole_corners_xy=corners,
            engine_reset=engine_reset)

    def _sole_corners_xy(self, feet) -> np.ndarray:
        """(N, 2, 4, 2) [m] the soles' corners in the world (x, y), from the feet's quaternions in the
        arithmetic of :meth:`SimFrame.sole_corners_xy` (the support polygon's vertex order depends on which
        of two corners level along x is lower: the same bits as the single env's)."""
        quaternion = self._xquat[:, feet, :, None]  # (N, 2, 4, 1)
        w, x, y, z = quaternion[:, :, 0], quaternion[:, :, 1], quaternion[:, :, 2], quaternion[:, :, 3]
        position = self._xpos[:, feet]
        a, b, c = self._corner_axes  # (2, 4) each
        r00, r01, r02 = 1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)
        r10, r11, r12 = 2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)
        px, py = position[..., 0:1], position[..., 1:2]
        return np.stack([px + r00 * a + r01 * b + r02 * c, py + r10 * a + r11 * b + r12 * c], axis=-1)

    def _velocity_at(self, body: int, points):
        """(angular velocity (N, 3) [rad/s], linear velocity (N, 3) [m/s] of the world points (N, 3) moving
        with ``body``), world axes, from MuJoCo's com-based velocities (as ``mj_objectVelocity``)."""
        cvel = self._cvel[:, body]
        w = cvel[:, :3]
        centre = self._subtree_com[:, self._root_of[body]]
        return w, cvel[:, 3:] + _cross(w, points - centre)


def _cross(a, b) -> np.ndarray:
    """Row-wise cross products of (N, 3) arrays (np.cross's checks cost more than the products here)."""
    a0, a1, a2 = a[:, 0], a[:, 1], a[:, 2]
    b0, b1, b2 = b[:, 0], b[:, 1], b[:, 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=1)
