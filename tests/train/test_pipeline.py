"""The learning floor: configuration, datasets, behaviour cloning (it walks), determinism, checkpoints,
and the pipeline's quick mode end to end."""
import json

import numpy as np
import pytest
import torch

from train.config import load_config
from train.data import Normalizer, collect, load_dataset, make_env, save_dataset
from train.evaluate import evaluate
from train.learning import (
    behaviour_cloning,
    load_checkpoint,
    make_vec_env,
    new_model,
    save_checkpoint,
    student_function,
)


@pytest.fixture(autouse=True)
def one_thread():
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)


def test_config_comes_from_the_robot_file_and_rejects_unknown_keys():
    config = load_config("spejbl")
    assert config.control == "pd" and config.env_id == "biped_envs/SpejblWalk-v2"
    assert load_config("spejbl", quick=True).ppo_timesteps < config.ppo_timesteps
    with pytest.raises(ValueError, match="unknown override"):
        load_config("spejbl", learning_rate=1.0)
    with pytest.raises(ValueError, match="robot must be one of"):
        load_config("atlas")
    # the env keywords of the run's envs are checked when the config is made, not at a stage's gym.make
    for overrides, named in (({"planner": "foo"}, "planner must be one of"), ({"env_kwargs": {"bogus": 1}}, "bogus"),
                             ({"train_world": {"mass_scale": (1.2, 0.8)}}, "train_world: mass_scale"),
                             ({"scratch_env_kwargs": {"pd_centre": "nominal"}}, r"scratch_env_kwargs .*pd_centre")):
        with pytest.raises(ValueError, match=named):
            load_config("spejbl", **overrides)
    # PPO from scratch's env is checked only where the run makes it
    assert load_config("spejbl", scratch_env_kwargs={"pd_centre": "nominal"}, scratch_timesteps=0).scratch_budget == 0


def test_dataset_round_trip_keeps_arrays_and_metadata(tmp_path):
    config = load_config("dany_walker", quick=True)
    data = collect(config, 1, 20, 0.01, seed=3, log=lambda *a: None)
    assert data["obs"].shape == (20, 55) and data["actions"].shape == (20, 10)
    assert not np.array_equal(data["actions"], data["executed"])  # the DART noise
    assert np.abs(data["executed"] - data["actions"]).max() < 0.1
    save_dataset(tmp_path / "d.npz", data, {"robot": "dany_walker", "seed": 3})
    loaded, meta = load_dataset(tmp_path / "d.npz")
    assert meta == {"robot": "dany_walker", "seed": 3}
    for key in data:
        assert np.array_equal(loaded[key], data[key])


def _clone(config, data, normalizer):
    vec = make_vec_env(config, normalizer, n_envs=1)
    model = new_model(config, vec)
    behaviour_cloning(model.policy, normalizer(data["obs"]), data["actions"], config.bc_epochs,
                      config.bc_batch_size, config.bc_learning_rate, config.seed, log=lambda *a: None)
    return model, vec


def test_behaviour_cloning_and_a_short_ppo_run_are_bit_identical_twice():
    config = load_config("spejbl", quick=True)
    data = collect(config, 1, 100, 0.01, seed=0, log=lambda *a: None)
    normalizer = Normalizer.fit(data["obs"])
    states = []
    for _ in range(2):
        model, vec = _clone(config, data, normalizer)
        bc_state = {k: v.clone() for k, v in model.policy.state_dict().items()}
        model.learn(256)
        states.append((bc_state, model.policy.state_dict()))
        vec.close()
    for (bc_a, ppo_a), (bc_b, ppo_b) in zip([states[0]], [states[1]]):
        for key in bc_a:
            assert torch.equal(bc_a[key], bc_b[key]), key
            assert torch.equal(ppo_a[key], ppo_b[key]), key
    assert any(not torch.equal(states[0][0][k], states[0][1][k]) for k in states[0][0])  # PPO changed it


