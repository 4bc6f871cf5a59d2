"""The defects found by trying the envs as a new user would (issue 13), one test each, and the
acceptance checks of the env architecture: vector envs, dropped envs, input checks."""
import ast
import copy
import gc
import os
import pickle
import re
import socket
import subprocess
import sys
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.error import ResetNeeded

import biped_envs  # noqa: F401  (registers the ids)
from biped_envs.bullet import pb
from biped_envs.registry import ENV_IDS

IDS = list(ENV_IDS.values())
ROOT = Path(__file__).resolve().parents[2]


def connected_clients() -> int:
    """PyBullet clients connected in this process."""
    return sum(pb.getConnectionInfo(physicsClientId=i)["isConnected"] for i in range(1024))


# ---------------------------------------------------------------- 1. vector envs
@pytest.mark.timeout(300)
@pytest.mark.parametrize("mode", ["sync", "async"])
@pytest.mark.parametrize("env_id", IDS)
def test_make_vec_runs_a_thousand_random_steps_and_closes(env_id, mode):
    """info entries keep their shapes (the support polygon was 4x2 or 6x2, zmp None or (2,)), so
    Gymnasium stacks them through falls and autoresets; the vector env closes promptly."""
    vec = gym.make_vec(env_id, num_envs=2, vectorization_mode=mode)
    vec.action_space.seed(0)
    vec.reset(seed=0)
    ends = 0
    for _ in range(1000):
        obs, reward, term, trunc, info = vec.step(vec.action_space.sample())
        ends += int(np.sum(term | trunc))
    assert obs.shape == (2,) + vec.single_observation_space.shape and np.all(np.isfinite(obs))
    assert info["support_polygon"].shape == (2, 8, 2) and info["zmp"].shape == (2, 2)
    assert ends > 0  # random actions fall: the autoreset path ran
    start = time.perf_counter()
    vec.close()
    assert time.perf_counter() - start < 5.0


def _make_planar7():

    return gym.make("biped_envs/Planar7Walk-v2")


@pytest.mark.timeout(300)
def test_sb3_subproc_vec_env_steps_through_falls():
    from stable_baselines3.common.vec_env import SubprocVecEnv

    vec = SubprocVecEnv([_make_planar7, _make_planar7], start_method="spawn")
    vec.seed(0)
    vec.reset()
    rng = np.random.default_rng(0)
    dones = 0
    for _ in range(300):
        _, _, done, infos = vec.step(rng.uniform(-1, 1, (2, 6)).astype(np.float32))
        dones += int(done.sum())
    assert dones > 0 and infos[0]["support_polygon"].shape == (8, 2)
    start = time.perf_counter()
    vec.close()
    assert time.perf_counter() - start < 5.0


@pytest.mark.parametrize("env_id", IDS)
def test_info_entries_keep_their_shape_and_dtype(env_id):
    env = gym.make(env_id)
    env.reset(seed=0)
    env.action_space.seed(0)
    seen = {}
    for _ in range(200):
        _, _, term, trunc, info = env.step(env.action_space.sample())
        for key, value in info.items():
            if key == "reward_terms":
                continue
            kind = (np.shape(value), np.asarray(value).dtype)
            assert seen.setdefault(key, kind) == kind, key
        if term or trunc:
            env.reset()
    env.close()


# ---------------------------------------------------------------- 2. render sizes
@pytest.mark.parametrize("key, value", [("width", -1), ("height", -5), ("width", 10 ** 6), ("height", 0),
                                        ("width", 0), ("width", 64.5), ("height", True), ("width", "64")])
def test_bad_render_sizes_are_refused_and_leave_no_client(key, value):
    before = connected_clients()
    with pytest.raises(ValueError, match=key):
        gym.make(IDS[0], render_mode="rgb_array", **{key: value})
    assert connected_clients() == before


# ---------------------------------------------------------------- 3. dropped envs
def test_dropped_envs_release_their_clients():
    gc.collect()
    before = connected_clients()
    for _ in range(100):
        env = gym.make(IDS[0])
        env.reset(seed=0)
        del env
    gc.collect()
    assert connected_clients() == before


# ---------------------------------------------------------------- 4. human rendering without a display
def _free_display_number() -> int:
    for n in range(97, 60, -1):
        if not os.path.exists(f"/tmp/.X11-unix/X{n}"):
            with socket.socket() as s:
                if s.connect_ex(("127.0.0.1", 6000 + n)) != 0:
                    return n
    pytest.skip("no free X display number")


