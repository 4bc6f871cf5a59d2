"""Floor 1 of the house: robot descriptions, kinematics, dynamics and gait planners.

Pure numpy/scipy: this package never imports pybullet, gymnasium or torch.
"""
__version__ = "0.1.0"
