"""The generated MJCF is the described robot: MuJoCo reads back the same masses, inertias and frames, and
its inverse dynamics (mj_inverse, recursive Newton-Euler) equals the reference's Newton-Euler."""
import mujoco
import numpy as np
import pytest

from biped_envs.robot_files import asset_path, mjcf_path, same_model_text, write_assets
from reference.dynamics import inverse_dynamics
from reference.dynamics.newton_euler import _inverse_dynamics_flat
from reference.kinematics import forward_kinematics
from reference.robots import ROBOT_NAMES, get_robot
from tests.conftest import random_configurations


def _model(robot, planar_rig=False):
    model = mujoco.MjModel.from_xml_path(str(mjcf_path(robot, planar_rig)))
    model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONSTRAINT  # no joint-limit forces in the oracles
    return model


def _root_dofs(planar_rig):
    return 3 if planar_rig else 6


def _rigs(robot):
    return (False, True) if robot.planar else (False,)


@pytest.mark.parametrize("name", ROBOT_NAMES)
def test_committed_mjcf_is_regenerated(name, tmp_path):
    written = {p.name: p.read_text() for p in write_assets(tmp_path)}
    for rig in _rigs(get_robot(name)):
        path = asset_path(name, rig, "mjcf")
        assert same_model_text(written[path.name], path.read_text()), \
            "stale MJCF: run `python -m biped_envs.assets --out biped_envs/assets` and commit the result"
        assert mjcf_path(get_robot(name), rig) == path


def test_masses_and_inertias_read_back(robot):
    for rig in _rigs(robot):
        model = _model(robot, rig)
        assert model.nbody == robot.n_links + 1  # the world body
        assert model.body_mass[1:].sum() == pytest.approx(robot.total_mass, abs=1e-9)
        for j, link in enumerate(robot.links):
            b = j + 1
            assert model.body_mass[b] == pytest.approx(link.mass, abs=1e-12)
            assert np.allclose(model.body_ipos[b], link.com, atol=1e-12)
            R = np.empty(9)
            mujoco.mju_quat2Mat(R, model.body_iquat[b])
            R = R.reshape(3, 3)
            inertia = R @ np.diag(model.body_inertia[b]) @ R.T
            assert np.abs(inertia - link.inertia).max() <= 1e-9 * max(1.0, np.abs(link.inertia).max()), link.name


def test_forward_kinematics_of_100_configurations(robot):
    W = np.eye(4)
    W[:3, :3] = robot.world_from_base
    for rig in _rigs(robot):
        model = _model(robot, rig)
        data = mujoco.MjData(model)
        root = _root_dofs(rig) + (1 if not rig else 0)  # a free joint's qpos has 7 entries
        for q in random_configurations(robot, 100, seed=3):
            data.qpos[:] = model.qpos0
            data.qpos[root:] = q
            mujoco.mj_kinematics(model, data)
            frames = W @ forward_kinematics(robot, q)  # R_j in the z-up world
            assert np.abs(data.xpos[1:] - frames[:, :3, 3]).max() <= 1e-9
            assert np.abs(data.xmat[1:].reshape(-1, 3, 3) - frames[:, :3, :3]).max() <= 1e-9


def test_mj_inverse_equals_the_reference_newton_euler(robot):
    """The stance foot held (the base's velocity and acceleration zero): MuJoCo's joint forces are the
    reference's torques to 1e-6, and its force on the root the ground wrench of Tlalolini eqs 1-10."""
    rng = np.random.default_rng(7)
    W = np.asarray(robot.world_from_base)
    scale = max(1.0, float(np.abs(robot.torque_limits).max()))
    for rig in _rigs(robot):
        model = _model(robot, rig)
        data = mujoco.MjData(model)
        dofs = _root_dofs(rig)
        root = dofs + (0 if rig else 1)
        for q in random_configurations(robot, 20, seed=5):
            qd, qdd = rng.uniform(-2, 2, robot.n_joints), rng.uniform(-10, 10, robot.n_joints)
            data.qpos[:] = model.qpos0
            data.qpos[root:] = q
            data.qvel[:] = 0.0
            data.qvel[dofs:] = qd
            data.qacc[:] = 0.0
            data.qacc[dofs:] = qdd
            mujoco.mj_inverse(model, data)
            tau, wrench = inverse_dynamics(robot, q, qd, qdd)
            assert np.abs(data.qfrc_inverse[dofs:] - tau).max() <= 1e-6 * scale
            if rig:  # slide x, slide z (world), hinge about world y through R0: (Fz0, Fx0, -My0)
                fx, fz, my = wrench
                assert np.allclose(data.qfrc_inverse[:3], [fz, fx, -my], atol=1e-6 * scale)
            else:  # the free joint: force in world axes, couple about the root's origin in its own axes
                full = _inverse_dynamics_flat(robot, q[None], qd[None], qdd[None])[1][0]
                assert np.allclose(W.T @ data.qfrc_inverse[:3], full[:3], atol=1e-6 * scale)
                assert np.allclose(data.qfrc_inverse[3:6], full[3:], atol=1e-6 * scale)