def test_human_render_with_an_unreachable_display_raises_instead_of_exiting():
    """With DISPLAY set but no X server, PyBullet's GUI connection ends the process (exit 1): the env
    probes the display first and raises DisplayError; the process lives on."""
    code = ("import gymnasium as gym, biped_envs\n"
            "from biped_envs.bullet import DisplayError\n"
            "try:\n    gym.make('biped_envs/SpejblWalk-v2', render_mode='human')\n"
            "except DisplayError as e:\n    print('DisplayError:', e)\n"
            "print('still alive')\n")
    env = dict(os.environ, DISPLAY=f":{_free_display_number()}")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=ROOT,
                         timeout=120)
    assert out.returncode == 0, out.stderr
    assert "DisplayError: render_mode='human' needs a display" in out.stdout and "still alive" in out.stdout


def test_display_probe_sees_a_listening_x_socket(monkeypatch):
    """The socket probe (used where libX11 is absent) answers True while something listens on the
    display's TCP port, False once it is gone."""
    import ctypes.util

    from biped_envs.bullet import x_display_reachable

    real = ctypes.util.find_library
    monkeypatch.setattr(ctypes.util, "find_library", lambda name: None if name == "X11" else real(name))
    n = _free_display_number()
    server = socket.socket()
    server.bind(("127.0.0.1", 6000 + n))
    server.listen(1)
    try:
        assert x_display_reachable(f"127.0.0.1:{n}.0")
    finally:
        server.close()
    assert not x_display_reachable(f"127.0.0.1:{n}")
    assert not x_display_reachable("nonsense")


# ---------------------------------------------------------------- 5. reward weights and scales
@pytest.mark.parametrize("key", ["torque", "progress", "tracking_joint_position", "tracking_torso_scale"])
@pytest.mark.parametrize("value", [float("nan"), float("inf"), "1.0", None, -0.1, True])
def test_bad_reward_weights_are_refused(key, value):
    if key.endswith("_scale") and value == -0.1:
        value = 0.0  # a kernel scale must be positive
    with pytest.raises(ValueError, match=key):
        gym.make(IDS[0], **{key: value})


def test_reward_weights_take_effect():
    """A weight given as a keyword scales its term (and zero switches it off)."""
    base, heavy = gym.make(IDS[0]), gym.make(IDS[0], torque=0.5, alive=0.0)
    for env in (base, heavy):
        env.reset(seed=0)
    a = np.zeros(12, dtype=np.float32)
    terms_base, terms_heavy = base.step(a)[4]["reward_terms"], heavy.step(a)[4]["reward_terms"]
    assert terms_heavy["cost_torque"] == pytest.approx(10 * terms_base["cost_torque"], rel=1e-12)
    assert terms_heavy["reward_alive"] == 0.0 and terms_base["reward_alive"] == 0.2
    base.close()
    heavy.close()


# ---------------------------------------------------------------- 6. copies and stepping before reset
@pytest.mark.parametrize("duplicate", [copy.deepcopy, lambda env: pickle.loads(pickle.dumps(env))])
def test_a_copied_env_inside_its_wrappers_asks_for_a_reset_then_replays(duplicate):
    env = gym.make(IDS[2])
    first, _ = env.reset(seed=3)
    twin = duplicate(env)
    with pytest.raises(ResetNeeded, match="reset"):
        twin.step(np.zeros(10, dtype=np.float32))
    again, _ = twin.reset(seed=3)
    assert np.array_equal(first, again)
    a = np.full(10, 0.1, dtype=np.float32)
    assert np.array_equal(env.step(a)[0], twin.step(a)[0])
    # the copy took the random generator along: the next unseeded resets agree too
    assert np.array_equal(env.reset()[0], twin.reset()[0])
    env.close()
    twin.close()


def test_stepping_the_bare_env_before_reset_raises_reset_needed():
    env = gym.make(IDS[0]).unwrapped
    with pytest.raises(ResetNeeded):
        env.step(np.zeros(12))
    env.close()


# ---------------------------------------------------------------- 7. keyword types
@pytest.mark.filterwarnings("ignore:.*render_mode")  # Gymnasium's own warning before the env refuses it
@pytest.mark.parametrize("key, value", [("feedforward", "no"), ("reference_state_init", "False"),
                                        ("feedforward", 1), ("frame_skip", True), ("frame_skip", "10"),
                                        ("frame_skip", 2.5), ("pd_frequency", "40"), ("residual_scale", "0.3"),
                                        ("sim_timestep", np.nan), ("control", 0), ("fall_tilt", 4.0),
                                        ("robot", "spejbel"), ("speed", "0.2"), ("render_mode", "rgb")])
def test_keywords_of_the_wrong_type_name_themselves_and_leave_no_client(key, value):
    before = connected_clients()
    with pytest.raises(ValueError, match=key):
        gym.make(IDS[0], **{key: value})
    assert connected_clients() == before


