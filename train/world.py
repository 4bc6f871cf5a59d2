"""The training world's keywords at a fraction of their spread about the nominal: the curriculum's scaling
(:class:`train.learning.WorldCurriculum` sets it on the training envs through ``env.set_world``)."""
from __future__ import annotations

FACTOR_RANGES = ("mass_scale", "friction_scale", "motor_strength", "pd_gain_scale")
"""Randomisation ranges of factors about 1 (nominal)."""
UNSCALED = ("push_interval", "push_duration", "push_direction")
"""Push keywords a curriculum keeps (when and how long, not how hard)."""


def scaled_world(world: dict, fraction: float) -> dict:
    """The keywords of a training world at ``fraction`` in [0, 1] of its spread about the nominal: a
    factor range (lo, hi) -> (1 + f (lo - 1), 1 + f (hi - 1)); a centre-of-mass offset, the action noise,
    every observation noise std and the push's dv range -> f x; a latency k -> round(f k); the push
    interval, duration and direction unchanged. ValueError for a keyword a curriculum cannot scale (the
    terrain needs a new env)."""
    if not 0.0 <= fraction <= 1.0:
        raise ValueError(f"fraction must lie in [0, 1], got {fraction!r}")
    f = float(fraction)
    out = {}
    for key, value in world.items():
        if key in FACTOR_RANGES:
            out[key] = None if value is None else tuple(1.0 + f * (float(v) - 1.0) for v in value)
        elif key in ("com_offset", "action_noise"):
            out[key] = f * float(value)
        elif key == "push_dv":
            out[key] = tuple(f * float(v) for v in value)
        elif key == "observation_noise":
            out[key] = None if value is None else {name: f * float(std) for name, std in dict(value).items()}
        elif key in ("action_latency", "action_latency_min"):
            out[key] = int(round(f * int(value)))
        elif key in UNSCALED:
            out[key] = value
        else:
            raise ValueError(f"train_world keyword {key!r} has no curriculum (the randomisation and push "
                             f"keywords have; a terrain needs a new env)")
    return out
