"""Floor 2 of the house: PyBullet simulation of the robots described in :mod:`reference`, and the
Gymnasium environments in which they track the planners' reference gaits.

``import biped_envs`` registers one env id per robot of :data:`biped_envs.registry.ROBOT_ENVS`:
``biped_envs/SpejblWalk-v2``, ``biped_envs/Planar7Walk-v2`` (kept in the sagittal plane by a rig of two
prismatic joints and a pitch joint) and ``biped_envs/DanyWalkerWalk-v2``. The generated URDF files live
in ``biped_envs/assets`` (regenerate with ``python -m biped_envs.assets --out biped_envs/assets``).
"""
import os

# MuJoCo picks its OpenGL platform when it is first imported: headless EGL for the envs' offscreen
# rendering (engine="mujoco"), unless the user chose one (biped_envs.mujoco_sim)
os.environ.setdefault("MUJOCO_GL", "egl")

from .registry import ENV_IDS, ROBOT_ENVS, register_all  # noqa: E402

register_all()


def make_expert(env, **kwargs):
    """The planner's expert policy for an env made by ``gym.make``: ``predict(obs, deterministic=True)
    -> (action, None)`` (see :mod:`biped_envs.experts`)."""
    from .experts import PlannerExpert

    return PlannerExpert(env, **kwargs)


__all__ = ["ENV_IDS", "ROBOT_ENVS", "make_expert"]
