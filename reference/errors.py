"""Project exceptions (all are ValueErrors: bad or infeasible requests)."""
from __future__ import annotations


class InfeasibleGaitError(ValueError):
    """A planner could not produce a gait that satisfies its constraints.

    ``violations`` lists (constraint name, worst value, bound, where) for every violated constraint.
    """

    def __init__(self, message: str, violations=()):
        super().__init__(message)
        self.violations = list(violations)
