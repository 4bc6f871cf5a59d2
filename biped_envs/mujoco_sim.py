"""One MuJoCo world with one robot: the MuJoCo backend of :class:`biped_envs.simulation.Simulation`,
beside PyBullet's :class:`biped_envs.sim.BulletSim` (``gym.make(..., engine="mujoco")``).

The robot is the MJCF generated from its description (:mod:`reference.robots.mjcf`, the URDF's twin);
this module adds the world around it: the ground, gravity (turned for a slope, as in PyBullet), the
contact model and a light and camera for rendering.

Contact model, and why:

* ``timestep`` is the env's physics step (1 ms by default), at which the PD law is evaluated, as in
  PyBullet; the integrator is semi-implicit Euler (MuJoCo's default): the model has no damping of its
  own to integrate implicitly, the PD is explicit in both engines.
* soft contacts with MuJoCo's default impedance (``solimp`` 0.9 0.95 0.001), a time constant of
  :data:`SOLREF_TIMECONST` = 2 ms — the stiffest the 1 ms step resolves (MuJoCo needs >= 2 steps) — and
  a damping ratio of :data:`SOLREF_DAMPING` = 3, overdamped. A critically damped contact rings after a
  landing: planar7's new stance foot's normal force swings between 40 and 2500 N for 0.3 s after its
  first impact (70 kg, 687 N weight), the feedback sized for a held foot shakes it, and the robot
  falls within 2-5 half steps. Measured on the optimal-gait experts (registered defaults, seeds 0-2,
  20 half steps; walked / 3, speed / the plan's, CoP inside):

  | damping ratio | SPEJBL | Dany Walker | planar7 |
  |---|---|---|---|
  | 1 | 3, 1.00, 100 % | 3, 0.99, 97 % | 0 |
  | 2 | 3, 1.00, 100 % | 3, 0.99, 99 % | 2, 1.02, 100 % |
  | 3 | 3, 1.00, 100 % | 3, 0.99, 98 % | 3, 1.02, 100 % |
  | 4 | | | 0 |
  | 5 | 3, 1.00, 100 % | 3, 1.00, 100 % | 0 |

  planar7 walks in a narrow band only (its expert's feedback against MuJoCo's contact compliance; the
  sim-to-sim table in the README). A time constant of 5 ms (1 ms for the step of 0.5 ms) did not help:
  at damping 1, Dany Walker's speed -4.3 % and CoP inside 95.5 %, -11 % and 93 % at MuJoCo's default
  20 ms.
* an elliptic friction cone (the Coulomb cone of the gaits' friction constraint, Tlalolini eqs 32-33,
  not its pyramid approximation) with ``impratio`` :data:`IMPRATIO` (MuJoCo's remedy for the slip a
  soft cone lets through: a stance foot that creeps is a walking artefact).
* hard joint limits (:data:`JOINT_LIMIT_SOLREF`), as PyBullet's.
* friction: the ground's coefficient is 0 and MuJoCo takes the larger of two geoms' coefficients, so a
  foot slides at its soles' own coefficient — the robot's (``exact``), or its square (``product``, the
  v1 envs' PyBullet combination).

The ZMP is measured as in PyBullet: the normal-force weighted mean of the feet's contact points (MuJoCo's
contact positions, midway in the penetration), from ``mj_contactForce``.

Rendering is MuJoCo's offscreen renderer, headless through EGL (``MUJOCO_GL=egl``, set here unless the
caller chose another backend); where no GL is present, :meth:`MujocoSim.render` raises RenderError
naming ``MUJOCO_GL``, and the PyBullet engine (TinyRenderer, no GL) renders the same env.
"""
from __future__ import annotations

import os

import numpy as np

os.environ.setdefault("MUJOCO_GL", "egl")
import mujoco  # noqa: E402

from reference.robots import Robot  # noqa: E402
from reference.robots.mjcf import quaternion_wxyz  # noqa: E402

from .simulation import SimFrame, Simulation, body_points  # noqa: E402

