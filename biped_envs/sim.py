"""One PyBullet world with one robot: loading once, resets by restoring state, torque stepping, and the
physical accessors the environments read (dm_control style: physics apart from the task).

Every call goes through this simulation's own client id.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pybullet as pb
import pybullet_data

from reference.robots import Robot
from reference.spatial import inverse_transform, matrix_from_quaternion_xyzw, quaternion_xyzw_from_matrix

from .bullet import connect, load_robot
from .robot_files import urdf_path


def _pose(position, quaternion) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = matrix_from_quaternion_xyzw(quaternion)
    T[:3, 3] = position
    return T


class BipedSim:
    """A floating-base robot on a flat ground plane.

    Args:
        robot: the description (its generated URDF is loaded with its own inertias).
        timestep: physics step [s].
        friction: Coulomb coefficient of the soles on the ground (the robot's, from its paper).
        gui: open PyBullet's GUI (needs a display).
    """

    def __init__(self, robot: Robot, timestep: float = 0.002, friction: float | None = None, gui: bool = False):
        self.robot = robot
        self.timestep = float(timestep)
        self.client = connect(gui=gui)
        c = self.client
        pb.setGravity(0.0, 0.0, -9.81, physicsClientId=c)
        pb.setTimeStep(self.timestep, physicsClientId=c)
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
        self.friction = mu
        pb.changeDynamics(self.plane, -1, lateralFriction=mu, physicsClientId=c)
        self.foot_links = (self.link_id(0), self.link_id(robot.n_joints))  # PyBullet ids of the two feet
        for link in self.foot_links:
            pb.changeDynamics(self.body, link, lateralFriction=mu, physicsClientId=c)
        self.joints = [self.offset + j for j in range(robot.n_joints)]
        info = pb.getDynamicsInfo(self.body, -1, physicsClientId=c)
        self._base_inertial = _pose(info[3], info[4])  # base link frame -> base CoM frame
        self._base_inertial_inv = inverse_transform(self._base_inertial)
        self._disable_motors()
        self._baseline = pb.saveState(physicsClientId=c)
        self._closed = False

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
            for j, qj, vj in zip(self.joints, q, qd):
                pb.resetJointState(self.body, j, float(qj), float(vj), physicsClientId=c)
            self._disable_motors()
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
        for j, qj, vj in zip(self.joints, q, qd):
            pb.resetJointState(self.body, j, float(qj), float(vj), physicsClientId=c)
        self._disable_motors()

    def step(self, torques) -> None:
        """One physics step with joint torques [N m], clipped to the robot's limits (URDF effort limits
        are not enforced in torque mode). Torque control lasts one step: send it every step."""
        tau = np.clip(np.asarray(torques, dtype=float), -self.robot.torque_limits, self.robot.torque_limits)
        pb.setJointMotorControlArray(self.body, self.joints, pb.TORQUE_CONTROL, forces=tau.tolist(),
                                     physicsClientId=self.client)
        pb.stepSimulation(physicsClientId=self.client)
        self.last_torques = tau

    def close(self) -> None:
        if not self._closed:
            try:
                pb.disconnect(physicsClientId=self.client)
            except pb.error:
                pass
            self._closed = True

    # ------------------------------------------------------------------ accessors
    def joint_state(self):
        """q [rad], qd [rad/s] in the robot's joint order."""
        states = pb.getJointStates(self.body, self.joints, physicsClientId=self.client)
        return np.array([s[0] for s in states]), np.array([s[1] for s in states])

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
