"""The generated URDF files: where they live, how they are (re)written, and which one to load."""
from __future__ import annotations

import hashlib
import tempfile
from pathlib import Path

from reference.robots import ROBOT_NAMES, Robot, get_robot

ASSET_DIR = Path(__file__).resolve().parent / "assets"


def asset_path(name: str, planar_rig: bool = False) -> Path:
    """Path of the committed URDF generated for the default robot ``name`` (its rigged variant)."""
    return ASSET_DIR / (f"{name}_planar.urdf" if planar_rig else f"{name}.urdf")


def write_assets(directory: Path | None = None) -> list[Path]:
    """Regenerate the URDF of every default robot (``python -m biped_envs.assets``)."""
    directory = Path(directory) if directory is not None else ASSET_DIR
    directory.mkdir(parents=True, exist_ok=True)
    paths = []
    for name in ROBOT_NAMES:
        robot = get_robot(name)
        for rig in ((False, True) if robot.planar else (False,)):
            path = directory / asset_path(name, rig).name
            path.write_text(robot.urdf(rig), encoding="utf-8")
            paths.append(path)
    return paths


def urdf_path(robot: Robot, planar_rig: bool = False) -> Path:
    """A URDF file that matches ``robot`` exactly.

    The committed asset when it is byte-identical to the description's URDF; otherwise (a robot built
    from modified parameters) a file in the temporary directory named by the text's hash — never a
    stale file.
    """
    text = robot.urdf(planar_rig)
    committed = asset_path(robot.name, planar_rig)
    if committed.is_file() and committed.read_text(encoding="utf-8") == text:
        return committed
    digest = hashlib.sha1(text.encode()).hexdigest()[:16]
    path = Path(tempfile.gettempdir()) / f"biped_envs_{robot.name}{'_planar' if planar_rig else ''}_{digest}.urdf"
    if not path.is_file():
        tmp = path.with_suffix(".tmp")
        tmp.write_text(text, encoding="utf-8")
        tmp.replace(path)
    return path