SOLREF_TIMECONST = 0.002
"""[s] the contacts' time constant (MuJoCo ``solref[0]``). See the module docstring."""
SOLREF_DAMPING = 3.0
"""The contacts' damping ratio (MuJoCo ``solref[1]``): overdamped, see the module docstring."""
SOLIMP = (0.9, 0.95, 0.001)
"""The contacts' impedance (MuJoCo ``solimp``: d0, d_width, width [m]); module docstring."""
JOINT_LIMIT_SOLREF = (0.002, 1.0)
"""The joint limits' (time constant [s], damping ratio): hard, as PyBullet's (MuJoCo's default 0.02 s let
planar7's stance knee, 2 mrad from its limit in the plan, overshoot it by 0.1-0.3 rad; measured)."""
JOINT_LIMIT_SOLIMP = (0.99, 0.999, 0.001)
IMPRATIO = 10.0
"""The ratio of frictional to normal constraint impedance (elliptic cones; module docstring)."""
CONTACT_SINK = 1e-6
"""[m] the robot is placed this much below its planned pose at a reset (as in PyBullet)."""
HEIGHT_BOUND = 0.1
"""[m] a rough ground's heights stay within +-this."""
GROUND_GROUP = 2
"""The ground's geom group (the robot's geoms are in group 0): rays cast for the ground's height see it only."""
GROUND_ONLY = np.array([int(g == GROUND_GROUP) for g in range(6)], dtype=np.uint8)
RESETTING_WARNINGS = (int(mujoco.mjtWarning.mjWARN_BADQACC), int(mujoco.mjtWarning.mjWARN_BADQPOS),
                      int(mujoco.mjtWarning.mjWARN_BADQVEL))
"""The warnings on which MuJoCo resets the simulation to its model's initial state (and carries on)."""


class RenderError(RuntimeError):
    """MuJoCo's offscreen renderer could not make a GL context."""


CONTACT_SLOTS = 8
"""Contacts a foot's contact sensor reports (``world_mjcf(..., contact_sensors=True)``): a box sole on a
plane makes at most 4."""


def world_mjcf(robot: Robot, timestep: float, gravity, terrain=None, contact_sensors: bool = False) -> str:
    """The MJCF text of the world: the robot's generated model with the ground, options and a light.

    ``contact_sensors``: MuJoCo contact sensors that report each foot's ground contacts (up to
    :data:`CONTACT_SLOTS`: count, force in the contact frame, normal first, and position) and, for every
    other link, whether it touches the ground — what a control step reads, in ``sensordata``, where a
    batch of simulations (:mod:`biped_envs.mujoco_batch`) can read it for every robot at once (its
    contacts cannot be). Sensors do not change the dynamics."""
    text = robot.mjcf(bool(robot.planar))
    head, tail = text.split("  <default>", 1)
    options = (f'  <option timestep="{float(timestep)!r}" gravity="{" ".join(repr(float(g)) for g in gravity)}" '
               f'cone="elliptic" impratio="{IMPRATIO!r}"/>\n'
               '  <visual><global offwidth="1280" offheight="960"/><quality shadowsize="0"/></visual>\n')
    assets = ['  <asset>',
              '    <texture name="grid" type="2d" builtin="checker" rgb1="0.82 0.82 0.8" rgb2="0.7 0.7 0.68" '
              'width="256" height="256"/>',
              '    <material name="ground" texture="grid" texrepeat="8 8" texuniform="true"/>']
    impedance = " ".join(repr(float(v)) for v in SOLIMP)
    ground_contact = f'group="{GROUND_GROUP}" condim="3" friction="0 0 0" contype="0" conaffinity="1" ' \
                     f'solref="{SOLREF_TIMECONST!r} {SOLREF_DAMPING!r}" solimp="{impedance}"'
    if terrain is not None and terrain.rough:
        cell = terrain.config.roughness_cell
        half_x, half_y = float(0.5 * cell * (terrain.rows - 1)), float(0.5 * cell * (terrain.columns - 1))
        assets.append(f'    <hfield name="terrain" nrow="{terrain.columns}" ncol="{terrain.rows}" '
                      f'size="{half_x!r} {half_y!r} {2 * HEIGHT_BOUND!r} 0.05"/>')
        centre = [float(v) for v in terrain.origin + np.array([half_x, half_y])]
        ground = (f'    <geom name="ground" type="hfield" hfield="terrain" pos="{centre[0]!r} {centre[1]!r} '
                  f'{-HEIGHT_BOUND!r}" material="ground" {ground_contact}/>')
    else:
        ground = f'    <geom name="ground" type="plane" size="0 0 1" material="ground" {ground_contact}/>'
    assets.append('  </asset>')
    light = '    <light name="sun" pos="0 0 4" dir="0 0.3 -1" directional="true"/>'
    body = tail.replace("  <worldbody>\n", "  <worldbody>\n" + light + "\n" + ground + "\n", 1)
    if contact_sensors:
        body = body.replace("</mujoco>", _contact_sensors(robot, body) + "</mujoco>")
    return head + options + "\n".join(assets) + "\n  <default>" + body


