"""One PyBullet world with one robot: loading once, resets by restoring state, torque stepping, and the
physical accessors the environments read (dm_control style: physics apart from the task). The
PyBullet backend of :class:`biped_envs.simulation.Simulation`.

Every call goes through this simulation's own client id; a simulation dropped without ``close()``
disconnects its client when it is garbage-collected.
"""
from __future__ import annotations

import weakref
from itertools import chain
from pathlib import Path

import numpy as np
import pybullet_data

from reference.robots import Robot
from reference.spatial import (
    inverse_transform,
    matrix_from_quaternion_xyzw,
    quaternion_xyzw_from_matrix,
    quaternion_xyzw_product,
)

from .bullet import connect, load_robot, pb
from .contact import foot_contact
from .robot_files import urdf_path
from .simulation import SimFrame, Simulation, body_points


def _pose(position, quaternion) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = matrix_from_quaternion_xyzw(quaternion)
    T[:3, 3] = position
    return T


def _pose_fast(position, quaternion) -> np.ndarray:
    """_pose for a PyBullet (unit) quaternion, in plain float arithmetic: the env reads several per step."""
    T = np.eye(4)
    T[:3, :3] = _rotation_fast(quaternion)
    T[:3, 3] = position
    return T


def _rotation_fast(quaternion) -> np.ndarray:
    """The rotation (3, 3) of a PyBullet (unit) quaternion (x, y, z, w)."""
    x, y, z, w = quaternion
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


FRICTION_COMBINATIONS = ("exact", "product")
"""How the ground's and the soles' friction coefficients make the one between them (see BulletSim)."""

CONTACT_SINK = 1e-6
"""[m] the robot is placed this much below its planned pose at a reset, so that every sole resting on
the ground is in contact from the first step."""


class Snapshot:
    """What an environment step reads from the simulation (see :meth:`BipedSim.snapshot`); the link
    poses are built on first use (a foot's only when it is needed)."""

    __slots__ = ("q", "qd", "torso_com_position", "torso_com_rotation", "torso_quaternion", "torso_com_velocity",
                 "root_com_velocity", "contacts", "_sim", "_feet_raw", "_feet", "_torso")

    def __init__(self, sim, q, qd, torso_state, feet_raw, root_com_velocity, contacts):
        self._sim = sim
        self.q, self.qd = q, qd
        """(n,) joint positions [rad] and velocities [rad/s]."""
        self.torso_com_position = torso_state[0]
        """World position of the torso's centre of mass (3,) [m]."""
        self.torso_com_rotation = _rotation_fast(torso_state[1])
        """World rotation (3, 3) of the torso's centre-of-mass (inertial) frame."""
        self.torso_quaternion = quaternion_xyzw_product(torso_state[1], sim._torso_frame_in_com_quaternion)
        """The torso link frame's orientation as a quaternion (x, y, z, w)."""
        self.torso_com_velocity = (torso_state[6], torso_state[7])
        """(v [m/s] of the torso's centre of mass, w [rad/s]), world axes."""
        self.root_com_velocity = root_com_velocity
        """(v, w) of the root link's (right foot's) centre of mass, world axes."""
        self.contacts = contacts
        """Ground contacts, as :meth:`BipedSim.contacts`: (PyBullet link id, world point on the ground
        (3,) [m], normal force [N])."""
        self._feet_raw, self._feet, self._torso = feet_raw, [None, None], None

    @property
    def torso(self) -> np.ndarray:
        """(4, 4) world pose of the torso link's frame."""
        if self._torso is None:
            T = np.eye(4)
            T[:3, :3] = self.torso_com_rotation
            T[:3, 3] = self.torso_com_position
            self._torso = T @ self._sim._frame_in_com[self._sim._torso_id]
        return self._torso

    def foot_points_xy(self, i: int, points_in_com) -> list:
        """World (x, y) [m] of points (k, 3) given in the right (0) or left (1) foot's centre-of-mass
        frame, as a list of pairs (plain floats: the env does this every step)."""
        (px, py, _), (x, y, z, w) = self._feet_raw[i]
        r00, r01, r02 = 1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)
        r10, r11, r12 = 2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)
        return [(px + r00 * a + r01 * b + r02 * c, py + r10 * a + r11 * b + r12 * c) for a, b, c in points_in_com]

    def foot(self, i: int) -> np.ndarray:
        """(4, 4) world pose of the right (0) or left (1) foot link's frame."""
        if self._feet[i] is None:
            position, quaternion = self._feet_raw[i]
            self._feet[i] = _pose_fast(position, quaternion) @ self._sim._frame_in_com[self._sim.foot_links[i]]
        return self._feet[i]


def _disconnect(client: int) -> None:
    """Disconnect a PyBullet client (the finaliser of a dropped simulation; safe if already gone)."""
    try:
        pb.disconnect(physicsClientId=client)
    except pb.error:
        pass


