"""The generated URDF is the described robot: PyBullet reads back the same masses, joints and frames."""
import numpy as np
import pytest

from biped_envs.bullet import connect, link_frames, load_robot, pb, set_configuration, total_mass
from biped_envs.robot_files import asset_path, same_model_text, urdf_path, write_assets
from reference.kinematics import forward_kinematics
from reference.robots import ROBOT_NAMES, get_robot
from reference.spatial import matrix_from_quaternion_xyzw, rotation_angle
from tests.conftest import random_configurations


@pytest.fixture
def client():
    cid = connect()
    yield cid
    pb.disconnect(physicsClientId=cid)


@pytest.mark.parametrize("name", ROBOT_NAMES)
def test_committed_urdf_is_regenerated(name, tmp_path):
    written = {p.name: p.read_text() for p in write_assets(tmp_path)}
    rigs = (False, True) if get_robot(name).planar else (False,)
    for rig in rigs:
        assert same_model_text(written[asset_path(name, rig).name], asset_path(name, rig).read_text()), \
            "stale URDF: run `python -m biped_envs.assets` and commit the result"
        assert urdf_path(get_robot(name), rig) == asset_path(name, rig)


def test_total_mass_read_back(robot, client):
    body = load_robot(client, robot, fixed_base=False)
    assert total_mass(client, body) == pytest.approx(robot.total_mass, abs=1e-9)


def test_inertias_read_back(robot, client):
    body = load_robot(client, robot, fixed_base=False)
    for j, link in enumerate(robot.links):
        info = pb.getDynamicsInfo(body, j - 1, physicsClientId=client)
        assert info[0] == pytest.approx(link.mass, abs=1e-12)
        assert np.allclose(info[3], link.com, atol=1e-12)
        # PyBullet keeps the principal frame and moments written in the URDF
        R = matrix_from_quaternion_xyzw(info[4])
        inertia = R @ np.diag(info[2]) @ R.T
        assert np.abs(inertia - link.inertia).max() < 1e-12 * max(1.0, np.abs(link.inertia).max())


def test_joint_names_order_axes_and_limits_read_back(robot, client):
    body = load_robot(client, robot, fixed_base=True)
    assert pb.getNumJoints(body, physicsClientId=client) == robot.n_joints
    for j, joint in enumerate(robot.joints):
        info = pb.getJointInfo(body, j, physicsClientId=client)
        assert info[1].decode() == joint.name
        assert info[2] == pb.JOINT_REVOLUTE
        assert info[12].decode() == robot.links[j + 1].name
        assert info[16] == j - 1  # serial chain: the parent of link j is link j-1
        # PyBullet reports the axis in the child's inertial frame; in the link frame it is z
        R_inertial = matrix_from_quaternion_xyzw(pb.getDynamicsInfo(body, j, physicsClientId=client)[4])
        assert np.abs(R_inertial @ np.asarray(info[13]) - [0.0, 0.0, 1.0]).max() < 1e-12
        assert (info[8], info[9]) == (joint.lower, joint.upper)
        assert info[10] == pytest.approx(joint.effort) and info[11] == pytest.approx(joint.velocity)


def test_forward_kinematics_equals_pybullet_link_frames(robot, client):
    body = load_robot(client, robot, fixed_base=True)
    qs = random_configurations(robot, 100, seed=11)
    ours = forward_kinematics(robot, qs)
    worst_pos = worst_rot = 0.0
    for q, T_ref in zip(qs, ours):
        set_configuration(client, body, q)
        T_pb = link_frames(client, body, robot.n_links)
        worst_pos = max(worst_pos, np.abs(T_pb[:, :3, 3] - T_ref[:, :3, 3]).max())
        rel = np.swapaxes(T_ref[:, :3, :3], -1, -2) @ T_pb[:, :3, :3]
        worst_rot = max(worst_rot, rotation_angle(rel).max())
    assert worst_pos <= 1e-9
    assert worst_rot <= 1e-9


def test_base_placement_in_a_z_up_world(robot, client):
    """Standing at q = 0 with R0 turned by world_from_base, the robot is upright in PyBullet's z-up world."""
    body = load_robot(client, robot, fixed_base=True, base_rotation=robot.world_from_base)
    frames = link_frames(client, body, robot.n_links)
    torso = frames[robot.torso_link, :3, 3]
    assert torso[2] > 0.1
    R = np.asarray(robot.world_from_base)
    assert np.allclose(R @ [1, 0, 0], [0, 0, 1]) and np.allclose(R @ [0, 0, 1], [1, 0, 0])
    assert np.isclose(np.linalg.det(R), 1.0)


def test_modified_description_loads_its_own_urdf(client):
    """A robot built from other parameters gets its own URDF file, and PyBullet's frames follow it."""
    from reference.robots.spejbl import SpejblParameters, build

    robot = build(SpejblParameters(knee_offset=0.01, hip_spacing=0.14))
    path = urdf_path(robot)
    assert path != asset_path("spejbl") and path.read_text() == robot.urdf()
    body = load_robot(client, robot, fixed_base=True)
    qs = random_configurations(robot, 20, seed=12)
    for q, T_ref in zip(qs, forward_kinematics(robot, qs)):
        set_configuration(client, body, q)
        assert np.abs(link_frames(client, body, robot.n_links)[:, :3, 3] - T_ref[:, :3, 3]).max() <= 1e-9


def test_model_texts_compare_by_their_numbers_to_1e_12():
    a = '<inertial pos="0.003 0 0.00525" quat="0.8189537133720153 0 -0.5738595780800274 0"/>'
    assert same_model_text(a, a.replace("0.8189537133720153", "0.8189537133720152"))  # an ulp
    assert not same_model_text(a, a.replace("0.00525", "0.00526"))  # a changed description
    assert not same_model_text(a, a.replace("quat", "euler"))
    assert not same_model_text(a, a + " 1")
