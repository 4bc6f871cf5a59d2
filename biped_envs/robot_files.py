"""The generated robot files — URDF (PyBullet) and MJCF (MuJoCo): where they live, how they are
(re)written, and which one to load."""
from __future__ import annotations

import hashlib
import re
import tempfile
from pathlib import Path

import numpy as np

from reference.robots import ROBOT_NAMES, Robot, get_robot

ASSET_DIR = Path(__file__).resolve().parent / "assets"

FORMATS = {"urdf": ("urdf", Robot.urdf), "mjcf": ("xml", Robot.mjcf)}
"""Model format -> (file extension, the description's generator)."""


def asset_path(name: str, planar_rig: bool = False, format: str = "urdf") -> Path:
    """Path of the committed model file (``format`` "urdf" or "mjcf") generated for the default robot
    ``name`` (its rigged variant)."""
    extension = _format(format)[0]
    return ASSET_DIR / (f"{name}_planar.{extension}" if planar_rig else f"{name}.{extension}")


def _format(format: str):
    if format not in FORMATS:
        raise ValueError(f"format must be one of {sorted(FORMATS)}, got {format!r}")
    return FORMATS[format]


def write_assets(directory: Path | None = None) -> list[Path]:
    """Regenerate the URDF and MJCF files of every default robot (``python -m biped_envs.assets``)."""
    directory = Path(directory) if directory is not None else ASSET_DIR
    directory.mkdir(parents=True, exist_ok=True)
    paths = []
    for name in ROBOT_NAMES:
        robot = get_robot(name)
        for rig in ((False, True) if robot.planar else (False,)):
            for format, (_, generate) in FORMATS.items():
                path = directory / asset_path(name, rig, format).name
                path.write_text(generate(robot, rig), encoding="utf-8")
                paths.append(path)
    return paths


_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


def same_model_text(a: str, b: str, rtol: float = 1e-12) -> bool:
    """Whether two model texts describe the same robot: the text outside the numbers equal to the letter,
    the numbers to ``rtol`` relative (1e-15 absolute). Not bytes: the inertias' principal frames come out
    of LAPACK's eigensolver, whose last bits depend on the CPU's OpenBLAS kernel (an AMD EPYC and the
    Intel machine that wrote the assets differ in the last digit of a few of Dany Walker's quaternions),
    while a changed description differs by far more."""
    if _NUMBER.split(a) != _NUMBER.split(b):
        return False
    x = np.array([float(v) for v in _NUMBER.findall(a)])
    y = np.array([float(v) for v in _NUMBER.findall(b)])
    return x.shape == y.shape and bool(np.allclose(x, y, rtol=rtol, atol=1e-15))


def model_path(robot: Robot, planar_rig: bool = False, format: str = "urdf") -> Path:
    """A model file (``format`` "urdf" or "mjcf") that matches ``robot``.

    The committed asset when it describes the same robot as the description's text (:func:`same_model_text`:
    on every CPU, the one file); otherwise (a robot built from modified parameters) a file in the temporary
    directory named by the text's hash — never a stale file.
    """
    extension, generate = _format(format)
    text = generate(robot, planar_rig)
    committed = asset_path(robot.name, planar_rig, format)
    if committed.is_file() and same_model_text(committed.read_text(encoding="utf-8"), text):
        return committed
    digest = hashlib.sha1(text.encode()).hexdigest()[:16]
    rig = "_planar" if planar_rig else ""
    path = Path(tempfile.gettempdir()) / f"biped_envs_{robot.name}{rig}_{digest}.{extension}"
    if not path.is_file():
        tmp = path.with_suffix(".tmp")
        tmp.write_text(text, encoding="utf-8")
        tmp.replace(path)
    return path


def urdf_path(robot: Robot, planar_rig: bool = False) -> Path:
    """:func:`model_path` of the URDF (the file PyBullet loads)."""
    return model_path(robot, planar_rig, "urdf")


def mjcf_path(robot: Robot, planar_rig: bool = False) -> Path:
    """:func:`model_path` of the MJCF (the robot MuJoCo loads)."""
    return model_path(robot, planar_rig, "mjcf")
