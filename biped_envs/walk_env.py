"""Gymnasium environments in which a biped tracks a planner's reference gait in PyBullet."""
from __future__ import annotations

from dataclasses import dataclass, fields

import gymnasium as gym
import numpy as np
import pybullet as pb
from gymnasium import spaces

from reference.dynamics import mass_matrix
from reference.gait import ReferenceGait
from reference.kinematics import crouch
from reference.robots import get_robot
from reference.spatial import quaternion_xyzw_from_matrix

from .contact import contact_cop, support_polygon, zmp_margin
from .gaits import reference_gait, solved_gait
from .sim import BipedSim


@dataclass
class RewardWeights:
    """Weights of the named reward terms (each a ``gym.make`` keyword of the same name)."""

    tracking_joint_position: float = 0.5
    """reward_tracking_joint_position = exp(-scale ||q - q_ref||^2 / n), DeepMimic-style."""
    tracking_joint_velocity: float = 0.1
    """exp(-scale ||qd - qd_ref||^2 / n)."""
    tracking_torso: float = 0.2
    """exp(-scale (hip-height error^2 / l^2 + tilt^2)), l the leg length, tilt the angle between the
    torso's upright axis and the reference torso's."""
    progress: float = 0.3
    """exp(-((v - v_ref) / v_ref)^2): the hip centre's forward speed v against the reference's mean
    speed (rushing forward earns no more than standing still)."""
    alive: float = 0.2
    """Per control step while the episode goes on."""
    zmp_margin: float = 0.1
    """Signed distance of the measured ZMP to the support polygon's edge / sole length (-1 airborne)."""
    torque: float = 0.05
    """cost: mean_i (tau_i / tau_max,i)^2 over the step's physics substeps (the per-step form of J_r)."""


TRACKING_SCALES = {"q": 5.0, "qd": 0.1, "torso": 10.0}
"""Kernel scales of the tracking terms (1/rad^2, s^2/rad^2, 1)."""


