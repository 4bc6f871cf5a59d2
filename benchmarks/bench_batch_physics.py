"""Batched MuJoCo physics for a vector env: N robots' control steps, the PD law at every substep, in one run.

    python benchmarks/bench_batch_physics.py [--robots spejbl dany_walker] [--sizes 1 8 32 64 128]
        [--steps 20] [--repeats 5] [--no-checks]

A control step is ``frame_skip`` physics substeps; before every substep each robot's torque
tau = clip(bias - G [q; qd]) (G = [Kp | Kd], (n, 2n), coupled) is written to ``ctrl``. A recording pass
(untimed) resets the robot's MuJoCo env (``engine="mujoco"``) with seeds 0, 1, ... (its noisy starts at
random phases: walking states), saves each start's integration state and runs ``--steps`` control steps
with the zero action (residual control: the expert's law), saving every substep's bias
G [q_ref; qd_ref] + tau_ff and G (bench_env's recording). Robot i of a batch starts from seed i's state
and is driven by seed i's set points and gains. Timed, per option: the ``--steps`` control steps of all N
robots (loading the start states is not timed). Options:

* (a) loop: N MjModel/MjData pairs (copies of the env's model), per robot its control step as the env's
  ``step_pd`` (numpy on (2n,) vectors, ``mj_step``) — the baseline, ratio 1;
* (a2) (a) split over 2 threads (each steps its half's MjData in a loop; one sync per control step);
* (b) one MjModel with N copies of the robot (``MjSpec`` ``attach_body`` with prefixes; the robot's geoms
  are contype 1 / conaffinity 0, the ground 0 / 1, so copies collide with the ground only), qpos, qvel
  and ctrl as (N, .) views, the PD as one batched numpy op, one ``mj_step`` per substep;
* (b') (b) with robot j placed j x 1 m along y (the free joint's qpos; a flat ground is the same
  everywhere): robots superimposed at one place cost MuJoCo's broadphase (sweep and prune on bounding
  boxes, before the contype/conaffinity filter) quadratically in N;
* (c) (b) as two models of N/2 robots stepped on 2 threads (``mj_step`` releases the GIL; one sync per
  control step: each thread runs its half's substeps, PD included); (c') the same, robots 1 m apart;
* (d) ``mujoco.rollout.Rollout(nthread=2)``, one call of nstep=1 per substep over N states (mjSTATE_
  FULLPHYSICS in and out; no warm start is carried between calls, so the solve differs from (a));
* (e) ``mujoco.batch.Batch`` (MuJoCo 4.x: N simulations of one model on a thread pool, state as
  (N, nstate) rows, ``bind`` views): the PD on the bound (N, nq) / (N, nv) / (N, nu) views, one
  ``batch.step()`` per substep; nthread 1 and 2, non-persistent and persistent (one MjData per sim).

Rates are robot control steps per second; "x (a)" is the median over the repeats of the option's rate
over (a)'s in the same repeat (the options alternate within a repeat); "x env" divides by one gym env's
``env.step`` rate (MuJoCo, residual control with the zero action, as bench_mujoco; resets untimed).

Checks (``--no-checks`` skips them): whether robot i of the N-robot model (b) steps as a single-robot
model from the same state and controls (after 1 substep with the same ctrl, and after 10 control steps
of the same PD law), by jacobian (mjJAC_AUTO / DENSE / SPARSE) and islands (on, or off through
mjDSBL_ISLAND); Batch and Rollout against the loop; per-robot model parameters (mass, inertia, centre of
mass, friction) changed for one robot of (b) and of a Batch, with mj_setConst, and what that does to
the other robots; contacts and their forces attributed per robot (geom ids); mj_step and the GIL.
BLAS and OpenMP run one thread (OMP_NUM_THREADS, OPENBLAS_NUM_THREADS).
"""
from __future__ import annotations

import argparse
import copy
import os
import time
from concurrent.futures import ThreadPoolExecutor

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("MUJOCO_GL", "egl")

import gymnasium as gym  # noqa: E402
import mujoco  # noqa: E402
import numpy as np  # noqa: E402
from mujoco import batch as mjbatch  # noqa: E402
from mujoco import rollout as mjrollout  # noqa: E402

import biped_envs  # noqa: E402,F401
from biped_envs.mujoco_sim import world_mjcf  # noqa: E402
from biped_envs.registry import ENV_IDS, ROBOT_ENVS  # noqa: E402

INTEGRATION = mujoco.mjtState.mjSTATE_INTEGRATION
FULLPHYSICS = mujoco.mjtState.mjSTATE_FULLPHYSICS
COPIED_FIELDS = ("geom_friction", "jnt_solref", "jnt_solimp")
"""Fields MujocoSim edits after compiling (the soles' friction, the joint limits' softness): copied into
every robot copy of the N-robot model."""
SPACING = 1.0
"""[m] between neighbouring robots along y in (b') and (c'): robots superimposed at one place cost the
broadphase (sweep and prune on bounding boxes, before the contype/conaffinity filter) quadratically."""
CHECKED_FIELDS = ("body_mass", "body_inertia", "body_ipos", "body_iquat", "body_pos", "body_quat", "geom_size",
                  "geom_pos", "geom_quat", "geom_friction", "geom_solref", "geom_solimp", "geom_contype",
                  "geom_conaffinity", "geom_condim", "jnt_range", "jnt_solref", "jnt_solimp", "dof_armature",
                  "dof_damping", "actuator_gear", "dof_invweight0", "body_invweight0", "actuator_acc0")


