"""Sweeps of runs on the native vector env: beyond one machine, ``train.sweep --address`` on a Ray
cluster started apart from it (``ray start --head``, on the loopback, with token authentication: Ray's
default), two quick runs, then the cluster stopped; and a MuJoCo run's robustness panel measured on
PyBullet too, zero-shot."""
import json
import os
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _ray() -> str:
    ray = shutil.which("ray", path=str(Path(sys.executable).parent)) or shutil.which("ray")
    if ray is None:
        pytest.fail("the ray command is not installed (the README's install command installs it)")
    return ray


def test_a_sweep_runs_two_vector_env_runs_on_a_ray_head_started_apart(tmp_path):
    port = _free_port()
    # the head, its clients and its workers share one token (RAY_AUTH_TOKEN); nothing is written to ~/.ray
    env = dict(os.environ, RAY_AUTH_TOKEN=secrets.token_hex(32), OMP_NUM_THREADS="1")
    ray = _ray()
    # a short folder of its own (Ray's socket paths in it must stay within AF_UNIX's 107 bytes), and the head
    # in a session of its own, stopped by its process group: `ray stop` would kill every Ray on the machine
    temp = tempfile.mkdtemp(prefix="ray", dir="/tmp")
    command = [ray, "start", "--head", "--block", f"--port={port}", "--node-ip-address=127.0.0.1", "--num-cpus=2",
               "--include-dashboard=false", "--disable-usage-stats", f"--temp-dir={temp}"]
    head = subprocess.Popen(command, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    address = f"127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + 120
        while subprocess.run([ray, "status", "--address", address], env=env, capture_output=True).returncode != 0:
            assert head.poll() is None and time.monotonic() < deadline, "the Ray head did not come up"
            time.sleep(1)
        out = tmp_path / "sweep"
        sweep = subprocess.run([sys.executable, "-m", "train.sweep", "--robots", "spejbl", "--seeds", "2",
                                "--variants", "nominal", "--quick", "--engine", "mujoco", "--batched", "4",
                                "--address", address, "--out", str(out)],
                               env=env, capture_output=True, text=True, timeout=900)
        assert sweep.returncode == 0, sweep.stdout[-3000:] + sweep.stderr[-3000:]
    finally:
        os.killpg(head.pid, signal.SIGTERM)
        try:
            head.wait(timeout=60)
        except subprocess.TimeoutExpired:
            os.killpg(head.pid, signal.SIGKILL)
            head.wait()
        left = subprocess.run(["pgrep", "-f", temp], capture_output=True, text=True).stdout.split()
        shutil.rmtree(temp, ignore_errors=True)
    assert not left, f"Ray processes of the head left running: {left}"
    statuses = [json.loads((out / f"spejbl_optimal_nominal_mujoco_batched4_seed{seed}_quick" / "status.json")
                           .read_text()) for seed in (0, 1)]
    for status in statuses:
        assert status["state"] == "done", status.get("error")
        assert status["spec"]["engine"] == "mujoco" and status["spec"]["batched"] == 4
        assert "BC+DAgger+PPO (PyBullet, zero-shot)" in status["summaries"]
    a, b = statuses
    assert a["began"] < b["ended"] and b["began"] < a["ended"]  # side by side on the cluster's two CPUs
    assert (out / "report.md").stat().st_size > 0


def test_a_mujoco_runs_panel_is_measured_on_pybullet_too(tmp_path):
    """A sweep run on the vector env (MuJoCo) measures its robustness panel on MuJoCo and, zero-shot, on
    PyBullet: the expert's and the fine-tuned policy's, each its own file and row."""
    from tests.train.test_sweep import PANEL
    from train.sweep import RunSpec, sweep

    spec = RunSpec("spejbl", "optimal", 0, quick=True, engine="mujoco", batched=4,
                   overrides={"ppo_timesteps": 1024, "ppo_n_steps": 256, "critic_warmup_timesteps": 512,
                              "dataset_steps": 100, "dagger_steps": 100, "bc_epochs": 4, "eval_steps": 60},
                   panel=PANEL)
    status, = sweep([spec], tmp_path, say=lambda *a, **k: None)
    assert status["state"] == "done", status.get("error")
    assert set(status["panels"]) == {"expert", "bc_dagger_ppo", "expert_pybullet", "bc_dagger_ppo_pybullet"}
    run = tmp_path / spec.name
    for name in status["panels"]:
        result = json.loads((run / f"panel_{name}.json").read_text())
        assert result["base"]["engine"] == ("pybullet" if name.endswith("_pybullet") else "mujoco"), name


def _batch_threads_here() -> int:
    from train.batched import batch_threads

    return batch_threads()


def test_a_run_as_a_ray_task_gives_its_batch_the_tasks_cpus_and_one_alone_every_core():
    """Runs side by side on Ray (each a task of one CPU) each step their robots on one thread, so that two
    batches do not share the cores twice over; a run in a process of its own uses every core (0)."""
    from reference.optimal.parallel import RayRunner

    assert _batch_threads_here() == 0
    runner = RayRunner(num_cpus=2, verbose=False)
    try:
        assert runner.map(_batch_threads_here, [(), ()]) == [1, 1]
        assert _batch_threads_here() == 0  # the driver of a local Ray is no task
    finally:
        runner.shutdown()
