import dataclasses

import numpy as np
import pytest

from reference.kinematics import (
    KinematicsError,
    center_of_mass,
    crouch,
    flat_foot_pose,
    forward_kinematics,
    link_com_positions,
    mirror_points,
    solve_swing_leg,
    swing_foot_pose,
)
from reference.robots import ROBOT_NAMES, get_robot
from reference.robots.parameters import parameter_table
from tests.conftest import random_configurations


def test_unknown_robot_names_the_value():
    with pytest.raises(ValueError, match="'atlas'"):
        get_robot("atlas")


def test_spejbl_matches_the_paper():
    robot = get_robot("spejbl")
    assert robot.n_joints == 12 and robot.n_links == 13
    assert robot.total_mass == pytest.approx(2.14, abs=0.05)
    assert robot.joint_names == ("r_ankle_roll", "r_ankle_pitch", "r_knee", "r_hip_pitch", "r_hip_roll",
                                 "r_hip_yaw", "l_hip_yaw", "l_hip_roll", "l_hip_pitch", "l_knee",
                                 "l_ankle_pitch", "l_ankle_roll")
    # Table 1 relations d10 = d4, r10 = r4, d11 = d3; R13: r13 = -r1, d13 = d1.
    j = robot.joints
    assert (j[9].d, j[9].r, j[10].d) == (j[3].d, j[3].r, j[2].d)
    assert robot.swing_foot_frame[0, 3] == j[0].d and robot.swing_foot_frame[2, 3] == -j[0].r
    # standing straight: hip yaw axes vertical, hips at shin + thigh + ankle height.
    T = forward_kinematics(robot, np.zeros(12))
    assert T[6, 0, 3] == pytest.approx(0.042 + 0.12 + 0.12)
    assert np.allclose(T[6, :3, 2], [1, 0, 0])
    assert (robot.foot_length, robot.foot_width) == (0.18, 0.11)


def test_planar7_knee_singularity_is_near_the_papers_hip_height():
    robot = get_robot("planar7")
    p = robot.parameters
    assert robot.planar and robot.n_joints == 6 and robot.n_links == 7
    step = 0.5
    hip_height_limit = p.ankle_height + np.sqrt((2 * p.segment_length) ** 2 - (step / 2) ** 2)
    # H = 0.88 m is close to (but below) the straight-knee limit, 0.86 m further from it (Al-Shuka Tab. 1-2).
    assert 0.0 < hip_height_limit - 0.88 < 0.04
    # all joint axes are lateral
    T = forward_kinematics(robot, random_configurations(robot, 5))
    assert np.allclose(np.abs(T[:, 1:, 1, 2]), 1.0)


def test_dany_walker_hip_height():
    robot = get_robot("dany_walker")
    assert robot.n_joints == 10
    T = forward_kinematics(robot, np.zeros(10))
    assert T[5, 0, 3] > 0.20  # straight legs reach above the paper's z_h = 0.20 m


def test_every_parameter_has_a_unit_and_a_source(robot):
    for name, value, unit, source in parameter_table(robot.parameters):
        assert unit, name
        assert len(source) > 3, name
    assert dataclasses.is_dataclass(robot.parameters)
    with pytest.raises(dataclasses.FrozenInstanceError):
        robot.parameters.__setattr__(dataclasses.fields(robot.parameters)[0].name, 1.0)


def test_links_are_physical(robot):
    for link in robot.links:
        assert link.mass > 0
        m = link.principal_moments
        assert np.all(m > 0)
        assert m[0] + m[1] >= m[2] - 1e-15 and m[1] + m[2] >= m[0] - 1e-15 and m[0] + m[2] >= m[1] - 1e-15
        R = link.principal_axes
        assert np.allclose(R @ R.T, np.eye(3)) and np.linalg.det(R) == pytest.approx(1.0)
    assert len(set(robot.joint_names)) == robot.n_joints
    assert np.all(robot.lower_limits < robot.upper_limits)
    assert np.all(robot.lower_limits <= 0) and np.all(robot.upper_limits >= 0)


def test_leg_exchange_is_a_signed_anti_diagonal_involution(robot):
    E = robot.leg_exchange
    n = robot.n_joints
    assert np.array_equal(E @ E, np.eye(n))
    assert np.array_equal(np.abs(E), np.fliplr(np.eye(n)))