# ---------------------------------------------------------------------- recording
class Recording:
    """Start states (S, nstate) (mjSTATE_INTEGRATION), per substep biases (K, fs, S, n) and gains
    (K, fs, S, n, 2n) of S seeded episodes of K control steps."""

    def __init__(self, env, seeds: int, steps: int):
        sim = env.sim
        m, d = sim.model, sim.data
        self.model, self.env, self.fs, self.n = m, env, env.frame_skip, env.robot.n_joints
        self.rq, self.rv = sim.root_qpos, sim.root_dofs
        self.high = np.array(sim.torque_limits, dtype=float)
        self.low = -self.high
        size = mujoco.mj_stateSize(m, INTEGRATION)
        self.starts = np.empty((seeds, size))
        self.biases = np.empty((steps, self.fs, seeds, self.n))
        self.gains = np.empty((steps, self.fs, seeds, self.n, 2 * self.n))
        self.falls = 0
        action = np.zeros(env.action_space.shape, dtype=np.float32)
        for s in range(seeds):
            env.reset(seed=s)
            mujoco.mj_getState(m, d, self.starts[s], INTEGRATION)
            fallen = False
            for k in range(steps):
                if not fallen:  # after a fall the last step's set points are held
                    q_refs, qd_refs, tau_refs = env.track.window(env.tick, self.fs)
                    G = env.controller.schedule.table[env.track.extra("gain_row", env.tick, self.fs)]
                    bias = np.einsum("kij,kj->ki", G, np.concatenate([q_refs, qd_refs], axis=1))
                    bias = bias if tau_refs is None else bias + tau_refs
                    _, _, term, _, _ = env.step(action)
                    if term:
                        fallen = True
                        self.falls += 1
                self.biases[k, :, s], self.gains[k, :, s] = bias, G
        self.gains = np.ascontiguousarray(self.gains)
        self.steps = steps


def multi_model(rec: Recording, count: int, jacobian=None, islands: bool = True) -> mujoco.MjModel:
    """One model holding ``count`` copies of the env's robot (robot 0 unprefixed, robot k "r{k}/"), each with
    the env's post-compile edits; checked field by field against the env's model."""
    env, m1 = rec.env, rec.model
    text = world_mjcf(env.robot, float(m1.opt.timestep), np.array(m1.opt.gravity))
    world = mujoco.MjSpec.from_string(text)
    root = world.worldbody.first_body().name
    for k in range(1, count):
        child = mujoco.MjSpec.from_string(text)
        world.worldbody.add_frame().attach_body(child.body(root), f"r{k}/", "")
    m = world.compile()
    per_robot = {"body": m1.nbody - 1, "geom": m1.ngeom - 1}
    for name in COPIED_FIELDS:
        single = getattr(m1, name)
        first = 1 if name.startswith("geom") else 0  # the ground is geom 0
        block = getattr(m, name)[first:].reshape(count, single.shape[0] - first, *single.shape[1:])
        block[:] = single[first:]
    configure(m, jacobian, islands)
    d = mujoco.MjData(m)
    mujoco.mj_setConst(m, d)
    for name in CHECKED_FIELDS:  # every robot copy is the env's robot
        single = getattr(m1, name)
        kind = name.split("_")[0]
        first = 1 if kind in per_robot else 0
        rows = single.shape[0] - first
        block = getattr(m, name)[first:].reshape(count, rows, *single.shape[1:])
        if not np.allclose(block, single[first:], rtol=1e-12, atol=0):
            raise RuntimeError(f"{name}: the N-robot model's copies differ from the env's model")
    if m.nq != count * m1.nq or m.nv != count * m1.nv or m.nu != count * m1.nu:
        raise RuntimeError("the N-robot model's sizes are not count x the robot's")
    joints = m.actuator_trnid[:, 0].reshape(count, m1.nu) - np.arange(count)[:, None] * m1.njnt
    if not np.array_equal(joints, np.broadcast_to(m1.actuator_trnid[:, 0], joints.shape)):
        raise RuntimeError("the N-robot model's actuators are not robot by robot in the env's order")
    return m


def configure(m, jacobian=None, islands: bool = True):
    if jacobian is not None:
        m.opt.jacobian = jacobian
    if islands:
        m.opt.disableflags &= ~int(mujoco.mjtDisableBit.mjDSBL_ISLAND)
    else:
        m.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_ISLAND)
    return m


def single_model(rec: Recording, jacobian=None, islands: bool = True) -> mujoco.MjModel:
    return configure(copy.copy(rec.model), jacobian, islands)


