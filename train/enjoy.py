"""Run a saved policy in its env, as rl_zoo3's ``enjoy`` does: load, reset, predict, step, report.

    python -m train.enjoy runs/spejbl_optimal/bc_dagger_ppo [--episodes 3] [--steps 1200] [--onnx]
                          [--gif runs/enjoy.gif]

The checkpoint (:func:`train.learning.save_checkpoint`: SB3 ``.zip``, normaliser, config) names its env:
the robot's id with the config's planner, control and task keywords (the nominal task, not its training
world). ``--onnx`` runs the exported ONNX file beside it instead (:mod:`train.export`), in onnxruntime.
Prints each episode's return, length, distance and whether it fell.
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np


def policy_of(checkpoint, onnx: bool = False):
    """obs -> action of a checkpoint (deterministic), from SB3 or from its exported ``.onnx``."""
    checkpoint = Path(checkpoint)
    if onnx:
        import onnxruntime

        session = onnxruntime.InferenceSession(str(checkpoint.with_suffix(".onnx")), providers=["CPUExecutionProvider"])
        return lambda obs: session.run(["action"], {"observation": np.asarray(obs, np.float32)[None]})[0][0]
    from .learning import load_checkpoint

    model, normalizer = load_checkpoint(checkpoint)
    return lambda obs: model.predict(normalizer(obs), deterministic=True)[0]


def enjoy(checkpoint, episodes: int = 3, steps: int = 1200, seed: int = 0, onnx: bool = False, frames=None) -> list:
    """[(return, length, distance [m], fell)] of ``episodes`` episodes of at most ``steps`` control steps
    from seeds ``seed``, ``seed + 1``, ...; ``frames``: a list to append rendered frames to."""
    from .config import TrainConfig
    from .data import make_env
    from .learning import checkpoint_config, checkpoint_stem

    checkpoint = checkpoint_stem(checkpoint)
    config = TrainConfig.from_dict(checkpoint_config(checkpoint))
    env = make_env(config, max_episode_steps=steps, render_mode="rgb_array" if frames is not None else None)
    act = policy_of(checkpoint, onnx)
    rows = []
    try:
        for e in range(episodes):
            obs, _ = env.reset(seed=seed + e)
            x0, total, n, fell = env.unwrapped.frame.hip[0], 0.0, 0, False
            while True:
                obs, reward, terminated, truncated, _ = env.step(act(obs))
                total, n = total + reward, n + 1
                if frames is not None:
                    frames.append(env.render())
                if terminated or truncated:
                    fell = bool(terminated)
                    break
            rows.append((total, n, float(env.unwrapped.frame.hip[0] - x0), fell))
    finally:
        env.close()
    return rows


def main(argv=None) -> None:
    from .config import checkpoint_argument

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("checkpoint", type=checkpoint_argument, help="checkpoint path (with or without .zip)")
    parser.add_argument("--episodes", type=int, default=3)
    parser.add_argument("--steps", type=int, default=1200)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--onnx", action="store_true", help="run the exported .onnx beside the checkpoint")
    parser.add_argument("--gif", type=Path, default=None, help="write the episodes' frames as a GIF")
    args = parser.parse_args(argv)
    frames = [] if args.gif else None
    for e, (ret, n, distance, fell) in enumerate(enjoy(args.checkpoint, args.episodes, args.steps, args.seed,
                                                        args.onnx, frames)):
        print(f"episode {e + 1}: return {ret:.1f}, {n} steps, {distance:.3f} m" + (", fell" if fell else ""))
    if frames:
        from PIL import Image

        images = [Image.fromarray(f) for f in frames[::5]]
        args.gif.parent.mkdir(parents=True, exist_ok=True)
        images[0].save(args.gif, save_all=True, append_images=images[1:], duration=50, loop=0)
        print(f"wrote {args.gif}")


if __name__ == "__main__":
    main()
