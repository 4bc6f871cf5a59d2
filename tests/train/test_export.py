"""A checkpoint exported to ONNX acts as the checkpoint does: raw observation in, env action out."""
from __future__ import annotations

import json

import numpy as np
import pytest
import torch
from stable_baselines3.common.vec_env import DummyVecEnv

from train.config import load_config
from train.data import Normalizer, make_env
from train.export import export, parity
from train.learning import new_model, save_checkpoint


@pytest.fixture(scope="module")
def checkpoint(tmp_path_factory):
    config = load_config("spejbl", quick=True)
    env = make_env(config)
    rng = np.random.default_rng(0)
    obs = [env.reset(seed=s)[0] for s in range(4)]
    for _ in range(40):
        obs.append(env.step(rng.uniform(-0.2, 0.2, env.action_space.shape))[0])
    normalizer = Normalizer.fit(obs)
    model = new_model(config, DummyVecEnv([lambda: make_env(config, normalizer)]))
    with torch.no_grad():  # a policy whose actions reach the bounds (a fresh one's are ~0.01): the clip counts
        model.policy.action_net.weight.mul_(200.0)
    path = save_checkpoint(model, normalizer, config, tmp_path_factory.mktemp("ckpt") / "policy")
    out = export(path.with_suffix(""), path.with_suffix(".onnx"), env)
    yield path.with_suffix(""), out, env, np.array(obs, dtype=np.float32)
    env.close()


def test_onnx_matches_the_checkpoint_on_1000_observations(checkpoint):
    ckpt, onnx_path, _, visited = checkpoint
    rng = np.random.default_rng(1)
    rows = rng.integers(len(visited), size=1000)
    many = visited[rows] + rng.normal(0.0, 0.05, (1000, visited.shape[1])).astype(np.float32)
    assert parity(onnx_path, ckpt, many) <= 1e-5


def test_onnx_actions_are_clipped_to_the_action_space_and_drive_the_env(checkpoint):
    import onnxruntime

    _, onnx_path, env, obs = checkpoint
    session = onnxruntime.InferenceSession(str(onnx_path), providers=["CPUExecutionProvider"])
    actions = session.run(["action"], {"observation": obs})[0]
    assert actions.shape == (len(obs), env.action_space.shape[0]) and actions.dtype == np.float32
    assert np.abs(actions).max() == 1.0  # the weights above push some past the bounds: clipped
    o, _ = env.reset(seed=7)
    for _ in range(5):
        o, *_ = env.step(session.run(["action"], {"observation": o[None]})[0][0])


def test_onnx_metadata_names_the_env_and_the_observation(checkpoint):
    import onnx

    _, onnx_path, env, _ = checkpoint
    meta = {p.key: p.value for p in onnx.load(str(onnx_path)).metadata_props}
    assert meta["control"] == "pd" and meta["env_id"] == env.spec.id
    entries = json.loads(meta["observation_entries"])
    assert entries[0][:3] == ["joint_position", 0, env.unwrapped.robot.n_joints]
    assert json.loads(meta["config"])["robot"] == "spejbl"


def test_parity_refuses_observations_of_the_wrong_shape(checkpoint):
    ckpt, onnx_path, _, visited = checkpoint
    with pytest.raises(ValueError, match="observations must have shape"):
        parity(onnx_path, ckpt, np.delete(visited, -1, axis=1))


def test_the_enjoy_loop_runs_the_checkpoint_and_its_onnx_file_alike(checkpoint):
    from train.enjoy import enjoy

    ckpt, _, _, _ = checkpoint
    sb3 = enjoy(ckpt, episodes=2, steps=25, seed=3)
    deployed = enjoy(ckpt, episodes=2, steps=25, seed=3, onnx=True)
    assert [r[1] for r in sb3] == [r[1] for r in deployed]
    for a, b in zip(sb3, deployed):
        assert a[0] == pytest.approx(b[0], rel=1e-3) and a[2] == pytest.approx(b[2], abs=1e-3)


def test_a_checkpoint_is_found_with_or_without_suffix_and_a_missing_one_is_named(checkpoint, tmp_path, capsys):
    from train import commands, enjoy, export, robustness, sim_to_sim
    from train.learning import checkpoint_config, checkpoint_stem

    ckpt, _, _, _ = checkpoint
    assert {checkpoint_stem(ckpt.with_suffix(s) if s else ckpt) for s in ("", ".zip", ".json", ".onnx")} == {ckpt}
    assert checkpoint_config(ckpt.with_suffix(".zip"))["robot"] == "spejbl"
    missing = tmp_path / "nothing" / "bc"
    named = r"no policy checkpoint at .*nothing/bc \(no bc.zip, bc.json, bc.normalizer.npz\)"
    with pytest.raises(FileNotFoundError, match=named):
        checkpoint_stem(missing)
    # every command that takes a checkpoint says so and exits as argparse does, before loading anything
    for main, argv in ((enjoy.main, [str(missing)]), (export.main, [str(missing)]),
                       (commands.main, ["--policy", str(missing)]),
                       (robustness.main, ["--robot", "spejbl", "--policy", str(missing)]),
                       (sim_to_sim.main, ["--policies", str(missing), "--out", str(tmp_path / "s2s")])):
        with pytest.raises(SystemExit) as exit_:
            main(argv)
        assert exit_.value.code == 2 and "no policy checkpoint at" in capsys.readouterr().err
    half = tmp_path / "half" / "policy"  # a checkpoint without its normaliser
    half.parent.mkdir()
    for suffix in (".zip", ".json"):
        half.with_suffix(suffix).write_bytes(ckpt.with_suffix(suffix).read_bytes())
    with pytest.raises(FileNotFoundError, match=r"no policy.normalizer.npz"):
        checkpoint_stem(half)
