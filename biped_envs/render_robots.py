"""Render each robot standing to a PNG, headless (PyBullet's TinyRenderer).

    python -m biped_envs.render_robots --out docs --env

writes ``docs/<robot>.png`` (and ``docs/env_<robot>.png``) for every robot, the README's pictures
(default ``--out runs/robots``).
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pybullet_data

from reference.robots import ROBOT_NAMES, get_robot

from .bullet import connect, load_robot, pb, set_configuration
from .registry import ROBOT_ENVS


def render_standing(name: str, width: int = 480, height: int = 480, q=None) -> np.ndarray:
    """RGB image (height, width, 3) uint8 of robot ``name`` standing at ``q`` (default: zero)."""
    robot = get_robot(name)
    q = np.zeros(robot.n_joints) if q is None else np.asarray(q, dtype=float)
    client = connect()
    try:
        pb.loadURDF(str(Path(pybullet_data.getDataPath()) / "plane.urdf"), physicsClientId=client)
        R = np.asarray(robot.world_from_base)
        body = load_robot(client, robot, fixed_base=True, base_rotation=R)
        set_configuration(client, body, q)
        # frame the whole robot: centre and size of its bounding box in the world
        boxes = np.array([pb.getAABB(body, j, physicsClientId=client) for j in range(-1, robot.n_joints)])
        lo, hi = boxes[:, 0].min(axis=0), boxes[:, 1].max(axis=0)
        extent = float(np.max(hi - lo))
        fov = 40.0
        distance = 0.75 * extent / np.tan(np.radians(fov / 2))
        view = pb.computeViewMatrixFromYawPitchRoll(cameraTargetPosition=list(0.5 * (lo + hi)), distance=distance,
                                                    yaw=50.0, pitch=-15.0, roll=0.0, upAxisIndex=2,
                                                    physicsClientId=client)
        proj = pb.computeProjectionMatrixFOV(fov=fov, aspect=width / height, nearVal=0.01, farVal=20.0,
                                             physicsClientId=client)
        _, _, rgba, _, _ = pb.getCameraImage(width, height, view, proj, renderer=pb.ER_TINY_RENDERER,
                                             lightDirection=[1.0, -1.0, 2.0], shadow=1, physicsClientId=client)
        return np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)[..., :3]
    finally:
        pb.disconnect(physicsClientId=client)


def render_env(name: str, width: int, height: int) -> np.ndarray:
    """A frame of the robot's walking env (rgb_array), a quarter of a half step after the reset."""
    import gymnasium as gym

    import biped_envs  # noqa: F401

    env = gym.make(ROBOT_ENVS[name].env_id, render_mode="rgb_array", width=width, height=height,
                   reference_state_init=False, reset_noise_scale=0.0)
    env.reset(seed=0)
    for _ in range(int(0.25 * env.unwrapped.gait.half_period / env.unwrapped.dt)):
        env.step(np.zeros(env.action_space.shape, dtype=np.float32))
    frame = env.render()
    env.close()
    return frame


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, default=Path("runs/robots"),
                        help="output directory (default: runs/robots; the README's pictures: docs)")
    parser.add_argument("--robot", choices=ROBOT_NAMES, action="append",
                        help="robot to render (repeatable; default: all)")
    parser.add_argument("--size", type=int, default=480, help="image width and height [pixels]")
    parser.add_argument("--env", action="store_true",
                        help="also render each robot's walking env at mid-stance to <out>/env_<robot>.png")
    args = parser.parse_args(argv)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    args.out.mkdir(parents=True, exist_ok=True)
    for name in args.robot or ROBOT_NAMES:
        image = render_standing(name, args.size, args.size)
        path = args.out / f"{name}.png"
        plt.imsave(path, image)
        print(f"wrote {path}")
        if args.env:
            path = args.out / f"env_{name}.png"
            plt.imsave(path, render_env(name, args.size, int(args.size * 0.75)))
            print(f"wrote {path}")


if __name__ == "__main__":
    main()
