"""The generated robot files — URDF (PyBullet) and MJCF (MuJoCo): where they live, how they are
(re)written, and which one to load."""
from __future__ import annotations

import hashlib
import tempfile
from pathlib import Path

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


def model_path(robot: Robot, planar_rig: bool = False, format: str = "urdf") -> Path:
    """A model file (``format`` "urdf" or "mjcf") that matches ``robot`` exactly.

    The committed asset when it is byte-identical to the description's text; otherwise (a robot built
    from modified parameters) a file in the temporary directory named by the text's hash — never a
    stale file.
    """
    extension, generate = _format(format)
    text = generate(robot, planar_rig)
    committed = asset_path(robot.name, planar_rig, format)
    if committed.is_file() and committed.read_text(encoding="utf-8") == text:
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