def _contact_sensors(robot: Robot, text: str) -> str:
    """The ``<sensor>`` block of :func:`world_mjcf`'s contact sensors: the feet first (right, left), then
    one per other link, in the description's link order."""
    import re

    names = re.findall(r'<body name="([^"]+)"', text)[:robot.n_links]  # the links, in the description's order
    feet = (names[0], names[-1])
    rows = [f'    <contact name="ground_{name}" body1="{name}" geom2="ground" num="{CONTACT_SLOTS}" '
            'data="found force pos" reduce="none"/>' for name in feet]
    rows += [f'    <contact name="touch_{name}" body1="{name}" geom2="ground" data="found"/>'
             for name in names[1:-1]]
    return "  <sensor>\n" + "\n".join(rows) + "\n  </sensor>\n"


class MujocoSim(Simulation):
    """A robot on a ground in MuJoCo (the module docstring gives the world and its contact model).

    Args:
        robot: the description (its generated MJCF is loaded with its own inertias).
        timestep: physics step [s].
        friction: Coulomb coefficient of the soles on the ground (the robot's, from its paper).
        friction_combination: ``"exact"``: the soles slide at ``friction``; ``"product"``: at friction^2
            (the v1 envs' PyBullet combination).
        terrain: a :class:`biped_envs.terrain.Terrain` (default: flat ground, vertical gravity).
        contact_sensors: the model carries :func:`world_mjcf`'s contact sensors (for a batch's template).
    """

    def __init__(self, robot: Robot, timestep: float = 0.001, friction: float | None = None,
                 friction_combination: str = "exact", terrain=None, contact_sensors: bool = False):
        if friction_combination not in ("exact", "product"):
            raise ValueError(f"friction_combination must be 'exact' or 'product', got {friction_combination!r}")
        self.robot, self.timestep, self.terrain = robot, float(timestep), terrain
        self.gravity = np.array([0.0, 0.0, -9.81]) if terrain is None else np.array(terrain.gravity, dtype=float)
        self.model = mujoco.MjModel.from_xml_string(world_mjcf(robot, self.timestep, self.gravity, terrain,
                                                               contact_sensors))
        self.data = mujoco.MjData(self.model)
        m = self.model
        self.planar = bool(robot.planar)
        self.root_qpos, self.root_dofs = (3, 3) if self.planar else (7, 6)
        n = robot.n_joints
        self._joint_qpos = slice(self.root_qpos, self.root_qpos + n)
        self._joint_dofs = slice(self.root_dofs, self.root_dofs + n)
        self.bodies = np.arange(1, robot.n_links + 1)
        """MuJoCo body ids of the robot's links, the description's order (0 is the world)."""
        self.torso_body = int(self.bodies[robot.torso_link])
        self.foot_bodies = (int(self.bodies[0]), int(self.bodies[-1]))
        self.ground_geom = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "ground")
        self._foot_geoms = np.flatnonzero(np.isin(m.geom_bodyid, self.foot_bodies))
        mu = robot.friction_coefficient if friction is None else float(friction)
        self.friction = mu * mu if friction_combination == "product" else mu
        self.friction_combination = friction_combination
        m.geom_friction[self._foot_geoms, 0] = self.friction
        hinges = m.jnt_type == mujoco.mjtJoint.mjJNT_HINGE
        limited = np.flatnonzero(hinges & (m.jnt_limited == 1))
        m.jnt_solref[limited] = JOINT_LIMIT_SOLREF
        m.jnt_solimp[limited, :3] = JOINT_LIMIT_SOLIMP
        self._nominal = (m.body_mass.copy(), m.body_inertia.copy(), m.body_ipos.copy())
        self.torque_limits = np.asarray(robot.torque_limits, dtype=float)
        self._negative_torque_limits = -self.torque_limits
        self._constants_stale = False
        self._pushing = False
        mujoco.mj_setConst(m, self.data)
        points = body_points(robot)
        self._hip_in_torso = np.asarray(points.hip_in_torso)
        self._up_in_torso = np.asarray(points.up_in_torso)
        self._sole_corners = [np.asarray(c).tolist() for c in points.sole_corners]
        self._velocity = np.zeros(6)
        self._state = np.zeros(2 * n)
        d = self.data
        self._q_view, self._qd_view, self._ctrl_view = d.qpos[self._joint_qpos], d.qvel[self._joint_dofs], d.ctrl
        self._geom_body = m.geom_bodyid.tolist()
        self._scratch = np.zeros(n)
        self._fresh = True
        """The data's kinematics and contact forces are those of the current state (after a reset)."""
        self._force = np.zeros(6)
        self._renderer = None
        self._closed = False
        self._warnings_seen = 0
        mujoco.mj_forward(m, self.data)

    # ------------------------------------------------------------------ lifecycle
    def reset(self, q, qd, root_pose, root_velocity=None) -> None:
        """The initial state restored (``mj_resetData``: time, velocities, warm starts, applied forces),
        then the robot placed: joints q, qd and the world pose (4, 4) of the root link (the right foot),
        optionally its twist (v of the link origin [m/s], w [rad/s])."""
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        self._pushing = False
        self._place(root_pose, None if root_velocity is None else root_velocity, d.qpos, d.qvel)
        d.qpos[self._joint_qpos] = q
        d.qvel[self._joint_dofs] = qd
        mujoco.mj_forward(m, d)
        self._fresh = True
        self._warnings_seen, self.engine_reset = self._resetting_warnings(), False

    def _place(self, root_pose, root_velocity, qpos, qvel) -> None:
        """Write the root's coordinates of a world pose (4, 4) of the root link (sunk by CONTACT_SINK) and
        of its twist (6,) (or None: at rest) into ``qpos``, ``qvel`` (a robot's rows)."""
        T = np.array(root_pose, dtype=float)
        T[2, 3] -= CONTACT_SINK
        twist = np.zeros(6) if root_velocity is None else np.asarray(root_velocity, dtype=float)
        if self.planar:
            M = T[:3, :3] @ np.asarray(self.robot.world_from_base).T  # Ry(pitch)
            qpos[:3] = T[0, 3], T[2, 3], np.arctan2(M[0, 2], M[0, 0])
            qvel[:3] = twist[0], twist[2], twist[4]
        else:
            qpos[:3] = T[:3, 3]
            qpos[3:7] = quaternion_wxyz(T[:3, :3])
            qvel[:3] = twist[:3]  # a free joint: the origin's velocity in the world, w in the body's axes
            qvel[3:6] = T[:3, :3].T @ twist[3:]

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        self._closed = True

    @property
    def closed(self) -> bool:
        return self._closed

    # ------------------------------------------------------------------ stepping
    def _before_step(self, external) -> None:
        if self._constants_stale:
            self._refresh_constants()
        if external is not None and (external[0] or external[1] or external[2]):
            self.data.xfrc_applied[self.torso_body, :3] = external  # at the torso's centre of mass
            self._pushing = True
        elif self._pushing:  # MuJoCo keeps applied forces until changed: a push lasts its steps only
            self.data.xfrc_applied[self.torso_body, :3] = 0.0
            self._pushing = False

    def step(self, torques, external=None) -> np.ndarray:
        """One physics step with joint torques [N m] clipped to the limits (and a world force [N] (3,) on
        the torso's centre of mass, if ``external``); returns the torques applied."""
        tau = np.minimum(np.maximum(torques, self._negative_torque_limits), self.torque_limits)
        self._before_step(external)
        self.data.ctrl[:] = tau
        mujoco.mj_step(self.model, self.data)
        self._fresh = False
        return tau

    def step_pd(self, bias, gains, external=None) -> np.ndarray:
        """len(bias) physics steps of tau_k = clip(bias_k - [Kp | Kd] [q; qd]) evaluated at every step
        (``gains`` (n, 2n) or one per step (k, n, 2n)), ``external`` (k, 3) world forces [N] on the torso's
        centre of mass (or None); returns the applied torques (k, n)."""
        m, d = self.model, self.data
        low, high = self._negative_torque_limits, self.torque_limits
        n = self.robot.n_joints
        single = np.ndim(gains) == 2
        taus = np.empty(np.shape(bias))
        x, scratch = self._state, self._scratch  # [q; qd] and the torque, refilled at every substep
        q_now, qd_now, ctrl = self._q_view, self._qd_view, self._ctrl_view  # views into the data
        for k, b in enumerate(bias):
            if external is not None or self._pushing or self._constants_stale:
                self._before_step(None if external is None else external[k])
            x[:n] = q_now
            x[n:] = qd_now
            np.matmul(gains if single else gains[k], x, out=scratch)
            np.subtract(b, scratch, out=scratch)
            np.minimum(scratch, high, out=scratch)
            np.maximum(scratch, low, out=ctrl)
            taus[k] = ctrl
            mujoco.mj_step(m, d)
        self._fresh = False
        return taus

    # ------------------------------------------------------------------ randomised dynamics
    def _refresh_constants(self) -> None:
        """``mj_setConst`` after the inertias changed (its constraint scalings depend on them); it
        computes at qpos0 in the data, so the state is kept around it."""
        m, d = self.model, self.data
        saved = (d.time, d.qpos.copy(), d.qvel.copy(), d.qacc_warmstart.copy(), d.ctrl.copy())
        mujoco.mj_setConst(m, d)
        d.time, d.qpos[:], d.qvel[:], d.qacc_warmstart[:], d.ctrl[:] = saved
        mujoco.mj_forward(m, d)
        self._constants_stale = False

    def set_mass_scales(self, scales) -> None:
        """Each link's mass and inertia (same density) = nominal x ``scales`` (n_links,)."""
        scales = np.asarray(scales, dtype=float)
        mass, inertia, _ = self._nominal
        self.model.body_mass[self.bodies] = mass[self.bodies] * scales
        self.model.body_inertia[self.bodies] = inertia[self.bodies] * scales[:, None]
        self._constants_stale = True

    def set_com_offsets(self, offsets) -> None:
        """Each link's centre of mass moved by ``offsets`` (n_links, 3) [m] in its frame (MuJoCo moves the
        inertial frame itself: the offset's inertia is exact, unlike PyBullet's weight couple)."""
        self.model.body_ipos[self.bodies] = self._nominal[2][self.bodies] + np.asarray(offsets, dtype=float)
        self._constants_stale = True

    def set_friction_scale(self, scale: float) -> None:
        """The soles' friction coefficient = nominal x ``scale``."""
        self.model.geom_friction[self._foot_geoms, 0] = self.friction * float(scale)

    def set_torque_limit_scales(self, scales) -> None:
        """The torque limits the joints are clipped to = the robot's x ``scales`` (n,)."""
        self.torque_limits = np.asarray(self.robot.torque_limits, dtype=float) * np.asarray(scales, dtype=float)
        self._negative_torque_limits = -self.torque_limits

    def total_mass(self) -> float:
        """The simulated robot's mass [kg]."""
        return float(self.model.body_mass[self.bodies].sum())

    # ------------------------------------------------------------------ the ground
    def set_ground_heights(self, heights) -> None:
        """The heightfield's heights [m] (rows * columns, x index fastest), within +-HEIGHT_BOUND."""
        heights = np.asarray(heights, dtype=float)
        if np.abs(heights).max() > HEIGHT_BOUND:
            raise ValueError(f"ground heights must stay within +-{HEIGHT_BOUND} m, got {np.abs(heights).max()}")
        # the field's elevation spans [0, 2 HEIGHT_BOUND] from its geom at z = -HEIGHT_BOUND
        self.model.hfield_data[:] = (heights + HEIGHT_BOUND) / (2 * HEIGHT_BOUND)
        if self._renderer is not None:
            mujoco.mjr_uploadHField(self.model, self._renderer._mjr_context, 0)

    def ground_height(self, x: float, y: float) -> float:
        """The ground's height [m] at (x, y) (0 on a flat ground or a slope, in the ground frame)."""
        if self.terrain is None or not self.terrain.rough:
            return 0.0
        geom = np.zeros(1, dtype=np.int32)
        distance = mujoco.mj_ray(self.model, self.data, np.array([x, y, 1.0]), np.array([0.0, 0.0, -1.0]),
                                 GROUND_ONLY, 1, -1, geom)
        return 1.0 - distance if geom[0] == self.ground_geom else 0.0

    # ------------------------------------------------------------------ what a control step reads
    def _contacts(self):
        """(feet's normal forces [N], CoP (x, y) or None, whether another link touches the ground) of the
        data's contacts, in plain float arithmetic (every control step reads them). With an elliptic cone
        a contact's first constraint row is its normal force."""
        d = self.data
        forces, total, x, y, other = [0.0, 0.0], 0.0, 0.0, 0.0, False
        if d.ncon == 0:
            return forces, None, other
        contact, ground, body_of = d.contact, self.ground_geom, self._geom_body
        right, left = self.foot_bodies
        efc = d.efc_force
        for g1, g2, address, (px, py, _) in zip(contact.geom1.tolist(), contact.geom2.tolist(),
                                                 contact.efc_address.tolist(), contact.pos.tolist()):
            if g1 != ground and g2 != ground:
                continue
            body = body_of[g2 if g1 == ground else g1]
            if body != right and body != left:
                other = True
                continue
            if address < 0:  # not in the solve (beyond the margin)
                continue
            f = float(efc[address])
            forces[0 if body == right else 1] += f
            if f > 0:
                total += f
                x += f * px
                y += f * py
        return forces, (np.array([x / total, y / total]) if total > 0 else None), other

    def _resetting_warnings(self) -> int:
        """How many times MuJoCo has warned of a state it resets on (:data:`RESETTING_WARNINGS`)."""
        warning = self.data.warning
        return sum(warning[w].number for w in RESETTING_WARNINGS)

    def read(self) -> SimFrame:
        """Everything a control step reads: poses and velocities at the current state, and the ground
        contacts and their forces of the last physics step (as PyBullet reports them; after a reset, of
        the reset's state). Only the kinematics are recomputed — the next step's ``mj_step`` does the
        rest anyway. Sets :attr:`engine_reset` (MuJoCo reset the simulation since the last read)."""
        warnings = self._resetting_warnings()
        self.engine_reset, self._warnings_seen = warnings > self._warnings_seen, warnings
        m, d = self.model, self.data
        if self._constants_stale:
            self._refresh_constants()
        self._update_kinematics()
        b, velocity = self.torso_body, self._velocity
        R = d.xmat[b].reshape(3, 3)
        mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_XBODY, b, velocity, 0)  # (w, v) at the origin
        wx, wy, wz, vx, vy, vz = velocity.tolist()
        rx, ry, rz = (R @ self._hip_in_torso).tolist()
        px, py, pz = d.xpos[b].tolist()
        hip = (px + rx, py + ry, pz + rz)
        hip_velocity = (vx + wy * rz - wz * ry, vy + wz * rx - wx * rz, vz + wx * ry - wy * rx)
        root = self.foot_bodies[0]
        mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_XBODY, root, velocity, 0)
        wx2, wy2, wz2, vx2, vy2, vz2 = velocity.tolist()
        cx, cy, cz = (d.xipos[root] - d.xpos[root]).tolist()
        # the root's centre-of-mass velocity, as PyBullet reports a link's
        base_velocity = (vx2 + wy2 * cz - wz2 * cy, vy2 + wz2 * cx - wx2 * cz, vz2 + wx2 * cy - wy2 * cx)
        forces, cop, other = self._contacts()
        w, x, y, z = d.xquat[b].tolist()
        right, left = self.foot_bodies
        w_r, x_r, y_r, z_r = d.xquat[right].tolist()
        w_l, x_l, y_l, z_l = d.xquat[left].tolist()
        feet = ((tuple(d.xpos[right].tolist()), (x_r, y_r, z_r, w_r)),
                (tuple(d.xpos[left].tolist()), (x_l, y_l, z_l, w_l)))
        return SimFrame(d.qpos[self._joint_qpos].copy(), d.qvel[self._joint_dofs].copy(), (x, y, z, w),
                        (wx, wy, wz), hip, hip_velocity, tuple((R @ self._up_in_torso).tolist()),
                        base_velocity, forces, cop, other, feet, self._sole_corners)

    def _update_kinematics(self) -> None:
        """Body poses, centres of mass and velocities at the current state (no collision, no solve: the
        contacts and their forces stay the last step's)."""
        if not self._fresh:
            m, d = self.model, self.data
            mujoco.mj_kinematics(m, d)
            mujoco.mj_comPos(m, d)
            mujoco.mj_comVel(m, d)
            self._fresh = True

    def hip_centre(self) -> np.ndarray:
        """World position of the hip centre [m] (3,), at the last computed kinematics."""
        b = self.torso_body
        return self.data.xpos[b] + self.data.xmat[b].reshape(3, 3) @ self._hip_in_torso

    def link_pose(self, j: int) -> np.ndarray:
        """World pose (4, 4) of the robot's link j (its description frame R_j), at the last kinematics."""
        b = int(self.bodies[j])
        T = np.eye(4)
        T[:3, :3] = self.data.xmat[b].reshape(3, 3)
        T[:3, 3] = self.data.xpos[b]
        return T

    def foot_pose(self, foot: int) -> np.ndarray:
        """World pose (4, 4) of the right (0) or left (1) foot's link frame, at the last kinematics."""
        return self.link_pose(0 if foot == 0 else self.robot.n_links - 1)

    def render(self, width: int, height: int, target, distance: float, yaw: float = 60.0,
               pitch: float = -15.0) -> np.ndarray:
        """MuJoCo's offscreen renderer (headless through EGL); the camera as PyBullet's (yaw about the
        vertical from the +y axis, pitch up)."""
        if self._renderer is None or self._renderer.width != width or self._renderer.height != height:
            if self._renderer is not None:
                self._renderer.close()
            try:
                self._renderer = mujoco.Renderer(self.model, height, width)
            except Exception as error:  # no GL context (EGL or OSMesa absent)
                chosen = os.environ.get("MUJOCO_GL")
                raise RenderError(f"MuJoCo's offscreen renderer needs OpenGL (MUJOCO_GL={chosen!r}, read when "
                                  f"mujoco was first imported: set it to 'egl' before that; {error}); or render "
                                  "with engine='pybullet'") from error
        camera = mujoco.MjvCamera()
        camera.lookat[:] = target
        camera.distance = float(distance)
        camera.azimuth = float(yaw) - 90.0  # PyBullet's yaw 0 looks along +y; MuJoCo's azimuth 0 along +x
        camera.elevation = float(pitch)
        self._renderer.update_scene(self.data, camera)
        return self._renderer.render().copy()
