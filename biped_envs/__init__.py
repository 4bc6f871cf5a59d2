"""Floor 2 of the house: PyBullet simulation of the robots described in :mod:`reference`.

The generated URDF files live in ``biped_envs/assets`` (regenerate with ``python -m biped_envs.assets``);
:mod:`biped_envs.bullet` loads them through an explicit PyBullet client; ``python -m
biped_envs.render_robots`` renders each robot standing.
"""
