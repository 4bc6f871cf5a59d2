"""Helpers for the per-robot parameter dataclasses: every field carries its unit and its source."""
from __future__ import annotations

import dataclasses


def param(value, unit: str, source: str):
    """A frozen-dataclass field with a default ``value`` in SI ``unit`` and a ``source`` note."""
    return dataclasses.field(default=value, metadata={"unit": unit, "source": source})


def parameter_table(params) -> list[tuple[str, object, str, str]]:
    """(name, value, unit, source) for every field of a parameter dataclass instance."""
    return [(f.name, getattr(params, f.name), f.metadata.get("unit", ""), f.metadata.get("source", ""))
            for f in dataclasses.fields(params)]


def parameter_markdown(params) -> str:
    """The parameter table as markdown (used by the README and the docs)."""
    rows = ["| parameter | value | unit | source / reason |", "|---|---|---|---|"]
    for name, value, unit, source in parameter_table(params):
        rows.append(f"| `{name}` | {value} | {unit} | {source} |")
    return "\n".join(rows)