def load_multi(rec: Recording, m, d, robots) -> None:
    """The integration states of seeds ``robots`` into the N-robot model's data (its robot j = seed robots[j])."""
    m1 = rec.model
    tmp = mujoco.MjData(m1)
    mujoco.mj_resetData(m, d)
    for j, i in enumerate(robots):
        mujoco.mj_setState(m1, tmp, rec.starts[i], INTEGRATION)
        d.qpos[j * m1.nq:(j + 1) * m1.nq] = tmp.qpos
        d.qvel[j * m1.nv:(j + 1) * m1.nv] = tmp.qvel
        d.qacc_warmstart[j * m1.nv:(j + 1) * m1.nv] = tmp.qacc_warmstart
        d.ctrl[j * m1.nu:(j + 1) * m1.nu] = tmp.ctrl
        d.time = tmp.time


# ---------------------------------------------------------------------- the options
class Loop:
    """(a): robots lo..hi-1, one MjModel/MjData each, the env's step_pd per robot."""

    def __init__(self, rec: Recording, lo: int, hi: int, models=None):
        self.rec, self.lo, self.hi = rec, lo, hi
        self.models = [single_model(rec) for _ in range(lo, hi)] if models is None else models
        self.datas = [mujoco.MjData(m) for m in self.models]
        n = rec.n
        self.views = [(d.qpos[rec.rq:rec.rq + n], d.qvel[rec.rv:rec.rv + n], d.ctrl) for d in self.datas]
        self.x, self.scratch = np.zeros(2 * n), np.zeros(n)

    def load(self):
        for i, (m, d) in enumerate(zip(self.models, self.datas)):
            mujoco.mj_setState(m, d, self.rec.starts[self.lo + i], INTEGRATION)

    def control_step(self, k):
        rec, n = self.rec, self.rec.n
        x, scratch, low, high = self.x, self.scratch, rec.low, rec.high
        biases, gains = rec.biases[k], rec.gains[k]
        for i, (m, d, (q, qd, ctrl)) in enumerate(zip(self.models, self.datas, self.views)):
            r = self.lo + i
            for s in range(rec.fs):
                x[:n] = q
                x[n:] = qd
                np.matmul(gains[s, r], x, out=scratch)
                np.subtract(biases[s, r], scratch, out=scratch)
                np.minimum(scratch, high, out=scratch)
                np.maximum(scratch, low, out=ctrl)
                mujoco.mj_step(m, d)

    def qpos(self):
        return np.stack([d.qpos for d in self.datas])

    def qvel(self):
        return np.stack([d.qvel for d in self.datas])


def batched_pd(stepper, biases, gains, step) -> None:
    """One control step of a batched option (``stepper``: its ``rec``, (N, 2n, 1) ``x``, ``tau``, views ``q``,
    ``qd``, ``ctrl``): per substep the PD of every robot in one numpy operation into ``ctrl``, then ``step()``."""
    rec, n = stepper.rec, stepper.rec.n
    x, tau, ctrl, low, high = stepper.x, stepper.tau[..., 0], stepper.ctrl, rec.low, rec.high
    for s in range(rec.fs):
        x[:, :n, 0] = stepper.q
        x[:, n:, 0] = stepper.qd
        np.matmul(gains[s], x, out=stepper.tau)
        np.subtract(biases[s], tau, out=tau)
        np.minimum(tau, high, out=tau)
        np.maximum(tau, low, out=ctrl)
        step()


class Multi:
    """(b): robots lo..hi-1 in one model, the PD as one batched op on (N, .) views, one mj_step a substep."""

    def __init__(self, rec: Recording, lo: int, hi: int, model=None, spacing: float = 0.0):
        self.rec, self.lo, self.hi, count = rec, lo, hi, hi - lo
        if spacing and rec.rq != 7:
            raise ValueError("spacing moves a free joint's y: a 3D robot's")
        self.spacing = spacing
        self.m = multi_model(rec, count) if model is None else model
        self.d = mujoco.MjData(self.m)
        m1, n = rec.model, rec.n
        self.q = self.d.qpos.reshape(count, m1.nq)[:, rec.rq:rec.rq + n]
        self.qd = self.d.qvel.reshape(count, m1.nv)[:, rec.rv:rec.rv + n]
        self.ctrl = self.d.ctrl.reshape(count, m1.nu)
        self.x = np.zeros((count, 2 * n, 1))
        self.tau = np.zeros((count, n, 1))

    def load(self):
        load_multi(self.rec, self.m, self.d, range(self.lo, self.hi))
        if self.spacing:  # robot j moved j x spacing along y (the free joint's qpos is its world position)
            self.d.qpos.reshape(self.hi - self.lo, -1)[:, 1] += self.spacing * np.arange(self.hi - self.lo)

    def control_step(self, k):
        m, d = self.m, self.d
        batched_pd(self, self.rec.biases[k, :, self.lo:self.hi], self.rec.gains[k, :, self.lo:self.hi],
                   lambda: mujoco.mj_step(m, d))

    def qpos(self):
        return self.d.qpos.reshape(self.hi - self.lo, -1).copy()

    def qvel(self):
        return self.d.qvel.reshape(self.hi - self.lo, -1).copy()