def test_leg_exchange_maps_the_limits_onto_themselves(robot):
    E = robot.leg_exchange
    lo, hi = robot.lower_limits, robot.upper_limits
    a, b = E @ lo, E @ hi
    assert np.allclose(np.minimum(a, b), lo) and np.allclose(np.maximum(a, b), hi)


def _mirror_checks(robot, q):
    Eq = q @ robot.leg_exchange.T
    # link centres of mass: link j of E q sits where the mirror image of link n-j of q is
    c = link_com_positions(robot, q)
    assert np.abs(link_com_positions(robot, Eq) - mirror_points(robot, q, c[..., ::-1, :])).max() < 1e-12
    # inertia tensors in R0: I_j(Eq) = S R I_{n-j}(q) R^T S with the mirror reflection
    frames, frames_e = forward_kinematics(robot, q), forward_kinematics(robot, Eq)
    from reference.kinematics import mirror_view
    from reference.spatial import inverse_transform

    V = inverse_transform(mirror_view(robot, q))[..., :3, :3]
    S = np.diag([1.0, -1.0, 1.0])
    inertias = np.stack([link.inertia for link in robot.links])
    I0 = np.einsum("...jab,jbc,...jdc->...jad", frames[..., :3, :3], inertias, frames[..., :3, :3])
    I0e = np.einsum("...jab,jbc,...jdc->...jad", frames_e[..., :3, :3], inertias, frames_e[..., :3, :3])
    mirrored = np.einsum("ab,...bc,...jcd,...ed,fe->...jaf", S, V, I0[..., ::-1, :, :], V, S)
    assert np.abs(I0e - mirrored).max() < 1e-12
    # the feet: the sole corners of the new swing foot are the mirror of the stance sole
    corners = robot.sole_corners()
    F_e = swing_foot_pose(robot, Eq)
    swing_corners_e = np.einsum("...ab,kb->...ka", F_e[..., :3, :3], corners) + F_e[..., None, :3, 3]
    assert np.abs(swing_corners_e
                  - mirror_points(robot, q, np.broadcast_to(corners, swing_corners_e.shape))).max() < 1e-12


def test_exchange_mirrors_any_configuration(robot):
    _mirror_checks(robot, random_configurations(robot, 50, seed=4))


def crouched(robot):
    """A bent-knee standing configuration, mirrored onto the swing leg through E, so that q = E q."""
    return crouch(robot, 0.8)


def test_exchange_mirrors_double_support(robot):
    rng = np.random.default_rng(5)
    q0 = crouched(robot)
    half = robot.n_joints // 2
    checked = 0
    for _ in range(10):
        q = q0.copy()
        q[:half] += rng.uniform(-0.05, 0.05, half)
        F_guess = swing_foot_pose(robot, q)
        yaw = 0.0 if robot.planar else rng.uniform(-0.1, 0.1)
        target = flat_foot_pose(F_guess[1, 3], F_guess[2, 3] + rng.uniform(-0.1, 0.1) * robot.foot_length, yaw)
        qd = solve_swing_leg(robot, q, target)
        # both feet flat on the ground: every sole corner at height 0
        F = swing_foot_pose(robot, qd)
        corners = np.einsum("ab,kb->ka", F[:3, :3], robot.sole_corners()) + F[:3, 3]
        assert np.abs(corners[:, 0]).max() < 1e-9
        _mirror_checks(robot, qd)
        # and E q is a double-support configuration too
        Fe = swing_foot_pose(robot, qd @ robot.leg_exchange.T)
        corners_e = np.einsum("ab,kb->ka", Fe[:3, :3], robot.sole_corners()) + Fe[:3, 3]
        assert np.abs(corners_e[:, 0]).max() < 1e-9
        checked += 1
    assert checked == 10


def test_standing_centre_of_mass_is_between_the_feet(robot):
    com = center_of_mass(robot, np.zeros(robot.n_joints))
    F = swing_foot_pose(robot, np.zeros(robot.n_joints))
    assert com[1] == pytest.approx(F[1, 3] / 2, abs=1e-12)  # mid-plane
    assert -robot.foot_length < com[2] < 0.0  # above the soles
    assert com[0] > 0.0


def test_bad_configuration_names_the_argument(robot):
    with pytest.raises(ValueError, match="q must have shape"):
        forward_kinematics(robot, np.zeros(robot.n_joints + 1))
    q = np.zeros(robot.n_joints)
    q[2] = np.nan
    with pytest.raises(ValueError, match=r"q\[2\] = nan"):
        forward_kinematics(robot, q)