def test_checkpoint_round_trip_resume_and_space_mismatch(tmp_path):
    config = load_config("spejbl", quick=True)
    data = collect(config, 1, 60, 0.01, seed=0, log=lambda *a: None)
    normalizer = Normalizer.fit(data["obs"])
    model, vec = _clone(config, data, normalizer)
    path = save_checkpoint(model, normalizer, config, tmp_path / "bc")
    assert json.loads((tmp_path / "bc.json").read_text())["robot"] == "spejbl"
    loaded, loaded_normalizer = load_checkpoint(path, vec)
    obs = normalizer(data["obs"][:20])
    assert np.array_equal(model.predict(obs, deterministic=True)[0], loaded.predict(obs, deterministic=True)[0])
    assert np.array_equal(loaded_normalizer.mean, normalizer.mean)
    # training resumes where it stopped
    loaded.learn(512, reset_num_timesteps=False)
    assert loaded.num_timesteps == model.num_timesteps + 512
    vec.close()
    other = make_env(load_config("dany_walker", quick=True))
    with pytest.raises(ValueError, match="observation_space"):
        load_checkpoint(path, other)
    other.close()
    # a model of 2 training envs runs in one env (the robustness panel's, an evaluation's)
    two = make_vec_env(config, normalizer, n_envs=2)
    wide = new_model(config, two)
    wide_path = save_checkpoint(wide, normalizer, config, tmp_path / "two_envs")
    two.close()
    one = make_env(config, normalizer)
    single, _ = load_checkpoint(wide_path, one)
    assert single.n_envs == 1
    assert np.array_equal(single.predict(obs, deterministic=True)[0], wide.predict(obs, deterministic=True)[0])
    one.close()


def test_cloned_policy_walks_ten_steps_on_spejbl_with_the_optimal_gait():
    """BC alone (0 PPO steps), the robot's configuration: >= 10 half steps without a fall."""
    config = load_config("spejbl")
    data = collect(config, config.dataset_episodes, config.dataset_steps, config.dart_sigma, config.seed,
                   log=lambda *a: None)
    normalizer = Normalizer.fit(data["obs"])
    model, vec = _clone(config, data, normalizer)
    vec.close()
    result = evaluate(student_function(model.policy), config, normalizer, episodes=1, steps=700, seed=500)
    s = result["summary"]
    assert s["falls per episode"] == 0 and s["half steps"] >= 10, s


@pytest.mark.parametrize("planner", ["optimal", pytest.param("lipm", marks=pytest.mark.slow),
                                     pytest.param("cubic", marks=pytest.mark.slow)])
def test_pipeline_quick_mode_writes_its_report(tmp_path, planner):
    """The whole pipeline in quick mode, for each planner (the LIPM and cubic runs in the slow suite)."""
    from train.pipeline import main

    main(["--robot", "dany_walker", "--planner", planner, "--quick", "--out", str(tmp_path)])
    run = tmp_path / f"dany_walker_{planner}_quick"
    table = (run / "evaluation.md").read_text()
    for name in ("expert", "BC", "BC+DAgger", "BC+DAgger+PPO", "PPO scratch"):
        assert f"| {name} |" in table
    for f in ("dataset.npz", "bc.zip", "bc_dagger.zip", "bc_dagger_ppo.zip", "ppo_scratch.zip",
              "learning_curves.csv", "learning_curves.png", "tracking_and_cop.png", "timings.json"):
        assert (run / f).stat().st_size > 0, f
    _, meta = load_dataset(run / "dataset.npz")
    assert meta["robot"] == "dany_walker" and meta["planner"] == planner
    # PPO from scratch acts about the nominal pose (its checkpoint's config says so, for its env); the others not
    assert json.loads((run / "ppo_scratch.json").read_text())["env_kwargs"]["pd_center"] == "nominal"
    assert "pd_center" not in json.loads((run / "bc_dagger_ppo.json").read_text())["env_kwargs"]
    # TensorBoard: SB3's PPO scalars with the per-term rewards, the imitation losses, the evaluations
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    def scalars(folder):
        events = EventAccumulator(str(folder))
        events.Reload()
        return {tag: [e.value for e in events.Scalars(tag)] for tag in events.Tags()["scalars"]}

    imitation = scalars(run / "tensorboard" / "imitation")
    config = json.loads((run / "config.json").read_text())
    assert len(imitation["imitation/nll"]) == config["bc_epochs"] * (config["dagger_rounds"] + 1)
    assert np.isfinite(imitation["imitation/nll"]).all()
    assert imitation["eval/expert/falls_per_episode"] == [0.0]
    for run_name in ("finetune_1", "scratch_1"):
        ppo = scalars(run / "tensorboard" / run_name)
        assert "rollout/ep_rew_mean" in ppo and "train/value_loss" in ppo
        assert "reward_terms/reward_alive" in ppo and "reward_terms/cost_torque" in ppo
        assert all(v <= 0 for v in ppo["reward_terms/cost_torque"])