class Threaded:
    """(a2), (c): two halves, one on a worker thread and one on the caller's, synced every control step."""

    def __init__(self, halves, pool):
        self.halves, self.pool = halves, pool

    def load(self):
        for h in self.halves:
            h.load()

    def control_step(self, k):
        future = self.pool.submit(self.halves[1].control_step, k)
        self.halves[0].control_step(k)
        future.result()


class Rollout:
    """(d): mujoco.rollout, one nstep=1 call per substep over the N FULLPHYSICS states, 2 threads."""

    def __init__(self, rec: Recording, count: int, nthread: int = 2, skip_checks: bool = True):
        self.rec, self.count, m1, n = rec, count, rec.model, rec.n
        self.m = single_model(rec)
        self.models = [self.m] * count
        self.datas = [mujoco.MjData(self.m) for _ in range(max(1, nthread))]
        self.runner = mjrollout.Rollout(nthread=nthread)
        size = mujoco.mj_stateSize(self.m, FULLPHYSICS)
        self.state = np.zeros((count, size))
        self.out = np.zeros((count, 1, size))
        self.control = np.zeros((count, 1, m1.nu))
        self.sensordata = np.zeros((count, 1, m1.nsensordata))
        self.skip_checks = skip_checks
        qpos = 1  # FULLPHYSICS = time, qpos, qvel, act, ...
        self.q = (slice(None), slice(qpos + rec.rq, qpos + rec.rq + n))
        self.qd = (slice(None), slice(qpos + m1.nq + rec.rv, qpos + m1.nq + rec.rv + n))
        self.x = np.zeros((count, 2 * n, 1))
        self.tau = np.zeros((count, n, 1))

    def load(self):
        tmp = mujoco.MjData(self.m)
        for i in range(self.count):
            mujoco.mj_setState(self.m, tmp, self.rec.starts[i], INTEGRATION)
            mujoco.mj_getState(self.m, tmp, self.state[i], FULLPHYSICS)

    def control_step(self, k):
        rec, n = self.rec, self.rec.n
        x, tau, low, high = self.x, self.tau[..., 0], rec.low, rec.high
        ctrl = self.control[:, 0]
        biases, gains = rec.biases[k, :, :self.count], rec.gains[k, :, :self.count]
        for s in range(rec.fs):
            x[:, :n, 0] = self.state[self.q]
            x[:, n:, 0] = self.state[self.qd]
            np.matmul(gains[s], x, out=self.tau)
            np.subtract(biases[s], tau, out=tau)
            np.minimum(tau, high, out=tau)
            np.maximum(tau, low, out=ctrl)
            self.runner.rollout(self.models, self.datas, self.state, self.control, nstep=1, state=self.out,
                                sensordata=self.sensordata, skip_checks=self.skip_checks)
            self.state[:] = self.out[:, 0]

    def qpos(self):
        return self.state[:, 1:1 + self.rec.model.nq].copy()

    def qvel(self):
        nq, nv = self.rec.model.nq, self.rec.model.nv
        return self.state[:, 1 + nq:1 + nq + nv].copy()


class Batched:
    """(e): mujoco.batch.Batch of the env's model, the PD on the bound views, one batch.step() a substep."""

    def __init__(self, rec: Recording, count: int, nthread: int = 1, persistent: bool = False, model=None):
        self.rec, self.count, n = rec, count, rec.n
        self.batch = mjbatch.Batch(single_model(rec) if model is None else model, count, nthread=nthread,
                                   persistent=persistent)
        self.q = self.batch.bind("qpos")[:, rec.rq:rec.rq + n]
        self.qd = self.batch.bind("qvel")[:, rec.rv:rec.rv + n]
        self.ctrl = self.batch.bind("ctrl")
        self.x = np.zeros((count, 2 * n, 1))
        self.tau = np.zeros((count, n, 1))
        if self.batch.nstate != rec.starts.shape[1]:
            raise RuntimeError("Batch's state rows are not mjSTATE_INTEGRATION")

    def load(self):
        self.batch.state[:] = self.rec.starts[:self.count]

    def control_step(self, k):
        batched_pd(self, self.rec.biases[k, :, :self.count], self.rec.gains[k, :, :self.count], self.batch.step)

    def qpos(self):
        return self.batch.bind("qpos").copy()

    def qvel(self):
        return self.batch.bind("qvel").copy()


