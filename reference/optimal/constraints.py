"""The constraint vector of the optimal half step: its named groups, the axes of each group's values and
their place in the one flat vector the SQP solver sees (Tlalolini et al. 2008, §3.2).

A group's values g (feasible where g >= 0, or g == 0 for an equality) form an array of the group's
axes — e.g. ``torque``: (time, bound, joint) — stored row-major in the group's slice of the flat vector.
Inequality groups come first, in their order, then the equalities: the order SLSQP gets them in. The
problem writes each group through :meth:`ConstraintLayout.put`; the solver flattens, adds margins, splits
multipliers and decodes an index (:meth:`ConstraintLayout.locate`) with the same object.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

CONSTRAINT_DOCS = {
    "torque": "eq 25: |Gamma_i| <= Gamma_max,i on the grid",
    "joint_velocity": "eq 26: |qd_i| <= qd_max,i on the grid",
    "joint_limits": "eq 27: q_min <= q <= q_max on the grid",
    "hip_foot_distance": "eq 28: each hip to its ankle <= l_hip in double support",
    "lateral_foot_clearance": "eq 31: every swing-sole corner at y <= -a, a > l_p / 2, through the half step",
    "swing_foot_height": "swing-sole corners above the ground in single support, by a clearance envelope",
    "landing": "every swing-sole corner comes down onto the ground just before the impact",
    "friction": "eq 32: sqrt(Fy^2 + Fz^2) <= mu Fx on the grid (squared form)",
    "impact_friction": "eq 33: the impact impulse inside the friction cone (squared form)",
    "unilateral": "eq 34: Fx >= 0 on the grid",
    "impact_unilateral": "eq 35: the normal impulse >= 0",
    "cop": "eqs 36-37: the CoP inside the sole (-l_p/2 <= y <= l_p/2, -L_p <= z <= 0), times Fx",
    "takeoff": "section 2.4: every rear-sole corner moves up just after impact",
    "double_support_closure": "the inverse kinematics of p reached its targets",
    "step_length": "a forward half step: d >= d_min",
    "speed": "imposed speed d / Ts = v (equality)",
}
"""What each constraint group imposes (and the paper's equation)."""


@dataclass(frozen=True)
class Axis:
    """One axis of a constraint group's values."""

    name: str
    """What it runs over: "time" (a sample of the evaluation's times), "extremum" (a cubic piece's largest
    or smallest value, in closed form), "foot_time" and "air_time" (a sample of its swing-sole check times,
    all or those in the air), "bound", "joint", "leg", "corner", "edge"."""
    size: int
    labels: tuple = ()
    """The entries' names (joint names, "upper"/"lower", ...); empty: the entries are numbered."""

    def __post_init__(self):
        if self.size < 1 or (self.labels and len(self.labels) != self.size):
            raise ValueError(f"axis {self.name!r}: size {self.size} with {len(self.labels)} labels")


@dataclass(frozen=True)
class ConstraintGroup:
    """A named group of constraint values: its axes (outermost first) and its slice of the flat vector."""

    name: str
    axes: tuple
    start: int
    """Index of its first value in the flat vector."""
    equality: bool = False
    """g == 0 instead of g >= 0."""

    @property
    def shape(self) -> tuple:
        return tuple(a.size for a in self.axes)

    @property
    def size(self) -> int:
        return math.prod(a.size for a in self.axes)

    @property
    def slice(self) -> slice:
        return slice(self.start, self.start + self.size)

    @property
    def doc(self) -> str:
        return CONSTRAINT_DOCS.get(self.name, "")

    def axis(self, name: str) -> Axis:
        for a in self.axes:
            if a.name == name:
                return a
        raise ValueError(f"constraint group {self.name!r} has no axis {name!r}; its axes: "
                         f"{[a.name for a in self.axes]}")

    def locate(self, index: int) -> dict:
        """{axis name: index along it} of the group's ``index``-th value (0 <= index < size)."""
        index = int(index)
        if not 0 <= index < self.size:
            raise ValueError(f"constraint group {self.name!r} has {self.size} values; index {index} is outside")
        return {a.name: int(i) for a, i in zip(self.axes, np.unravel_index(index, self.shape))}


@dataclass(frozen=True)
class ConstraintLayout:
    """The flat constraint vector: its groups in order, inequalities first, then the equalities."""

    groups: tuple
    """The :class:`ConstraintGroup` s in flat-vector order."""
    _by_name: dict = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        start, seen_equality = 0, False
        for g in self.groups:
            if g.start != start:
                raise ValueError(f"constraint group {g.name!r} starts at {g.start}, not {start}")
            if seen_equality and not g.equality:
                raise ValueError(f"inequality group {g.name!r} after an equality: SLSQP takes them apart")
            seen_equality |= g.equality
            start += g.size
        object.__setattr__(self, "_by_name", {g.name: g for g in self.groups})
        if len(self._by_name) != len(self.groups):
            raise ValueError(f"constraint group names repeat: {[g.name for g in self.groups]}")

    @classmethod
    def of(cls, groups) -> "ConstraintLayout":
        """The layout of ``groups``: (name, axes) or (name, axes, equality), in order."""
        out, start = [], 0
        for name, axes, *equality in groups:
            group = ConstraintGroup(name, tuple(axes), start, bool(equality and equality[0]))
            out.append(group)
            start += group.size
        return cls(tuple(out))

    # ------------------------------------------------------------------ sizes and parts
    def __iter__(self):
        return iter(self.groups)

    def __contains__(self, name) -> bool:
        return name in self._by_name

    def __getitem__(self, name: str) -> ConstraintGroup:
        try:
            return self._by_name[name]
        except KeyError:
            raise ValueError(f"no constraint group {name!r}; the groups: {list(self._by_name)}") from None

    @property
    def size(self) -> int:
        return sum(g.size for g in self.groups)

    @property
    def equality_size(self) -> int:
        return sum(g.size for g in self.groups if g.equality)

    @property
    def inequality(self) -> slice:
        """The inequality part of the flat vector."""
        return slice(0, self.size - self.equality_size)

    @property
    def equality(self) -> slice:
        """The equality part of the flat vector."""
        return slice(self.size - self.equality_size, self.size)

    # ------------------------------------------------------------------ values
    def empty(self, count: int) -> np.ndarray:
        """An uninitialised (count, size) flat vector for ``count`` parameter vectors."""
        return np.empty((count, self.size))

    def put(self, flat: np.ndarray, name: str, values) -> None:
        """Write group ``name``'s values, shape (count,) + its axes' sizes, into ``flat`` (count, size)."""
        group = self[name]
        values = np.asarray(values)
        if values.shape != flat.shape[:1] + group.shape:
            raise ValueError(f"constraint group {name!r}: values of shape {values.shape}, its axes "
                             f"{[(a.name, a.size) for a in group.axes]} want {flat.shape[:1] + group.shape}")
        flat[:, group.slice] = values.reshape(flat.shape[0], group.size)

    def split(self, values, part: str = "all") -> dict:
        """{group name: its values} (views) of ``values`` (..., m): the whole flat vector (``part`` "all"),
        or only its "inequality" or "equality" part (m that part's size)."""
        values = np.asarray(values)
        groups = {"all": self.groups, "inequality": [g for g in self.groups if not g.equality],
                  "equality": [g for g in self.groups if g.equality]}.get(part)
        if groups is None:
            raise ValueError(f"part must be 'all', 'inequality' or 'equality', got {part!r}")
        offset = self.equality.start if part == "equality" else 0
        size = sum(g.size for g in groups)
        if values.shape[-1] != size:
            raise ValueError(f"{part} constraint values must have {size} entries, got shape {values.shape}")
        return {g.name: values[..., g.start - offset:g.start - offset + g.size] for g in groups}

    def inequality_margins(self, margin_of) -> np.ndarray:
        """The inequality part's margins: ``margin_of(group name)`` repeated over each group's values."""
        return np.concatenate([np.full(g.size, margin_of(g.name)) for g in self.groups if not g.equality])

    def locate(self, name: str, index: int) -> dict:
        """{axis name: index} of the ``index``-th value of group ``name``."""
        return self[name].locate(index)