def test_critic_warmup_leaves_the_actor_and_trains_the_critic():
    from dataclasses import replace

    from train.learning import _actor_parameters, finetune

    config = replace(load_config("spejbl", quick=True), ppo_timesteps=1024, critic_warmup_timesteps=1024)
    data = collect(config, 1, 60, 0.01, seed=0, log=lambda *a: None)
    normalizer = Normalizer.fit(data["obs"])
    model, vec = _clone(config, data, normalizer)
    with torch.no_grad():
        model.policy.log_std.fill_(config.ppo_log_std)
    actor = [p.clone() for p in _actor_parameters(model.policy)]
    critic = [p.clone() for name, p in model.policy.named_parameters() if "value" in name]
    finetune(model, config, log=lambda *a: None)  # the whole budget is warm-up
    assert all(torch.equal(a, b) for a, b in zip(actor, _actor_parameters(model.policy)))
    after = [p for name, p in model.policy.named_parameters() if "value" in name]
    assert any(not torch.equal(a, b) for a, b in zip(critic, after))
    vec.close()


def test_the_randomised_variant_trains_in_its_world_and_is_evaluated_in_the_nominal_task():
    config = load_config("planar7", variant="randomised", quick=True)
    assert config.variant == "randomised" and config.train_world["friction_scale"] == [0.45, 1.1]
    world, task = make_env(config, world=True).unwrapped, make_env(config).unwrapped
    assert world.config.randomization.enabled and world.pushes.random
    assert not task.config.randomization.enabled and not task.pushes.active
    assert world.observation_space == task.observation_space  # one policy for both
    _, info = world.reset(seed=0)
    assert 0.45 <= info["randomization"]["friction_scale"] <= 1.1
    assert load_config("planar7").train_world == {}
    # the imitation stages see the training world unless told otherwise
    from dataclasses import replace

    varied = collect(config, 1, 30, 0.0, seed=1, log=lambda *a: None)
    nominal = collect(replace(config, imitate_in_train_world=False), 1, 30, 0.0, seed=1, log=lambda *a: None)
    plain = collect(load_config("planar7", quick=True), 1, 30, 0.0, seed=1, log=lambda *a: None)
    assert np.array_equal(nominal["obs"], plain["obs"]) and not np.array_equal(varied["obs"], plain["obs"])
    with pytest.raises(ValueError, match="variant must be"):
        load_config("planar7", variant="stormy")


def test_a_scratch_budget_of_zero_skips_the_stage_and_the_report_reads_without_it(tmp_path):
    from train.pipeline import report_only, run

    config = load_config("spejbl", quick=True, scratch_timesteps=0, ppo_timesteps=1024, dataset_steps=100,
                         dagger_steps=100, eval_steps=60, bc_epochs=4)
    summaries = run(config, tmp_path)
    assert list(summaries) == ["expert", "BC", "BC+DAgger", "BC+DAgger+PPO"]
    assert not (tmp_path / "ppo_scratch.zip").exists()
    assert "PPO scratch" not in (tmp_path / "evaluation.md").read_text()
    again = report_only(config, tmp_path, log=lambda *a, **k: None)
    assert again["BC+DAgger+PPO"] == summaries["BC+DAgger+PPO"]  # deterministic evaluation of the same checkpoint


def test_a_per_joint_exploration_std_reaches_the_policy_and_bad_ones_are_refused():
    from dataclasses import replace

    from train.learning import finetune

    stds = [-3.0 - 0.25 * k for k in range(12)]
    config = replace(load_config("spejbl", quick=True, ppo_log_std=stds), ppo_timesteps=512,
                     critic_warmup_timesteps=512)  # the whole budget is warm-up: the actor, log std included, frozen
    assert config.ppo_log_std == tuple(stds)
    data = collect(config, 1, 60, 0.01, seed=0, log=lambda *a: None)
    normalizer = Normalizer.fit(data["obs"])
    model, vec = _clone(config, data, normalizer)
    finetune(model, config, log=lambda *a: None)
    assert torch.equal(model.policy.log_std.detach(), torch.tensor(stds, dtype=model.policy.log_std.dtype))
    with pytest.raises(ValueError, match="ppo_log_std has 3 entries"):
        finetune(model, replace(config, ppo_log_std=(-3.0, -3.0, -3.0)), log=lambda *a: None)
    vec.close()
    for bad in ([], [-3.0, float("nan")], "low"):
        with pytest.raises(ValueError, match="ppo_log_std"):
            load_config("spejbl", ppo_log_std=bad)


