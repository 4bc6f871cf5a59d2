"""Tables derived from a reference gait (PD gains, planned torques, the reference torso), built once
per gait and parameters while the gait lives, so that making an env of a gait already made in the
process costs little (the shipped gaits are themselves cached per process). The tables are read-only
arrays, safe to share between envs."""
from __future__ import annotations

import weakref

_TABLES: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()


def gait_table(gait, key: tuple, build):
    """``build()``'s result for (gait, key), computed on first use; dropped with the gait (with what the
    gait shares its half steps with: a ladder's library, ``gait.tables_owner``)."""
    tables = _TABLES.setdefault(gait.tables_owner, {})
    if key not in tables:
        tables[key] = build()
    return tables[key]


def clear() -> None:
    """Drop every cached table (the benchmarks measure a make without them)."""
    _TABLES.clear()