class BipedWalkEnv(gym.Env):
    """A biped tracks a reference gait in PyBullet.

    ## Action
    ``Box(-1, 1, (n,))``, one entry per joint in ``robot.joint_names`` order, scaled by ``control``:

    | control | joint torque |
    |---|---|
    | ``"torque"`` | a * tau_max |
    | ``"pd"`` | PD towards q_des = mid-range + a * half-range of the joint limits |
    | ``"residual"`` | PD towards the reference q_ref(t) + a * ``residual_scale`` [rad], with qd_ref, plus the
    planned torques when ``feedforward`` (the planner's inverse dynamics, stance foot flat) |

    PD gains are per joint, from the robot's inertia (kp = D_jj w^2, kd = 2 zeta D_jj w), recomputed
    every physics substep; torques are clipped to the robot's limits.

    ## Observation (float32)

    | entries | quantity | unit |
    |---|---|---|
    | n | joint positions q | rad |
    | n | joint velocities qd | rad/s |
    | 4 | torso orientation, quaternion (x, y, z, w), w >= 0 | 1 |
    | 3 | torso angular velocity (world axes) | rad/s |
    | 1 | hip-centre height | m |
    | 3 | hip-centre linear velocity (world) | m/s |
    | 2 | normal ground force on the right, left foot / (m g) | 1 |
    | 2 | gait phase (sin, cos) | 1 |
    | n | reference q at the next control step | rad |
    | n | reference qd at the next control step | rad/s |

    ## Rewards
    The weighted terms of :class:`RewardWeights`, in ``info["reward_terms"]``; the reward is exactly
    their sum (costs enter with a minus sign).

    Every entry has finite bounds in ``observation_space`` (joint speeds: 10x their limits); a value
    beyond them, or a non-finite one, ends the episode as diverged and is clipped into the space.

    ## Episode end
    ``terminated`` when the robot falls (hip height below ``fall_height`` x its reference, or torso
    tilt — the angle between its upright axis and the reference torso's — above ``fall_tilt``), a non-foot link touches the ground, or the simulation diverges
    (non-finite state, joint speed above 10x its limit, base speed above 10 m/s): ``info["fall"]``,
    ``info["ground_contact"]``, ``info["diverged"]`` say which. Truncation by ``TimeLimit``.

    ## Arguments
    ``robot`` (name), ``planner`` ("optimal" or a :class:`~reference.gait.ReferenceGait`), the planner
    parameters ``step_duration`` [s] and ``speed`` [m/s] (None: the shipped gait; otherwise the planner
    solves at construction, 3-30 s, cached per process), ``control``,
    ``sim_timestep`` [s], ``frame_skip`` (physics steps per action), ``reset_noise_scale`` (uniform joint
    noise [rad] and rate noise [rad/s] x this), ``reference_state_init`` (start at a random phase of the
    reference), ``residual_scale`` [rad], ``pd_frequency`` [rad/s], ``pd_damping``, ``fall_height``,
    ``fall_tilt`` [rad], ``feedforward`` (add the planned torques in residual control), every
    :class:`RewardWeights` field, ``render_mode`` ("rgb_array", "human").

    ## Version history
    * v0: first version.
    """

    metadata = {"render_modes": ["rgb_array", "human"], "render_fps": 50}

    def __init__(self, robot: str = "spejbl", planner="optimal", control: str = "residual",
                 step_duration: float | None = None, speed: float | None = None,
                 sim_timestep: float = 0.001, frame_skip: int = 10, reset_noise_scale: float = 0.01,
                 reference_state_init: bool = True, residual_scale: float = 0.3, pd_frequency: float = 30.0,
                 pd_damping: float = 1.0, fall_height: float = 0.6, fall_tilt: float = 0.8,
                 feedforward: bool = False,
                 render_mode: str | None = None, width: int = 320, height: int = 240, **reward_weights):
        self._init_kwargs = dict(robot=robot, planner=planner, control=control, step_duration=step_duration,
                                 speed=speed, sim_timestep=sim_timestep,
                                 frame_skip=frame_skip, reset_noise_scale=reset_noise_scale,
                                 reference_state_init=reference_state_init, residual_scale=residual_scale,
                                 pd_frequency=pd_frequency, pd_damping=pd_damping, fall_height=fall_height,
                                 fall_tilt=fall_tilt, feedforward=feedforward, render_mode=render_mode,
                                 width=width, height=height,
                                 **reward_weights)
        if control not in ("torque", "pd", "residual"):
            raise ValueError(f"control must be 'torque', 'pd' or 'residual', got {control!r}")
        if render_mode not in (None, "rgb_array", "human"):
            raise ValueError(f"render_mode must be None, 'rgb_array' or 'human', got {render_mode!r}")
        if not (np.isfinite(sim_timestep) and 0 < sim_timestep <= 0.02):
            raise ValueError(f"sim_timestep must be in (0, 0.02] s, got {sim_timestep!r}")
        if int(frame_skip) != frame_skip or frame_skip < 1:
            raise ValueError(f"frame_skip must be a positive integer, got {frame_skip!r}")
        names = {f.name for f in fields(RewardWeights)}
        unknown = set(reward_weights) - names
        if unknown:
            raise ValueError(f"unknown keyword(s) {sorted(unknown)}; reward weights are {sorted(names)}")
        self.weights = RewardWeights(**reward_weights)
        self.robot = get_robot(robot)
        if isinstance(planner, ReferenceGait):
            if planner.robot.name != self.robot.name:
                raise ValueError(f"planner gait is for {planner.robot.name!r}, not {self.robot.name!r}")
            if step_duration is not None or speed is not None:
                raise ValueError("step_duration and speed are planner parameters: give them with a planner name")
            self.gait = planner
        elif step_duration is None and speed is None:
            self.gait = reference_gait(self.robot.name, planner)
        else:
            self.gait = solved_gait(self.robot.name, planner, step_duration, speed)
        self.control, self.frame_skip = control, int(frame_skip)
        self.reset_noise_scale, self.reference_state_init = float(reset_noise_scale), bool(reference_state_init)
        self.residual_scale = float(residual_scale)
        self.fall_height, self.fall_tilt = float(fall_height), float(fall_tilt)
        self.feedforward = bool(feedforward)
        self.render_mode, self.width, self.height = render_mode, int(width), int(height)
        self.dt = sim_timestep * self.frame_skip
        self.sim = BipedSim(self.robot, sim_timestep, gui=(render_mode == "human"))
        self._nonfinite = False
        n = self.robot.n_joints
        self.action_space = spaces.Box(-1.0, 1.0, (n,), np.float32)
        self.obs_dim = 4 * n + 15
        r = self.robot
        vmax = 10 * r.velocity_limits  # the divergence threshold
        high = np.concatenate([np.full(n, 2 * np.pi), vmax, np.ones(4), np.full(3, 100.0), [10.0],
                               np.full(3, 20.0), np.full(2, 50.0), np.ones(2), np.full(n, 2 * np.pi), vmax])
        low = -high
        low[2 * n + 7] = -10.0
        low[2 * n + 11:2 * n + 13] = 0.0  # foot forces are non-negative
        self._obs_low, self._obs_high = low.astype(np.float32), high.astype(np.float32)
        self.observation_space = spaces.Box(self._obs_low, self._obs_high, (self.obs_dim,), np.float32)
        self._gains(pd_frequency, pd_damping, sim_timestep)
        self._leg = float(np.linalg.norm(self.robot.forward_kinematics(np.zeros(n))[self.robot.torso_link, :3, 3]))
        # the torso's upright axis in its own frame: x0 (vertical) in the standing pose
        R0 = self.robot.forward_kinematics(np.zeros(n))[self.robot.torso_link, :3, :3]
        self._torso_up = R0.T @ np.array([1.0, 0.0, 0.0])
        # the reference hip height over one cycle, tabulated every physics step (it is periodic)
        self._hip_table_t = np.linspace(0.0, self.gait.period, int(np.ceil(self.gait.period / sim_timestep)) + 1)
        table = [_reference_torso(self, t, self.gait.sample(np.array([t]))[0][0]) for t in self._hip_table_t]
        self._hip_table_z = np.array([hip[2] for hip, _ in table])
        self._up_table = np.array([up for _, up in table])  # the reference torso's upright axis (world)
        self.t = 0.0

    # ------------------------------------------------------------------ control
    def _gains(self, frequency, damping, dt):
        robot = self.robot
        q = crouch(robot, 0.4)
        D = mass_matrix(robot, np.stack([q, robot.leg_exchange @ q]))[:, 6:, 6:]
        inertia = np.diagonal(D, axis1=1, axis2=2).max(axis=0)
        # explicit PD is stable while kd dt / inertia stays well below 2: cap the frequency per joint
        w = np.minimum(frequency, 0.5 / (2 * damping * dt))
        self.kp = inertia * w ** 2
        self.kd = 2 * damping * inertia * w

    def _torque(self, action, q, qd, q_ref, qd_ref):
        robot = self.robot
        if self.control == "torque":
            return action * robot.torque_limits
        if self.control == "pd":
            mid = 0.5 * (robot.upper_limits + robot.lower_limits)
            half = 0.5 * (robot.upper_limits - robot.lower_limits)
            return self.kp * (mid + action * half - q) - self.kd * qd
        return self.kp * (q_ref + self.residual_scale * action - q) + self.kd * (qd_ref - qd)

    # ------------------------------------------------------------------ gym API
    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        gait = self.gait
        t0 = float(self.np_random.uniform(0.0, gait.period)) if self.reference_state_init else 0.0
        q, qd, _ = (a[0] for a in gait.sample(np.array([t0])))
        noise = self.reset_noise_scale
        q = np.clip(q + self.np_random.uniform(-noise, noise, q.shape), self.robot.lower_limits, self.robot.upper_limits)
        qd = qd + self.np_random.uniform(-noise, noise, qd.shape)
        eps = 1e-5
        poses = gait.root_pose(np.array([t0, t0 + eps]))
        twist = np.concatenate([(poses[1, :3, 3] - poses[0, :3, 3]) / eps, _angular_rate(poses[0], poses[1], eps)])
        self.sim.reset(q, qd, poses[0], twist)
        self.t = t0
        self._reference_now, self._reference_next = None, None
        obs = self._observation()
        self._x_prev = self._frame["hip"][0]
        return obs, {"time": self.t}

    def step(self, action):
        action = np.asarray(action, dtype=float)
        if action.shape != self.action_space.shape:
            raise ValueError(f"action must have shape {self.action_space.shape}, got {action.shape}")
        if not np.all(np.isfinite(action)):
            raise ValueError(f"action must be finite, got {action}")
        action = np.clip(action, -1.0, 1.0)
        torque_cost = 0.0
        # the reference at every substep, at the end of the step and one control step later, in one call
        times = self.t + self.sim.timestep * np.arange(self.frame_skip)
        times = np.concatenate([times, [self.t + self.dt, self.t + 2 * self.dt]])
        q_refs, qd_refs, _ = self.gait.sample(times)
        limits = self.robot.torque_limits
        feedforward = None
        if self.feedforward and self.control == "residual":
            feedforward = self.gait.torques(times[:self.frame_skip])
        for k in range(self.frame_skip):
            q, qd = self.sim.joint_state()
            tau = self._torque(action, q, qd, q_refs[k], qd_refs[k])
            if feedforward is not None:
                tau = tau + feedforward[k]
            tau = np.clip(tau, -limits, limits)
            self.sim.step(tau)
            torque_cost += float(np.mean((tau / limits) ** 2)) / self.frame_skip
        self.t += self.dt
        self._reference_now = (q_refs[-2], qd_refs[-2])
        self._reference_next = (q_refs[-1], qd_refs[-1])
        obs = self._observation()
        info = self._status()
        terms = self._reward_terms(info, torque_cost)
        reward = float(sum(terms.values()))
        terminated = bool(info["fall"] or info["ground_contact"] or info["diverged"])
        info.update(reward_terms=terms, time=self.t)
        if self.render_mode == "human":
            self.render()
        return obs, reward, terminated, False, info

    # ------------------------------------------------------------------ task
    def contact_zmp(self):
        """Read the simulation now: (measured CoP (x, y) [m] or None, support polygon (k, 2) or None,
        signed margin [m] or None) — the ZMP from the contact forces over the feet."""
        self._read_frame()
        info = self._status()
        return info["zmp"], info["support_polygon"], info["zmp_margin"]

    def reference_hip_height(self, t) -> float:
        """Height of the reference's hip centre at time t [m] (from the table made at construction)."""
        return float(np.interp(np.mod(t, self.gait.period), self._hip_table_t, self._hip_table_z))

    def reference_torso_up(self, t) -> np.ndarray:
        """The reference torso's upright axis in the world at time t (unit vector)."""
        tt = np.mod(t, self.gait.period)
        up = np.array([np.interp(tt, self._hip_table_t, self._up_table[:, i]) for i in range(3)])
        return up / np.linalg.norm(up)

    def _read_frame(self):
        """Everything this step reads from the simulation, read once: joint state, torso frame and
        velocity, hip centre, contacts and the normal force on each foot."""
        sim = self.sim
        k = self.robot.torso_link
        torso, other = sim.link_pose(sim.link_id(k)), sim.link_pose(sim.link_id(k + 1))
        q, qd = sim.joint_state()
        contacts = sim.contacts()
        forces = sim.foot_forces(contacts)
        self._frame = {"torso": torso, "hip": 0.5 * (torso[:3, 3] + other[:3, 3]), "q": q, "qd": qd,
                       "contacts": contacts, "foot_forces": forces, "torso_velocity": sim.torso_velocity()}

    def _observation(self) -> np.ndarray:
        self._read_frame()
        q, qd = self._frame["q"], self._frame["qd"]
        T = self._frame["torso"]
        quat = quaternion_xyzw_from_matrix(T[:3, :3])
        quat = quat if quat[3] >= 0 else -quat
        v_hip, w = self._frame["torso_velocity"]
        hip = self._frame["hip"]
        forces = self._frame["foot_forces"] / (self.robot.total_mass * 9.81)
        phase = 2 * np.pi * self.gait.phase(np.array(self.t + self.dt))
        if getattr(self, "_reference_next", None) is None:
            q_ref, qd_ref, _ = (a[0] for a in self.gait.sample(np.array([self.t + self.dt])))
        else:
            q_ref, qd_ref = self._reference_next
        obs = np.concatenate([q, qd, quat, w, [hip[2]], v_hip, forces, [np.sin(phase), np.cos(phase)], q_ref, qd_ref])
        obs = obs.astype(np.float32)
        # a non-finite or out-of-bounds value means the simulation diverged: the episode ends (see
        # _status) and the observation is brought back inside its space
        self._nonfinite = bool(not np.all(np.isfinite(obs)) or np.any(obs < self._obs_low)
                               or np.any(obs > self._obs_high))
        if self._nonfinite:
            obs = np.clip(np.nan_to_num(obs, nan=0.0), self._obs_low, self._obs_high)
        return obs

    def _status(self) -> dict:
        sim, robot = self.sim, self.robot
        q, qd = self._frame["q"], self._frame["qd"]
        contacts = self._frame["contacts"]
        feet = sim.foot_links
        ground_contact = any(link not in feet for link, _, _ in contacts)
        forces = self._frame["foot_forces"]
        down = forces > 0
        polygon = support_polygon([sim.sole_corners_world(i) if down[i] else None for i in (0, 1)], down)
        cop = contact_cop(contacts, feet)
        margin = zmp_margin(cop, polygon) if cop is not None and polygon is not None and len(polygon) >= 3 else None
        hip = self._frame["hip"]
        q_ref = self._reference_now[0] if getattr(self, "_reference_now", None) is not None else \
            self.gait.sample(np.array([self.t]))[0][0]
        ref_height = self.reference_hip_height(self.t)
        T = self._frame["torso"]
        # tilt: the angle of the torso's upright axis from the reference torso's (a yaw is no tilt)
        up = T[:3, :3] @ self._torso_up
        tilt = float(np.arccos(np.clip(up @ self.reference_torso_up(self.t), -1.0, 1.0)))
        v_base, _ = sim.link_velocity(sim.link_id(0))
        diverged = bool(self._nonfinite or np.any(np.abs(qd) > 10 * robot.velocity_limits)
                        or np.linalg.norm(v_base) > 10.0 or not np.all(np.isfinite(q)))
        fall = bool(hip[2] < self.fall_height * ref_height or tilt > self.fall_tilt)
        return {"fall": fall, "ground_contact": bool(ground_contact), "diverged": diverged, "zmp": cop,
                "support_polygon": polygon, "zmp_margin": margin, "hip_centre": hip, "reference_hip_height": ref_height,
                "q_error": float(np.sqrt(np.mean((q - q_ref) ** 2))), "foot_forces": forces, "torso_tilt": tilt}

    def _reward_terms(self, info, torque_cost) -> dict:
        w = self.weights
        robot, n = self.robot, self.robot.n_joints
        q, qd = self._frame["q"], self._frame["qd"]
        q_ref, qd_ref = self._reference_now
        e_q = float(np.sum((q - q_ref) ** 2) / n)
        e_qd = float(np.sum((qd - qd_ref) ** 2) / n)
        hip = info["hip_centre"]
        e_torso = float(((hip[2] - info["reference_hip_height"]) / self._leg) ** 2 + info["torso_tilt"] ** 2)
        x = hip[0]
        speed = (x - self._x_prev) / self.dt
        self._x_prev = x
        margin = -1.0 if info["zmp_margin"] is None else info["zmp_margin"] / robot.foot_length
        v_ref = max(self.gait.speed, 1e-6)
        return {
            "reward_tracking_joint_position": w.tracking_joint_position * float(np.exp(-TRACKING_SCALES["q"] * e_q)),
            "reward_tracking_joint_velocity": w.tracking_joint_velocity * float(np.exp(-TRACKING_SCALES["qd"] * e_qd)),
            "reward_tracking_torso": w.tracking_torso * float(np.exp(-TRACKING_SCALES["torso"] * e_torso)),
            "reward_progress": w.progress * float(np.exp(-((speed - v_ref) / v_ref) ** 2)),
            "reward_alive": w.alive,
            "reward_zmp_margin": w.zmp_margin * float(margin),
            "cost_torque": -w.torque * torque_cost,
        }

    # ------------------------------------------------------------------ rendering
    def render(self):
        if self.render_mode != "rgb_array":
            return None
        c = self.sim.client
        target = self.sim.hip_centre()
        view = pb.computeViewMatrixFromYawPitchRoll(cameraTargetPosition=target.tolist(), distance=4 * self._leg,
                                                    yaw=60.0, pitch=-15.0, roll=0.0, upAxisIndex=2, physicsClientId=c)
        proj = pb.computeProjectionMatrixFOV(fov=45.0, aspect=self.width / self.height, nearVal=0.01, farVal=20.0,
                                             physicsClientId=c)
        _, _, rgba, _, _ = pb.getCameraImage(self.width, self.height, view, proj, renderer=pb.ER_TINY_RENDERER,
                                             physicsClientId=c)
        return np.asarray(rgba, dtype=np.uint8).reshape(self.height, self.width, 4)[..., :3].copy()

    def close(self):
        if getattr(self, "sim", None) is not None:
            self.sim.close()

    # A PyBullet client cannot be pickled: a pickled or copied env is a new env with the same arguments
    # and its own client (vector envs should still be built from factories, one env per worker).
    def __getstate__(self):
        return {"init_kwargs": self._init_kwargs}

    def __setstate__(self, state):
        self.__init__(**state["init_kwargs"])


def _angular_rate(T0, T1, dt):
    W = (T1[:3, :3] - T0[:3, :3]) / dt @ T0[:3, :3].T
    return np.array([W[2, 1] - W[1, 2], W[0, 2] - W[2, 0], W[1, 0] - W[0, 1]]) / 2


def _reference_torso(env, t, q):
    """World hip centre and torso upright axis of the reference at time t (q: its configuration)."""
    robot = env.robot
    root = env.gait.root_pose(np.array([t]))[0]
    frames = root @ robot.forward_kinematics(q)
    k = robot.torso_link
    return 0.5 * (frames[k, :3, 3] + frames[k + 1, :3, 3]), frames[k, :3, :3] @ env._torso_up