def options(rec: Recording, count: int, pool) -> dict:
    """Label -> stepper for ``count`` robots (the two-thread splits need an even count)."""
    out = {"(a) loop over N MjData": Loop(rec, 0, count)}
    if count % 2 == 0:
        out["(a2) (a) on 2 threads"] = Threaded([Loop(rec, 0, count // 2), Loop(rec, count // 2, count)], pool)
    out["(b) one model, N robots"] = Multi(rec, 0, count)
    out["(b') (b), robots 1 m apart in y"] = Multi(rec, 0, count, spacing=SPACING)
    if count % 2 == 0:
        out["(c) 2 models of N/2, 2 threads"] = Threaded([Multi(rec, 0, count // 2),
                                                          Multi(rec, count // 2, count)], pool)
        out["(c') (c), robots 1 m apart in y"] = Threaded([Multi(rec, 0, count // 2, spacing=SPACING),
                                                          Multi(rec, count // 2, count, spacing=SPACING)], pool)
    out["(d) rollout nstep=1, 2 threads"] = Rollout(rec, count, nthread=2)
    out["(e1) Batch nthread=1"] = Batched(rec, count, nthread=1)
    out["(e2) Batch nthread=2"] = Batched(rec, count, nthread=2)
    out["(e3) Batch nthread=2 persistent"] = Batched(rec, count, nthread=2, persistent=True)
    return out


def run(stepper, steps: int) -> float:
    """Seconds for ``steps`` control steps of every robot, from the recorded starts (loading untimed)."""
    stepper.load()
    t0 = time.perf_counter()
    for k in range(steps):
        stepper.control_step(k)
    return time.perf_counter() - t0


def env_rate(env, steps: int) -> float:
    """One gym env's env.step rate (residual control, zero action: the expert's law; resets untimed)."""
    action = np.zeros(env.action_space.shape, dtype=np.float32)
    env.reset(seed=0)
    elapsed = 0.0
    for _ in range(steps):
        t0 = time.perf_counter()
        _, _, term, _, _ = env.step(action)
        elapsed += time.perf_counter() - t0
        if term:
            env.reset()
    return steps / elapsed


def benchmark(rec: Recording, env, sizes, steps: int, repeats: int, env_steps: int):
    labels, rates, ratios = [], {}, {}
    env_rates = []
    with ThreadPoolExecutor(max_workers=1) as pool:
        for count in sizes:
            steppers = options(rec, count, pool)
            if len(steppers) > len(labels):  # the order of a size with every option
                labels = list(steppers)
            for stepper in steppers.values():  # warm-up
                run(stepper, min(2, steps))
            per_repeat = {label: [] for label in steppers}
            for _ in range(repeats):
                for label, stepper in steppers.items():
                    per_repeat[label].append(count * steps / run(stepper, steps))
                env_rates.append(env_rate(env, env_steps))
            base = np.array(per_repeat["(a) loop over N MjData"])
            for label, r in per_repeat.items():
                rates[label, count] = float(np.median(r))
                ratios[label, count] = float(np.median(np.array(r) / base))
    return labels, rates, ratios, float(np.median(env_rates))


def table(title, labels, sizes, values, fmt):
    print(title)
    print(f"{'option':<34}" + "".join(f"{'N=' + str(c):>10}" for c in sizes))
    for label in labels:
        cells = [fmt(values[label, c]) if (label, c) in values else "-" for c in sizes]
        print(f"{label:<34}" + "".join(f"{c:>10}" for c in cells))


# ---------------------------------------------------------------------- checks
def pd_run(stepper, rec: Recording, control_steps: int, nudge: float = 0.0):
    """qpos, qvel (N, .) after ``control_steps`` of the PD law from the recorded starts (``nudge`` [rad] added to
    every joint angle after loading: the sensitivity of the walk itself)."""
    stepper.load()
    if nudge:
        for d in stepper.datas:
            d.qpos[rec.rq:] += nudge
    for k in range(control_steps):
        stepper.control_step(k)
    return stepper.qpos(), stepper.qvel()


def diff(a, b):
    return float(np.max(np.abs(np.asarray(a) - np.asarray(b))))


def spread(a, b, threshold: float = 1e-9):
    """(max |diff|, robots whose qpos differs by more than ``threshold``)."""
    per = np.abs(np.asarray(a) - np.asarray(b)).reshape(len(a), -1).max(axis=1)
    return float(per.max()), int(np.sum(per > threshold))


def check_equivalence(rec: Recording, count: int, control_steps: int):
    substeps = control_steps * rec.fs
    print(f"\n  (b) against single-robot models: {count} robots from their recorded starts; 1 substep with the same "
          f"ctrl, and {control_steps} control steps ({substeps} substeps) of the PD law; max |diff| over every robot's "
          f"qpos, qvel; 'robots': how many differ by > 1e-9 in qpos after {substeps} substeps")
    print(f"  {'jacobian':<8} {'islands':<15} {'tolerance':>9} {'1 step qpos':>12} {'qvel':>9} "
          f"{str(substeps) + ' steps qpos':>15} {'qvel':>9} {'robots':>7}")
    m1 = rec.model
    ctrl = np.clip(rec.biases[0, 0, :count], rec.low, rec.high)
    settings = [("AUTO", True, None), ("DENSE", True, None), ("SPARSE", True, None), ("AUTO", False, None),
                ("DENSE", False, None), ("SPARSE", False, None), ("DENSE", True, 0.0), ("SPARSE", True, 0.0),
                ("SPARSE", False, 0.0)]
    settings.insert(1, ("AUTO", True, None, SPACING))
    for jac_name, islands, tolerance, *spaced in settings:
        spacing = spaced[0] if spaced else 0.0
        jac = getattr(mujoco.mjtJacobian, f"mjJAC_{jac_name}")
        singles = [single_model(rec, jac, islands) for _ in range(count)]
        big = multi_model(rec, count, jac, islands)
        if tolerance is not None:  # the solver runs its iterations out
            for m in singles + [big]:
                m.opt.tolerance = tolerance
        loop = Loop(rec, 0, count, models=singles)
        multi = Multi(rec, 0, count, model=big, spacing=spacing)
        loop.load()
        multi.load()
        for i, (m, d) in enumerate(zip(loop.models, loop.datas)):
            d.ctrl[:] = ctrl[i]
            mujoco.mj_step(m, d)
        multi.ctrl[:] = ctrl
        mujoco.mj_step(multi.m, multi.d)
        offset = np.zeros((count, m1.nq))
        offset[:, 1] = spacing * np.arange(count)
        q1, v1 = diff(loop.qpos(), multi.qpos() - offset), diff(loop.qvel(), multi.qvel())
        a, b = pd_run(loop, rec, control_steps), pd_run(multi, rec, control_steps)
        b = (b[0] - offset, b[1])
        worst, robots = spread(a[0], b[0])
        tol = f"{m1.opt.tolerance:.0e}" if tolerance is None else f"{tolerance:.0e}"
        islands_text = ("on" if islands else "off") + (f", {spacing:g} m apart" if spacing else "")
        print(f"  {jac_name:<8} {islands_text:<15} {tol:>9} {q1:>12.1e} {v1:>9.1e} {worst:>15.1e} "
              f"{diff(a[1], b[1]):>9.1e} {robots:>4}/{count}")
    default = pd_run(Loop(rec, 0, count), rec, control_steps)
    for nudge in (1e-12, 1e-9):
        nudged = pd_run(Loop(rec, 0, count), rec, control_steps, nudge=nudge)
        worst, robots = spread(default[0], nudged[0])
        print(f"  yardstick: single models, every joint angle + {nudge:.0e} rad at the start: after {substeps} "
              f"substeps qpos {worst:.1e}, qvel {diff(default[1], nudged[1]):.1e}, {robots}/{count} robots > 1e-9")
    sparse = pd_run(Loop(rec, 0, count, models=[single_model(rec, mujoco.mjtJacobian.mjJAC_SPARSE)
                                                for _ in range(count)]), rec, control_steps)
    worst, robots = spread(default[0], sparse[0])
    print(f"  yardstick: single models, SPARSE against the env's AUTO (= dense at nv {m1.nv}): qpos {worst:.1e}, "
          f"{robots}/{count} robots > 1e-9")
    print(f"  (mjJAC_AUTO is dense below nv = 60: the single robot's nv = {m1.nv}, the N-robot model's "
          f"{count * m1.nv}; islands are MuJoCo's default, off = mjDSBL_ISLAND in opt.disableflags)")
    b1 = pd_run(Batched(rec, count, nthread=2), rec, control_steps)
    b2 = pd_run(Batched(rec, count, nthread=2, persistent=True), rec, control_steps)
    ro = pd_run(Rollout(rec, count, nthread=2), rec, control_steps)
    print(f"  Batch nthread=2 against the loop (a), {substeps} substeps: qpos {diff(b1[0], default[0]):.1e}, "
          f"qvel {diff(b1[1], default[1]):.1e}; persistent: qpos {diff(b2[0], default[0]):.1e}, qvel "
          f"{diff(b2[1], default[1]):.1e}")
    worst, robots = spread(ro[0], default[0])
    print(f"  Rollout (no warm start carried between its calls) against the loop (a): qpos {worst:.1e} "
          f"({robots}/{count} robots > 1e-9), qvel {diff(ro[1], default[1]):.1e}")


def perturb(model, bodies, feet, first_body=0, first_geom=0):
    """Robot's mass x1.2 (inertia alike), centre of mass +5 mm in x, soles' friction x0.8 (in place)."""
    b = np.asarray(bodies) + first_body
    model.body_mass[b] *= 1.2
    model.body_inertia[b] *= 1.2
    model.body_ipos[b, 0] += 0.005
    model.geom_friction[np.asarray(feet) + first_geom, 0] *= 0.8


def per_robot(values, count: int, first: int) -> np.ndarray:
    """A model array's rows from ``first`` on as (count, rows per robot, ...)."""
    rows = values[first:]
    return rows.reshape(count, rows.shape[0] // count, *rows.shape[1:])


def check_parameters(rec: Recording, count: int, control_steps: int, robot: int):
    m1 = rec.model
    nb, ng = m1.nbody - 1, m1.ngeom - 1
    bodies = np.arange(1, nb + 1)
    feet = np.flatnonzero(np.isin(m1.geom_bodyid, rec.env.sim.foot_bodies))
    others = np.arange(count) != robot
    print(f"\n  per-robot parameters: robot {robot} of {count} alone gets mass and inertia x1.2, its centre of mass "
          "+5 mm, its soles' friction x0.8; then mj_setConst")
    # (b): the N-robot model, edited in place, mj_setConst on its data
    reference = pd_run(Multi(rec, 0, count), rec, control_steps)
    multi = Multi(rec, 0, count)
    multi.load()
    perturb(multi.m, bodies, feet, first_body=robot * nb, first_geom=robot * ng)
    constants = {"dof_invweight0": 0, "body_invweight0": 1, "actuator_acc0": 0}  # name -> first per-robot row
    before = {name: getattr(multi.m, name).copy() for name in constants}
    meaninertia = multi.m.stat.meaninertia
    d = multi.d
    qpos = d.qpos.copy()
    mujoco.mj_setConst(multi.m, d)
    moved, to_qpos0 = diff(d.qpos, qpos), diff(d.qpos, multi.m.qpos0)
    changed = []
    for name, first in constants.items():
        old, new = per_robot(before[name], count, first), per_robot(getattr(multi.m, name), count, first)
        changed.append(f"{name} robot {robot} {diff(old[robot], new[robot]):.1e}, others "
                       f"{diff(old[others], new[others]):.1e}")
    print(f"  (b) mj_setConst writes qpos0 into every robot's qpos (max move {moved:.2f}, |qpos - qpos0| after: "
          f"{to_qpos0:.1e}): save and restore the whole state around it, as MujocoSim._refresh_constants does")
    print(f"  (b) constants recomputed, max change: {'; '.join(changed)}; stat.meaninertia {meaninertia:.10g} -> "
          f"{multi.m.stat.meaninertia:.10g} (model-wide; mj_setConst leaves it)")
    q, v = pd_run(Multi(rec, 0, count, model=multi.m), rec, control_steps)
    single = single_model(rec)
    perturb(single, bodies, feet)
    mujoco.mj_setConst(single, mujoco.MjData(single))
    models = [single_model(rec) for _ in range(count)]
    models[robot] = single
    singles = pd_run(Loop(rec, 0, count, models=models), rec, control_steps)
    print(f"  (b) after {control_steps} control steps: the other robots against the unmodified N-robot model: qpos "
          f"{diff(q[others], reference[0][others]):.1e}, qvel {diff(v[others], reference[1][others]):.1e}; "
          f"robot {robot} against a single model with the same change: qpos {diff(q[robot], singles[0][robot]):.1e}, "
          f"qvel {diff(v[robot], singles[1][robot]):.1e} (the change itself: qpos "
          f"{diff(q[robot], reference[0][robot]):.1e})")
    # Batch: expand the fields (per-simulation values), set_const for the one simulation
    plain = pd_run(Batched(rec, count, nthread=2), rec, control_steps)
    bt = Batched(rec, count, nthread=2)
    bt.load()
    state_before = bt.batch.state.copy()
    bt.batch.expand("body_mass")[robot, bodies] *= 1.2
    bt.batch.expand("body_inertia")[robot, bodies] *= 1.2
    bt.batch.expand("body_ipos")[robot, bodies, 0] += 0.005
    bt.batch.expand("geom_friction")[robot, feet, 0] *= 0.8
    bt.batch.set_const([robot])
    kept = diff(bt.batch.state, state_before)
    per_sim = bt.batch.expanded("dof_invweight0") is not None
    q_b, v_b = pd_run(bt, rec, control_steps)
    print(f"  Batch: expand('body_mass' / 'body_inertia' / 'body_ipos' / 'geom_friction') + set_const([{robot}]): "
          f"state rows changed by {kept:.1e}; dof_invweight0 per simulation after it: {per_sim}; after "
          f"{control_steps} control steps the others against an unmodified Batch: qpos "
          f"{diff(q_b[others], plain[0][others]):.1e}; robot {robot} against the single modified model: qpos "
          f"{diff(q_b[robot], singles[0][robot]):.1e}, qvel {diff(v_b[robot], singles[1][robot]):.1e}")


def check_contacts(rec: Recording, count: int):
    m1 = rec.model
    loop, multi = Loop(rec, 0, count), Multi(rec, 0, count)
    loop.load()
    multi.load()
    for k in range(3):
        loop.control_step(k)
        multi.control_step(k)
    m, d = multi.m, multi.d
    robot_of_geom = np.where(m.geom_bodyid == 0, -1, (m.geom_bodyid - 1) // (m1.nbody - 1))
    geoms = d.contact.geom  # (ncon, 2)
    owner = np.max(robot_of_geom[geoms], axis=1)  # the robot's geom (the other is the ground, -1)
    crossed = int(np.sum((robot_of_geom[geoms] >= 0).all(axis=1)))
    normal = d.efc_force[d.contact.efc_address]  # elliptic cones: a contact's first row is its normal force
    multi_force = np.bincount(owner, weights=np.where(d.contact.efc_address >= 0, normal, 0.0), minlength=count)
    multi_count = np.bincount(owner, minlength=count)
    single_force = np.array([sum(dd.efc_force[a] for a in dd.contact.efc_address if a >= 0) for dd in loop.datas])
    single_count = np.array([dd.ncon for dd in loop.datas])
    print(f"\n  contacts of (b) after 3 control steps: robot = (geom_bodyid - 1) // {m1.nbody - 1} (ground -1); "
          f"{d.ncon} contacts, {crossed} between two robots; per-robot counts equal the single models': "
          f"{bool(np.array_equal(multi_count, single_count))}; per-robot normal force [N] max |diff| "
          f"{diff(multi_force, single_force):.1e} (of {np.max(single_force):.2f})")
    b = Batched(rec, count, nthread=1, persistent=True)
    b.load()
    for k in range(3):
        b.control_step(k)
    data = mujoco.MjData(b.batch.model)
    t0 = time.perf_counter()
    for i in range(count):
        b.batch.get_data(i, data)
    per = (time.perf_counter() - t0) / count
    print(f"  Batch: contact, efc_* are not bindable (arena); a persistent batch's get_data(i, data) gives simulation "
          f"i's whole MjData with its contacts: {1e6 * per:.1f} us a robot")


def check_gil(rec: Recording, steps: int = 3000):
    datas = [mujoco.MjData(rec.model) for _ in range(2)]
    models = [single_model(rec) for _ in range(2)]
    for m, d in zip(models, datas):
        mujoco.mj_setState(m, d, rec.starts[0], INTEGRATION)

    def work(i):
        for _ in range(steps):
            mujoco.mj_step(models[i], datas[i])

    work(0)  # warm-up
    work(1)
    t0 = time.perf_counter()
    work(0)
    work(1)
    serial = time.perf_counter() - t0
    with ThreadPoolExecutor(max_workers=2) as pool:
        t0 = time.perf_counter()
        list(pool.map(work, (0, 1)))
        threaded = time.perf_counter() - t0
    print(f"\n  mj_step and the GIL: 2 x {steps} mj_step serial {serial:.3f} s, on 2 Python threads {threaded:.3f} s "
          f"(speedup {serial / threaded:.2f}; 2 cores: {os.cpu_count()})")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", nargs="+", default=["spejbl", "dany_walker"], choices=list(ROBOT_ENVS))
    parser.add_argument("--sizes", nargs="+", type=int, default=[1, 8, 32, 64, 128])
    parser.add_argument("--steps", type=int, default=20, help="control steps per timed run")
    parser.add_argument("--repeats", type=int, default=5, help="timed runs per option and size; medians printed")
    parser.add_argument("--env-steps", type=int, default=200, help="env.step calls per timed env run")
    parser.add_argument("--no-checks", action="store_true", help="skip the correctness checks")
    args = parser.parse_args()
    print(f"MuJoCo {mujoco.__version__}, numpy {np.__version__}, {os.cpu_count()} CPUs, OMP_NUM_THREADS="
          f"{os.environ['OMP_NUM_THREADS']}, OPENBLAS_NUM_THREADS={os.environ['OPENBLAS_NUM_THREADS']}")
    for name in args.robots:
        env = gym.make(ENV_IDS[name], engine="mujoco").unwrapped
        t0 = time.perf_counter()
        seeds = max(args.sizes)
        rec = Recording(env, seeds, max(args.steps, 10))
        label = ROBOT_ENVS[name].label
        print(f"\n{label} ({ENV_IDS[name]}, engine=mujoco): nq {rec.model.nq}, nv {rec.model.nv}, nu {rec.model.nu}, "
              f"frame_skip {rec.fs}, timestep {rec.model.opt.timestep} s; {seeds} seeded starts recorded in "
              f"{time.perf_counter() - t0:.1f} s ({rec.falls} fell within {rec.steps} control steps)")
        labels, rates, ratios, env_steps = benchmark(rec, env, args.sizes, args.steps, args.repeats, args.env_steps)
        print(f"one gym env, env.step (MuJoCo, zero action = the expert's law): {env_steps:.0f} steps/s "
              f"(median of {args.repeats * len(args.sizes)} runs of {args.env_steps})")
        table(f"robot control steps/s ({rec.fs} substeps each, PD at every substep; medians of {args.repeats} runs of "
              f"{args.steps} control steps)", labels, args.sizes, rates, lambda v: f"{v:.0f}")
        table("x (a): median of the per-repeat ratios to the loop", labels, args.sizes, ratios, lambda v: f"{v:.2f}")
        table("x env: against one gym env's env.step", labels, args.sizes,
              {key: value / env_steps for key, value in rates.items()}, lambda v: f"{v:.2f}")
        if not args.no_checks:
            print(f"\n{label}: checks")
            check_equivalence(rec, 16, 10)
            check_parameters(rec, 8, 10, robot=3)
            check_contacts(rec, 8)
            check_gil(rec)
        env.close()


if __name__ == "__main__":
    main()
