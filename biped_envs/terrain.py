"""The ground the robot walks on: flat, a constant slope, or a rough heightfield.

The envs' world frame is the ground's: x forward, y left, z normal to the mean ground. A **slope** of
pitch theta (uphill walking forward positive) and roll phi (the left side up positive) is that world
with gravity turned: g = R^T (0, 0, -9.81), R = R_y(-theta) R_x(phi) the slope's axes in a z-up frame.
A rigid world turned as a whole moves alike, so this is the slope exactly, and the contacts, the
measured ZMP, the support polygon and the reset's placement stay those of a ground at z = 0; the
torso's orientation and rate in the observation are what an IMU reads, relative to gravity (the z-up
frame).

A **rough ground** is a heightfield of cell ``roughness_cell`` [m] with heights uniform in
[-a/2, a/2] (a = ``roughness`` [m]), drawn per episode from the env's seeded generator; it is flat
(height 0) over the first two strides around the start, where the resets place the robot, and
``ground_height(x, y)`` reads it (a ray cast), for the hip's height above the ground under it. The
field spans FIELD_BACK behind the start to FIELD_LENGTH ahead (16 m: the fastest gait walks 5.6 m in
the registered 1000 control steps), FIELD_WIDTH wide; beyond it there is no ground.
"""
from __future__ import annotations

import math

import numpy as np

from reference.spatial import quaternion_xyzw_from_matrix, quaternion_xyzw_product

from .config import TerrainConfig

FIELD_LENGTH, FIELD_WIDTH, FIELD_BACK = 16.0, 4.0, 1.0
"""[m] the heightfield's extent: from FIELD_BACK behind the start to FIELD_LENGTH ahead, FIELD_WIDTH wide."""


def slope_rotation(pitch: float, roll: float) -> np.ndarray:
    """R (3, 3): the slope's axes (columns) in a z-up frame, R_y(-pitch) R_x(roll) [rad]."""
    cp, sp, cr, sr = math.cos(pitch), math.sin(pitch), math.cos(roll), math.sin(roll)
    Ry = np.array([[cp, 0.0, -sp], [0.0, 1.0, 0.0], [sp, 0.0, cp]])  # x -> (cos, 0, sin): uphill
    Rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])  # y -> (0, cos, sin): left side up
    return Ry @ Rx


class Terrain:
    """The ground of an env's config (:class:`~biped_envs.config.TerrainConfig`).

    Args:
        config: the terrain group. flat_length: [m] the flat patch ahead of the start (the resets'
        footprints: two strides and a sole).
    """

    def __init__(self, config: TerrainConfig, flat_length: float):
        self.config = config
        self.sloped = bool(config.slope_pitch or config.slope_roll)
        self.rough = bool(config.roughness)
        self.rotation = slope_rotation(config.slope_pitch, config.slope_roll)
        """The ground frame's axes in the gravity-aligned (z-up) frame."""
        self.gravity = self.rotation.T @ np.array([0.0, 0.0, -9.81])
        """[m/s^2] gravity in the ground frame."""
        self._rotation_quaternion = tuple(float(v) for v in quaternion_xyzw_from_matrix(self.rotation))
        self.flat_length = float(flat_length)
        cell = config.roughness_cell
        self.rows = int(round((FIELD_LENGTH + FIELD_BACK) / cell)) + 1  # along x
        self.columns = int(round(FIELD_WIDTH / cell)) + 1  # along y
        self.origin = np.array([-FIELD_BACK, -0.5 * FIELD_WIDTH])
        """(x, y) [m] of the heightfield's first grid point."""

    def heights(self, rng) -> np.ndarray:
        """(rows * columns,) heights [m], row (x) index fastest: PyBullet's heightfield order; flat over
        [-FIELD_BACK, flat_length] in x."""
        a, cell = self.config.roughness, self.config.roughness_cell
        h = rng.uniform(-0.5 * a, 0.5 * a, (self.columns, self.rows))
        x = self.origin[0] + cell * np.arange(self.rows)
        h[:, x <= self.flat_length] = 0.0
        return h.ravel()

    def quaternion_to_gravity_frame(self, quaternion) -> tuple:
        """An orientation (x, y, z, w) given in the ground frame, in the gravity-aligned frame."""
        if not self.sloped:
            return quaternion
        return quaternion_xyzw_product(self._rotation_quaternion, quaternion)