def test_planar7s_scratch_run_acts_in_pd_about_the_nominal_pose_where_its_students_act_in_residual():
    from biped_envs.control import nominal_pose

    config = load_config("planar7", variant="residual_nominal", quick=True)
    scratch = config.scratch()
    assert config.control == "residual" and scratch.control == "pd" and scratch.scratch_control is None
    env = make_env(scratch).unwrapped
    assert env.controller.mode == "pd"
    # a zero action holds the nominal pose, +-0.5 rad about it: not the mid-range crouch, not the reference
    assert np.allclose(env.controller.pd_target(np.zeros(env.action_space.shape)), nominal_pose(env.gait))
    assert np.allclose(env.controller.pd_half_range, 0.5)
    env.close()
    with pytest.raises(ValueError, match="scratch_control"):
        load_config("planar7", scratch_control="velocity")


def test_an_anchored_fine_tuning_records_its_kl_per_rollout_and_an_unanchored_one_none(tmp_path):
    from dataclasses import replace

    from train.learning import finetune
    from train.pipeline import anchor_kl_second_half, read_learning_curves, write_learning_curves

    base = replace(load_config("spejbl", quick=True), ppo_timesteps=2048, critic_warmup_timesteps=512)
    data = collect(base, 1, 60, 0.01, seed=0, log=lambda *a: None)
    normalizer = Normalizer.fit(data["obs"])
    curves = {}
    for name, config in (("anchored", replace(base, ppo_anchor_kl=0.1)), ("free", base)):
        model, vec = _clone(config, data, normalizer)
        curves[name] = finetune(model, config, log=lambda *a: None)
        vec.close()
    anchored, free = np.array(curves["anchored"]), np.array(curves["free"])
    assert anchored.shape[1] == 5 and np.isnan(free[:, 3]).all()
    assert (np.diff(anchored[:, 4]) > 0).all() and anchored[0, 4] > 0  # the wall time of each rollout
    warm = anchored[:, 0] <= 512
    assert np.isnan(anchored[warm, 3]).all()  # the warm-up's rollouts: no anchored update before them
    after = anchored[~warm & np.isfinite(anchored[:, 3]), 3]
    assert len(after) >= 1 and (after >= 0).all() and after.max() > 0  # PPO moved the actor off its clone
    # the curves' file keeps the KL, and the second half's mean is read from it
    write_learning_curves(tmp_path / "learning_curves.csv",
                          {"BC+DAgger+PPO": curves["anchored"], "PPO scratch": [(512, 1.0, 2.0)]})
    read = read_learning_curves(tmp_path / "learning_curves.csv")
    np.testing.assert_array_equal(np.array(read["BC+DAgger+PPO"]), anchored)
    assert np.isnan(read["PPO scratch"][0][3])
    half = anchored[(anchored[:, 0] >= anchored[-1, 0] / 2) & np.isfinite(anchored[:, 3]), 3]
    assert anchor_kl_second_half(read["BC+DAgger+PPO"]) == pytest.approx(half.mean())
    assert np.isnan(anchor_kl_second_half(read["PPO scratch"])) and np.isnan(anchor_kl_second_half([]))
    assert np.isnan(anchor_kl_second_half([(1.0, 2.0, 3.0)]))  # a file of before the KL column


def test_the_quick_pipeline_runs_every_stage_on_the_vector_env_and_evaluates_on_pybullet_zero_shot(tmp_path):
    """``--engine mujoco --batched 8``: the datasets, DAgger and evaluations on MuJoCo, both PPO stages on
    the native vector env of 8 robots (its seeds, the batch's rollout of 8 x n_steps), and every policy
    evaluated zero-shot on PyBullet as well (rows of its own)."""
    from train.pipeline import main

    main(["--robot", "spejbl", "--quick", "--engine", "mujoco", "--batched", "8", "--out", str(tmp_path)])
    run = tmp_path / "spejbl_optimal_mujoco_batched8_quick"
    table = (run / "evaluation.md").read_text()
    for name in ("expert", "BC", "BC+DAgger", "BC+DAgger+PPO", "PPO scratch"):
        assert f"| {name} |" in table and f"| {name} (PyBullet, zero-shot) |" in table, name
    config = json.loads((run / "config.json").read_text())
    assert config["ppo_batched"] and config["ppo_n_envs"] == 8 and config["env_kwargs"]["engine"] == "mujoco"
    assert json.loads((run / "bc_dagger_ppo.json").read_text())["ppo_batched"]
    from train.pipeline import read_learning_curves

    rollout = 8 * config["ppo_n_steps"]  # the batch's rollout: 8 robots x n_steps
    for name, rows in read_learning_curves(run / "learning_curves.csv").items():
        assert rows and all(row[0] % rollout == 0 for row in rows), name
    with pytest.raises(SystemExit):  # the batch is MuJoCo's
        main(["--robot", "spejbl", "--quick", "--batched", "8", "--out", str(tmp_path)])
