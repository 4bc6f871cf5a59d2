"""The env's fast per-step computations held against their plain counterparts: support polygon and
margin against the dynamics core's polygon distance, the one-call simulation snapshot against the
per-link accessors, the hip-centre velocity against a finite difference, the reference track against
the planner."""
import gymnasium as gym
import numpy as np
import pytest

import biped_envs  # noqa: F401
from biped_envs.contact import contact_cop, convex_hull, foot_contact, support_polygon, zmp_margin
from biped_envs.reference_track import ReferenceTrack
from reference.dynamics import signed_distance_to_polygon


def _random_sole(rng):
    """Corners (4, 3), in order around a tilted, turned, shifted rectangle."""
    L, W = rng.uniform(0.05, 0.3), rng.uniform(0.03, 0.15)
    local = np.array([[0, -W / 2, 0], [-L, -W / 2, 0], [-L, W / 2, 0], [0, W / 2, 0]])[::rng.choice([1, -1])]
    a, b = rng.uniform(-np.pi, np.pi), rng.uniform(-0.5, 0.5)
    Rz = np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])
    Ry = np.array([[np.cos(b), 0, np.sin(b)], [0, 1, 0], [-np.sin(b), 0, np.cos(b)]])
    return local @ (Rz @ Ry).T + rng.uniform(-0.3, 0.3, 3)


def test_support_polygon_and_margin_agree_with_the_plain_computations():
    rng = np.random.default_rng(0)
    for _ in range(300):
        soles = [_random_sole(rng), _random_sole(rng)]
        down = [(True, False), (False, True), (True, True)][rng.integers(3)]
        polygon = support_polygon(soles, down)
        expected = convex_hull(np.concatenate([s for s, d in zip(soles, down) if d])[:, :2])
        # the same vertices, counter-clockwise (positive area)
        assert sorted(map(tuple, polygon.round(12))) == sorted(map(tuple, expected.round(12)))
        x, y = polygon[:, 0], polygon[:, 1]
        assert x @ np.roll(y, -1) - y @ np.roll(x, -1) > 0
        for p in rng.uniform(-0.6, 0.6, (5, 2)):
            assert zmp_margin(p, polygon) == pytest.approx(float(signed_distance_to_polygon(p, polygon)), abs=1e-12)
            assert zmp_margin(p, polygon.tolist()) == zmp_margin(p, polygon)


def test_foot_contact_sums_forces_and_weights_the_cop():
    contacts = [(5, (0.1, 0.2, 0.0), 2.0), (5, (0.3, 0.0, 0.0), 6.0), (-1, (1.0, 1.0, 0.0), 4.0), (7, (9, 9, 0), 1.0)]
    forces, cop, other = foot_contact(contacts, (-1, 5))
    assert forces == [4.0, 8.0] and other
    assert np.allclose(cop, [(0.2 + 1.8 + 4.0) / 12.0, (0.4 + 4.0) / 12.0])
    assert np.array_equal(contact_cop(contacts, (-1, 5)), cop)
    assert foot_contact([], (-1, 5)) == ([0.0, 0.0], None, False)


