"""Golden rollouts: seeded episodes of every env id x control x planner, hashed bit for bit.

``python -m tests.golden --write`` records the hashes in ``tests/data/golden_rollouts.json`` (done
once, on the code before a refactor); ``tests/biped_envs/test_golden.py`` replays the rollouts and
compares — both in the CPU-independent arithmetic of :data:`PORTABLE`. Each rollout: two seeded
episodes (random phase, default reset noise) of up to ``STEPS`` control steps, actions = the planner's
expert's plus seeded uniform noise, every observation, reward, reward term, flag and the scalar info
entries hashed in float64 bytes.
"""
from __future__ import annotations

import argparse
import hashlib
import json
import os
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np

import biped_envs
from biped_envs.registry import ENV_IDS, LEGACY_ENV_IDS

VERSIONS = {"v1": LEGACY_ENV_IDS["v1"], "v2": ENV_IDS}
"""The recorded sets: v1's before the env refactor of issue 13 (its ids kept registered to reproduce
them), v2's (the soles' friction exact) before the randomisation, pushes and terrain of issue 14,
re-recorded for v2's reset keeping the feet on the ground and for its free-floating gains in the air."""
IDS = VERSIONS["v1"]

CONTROLS = ("torque", "pd", "residual")
PLANNERS = ("optimal", "lipm", "cubic")
STEPS = 40
NOISE = 0.05
PORTABLE = {"OPENBLAS_CORETYPE": "Nehalem", "NPY_DISABLE_CPU_FEATURES": "X86_V3 X86_V4 AVX512_ICL AVX512_SPR",
            "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}
"""The arithmetic the hashes are recorded and replayed in. OpenBLAS picks its kernels by CPU, and numpy its
ufunc loops: the same code on another CPU sums in another order (measured: every case differs between
the Intel AVX-512 machine the hashes were first recorded on and an AMD EPYC, and all agree again with
OpenBLAS forced to that machine's SkylakeX kernel). With OpenBLAS's SSE kernel and numpy's baseline loops
forced, any x86-64 machine does the same arithmetic. numpy and OpenBLAS read these when they load, so the
rollouts run in a process of their own (:func:`portable_hashes`)."""
ROOT = Path(__file__).resolve().parent.parent
DATA = Path(__file__).resolve().parent / "data"
PATHS = {"v1": DATA / "golden_rollouts.json", "v2": DATA / "golden_rollouts_v2.json"}
PATH = PATHS["v1"]


def polygon_points(info) -> np.ndarray:
    """The support polygon's vertices (k, 2) [m] of a step's info (empty with no foot down): the first
    ``support_polygon_size`` rows of the padded array (before the fixed-shape info: the array itself,
    or None)."""
    polygon = info["support_polygon"]
    if "support_polygon_size" in info:
        return np.asarray(polygon, dtype=float)[:info["support_polygon_size"]]
    return np.zeros((0, 2)) if polygon is None else np.asarray(polygon, dtype=float)


EXTRA = {
    "spejbl/residual/optimal/no_feedforward": ("spejbl", "residual", "optimal", {"feedforward": False}),
    "planar7/pd/lipm/frame_skip_4": ("planar7", "pd", "lipm", {"frame_skip": 4, "reset_noise_scale": 0.02}),
    "dany_walker/residual/cubic/start_of_cycle": ("dany_walker", "residual", "cubic",
                                                  {"reference_state_init": False, "residual_scale": 0.1}),
    "spejbl/torque/optimal/weights": ("spejbl", "torque", "optimal", {"torque": 0.5, "progress": 1.0}),
}
"""Non-default keywords, each a case of its own."""


def rollout_hash(robot: str, control: str, planner: str, steps: int = STEPS, version: str = "v1", **kwargs) -> str:
    env = gym.make(VERSIONS[version][robot], control=control, planner=planner, **kwargs)
    # the torque-mode expert's bandwidth of the recording (its default became the env's in issue 14)
    expert = biped_envs.make_expert(env, **({"torque_frequency": 8.0} if control == "torque" else {}))
    digest = hashlib.sha256()

    def add(*values):
        for v in values:
            digest.update(np.asarray(v, dtype=np.float64).tobytes())

    rng = np.random.default_rng(11)
    for seed in (0, 1):
        obs, _ = env.reset(seed=seed)
        add(obs)
        for _ in range(steps):
            action = expert.predict(obs)[0] + rng.uniform(-NOISE, NOISE, env.action_space.shape)
            action = np.clip(action, -1, 1).astype(np.float32)
            obs, reward, terminated, truncated, info = env.step(action)
            terms = info["reward_terms"]
            add(obs, reward, terminated, truncated, [terms[k] for k in sorted(terms)],
                info["foot_forces"], info["hip_centre"], info["q_error"], info["torso_tilt"],
                info["torques"], info["torque_square_integral"], info["fall"], info["ground_contact"],
                info["diverged"], np.nan if info["zmp_margin"] is None else info["zmp_margin"],
                [np.nan, np.nan] if info["zmp"] is None else info["zmp"], polygon_points(info))
            if terminated or truncated:
                break
    env.close()
    return digest.hexdigest()


def all_hashes(version: str = "v1") -> dict:
    hashes = {f"{r}/{c}/{p}": rollout_hash(r, c, p, version=version) for r in IDS for c in CONTROLS for p in PLANNERS}
    hashes.update({key: rollout_hash(r, c, p, version=version, **kw) for key, (r, c, p, kw) in EXTRA.items()})
    return hashes


def portable(environ=os.environ) -> bool:
    """Whether ``environ`` is :data:`PORTABLE`'s."""
    return all(environ.get(k) == v for k, v in PORTABLE.items())


def portable_hashes(version: str) -> dict:
    """:func:`all_hashes` of ``version`` computed in a new process under :data:`PORTABLE`."""
    result = subprocess.run([sys.executable, "-m", "tests.golden", "--version", version, "--json"], cwd=ROOT,
                            env={**os.environ, **PORTABLE}, capture_output=True, text=True, check=False)
    if result.returncode:
        raise RuntimeError(f"the golden rollouts of {version} failed to run (exit {result.returncode}):\n"
                           f"{result.stderr[-4000:]}")
    return json.loads(result.stdout.splitlines()[-1])


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--write", action="store_true", help="record the hashes (only before a refactor)")
    parser.add_argument("--check", action="store_true", help="compare with the recorded hashes")
    parser.add_argument("--version", choices=sorted(VERSIONS), default="v1", help="which env version's set")
    parser.add_argument("--json", action="store_true", help="print the hashes as one JSON line (under PORTABLE)")
    args = parser.parse_args()
    if not portable():  # the arithmetic of the recordings: run again under it
        raise SystemExit(subprocess.run([sys.executable, "-m", "tests.golden", *sys.argv[1:]], cwd=ROOT,
                                        env={**os.environ, **PORTABLE}, check=False).returncode)
    hashes = all_hashes(args.version)
    if args.json:
        print(json.dumps(hashes))
        raise SystemExit(0)
    PATH = PATHS[args.version]
    recorded = json.loads(PATH.read_text(encoding="utf-8")) if args.check else {}
    for key, value in hashes.items():
        print(key, value, ("same" if recorded.get(key) == value else "DIFFERENT") if args.check else "")
    if args.check and any(recorded.get(k) != v for k, v in hashes.items()):
        raise SystemExit("golden rollouts differ")
    if args.write:
        PATH.write_text(json.dumps(hashes, indent=1) + "\n", encoding="utf-8")
        print("wrote", PATH)