def _rotation_quadratic(vectors) -> np.ndarray:
    """(m, 3, 16) tensors K with R(q) v = K (q q^T).ravel() for each of ``vectors`` (m, 3) and any unit
    quaternion q = (x, y, z, w): R(q) v = (w^2 - u.u) v + 2 (u.v) u + 2 w (u x v), u = (x, y, z), is a
    quadratic form in q; its symmetric coefficients are read off by polarisation on the basis."""
    v = np.asarray(vectors, dtype=float)

    def rotate(q):  # the homogeneous formula, exact for any q
        u, w = np.asarray(q[:3], dtype=float), float(q[3])
        return (w * w - u @ u) * v + 2.0 * np.outer(v @ u, u) + 2.0 * w * np.cross(u, v)

    basis = np.eye(4)
    K = np.empty((len(v), 3, 4, 4))
    for a in range(4):
        K[:, :, a, a] = rotate(basis[a])
        for b in range(a):
            K[:, :, a, b] = K[:, :, b, a] = 0.5 * (rotate(basis[a] + basis[b]) - K[:, :, a, a] - K[:, :, b, b])
    return K.reshape(len(v), 3, 16)


class BulletSim(Simulation):
    """A floating-base robot on a flat ground plane, in PyBullet.

    Args:
        robot: the description (its generated URDF is loaded with its own inertias).
        timestep: physics step [s].
        friction: Coulomb coefficient of the soles on the ground (the robot's, from its paper).
        gui: open PyBullet's GUI (needs a display).
        friction_combination: ``"exact"``: the soles slide on the ground at ``friction`` (PyBullet
            multiplies the two bodies' coefficients, so the ground's is 1 and the soles' ``friction``);
            ``"product"``: both ``friction``, i.e. friction^2 between them (the v1 envs, kept to
            reproduce their episodes).
        terrain: a :class:`biped_envs.terrain.Terrain` (default: flat ground, vertical gravity): its
            gravity, and a heightfield instead of the plane for a rough ground.
    """

    def __init__(self, robot: Robot, timestep: float = 0.002, friction: float | None = None, gui: bool = False,
                 friction_combination: str = "exact", terrain=None):
        if friction_combination not in FRICTION_COMBINATIONS:
            raise ValueError(f"friction_combination must be one of {FRICTION_COMBINATIONS}, "
                             f"got {friction_combination!r}")
        self.robot = robot
        self.timestep = float(timestep)
        self._closed = True
        self.client = connect(gui=gui)
        self._closed = False
        # a simulation dropped without close() still disconnects its client (each holds ~30 MB)
        self._finalizer = weakref.finalize(self, _disconnect, self.client)
        c = self.client
        pb.setGravity(0.0, 0.0, -9.81, physicsClientId=c)
        pb.setTimeStep(self.timestep, physicsClientId=c)
        # contacts: penetration recovered gently (contactERP 0.01; the default 0.2 pops a landing foot
        # back out of the ground and bounces a 70 kg robot off its new stance foot), and 150 solver
        # iterations for the landing impulses (measured: tests/biped_envs/test_experts.py)
        pb.setPhysicsEngineParameter(contactERP=0.01, numSolverIterations=150, physicsClientId=c)
        self.terrain = terrain
        self.gravity = np.array([0.0, 0.0, -9.81]) if terrain is None else np.array(terrain.gravity)
        if terrain is not None and terrain.sloped:
            pb.setGravity(*self.gravity.tolist(), physicsClientId=c)
        if terrain is not None and terrain.rough:
            self.plane, self._heightfield = self._load_heightfield(terrain)
        else:
            self.plane = pb.loadURDF(str(Path(pybullet_data.getDataPath()) / "plane.urdf"), physicsClientId=c)
        self.planar = bool(robot.planar)
        if self.planar:
            # the sagittal-plane rig: a fixed world link, prismatic x and z, revolute pitch, then the robot
            self.body = pb.loadURDF(str(urdf_path(robot, planar_rig=True)), useFixedBase=True,
                                    flags=pb.URDF_USE_INERTIA_FROM_FILE, physicsClientId=c)
            self.rig_joints, self.offset = [0, 1, 2], 3
        else:
            self.body = load_robot(c, robot, fixed_base=False, base_position=(0.0, 0.0, 0.0),
                                   base_rotation=robot.world_from_base)
            self.rig_joints, self.offset = [], 0
        mu = robot.friction_coefficient if friction is None else float(friction)
        self.friction, self.friction_combination = mu, friction_combination
        self.ground_friction = 1.0 if friction_combination == "exact" else mu
        pb.changeDynamics(self.plane, -1, lateralFriction=self.ground_friction, physicsClientId=c)
        # PyBullet damps every link's velocity by default (0.04): the planned robot has no such damping
        for link in range(-1, pb.getNumJoints(self.body, physicsClientId=c)):
            pb.changeDynamics(self.body, link, linearDamping=0.0, angularDamping=0.0, jointDamping=0.0,
                              physicsClientId=c)
        self.foot_links = (self.link_id(0), self.link_id(robot.n_joints))  # PyBullet ids of the two feet
        for link in self.foot_links:
            pb.changeDynamics(self.body, link, lateralFriction=mu, physicsClientId=c)
        self.joints = [self.offset + j for j in range(robot.n_joints)]
        info = pb.getDynamicsInfo(self.body, -1, physicsClientId=c)
        self._base_inertial = _pose(info[3], info[4])  # base link frame -> base CoM frame
        self._base_inertial_inv = inverse_transform(self._base_inertial)
        # constant per link: the URDF frame in the link's centre-of-mass frame (link frame = com @ this)
        self._frame_in_com = {}
        for link in range(pb.getNumJoints(self.body, physicsClientId=c)):
            info = pb.getDynamicsInfo(self.body, link, physicsClientId=c)
            self._frame_in_com[link] = inverse_transform(_pose(info[3], info[4]))
        self._frame_in_com[-1] = self._base_inertial_inv
        self._torso_id = self.link_id(robot.torso_link)
        x, y, z, w = pb.getDynamicsInfo(self.body, self._torso_id, physicsClientId=c)[4]
        self._torso_frame_in_com_quaternion = (-x, -y, -z, w)
        self._left_foot_id = self.foot_links[1]
        self._root_id = self.foot_links[0]
        self._snapshot_links = [self._torso_id, self._left_foot_id] + ([] if self._root_id == -1 else [self._root_id])
        self.torque_limits = np.asarray(robot.torque_limits, dtype=float)
        self._negative_torque_limits = -self.torque_limits
        # the links' nominal dynamics, which randomisation scales (a restored state keeps the last ones)
        self._robot_links = [self.link_id(j) for j in range(robot.n_links)]
        self._nominal_dynamics = {link: pb.getDynamicsInfo(self.body, link, physicsClientId=c)[:3:2]
                                  for link in self._robot_links}
        self._offsets = None  # the centre-of-mass offsets' precomputed terms (set_com_offsets), or None
        # with offsets, read takes every robot link's state in its one getLinkStates call: the snapshot's
        # links first, then the others; _offset_read_order: where links 1.. n-1 are in it
        self._offset_read_links = self._snapshot_links + [link for link in self._robot_links[1:]
                                                          if link not in self._snapshot_links]
        self._offset_read_order = [self._offset_read_links.index(link) for link in self._robot_links[1:]]
        self._offset_quaternions = None  # the robot links' quaternions read at the current state (read), or None
        # each robot link's URDF frame axes in its centre-of-mass frame (link rotation = R_com @ this)
        self._com_to_link = np.stack([self._frame_in_com[link][:3, :3] for link in self._robot_links])
        self._disable_motors()
        self._baseline = pb.saveState(physicsClientId=c)
        # the points the task reads, in PyBullet's centre-of-mass frames of their links (which it reports)
        points = body_points(robot)
        R_link_in_com = self._frame_in_com[self._torso_id][:3, :3]
        com = np.asarray(robot.links[robot.torso_link].com, dtype=float)
        self._hip_in_torso_com = (R_link_in_com @ (points.hip_in_torso - com)).tolist()
        self._up_in_torso_com = (R_link_in_com @ points.up_in_torso).tolist()
        self._sole_corners_in_foot_com = [
            (pts @ F[:3, :3].T + F[:3, 3]).tolist()
            for pts, F in zip(points.sole_corners, (self._frame_in_com[link] for link in self.foot_links))]

    @property
    def snapshot_links(self) -> list:
        """The PyBullet links :meth:`snapshot` reads in one ``getLinkStates`` call (torso, left foot,
        the root unless it is the base; with centre-of-mass offsets on, every other robot link after
        them, for the offsets' loads)."""
        return list(self._snapshot_links)

    def link_id(self, j: int) -> int:
        """PyBullet link index of the robot's link j (0: the right foot; -1 is the base of a free robot)."""
        return j - 1 + self.offset

    # ------------------------------------------------------------------ lifecycle
    def _disable_motors(self) -> None:
        joints = self.rig_joints + self.joints
        pb.setJointMotorControlArray(self.body, joints, pb.VELOCITY_CONTROL, forces=[0.0] * len(joints),
                                     physicsClientId=self.client)

    def reset(self, q, qd, root_pose, root_velocity=None) -> None:
        """Restore the baseline state, then place the robot: joint values q, qd [rad, rad/s] and the world
        pose (4, 4) of the root link (the right foot), optionally its twist (v of the link origin, w)."""
        c = self.client
        # a sole resting exactly on the ground (distance 0) gets no contact point in the first step, and a
        # loaded one is thrown by its torques: sink the robot by CONTACT_SINK so every resting sole touches
        root_pose = np.array(root_pose, dtype=float)
        root_pose[2, 3] -= CONTACT_SINK
        self._offset_quaternions = None
        pb.restoreState(self._baseline, physicsClientId=c)
        # restoreState keeps the contact manifolds (and their warm-start impulses) of the last episode:
        # lift the robot away and let the broadphase drop them, so that every episode starts alike
        if self.planar:
            pb.resetJointState(self.body, 1, 1e3, 0.0, physicsClientId=c)
            pb.performCollisionDetection(physicsClientId=c)
            T = np.asarray(root_pose)
            M = T[:3, :3] @ np.asarray(self.robot.world_from_base).T  # Ry(pitch)
            twist = np.zeros(6) if root_velocity is None else np.asarray(root_velocity, dtype=float)
            rig = [(T[0, 3], twist[0]), (T[2, 3], twist[2]), (np.arctan2(M[0, 2], M[0, 0]), twist[4])]
            for j, (value, rate) in zip(self.rig_joints, rig):
                pb.resetJointState(self.body, j, float(value), float(rate), physicsClientId=c)
            self._reset_joints(q, qd)
            pb.performCollisionDetection(physicsClientId=c)  # see below
            return
        pb.resetBasePositionAndOrientation(self.body, [0.0, 0.0, 1e3], [0.0, 0.0, 0.0, 1.0], physicsClientId=c)
        pb.performCollisionDetection(physicsClientId=c)
        T_com = np.asarray(root_pose) @ self._base_inertial
        pb.resetBasePositionAndOrientation(self.body, T_com[:3, 3].tolist(),
                                           quaternion_xyzw_from_matrix(T_com[:3, :3]).tolist(), physicsClientId=c)
        if root_velocity is not None:
            v, w = np.asarray(root_velocity[:3]), np.asarray(root_velocity[3:])
            v_com = v + np.cross(w, T_com[:3, 3] - np.asarray(root_pose)[:3, 3])
            pb.resetBaseVelocity(self.body, v_com.tolist(), w.tolist(), physicsClientId=c)
        self._reset_joints(q, qd)
        # the contacts of the new pose, before the first step: without this, a foot placed on the ground
        # away from the root (the rear foot of a double support) has no contact in that step and is
        # thrown by its torques
        pb.performCollisionDetection(physicsClientId=c)

    def _reset_joints(self, q, qd) -> None:
        pb.resetJointStatesMultiDof(self.body, self.joints, targetValues=[[float(v)] for v in q],
                                    targetVelocities=[[float(v)] for v in qd], physicsClientId=self.client)
        self._disable_motors()

    def step(self, torques, external=None) -> np.ndarray:
        """One physics step with joint torques [N m], clipped to the robot's limits (URDF effort limits
        are not enforced in torque mode); returns the clipped torques applied. Torque control lasts one
        step: send it every step. ``external``: a world force [N] (3,) on the torso's centre of mass
        during the step."""
        limit = self.torque_limits
        tau = np.minimum(np.maximum(torques, -limit), limit)
        applied, couple, quaternions = tau, None, self._read_quaternions()
        if self._offsets is not None:
            joints, couple = self.offset_loads(quaternions)
            applied = tau + joints  # the offsets' load is the world's, not the motors': not clipped
        pb.setJointMotorControlArray(self.body, self.joints, pb.TORQUE_CONTROL, forces=applied.tolist(),
                                     physicsClientId=self.client)
        if external is not None or couple is not None:
            self.apply_loads(external, couple)
        pb.stepSimulation(physicsClientId=self.client)
        self.last_torques = tau
        return tau

    def step_pd(self, bias, gains, external=None) -> np.ndarray:
        """len(bias) physics steps under a joint PD law evaluated every step,
        tau_k = clip(bias_k - Kp q - Kd qd), with bias_k = Kp q_target,k + Kd qd_target,k (+ feed-forward)
        [N m] (k, n) and the gain matrices ``gains`` = [Kp | Kd] (n, 2n) [N m/rad | N m s/rad], one for
        all steps or one per step (k, n, 2n) (diagonal blocks for independent joints). ``external``: the
        world force [N] (k, 3) on the torso's centre of mass at each step (a push), or None. Returns the
        applied torques (k, n).

        The loop the envs' PD control modes run, kept tight: one state read and one torque write per step.
        """
        c, body, joints = self.client, self.body, self.joints
        low, high = self._negative_torque_limits, self.torque_limits
        taus = np.empty(np.shape(bias))
        single = np.ndim(gains) == 2
        offsets, quaternions = self._offsets is not None, self._read_quaternions()
        pushes = None if external is None else np.asarray(external, dtype=float).tolist()
        if offsets:  # the offsets' load, once per call: the links turn little in a control step
            offset_joints, couple = self.offset_loads(quaternions)
            root, world = self._root_id, pb.WORLD_FRAME
            # the offsets' load is the world's, not the motors': it is added after the clipping, as
            # clip(b - Gx, low, high) + o = clip(b + o - Gx, low + o, high + o), shifted once here
            bias, low, high = bias + offset_joints, low + offset_joints, high + offset_joints
        for k, b in enumerate(bias):
            states = pb.getJointStates(body, joints, physicsClientId=c)
            x = np.array([s[0] for s in states] + [s[1] for s in states])
            applied = np.minimum(np.maximum(b - (gains if single else gains[k]) @ x, low), high)
            pb.setJointMotorControlArray(body, joints, pb.TORQUE_CONTROL, forces=applied.tolist(), physicsClientId=c)
            if offsets:  # the external loads last one physics step: renewed at each (the client id
                pb.applyExternalTorque(body, root, couple, world, c)  # positional: the call a third cheaper)
            if pushes is not None:
                self._push(pushes[k])
            pb.stepSimulation(physicsClientId=c)
            taus[k] = applied
        if offsets:  # the motors' share, inside their limits
            taus = np.minimum(np.maximum(taus - offset_joints, self._negative_torque_limits), self.torque_limits)
        self.last_torques = taus[-1]
        return taus

    def _link_quaternions(self, root, links) -> np.ndarray:
        """(4 n_links,) the robot links' quaternions (x, y, z, w), the description's order, from the root's
        (position, quaternion) and the states of ``_offset_read_links`` (one ``getLinkStates`` call)."""
        return np.fromiter(chain(root[1], *[links[i][1] for i in self._offset_read_order]), float,
                           4 * len(self._robot_links))

    def _read_quaternions(self):
        """The links' quaternions :meth:`read` or :meth:`snapshot` took at this state (None if neither
        did since the state last changed), taken by every step whether it uses them or not: the step
        moves the state on. (Code that changes the state behind this simulation's methods, e.g. a
        ``restoreState`` of its own, must :meth:`reset` or read again before stepping.)"""
        quaternions, self._offset_quaternions = self._offset_quaternions, None
        return quaternions

    def apply_loads(self, force=None, offset_couple=None) -> None:
        """The external loads of the coming physics step (PyBullet clears them after it): the couple of
        the centre-of-mass offsets' weights on the root (see :meth:`offset_loads`) and ``force`` [N] (3,)
        on the torso's centre of mass."""
        c, body = self.client, self.body
        if offset_couple is not None:
            pb.applyExternalTorque(body, self._root_id, offset_couple, pb.WORLD_FRAME, physicsClientId=c)
        if force is not None:
            self._push(list(map(float, force)))

    def _push(self, force) -> None:
        """``force`` [N] (3 floats) on the torso's centre of mass (where it is now) in the coming step."""
        if force[0] or force[1] or force[2]:
            c, body, torso = self.client, self.body, self._torso_id
            centre = pb.getLinkState(body, torso, physicsClientId=c)[0]
            pb.applyExternalForce(body, torso, force, centre, pb.WORLD_FRAME, physicsClientId=c)

    def offset_loads(self, quaternions=None):
        """The generalised forces of the centre-of-mass offsets' weights now: each offset delta_i moves
        link i's weight m_i g, which adds the couple T_i = (R_i delta_i) x m_i g; a couple on link i acts
        on every joint j between the root and it as z_j . T_i and on the root as T_i. Returns (joint
        torques (n,) [N m], the couple on the root (3,) [N m], world) — exact in statics; evaluated once
        per control step in the PD modes (:meth:`step_pd`: the links turn little in one), at every
        physics step in torque control (:meth:`step`).

        R_i v is a quadratic form in link i's quaternion, so every sum_{i >= j} T_i and z_j is one
        precomputed matrix (see :meth:`set_com_offsets`) times the quaternions' outer products:
        ``quaternions`` (4 n_links,) (x, y, z, w) of the robot's links, the description's order, read
        from PyBullet now if None (the stepping methods pass those :meth:`read` or :meth:`snapshot` took
        at this state)."""
        if quaternions is None:
            c, body = self.client, self.body
            links = pb.getLinkStates(body, self._offset_read_links, physicsClientId=c)
            root = pb.getBasePositionAndOrientation(body, physicsClientId=c) if self._root_id == -1 else links[2]
            quaternions = self._link_quaternions(root, links)
        matrix, k = self._offsets, 3 * len(self._robot_links)
        q = np.asarray(quaternions, dtype=float).reshape(-1, 4, 1)
        beyond_axes = matrix @ (q * q.reshape(-1, 1, 4)).ravel()
        terms = beyond_axes[3:k] * beyond_axes[k + 3:]  # z_j . sum_{i >= j} T_i, j >= 1, per axis
        return terms[0::3] + terms[1::3] + terms[2::3], beyond_axes[:3].tolist()

    # ------------------------------------------------------------------ the ground
    HEIGHT_BOUND = 0.1
    """[m] the heightfield's heights stay within +-this (the bound its vertical placement is made for)."""

    def _load_heightfield(self, terrain):
        """The ground as a static heightfield at z = height: PyBullet centres a heightfield's vertical
        extent on its body, once, at creation; with two corner heights at +-HEIGHT_BOUND the centre is 0
        and later heights (:meth:`set_ground_heights`) sit where they say."""
        c = self.client
        heights = np.zeros(terrain.rows * terrain.columns)
        heights[0], heights[-1] = self.HEIGHT_BOUND, -self.HEIGHT_BOUND
        cell = terrain.config.roughness_cell
        shape = pb.createCollisionShape(pb.GEOM_HEIGHTFIELD, meshScale=[cell, cell, 1.0],
                                        heightfieldData=heights.tolist(), numHeightfieldRows=terrain.rows,
                                        numHeightfieldColumns=terrain.columns, physicsClientId=c)
        centre = terrain.origin + 0.5 * cell * np.array([terrain.rows - 1, terrain.columns - 1])
        body = pb.createMultiBody(0, shape, basePosition=[centre[0], centre[1], 0.0], physicsClientId=c)
        return body, shape

    def set_ground_heights(self, heights) -> None:
        """The heightfield's heights [m] (rows * columns, x index fastest), within +-HEIGHT_BOUND."""
        terrain = self.terrain
        heights = np.asarray(heights, dtype=float)
        if np.abs(heights).max() > self.HEIGHT_BOUND:
            raise ValueError(f"ground heights must stay within +-{self.HEIGHT_BOUND} m, got {np.abs(heights).max()}")
        cell = terrain.config.roughness_cell
        pb.createCollisionShape(pb.GEOM_HEIGHTFIELD, meshScale=[cell, cell, 1.0], heightfieldData=heights.tolist(),
                                numHeightfieldRows=terrain.rows, numHeightfieldColumns=terrain.columns,
                                replaceHeightfieldIndex=self._heightfield, physicsClientId=self.client)

    def ground_height(self, x: float, y: float) -> float:
        """The ground's height [m] at (x, y) (0 on a flat ground or a slope, in the ground frame)."""
        if self.terrain is None or not self.terrain.rough:
            return 0.0
        hit = pb.rayTest([x, y, 1.0], [x, y, -1.0], physicsClientId=self.client)[0]
        return float(hit[3][2]) if hit[0] == self.plane else 0.0

    # ------------------------------------------------------------------ randomised dynamics
    def set_mass_scales(self, scales) -> None:
        """Each link's mass and inertia (same density) = nominal x ``scales`` (n_links,), the description's
        link order."""
        for link, scale in zip(self._robot_links, np.asarray(scales, dtype=float)):
            mass, inertia = self._nominal_dynamics[link]
            pb.changeDynamics(self.body, link, mass=mass * scale, localInertiaDiagonal=[v * scale for v in inertia],
                              physicsClientId=self.client)

    def set_com_offsets(self, offsets) -> None:
        """Move each link's centre of mass by ``offsets`` (n_links, 3) [m] in its frame: its weight's
        moment acts through :meth:`offset_loads` at every physics step (PyBullet cannot move an inertial
        frame once loaded; see :mod:`biped_envs.randomization`). Call after :meth:`set_mass_scales`."""
        deltas = np.asarray(offsets, dtype=float)
        if not np.any(deltas):
            self._offsets = None
            return
        masses = np.array([pb.getDynamicsInfo(self.body, link, physicsClientId=self.client)[0]
                           for link in self._robot_links])
        # in the centre-of-mass frames: each offset and joint (z) axis
        offsets = (self._com_to_link @ deltas[:, :, None])[:, :, 0]
        axes = self._com_to_link[:, :, 2]
        gx, gy, gz = self.gravity  # r x g = -[g]x r
        minus_g_cross = -np.array([[0.0, -gz, gy], [gz, 0.0, -gx], [-gy, gx, 0.0]])
        couples = masses[:, None, None] * np.einsum("kl,nlm->nkm", minus_g_cross, _rotation_quadratic(offsets))
        rotated_axes = _rotation_quadratic(axes)
        # one matrix (6 n, 16 n) from the links' quaternions' outer products to [sum_{i >= j} T_i; z_j]
        # (z_0, the root's, is not needed: the root has no joint; kept for the rows' regular layout)
        n = len(masses)
        matrix = np.zeros((6 * n, 16 * n))
        for j in range(n):
            matrix[3 * j:3 * j + 3, 16 * j:] = couples[j:].transpose(1, 0, 2).reshape(3, -1)
            matrix[3 * (n + j):3 * (n + j) + 3, 16 * j:16 * j + 16] = rotated_axes[j]
        self._offsets = matrix

    def set_friction_scale(self, scale: float) -> None:
        """The soles' friction coefficient = nominal x ``scale``."""
        for link in self.foot_links:
            pb.changeDynamics(self.body, link, lateralFriction=self.friction * float(scale),
                              physicsClientId=self.client)

    def set_torque_limit_scales(self, scales) -> None:
        """The torque limits the joints are clipped to = the robot's x ``scales`` (n,)."""
        self.torque_limits = np.asarray(self.robot.torque_limits, dtype=float) * np.asarray(scales, dtype=float)
        self._negative_torque_limits = -self.torque_limits

    def total_mass(self) -> float:
        """The simulated robot's mass [kg] (the rig of a planar robot excluded)."""
        return float(sum(pb.getDynamicsInfo(self.body, link, physicsClientId=self.client)[0]
                         for link in self._robot_links))

    def close(self) -> None:
        if not self._closed:
            self._finalizer()
            self._closed = True

    @property
    def closed(self) -> bool:
        return self._closed

    # ------------------------------------------------------------------ what a control step reads
    def read(self) -> SimFrame:
        """Everything a control step reads, in the PyBullet calls of :meth:`snapshot`: the hip centre's
        position and velocity and the torso's upright axis from the torso's centre-of-mass frame, the
        feet's contact forces and CoP — in plain float arithmetic (the env reads this every step)."""
        q, qd, links, root, root_velocity, pts = self._read_raw()
        base_velocity = root_velocity[0]
        torso = links[0]
        x, y, z, w = quaternion = torso[1]
        # the torso's centre-of-mass rotation, as _rotation_fast
        r00, r01, r02 = 1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)
        r10, r11, r12 = 2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)
        r20, r21, r22 = 2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)
        # the hip centre is fixed in the torso: at r from its centre of mass, moving at v_com + w x r
        a, b, cc = self._hip_in_torso_com
        rx, ry, rz = r00 * a + r01 * b + r02 * cc, r10 * a + r11 * b + r12 * cc, r20 * a + r21 * b + r22 * cc
        px, py, pz = torso[0]
        vx, vy, vz = torso[6]
        wx, wy, wz = omega = torso[7]
        a, b, cc = self._up_in_torso_com
        forces, cop, other_link = foot_contact([(p[3], p[6], p[9]) for p in pts], self.foot_links)
        return SimFrame(
            q, qd, quaternion_xyzw_product(quaternion, self._torso_frame_in_com_quaternion), omega,
            (px + rx, py + ry, pz + rz), (vx + wy * rz - wz * ry, vy + wz * rx - wx * rz, vz + wx * ry - wy * rx),
            (r00 * a + r01 * b + r02 * cc, r10 * a + r11 * b + r12 * cc, r20 * a + r21 * b + r22 * cc),
            base_velocity, forces, cop, other_link, (root, (links[1][0], links[1][1])), self._sole_corners_in_foot_com)

    def render(self, width: int, height: int, target, distance: float, yaw: float = 60.0,
               pitch: float = -15.0) -> np.ndarray:
        """PyBullet's TinyRenderer (headless)."""
        c = self.client
        view = pb.computeViewMatrixFromYawPitchRoll(cameraTargetPosition=list(map(float, target)),
                                                    distance=float(distance), yaw=yaw, pitch=pitch, roll=0.0,
                                                    upAxisIndex=2, physicsClientId=c)
        proj = pb.computeProjectionMatrixFOV(fov=45.0, aspect=width / height, nearVal=0.01, farVal=20.0,
                                             physicsClientId=c)
        _, _, rgba, _, _ = pb.getCameraImage(width, height, view, proj, renderer=pb.ER_TINY_RENDERER,
                                             physicsClientId=c)
        return np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)[..., :3].copy()

    # ------------------------------------------------------------------ accessors
    def joint_state(self):
        """q [rad], qd [rad/s] in the robot's joint order."""
        states = pb.getJointStates(self.body, self.joints, physicsClientId=self.client)
        return np.array([s[0] for s in states]), np.array([s[1] for s in states])

    def _read_raw(self):
        """The four (five for a free base) PyBullet reads of a control step: q, qd (n,) arrays, the torso,
        left-foot (and root) link states, the root's (position, quaternion) and (v, w) of its centre of
        mass, the ground contact points. With centre-of-mass offsets on, the link-state call reads every
        robot link, and their quaternions are kept for the next step's offset loads."""
        c, body = self.client, self.body
        states = pb.getJointStates(body, self.joints, physicsClientId=c)
        q = np.array([s[0] for s in states])
        qd = np.array([s[1] for s in states])
        offsets = self._offsets is not None  # then every link, for the next step's offset loads
        links = pb.getLinkStates(body, self._offset_read_links if offsets else self._snapshot_links,
                                 computeLinkVelocity=1, computeForwardKinematics=1, physicsClientId=c)
        if self._root_id == -1:
            root = pb.getBasePositionAndOrientation(body, physicsClientId=c)
            root_velocity = pb.getBaseVelocity(body, physicsClientId=c)
        else:
            root = (links[2][0], links[2][1])
            root_velocity = (links[2][6], links[2][7])
        if offsets:
            self._offset_quaternions = self._link_quaternions(root, links)
        pts = pb.getContactPoints(bodyA=body, bodyB=self.plane, physicsClientId=c)
        return q, qd, links, root, root_velocity, pts

    def snapshot(self) -> Snapshot:
        """Read, in four PyBullet calls, everything an env step needs: joint state, torso pose and
        velocity, both foot poses, the root's velocity and the ground contacts. Poses are in double
        precision (built from the centre-of-mass frames, as :meth:`link_pose`)."""
        q, qd, links, root, root_velocity, pts = self._read_raw()
        contacts = [(p[3], p[6], p[9]) for p in pts]
        return Snapshot(self, q, qd, links[0], (root, (links[1][0], links[1][1])), root_velocity, contacts)

    def frame_in_com(self, link: int) -> np.ndarray:
        """(4, 4) pose of a link's URDF frame in its centre-of-mass frame (-1: the base); constant."""
        return self._frame_in_com[link].copy()

    def link_pose(self, link: int) -> np.ndarray:
        """World pose (4, 4) of a link's URDF frame (-1: the base), in double precision."""
        if link == -1:
            pos, orn = pb.getBasePositionAndOrientation(self.body, physicsClientId=self.client)
            return _pose(pos, orn) @ self._base_inertial_inv
        s = pb.getLinkState(self.body, link, computeForwardKinematics=True, physicsClientId=self.client)
        return _pose(s[0], s[1]) @ inverse_transform(_pose(s[2], s[3]))

    def link_velocity(self, link: int):
        """World linear velocity of a link's CoM [m/s] and its angular velocity [rad/s]."""
        if link == -1:
            v, w = pb.getBaseVelocity(self.body, physicsClientId=self.client)
        else:
            s = pb.getLinkState(self.body, link, computeLinkVelocity=True, physicsClientId=self.client)
            v, w = s[6], s[7]
        return np.asarray(v), np.asarray(w)

    def foot_pose(self, foot: int) -> np.ndarray:
        """World pose (4, 4) of the right (0) or left (1) foot's URDF link frame."""
        return self.link_pose(self.foot_links[foot])

    def torso_pose(self) -> np.ndarray:
        """World pose of the torso link's frame."""
        return self.link_pose(self.link_id(self.robot.torso_link))

    def torso_velocity(self):
        return self.link_velocity(self.link_id(self.robot.torso_link))

    def hip_centre(self) -> np.ndarray:
        """World position of the midpoint of the two hip joints [m]."""
        k = self.robot.torso_link
        return 0.5 * (self.link_pose(self.link_id(k))[:3, 3] + self.link_pose(self.link_id(k + 1))[:3, 3])

    def center_of_mass(self) -> np.ndarray:
        c = self.client
        total, acc = 0.0, np.zeros(3)
        for link in [self.link_id(j) for j in range(self.robot.n_links)]:
            m = pb.getDynamicsInfo(self.body, link, physicsClientId=c)[0]
            p = pb.getBasePositionAndOrientation(self.body, physicsClientId=c)[0] if link == -1 else \
                pb.getLinkState(self.body, link, physicsClientId=c)[0]
            total += m
            acc += m * np.asarray(p)
        return acc / total

    def contacts(self):
        """Ground contacts: list of (PyBullet link id, world point on the ground [m], normal force [N])."""
        pts = pb.getContactPoints(bodyA=self.body, bodyB=self.plane, physicsClientId=self.client)
        return [(p[3], np.asarray(p[6]), float(p[9])) for p in pts]

    def foot_forces(self, contacts=None) -> np.ndarray:
        """Normal ground force on the right and the left foot [N], from ``contacts`` (as returned by
        :meth:`contacts`) or read now."""
        forces = np.zeros(2)
        for link, _, f in (self.contacts() if contacts is None else contacts):
            if link in self.foot_links:
                forces[self.foot_links.index(link)] += f
        return forces

    def sole_corners_world(self, foot: int) -> np.ndarray:
        """(4, 3) world corners of the right (0) or left (1) sole."""
        T = self.link_pose(self.foot_links[foot])
        if foot == 1:
            T = T @ self.robot.swing_foot_frame
        return (T[:3, :3] @ self.robot.sole_corners().T).T + T[:3, 3]


BipedSim = BulletSim
"""The former name of :class:`BulletSim`."""