def test_forward_kinematics_is_batched(robot):
    q = random_configurations(robot, 12, seed=7).reshape(3, 4, robot.n_joints)
    T = forward_kinematics(robot, q)
    assert T.shape == (3, 4, robot.n_links, 4, 4)
    assert np.allclose(T[1, 2], forward_kinematics(robot, q[1, 2]))


@pytest.mark.parametrize("name", ROBOT_NAMES)
def test_unreachable_foot_raises(name):
    robot = get_robot(name)
    with pytest.raises(KinematicsError, match="residual"):
        solve_swing_leg(robot, np.zeros(robot.n_joints), flat_foot_pose(-0.1, 10.0))


def test_describe_command_prints_every_robot(capsys):
    from reference.robots.__main__ import main

    main([])
    out = capsys.readouterr().out
    assert all(f"# {name}:" in out for name in ROBOT_NAMES)
    with pytest.raises(SystemExit):
        main(["atlas"])


def test_spejbl_with_a_knee_offset_stays_mirror_symmetric():
    """Table 1's r10 = r4: a nonzero knee offset keeps the two legs mirror images (masses included)."""
    from reference.robots.spejbl import SpejblParameters, build

    robot = build(SpejblParameters(knee_offset=0.01))
    _mirror_checks(robot, random_configurations(robot, 20, seed=14))
    com = center_of_mass(robot, np.zeros(12))
    assert com[1] == pytest.approx(swing_foot_pose(robot, np.zeros(12))[1, 3] / 2, abs=1e-12)


def test_helpers_accept_robot_names_and_check_targets():
    q = np.zeros(12)
    assert np.allclose(center_of_mass("spejbl", q), center_of_mass(get_robot("spejbl"), q))
    with pytest.raises(ValueError, match="target must be a"):
        solve_swing_leg("spejbl", q, np.eye(3))
    with pytest.raises(ValueError, match=r"target\[0, 0\] = nan"):
        solve_swing_leg("spejbl", q, np.full((4, 4), np.nan))
    with pytest.raises(ValueError, match="robot name must be one of"):
        get_robot(["spejbl"])


def test_crouch_is_mirror_symmetric_and_keeps_the_torso_upright(robot):
    q = crouch(robot, 0.6)
    assert np.array_equal(robot.leg_exchange @ q, q)
    T = forward_kinematics(robot, q)
    assert np.allclose(T[robot.torso_link, :3, :3],
                       forward_kinematics(robot, np.zeros(robot.n_joints))[robot.torso_link, :3, :3])
    F = swing_foot_pose(robot, q)
    assert abs(F[0, 3]) < 1e-12  # both feet still flat on the ground
    with pytest.raises(ValueError, match="legs"):
        crouch(robot, 0.6, legs="arms")


@pytest.mark.parametrize("name", ROBOT_NAMES)
def test_joint_roles_are_mirrored_and_name_the_legs_structure(name):
    """Every joint has a role; the left leg's are the right leg's in mirror order (joint i and n-1-i);
    the pitch joints turn about the lateral axis (z_j parallel to y0 in the standing pose) and the
    ankle joints sit between the foot and the knee."""
    from reference.robots import JOINT_ROLES

    robot = get_robot(name)
    n = robot.n_joints
    roles = [j.role for j in robot.joints]
    assert all(r in JOINT_ROLES for r in roles) and roles == roles[::-1]
    frames = forward_kinematics(robot, np.zeros(n))
    for leg in (0, 1):
        knee = robot.joint_index("knee", leg)
        ankles = robot.ankle_joints(leg)
        assert ankles and all((i < knee) if leg == 0 else (i > knee) for i in ankles)
        for role in ("ankle_pitch", "knee", "hip_pitch"):
            axis = frames[robot.joint_index(role, leg) + 1, :3, 2]  # joint j turns about z of frame j + 1
            assert abs(abs(axis[1]) - 1.0) < 1e-12, (role, leg, axis)
    assert robot.has_role("hip_yaw") == (name == "spejbl")


def test_a_description_without_a_knee_role_is_refused():
    from reference.robots import spejbl

    real = spejbl.Joint

    def no_knee(*args, **kwargs):
        if kwargs.get("role") == "knee":
            kwargs["role"] = "hip_roll"  # a duplicate, and no knee left
        return real(*args, **kwargs)

    spejbl.Joint = no_knee
    try:
        with pytest.raises(ValueError, match="roles"):
            spejbl.build()
    finally:
        spejbl.Joint = real
