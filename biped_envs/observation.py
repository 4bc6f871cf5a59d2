"""The named observation layout: every entry's name, size, unit and bounds, and its slice.

The env publishes its layout (``env.observation_layout``); the expert, the evaluation and the tests
read entries by name (``layout.get(obs, "phase")``), never by hand-typed offsets.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Entry:
    """One named block of the observation."""

    name: str
    size: int
    unit: str
    doc: str
    low: np.ndarray
    high: np.ndarray


class ObservationLayout:
    """Ordered named entries of a flat float32 observation.

    >>> from reference.robots import get_robot
    >>> layout = walking_layout(get_robot("planar7"))
    >>> layout["phase"], layout.size
    (slice(27, 29, None), 39)
    """

    def __init__(self, entries):
        self.entries = tuple(entries)
        self.slices, start = {}, 0
        for e in self.entries:
            if e.name in self.slices:
                raise ValueError(f"observation entry {e.name!r} appears twice")
            self.slices[e.name] = slice(start, start + e.size)
            start += e.size
        self.size = start
        self.low = np.concatenate([e.low for e in self.entries]).astype(np.float32)
        self.high = np.concatenate([e.high for e in self.entries]).astype(np.float32)

    def __getitem__(self, name: str) -> slice:
        if name not in self.slices:
            raise KeyError(f"no observation entry {name!r}; the entries are {list(self.slices)}")
        return self.slices[name]

    def __contains__(self, name: str) -> bool:
        return name in self.slices

    def get(self, obs, name: str) -> np.ndarray:
        """The entry ``name`` of an observation (..., size) (a view)."""
        return np.asarray(obs)[..., self[name]]

    @property
    def structure(self) -> dict:
        """{name: size}, Gymnasium's ``observation_structure``."""
        return {e.name: e.size for e in self.entries}

    def markdown(self) -> str:
        """The layout as a Markdown table (entries, name, quantity, unit)."""
        rows = ["| entries | name | quantity | unit |", "|---|---|---|---|"]
        for e in self.entries:
            s = self.slices[e.name]
            rows.append(f"| {s.start}:{s.stop} | `{e.name}` | {e.doc} | {e.unit} |")
        return "\n".join(rows)


OBSERVATION_ENTRIES = ("joint_position", "joint_velocity", "torso_quaternion", "torso_angular_velocity", "hip_height",
                       "hip_velocity", "foot_forces", "phase", "reference_joint_position", "reference_joint_velocity")
"""The walking envs' observation entries, in order (:func:`walking_layout`)."""
COMMAND_ENTRIES = ("command", "reference_speed")
"""The entries a speed-command env (a gait library's) appends."""
LEAD_ENTRY = "reference_lead"
"""The entry an env with ``observe_reference_lead`` appends, last."""


def walking_layout(robot, commands: bool = False, lead: bool = False) -> ObservationLayout:
    """The walking envs' observation for ``robot`` (n joints: 4 n + 15 entries, + 2 with ``commands``:
    the commanded speed and the reference's own, + 1 with ``lead``: the reference hip's lead). Every
    bound is finite; joint speeds are bounded at 10x their limits (the divergence threshold)."""
    n = robot.n_joints
    vmax = 10 * np.asarray(robot.velocity_limits, dtype=float)

    def box(size, high, low=None):
        high = np.broadcast_to(np.asarray(high, dtype=float), (size,)).copy()
        return (-high if low is None else np.broadcast_to(np.asarray(low, dtype=float), (size,)).copy()), high

    def entry(name, size, unit, doc, bounds):
        return Entry(name, size, unit, doc, *bounds)

    layout = ObservationLayout([
        entry("joint_position", n, "rad", "joint positions q", box(n, 2 * np.pi)),
        entry("joint_velocity", n, "rad/s", "joint velocities qd", box(n, vmax)),
        entry("torso_quaternion", 4, "1", "torso orientation, quaternion (x, y, z, w), w >= 0", box(4, 1.0)),
        entry("torso_angular_velocity", 3, "rad/s", "torso angular velocity (world axes)", box(3, 100.0)),
        entry("hip_height", 1, "m", "hip-centre height", box(1, 10.0)),
        entry("hip_velocity", 3, "m/s", "hip-centre linear velocity (world)", box(3, 20.0)),
        entry("foot_forces", 2, "1", "normal ground force on the right, left foot / (m g)", box(2, 50.0, 0.0)),
        entry("phase", 2, "1", "gait phase at the next control step (sin, cos)", box(2, 1.0)),
        entry("reference_joint_position", n, "rad", "reference q at the next control step", box(n, 2 * np.pi)),
        entry("reference_joint_velocity", n, "rad/s", "reference qd at the next control step", box(n, vmax)),
    ] + ([
        entry("command", 1, "m/s", "commanded forward speed of the current half step", box(1, 10.0, 0.0)),
        entry("reference_speed", 1, "m/s", "the current reference half step's own mean speed (d / Ts)",
              box(1, 10.0, 0.0)),
    ] if commands else []) + ([
        entry(LEAD_ENTRY, 1, "m", "the reference hip centre's x gone on beyond the robot's since the episode's start",
              box(1, 100.0)),
    ] if lead else []))
    expected = OBSERVATION_ENTRIES + (COMMAND_ENTRIES if commands else ()) + ((LEAD_ENTRY,) if lead else ())
    if tuple(layout.slices) != expected:
        raise RuntimeError(f"walking_layout's entries {tuple(layout.slices)} differ from OBSERVATION_ENTRIES")
    return layout
