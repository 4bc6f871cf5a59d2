import numpy as np
import pytest

from reference.spatial import (
    box_inertia,
    inverse_transform,
    kk_transform,
    matrix_from_quaternion_xyzw,
    matrix_from_rpy,
    quaternion_xyzw_from_matrix,
    rot_x,
    rot_z,
    rotation_angle,
    rpy_from_matrix,
)


def _random_rotation(rng):
    q = rng.normal(size=4)
    return matrix_from_quaternion_xyzw(q)


@pytest.mark.parametrize("pitch", [np.pi / 2, -np.pi / 2, None])
def test_rpy_round_trip_including_gimbal_lock(pitch):
    rng = np.random.default_rng(1)
    for _ in range(50):
        if pitch is None:
            R = _random_rotation(rng)
        else:
            R = matrix_from_rpy([rng.uniform(-3, 3), pitch, rng.uniform(-3, 3)])
        assert np.abs(matrix_from_rpy(rpy_from_matrix(R)) - R).max() < 1e-14


def test_quaternion_round_trip():
    rng = np.random.default_rng(2)
    for _ in range(50):
        R = _random_rotation(rng)
        assert np.abs(matrix_from_quaternion_xyzw(quaternion_xyzw_from_matrix(R)) - R).max() < 1e-14
    # the four branches of the conversion
    for R in [np.eye(3), rot_x(np.pi), rot_z(np.pi), matrix_from_rpy([0, np.pi, 0])]:
        assert np.abs(matrix_from_quaternion_xyzw(quaternion_xyzw_from_matrix(R)) - R).max() < 1e-14


def test_kk_transform_is_the_product_of_its_factors():
    def trans(v):
        T = np.eye(4)
        T[:3, 3] = v
        return T

    def rot(R):
        T = np.eye(4)
        T[:3, :3] = R
        return T

    a, d, th, r, g, b = 0.3, 0.12, -0.7, 0.05, 0.4, -0.02
    expected = rot(rot_z(g)) @ trans([0, 0, b]) @ rot(rot_x(a)) @ trans([d, 0, 0]) @ rot(rot_z(th)) @ trans([0, 0, r])
    assert np.abs(kk_transform(a, d, th, r, g, b) - expected).max() < 1e-15
    batched = kk_transform(a, d, np.array([th, 0.0]), r, g, b)
    assert batched.shape == (2, 4, 4)
    assert np.abs(batched[0] - expected).max() < 1e-15


def test_inverse_transform():
    rng = np.random.default_rng(3)
    T = np.eye(4)
    T[:3, :3] = _random_rotation(rng)
    T[:3, 3] = rng.normal(size=3)
    assert np.abs(inverse_transform(T) @ T - np.eye(4)).max() < 1e-14


def test_rotation_angle_small_and_large():
    assert rotation_angle(rot_x(1e-12)) == pytest.approx(1e-12, rel=1e-6)
    assert rotation_angle(rot_z(2.5)) == pytest.approx(2.5)


def test_box_inertia_matches_integration():
    # Monte-Carlo-free check: integrate x^2 over the box with a fine midpoint rule.
    size = np.array([0.3, 0.2, 0.1])
    n = 40
    grid = [(np.arange(n) + 0.5) / n * s - s / 2 for s in size]
    X, Y, Z = np.meshgrid(*grid, indexing="ij")
    mass = 2.0
    Ixx = mass * np.mean(Y ** 2 + Z ** 2)
    assert box_inertia(mass, size)[0] == pytest.approx(Ixx, rel=1e-3)