def test_numpy_scalars_are_numbers_and_numpy_bools_bools():
    env = gym.make(IDS[0], frame_skip=np.int64(5), pd_frequency=np.float32(40.0), feedforward=np.bool_(True)).unwrapped
    assert env.frame_skip == 5 and type(env.frame_skip) is int and env.config.control.feedforward is True
    env.close()


# ---------------------------------------------------------------- 8. actions
@pytest.mark.parametrize("action, message", [
    (["0.1"] * 12, "real numbers"), (np.ones(12, dtype=bool), "real numbers"),
    (np.array([0.1] * 12, dtype=object), "real numbers"), (np.full(12, 0.1 + 0.2j), "real numbers"),
    (None, "got None"), (np.zeros(11), r"shape \(12,\)"), (np.full(12, np.inf), "finite")])
def test_bad_actions_are_refused_before_the_simulation_moves(action, message):
    env = gym.make(IDS[0])
    env.reset(seed=0)
    before = env.unwrapped.sim.joint_state()
    with pytest.raises(ValueError, match=message):
        env.step(action)
    after = env.unwrapped.sim.joint_state()
    assert all(np.array_equal(a, b) for a, b in zip(before, after))
    env.close()


def test_plain_lists_and_integer_arrays_are_actions():
    env = gym.make(IDS[0])
    env.reset(seed=0)
    a = env.step([0.0] * 12)[0]
    env.reset(seed=0)
    b = env.step(np.zeros(12, dtype=np.int64))[0]
    assert np.array_equal(a, b)
    env.close()


# ---------------------------------------------------------------- newcomer findings
def test_making_and_stepping_an_env_prints_nothing():
    """PyBullet's build banner (written by its C code at import) is silenced: a script that makes an env
    and steps it prints only what it prints itself."""
    code = ("import gymnasium as gym, biped_envs\n"
            "env = gym.make('biped_envs/Planar7Walk-v2')\nenv.reset(seed=0)\nenv.step(env.action_space.sample())\n"
            "env.close()\nprint('done')\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout == "done\n" and out.stderr == ""


def test_observation_offsets_are_not_typed_by_hand():
    """No module indexes an observation by position: entries are read through the layout. A batch's rows
    (robots) are selected with every entry kept, ``obs[rows, :]``."""
    pattern = re.compile(r"\bobs(ervation)?\[(?![^\]]*, :\])")
    assert pattern.search("q_ref = obs[2 * n + 15: 3 * n + 15]") and pattern.search("q = obs[:n]")
    assert pattern.search("lead = obs[:, 62]") and not pattern.search("obs[ids, :] = new[ids, :]")
    files = [p for folder in ("biped_envs", "train", "benchmarks", "tests") for p in (ROOT / folder).rglob("*.py")
             if p.name not in ("observation.py", "test_robustness.py")]
    hits = [f"{p.relative_to(ROOT)}:{i}" for p in files for i, line in enumerate(p.read_text().splitlines(), 1)
            if pattern.search(line)]
    assert hits == []


# ---------------------------------------------------------------- no reading of the env's privates
ENV_NAMES = {"env", "u", "unwrapped", "e", "twin", "clone", "environment"}


def _private_env_reads(path: Path):
    tree = ast.parse(path.read_text(encoding="utf-8"))
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and node.attr.startswith("_") and not node.attr.startswith("__"):
            owner = node.value
            name = owner.id if isinstance(owner, ast.Name) else owner.attr if isinstance(owner, ast.Attribute) else ""
            if name in ENV_NAMES:
                yield f"{path.relative_to(ROOT)}:{node.lineno}: {ast.unparse(node)}"


def test_no_module_outside_the_env_reads_its_private_attributes():
    """Outside ``biped_envs/walk_env.py`` nothing reads ``env._something``: what the expert, the
    evaluation, the benchmarks and the tests need is public (the control law, the track, the frame)."""
    files = [p for folder in ("biped_envs", "train", "benchmarks", "tests") for p in (ROOT / folder).rglob("*.py")
             if p.name != "walk_env.py"]
    offenders = [hit for p in files for hit in _private_env_reads(p)]
    assert offenders == []


def test_the_private_read_lint_catches_one(tmp_path):
    probe = ROOT / "tests" / "biped_envs" / "_probe_private_read.py"
    probe.write_text("def f(env):\n    return env._track\n", encoding="utf-8")
    try:
        assert list(_private_env_reads(probe)) == ["tests/biped_envs/_probe_private_read.py:2: env._track"]
    finally:
        probe.unlink()
