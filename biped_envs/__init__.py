"""Floor 2 of the house: PyBullet simulation of the robots described in :mod:`reference`, and the
Gymnasium environments in which they track the planners' reference gaits.

``import biped_envs`` registers ``biped_envs/SpejblWalk-v1``, ``biped_envs/Planar7Walk-v1`` (kept in the
sagittal plane by a rig of two prismatic joints and a pitch joint) and ``biped_envs/DanyWalkerWalk-v1``.
The generated URDF files live in ``biped_envs/assets`` (regenerate with ``python -m biped_envs.assets``).
"""
from gymnasium.envs.registration import register

# PD bandwidth per robot [rad/s]: the 3D robots need 40 rad/s to hold their yaw and roll; planar7's
# torque limits (150-200 N m for 70 kg) saturate above about 25 rad/s (measured: biped_envs.experts
# report and tests/biped_envs/test_experts.py)
register(id="biped_envs/SpejblWalk-v1", entry_point="biped_envs.walk_env:BipedWalkEnv",
         kwargs={"robot": "spejbl", "pd_frequency": 40.0}, max_episode_steps=1000)
register(id="biped_envs/Planar7Walk-v1", entry_point="biped_envs.walk_env:BipedWalkEnv",
         kwargs={"robot": "planar7", "pd_frequency": 20.0}, max_episode_steps=1000)
register(id="biped_envs/DanyWalkerWalk-v1", entry_point="biped_envs.walk_env:BipedWalkEnv",
         kwargs={"robot": "dany_walker", "pd_frequency": 40.0}, max_episode_steps=1000)


def make_expert(env, **kwargs):
    """The planner's expert policy for an env made by ``gym.make``: ``predict(obs, deterministic=True)
    -> (action, None)`` (see :mod:`biped_envs.experts`)."""
    from .experts import PlannerExpert

    return PlannerExpert(env, **kwargs)