@pytest.mark.parametrize("env_id", ["biped_envs/SpejblWalk-v2", "biped_envs/Planar7Walk-v2"])
def test_snapshot_matches_the_per_link_accessors(env_id):
    env = gym.make(env_id).unwrapped
    env.reset(seed=1)
    env.action_space.seed(1)  # reproducible random actions
    sim = env.sim
    for _ in range(30):
        obs, _, term, _, info = env.step(env.action_space.sample() * 0.2)
        snap = sim.snapshot()
        assert np.abs(snap.torso - sim.torso_pose()).max() < 1e-12
        for i in (0, 1):
            assert np.abs(snap.foot(i) - sim.link_pose(sim.foot_links[i])).max() < 1e-12
        q, qd = sim.joint_state()
        assert np.array_equal(snap.q, q) and np.array_equal(snap.qd, qd)
        # the quaternion is the torso frame's
        x, y, z, w = snap.torso_quaternion
        R = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                      [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                      [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
        assert np.abs(R - snap.torso[:3, :3]).max() < 1e-12
        assert np.allclose(info["hip_centre"], sim.hip_centre(), atol=1e-12)
        assert env.observation_layout.get(obs, "hip_height")[0] == np.float32(info["hip_centre"][2])
        if term:
            break
    env.close()


@pytest.mark.parametrize("env_id", ["biped_envs/SpejblWalk-v2", "biped_envs/Planar7Walk-v2"])
def test_hip_velocity_is_the_derivative_of_the_hip_position(env_id):
    """Over single physics steps, (hip(t + dt) - hip(t)) / dt equals the reported hip velocity at
    t + dt up to the step's own velocity change: Bullet integrates semi-implicitly, q(t + dt) = q(t) +
    qd(t + dt) dt, so the two differ by about |v(t + dt) - v(t)| (measured up to 0.95 of it on planar7
    over 12 action seeds); a wrong lever arm (the torso's centre-of-mass velocity instead) is off by
    |w x r|, 19-74 % of the speed, far above that bound."""
    # the start the bounds below were measured from (v1's reset at the cycle's start)
    env = gym.make(env_id, reference_state_init=False, keep_feet_on_ground=False).unwrapped
    env.reset(seed=2)
    env.action_space.seed(0)
    sim, dt = env.sim, env.sim.timestep
    rng = np.random.default_rng(0)
    worst, largest, step_change = 0.0, 0.0, 0.0
    for _ in range(5):
        env.step(env.action_space.sample() * 0.2)
        tau = rng.uniform(-0.2, 0.2, env.robot.n_joints) * sim.torque_limits
        for _ in range(10):
            frame = sim.read()
            h0, v0 = np.array(frame.hip), np.array(frame.hip_velocity)
            sim.step(tau)
            frame = sim.read()
            h1, v1 = np.array(frame.hip), np.array(frame.hip_velocity)
            worst = max(worst, np.abs((h1 - h0) / dt - v1).max())
            largest = max(largest, np.abs(v0).max())
            step_change = max(step_change, np.abs(v1 - v0).max())
    assert largest > 0.05  # it moved
    assert 1.5 * step_change < 0.1 * largest  # the bound below is tight enough to catch a lever-arm error
    assert worst < 1.5 * step_change
    env.close()


def test_reference_track_serves_the_planner_values():
    """q, qd and the extras exactly; the torques from the half-step table."""
    env = gym.make("biped_envs/SpejblWalk-v2").unwrapped
    gait, dt = env.gait, 0.001
    track = ReferenceTrack(gait, dt, chunk=50, torques=True, extras={"stance": gait.stance_leg})
    track.start(0.3217)
    for tick in (0, 7, 45, 46, 120, 3):  # across chunk boundaries, and back
        q, qd, tau = track.window(tick, 21)
        stance = track.extra("stance", tick, 21)
        times = 0.3217 + dt * np.arange(tick, tick + 21)
        q_ref, qd_ref, _ = gait.sample(times)
        assert np.array_equal(q, q_ref) and np.array_equal(qd, qd_ref)
        planned = gait.torques(times)
        # linear between the table's samples; the optimal gait's torque jumps at the spline knots (its
        # cubic pieces meet with continuous velocity, not acceleration): there the error is a blend
        assert np.abs(tau - planned).max() <= 1e-2 * np.abs(planned).max()
        assert np.median(np.abs(tau - planned)) <= 1e-4 * np.abs(planned).max()
        assert np.array_equal(stance, gait.stance_leg(times))
    env.close()


def test_batched_support_polygons_and_margins_equal_the_per_robot_ones():
    """:func:`support_polygons` and :func:`zmp_margins` over a batch give each robot the polygon (vertex
    for vertex, in order) and the margin :func:`support_polygon_points` and :func:`zmp_margin` give it
    alone: soles down one or both or neither, overlapping or apart, CoPs inside and out, planar too."""
    from biped_envs.contact import support_polygon_points, support_polygons, zmp_margins

    rng = np.random.default_rng(1)
    count = 400
    corners = np.stack([np.stack([_random_sole(rng)[:, :2] for _ in (0, 1)]) for _ in range(count)])
    corners[:50, 1] = corners[:50, 0] + rng.uniform(-0.02, 0.02, (50, 1, 2))  # overlapping soles
    corners[50:60, 1] = corners[50:60, 0]  # the same sole twice: repeated points
    down = rng.integers(0, 2, (count, 2)).astype(bool)
    down[:60] = True
    cops = rng.uniform(-0.6, 0.6, (count, 2))
    cops[::7] = np.nan  # no foot presses
    polygons, sizes = support_polygons(corners, down)
    for planar in (False, True):
        margins = zmp_margins(cops, polygons, sizes, planar=planar)
        for i in range(count):
            points = support_polygon_points([corners[i, 0], corners[i, 1]], down[i])
            if points is None:
                assert sizes[i] == 0 and not polygons[i].any() and np.isnan(margins[i])
                continue
            assert sizes[i] == len(points)
            assert np.array_equal(polygons[i, :sizes[i]], np.array(points)), i
            assert (polygons[i, sizes[i]:] == points[0]).all()
            if np.isnan(cops[i, 0]) or len(points) < 3:
                assert np.isnan(margins[i])
            elif planar:
                xs = [p[0] for p in points]
                assert margins[i] == min(cops[i, 0] - min(xs), max(xs) - cops[i, 0])
            else:
                assert margins[i] == pytest.approx(zmp_margin(cops[i], points), abs=1e-15)
