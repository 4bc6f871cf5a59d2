"""Evaluation of a policy in the env: distance walked, its speed over the planned one, falls, torque cost
per metre, ZMP margin, tracking error, return — and the traces the plots need."""
from __future__ import annotations

import numpy as np


def evaluate(policy, config, normalizer, episodes: int, steps: int, seed: int, frames: int = 0) -> dict:
    """Run ``policy`` (a function of the *normalised* observation, or None for the expert, which reads
    the raw one) for ``episodes`` episodes of at most ``steps`` control steps, deterministically, from
    random reference phases seeded by ``seed``. Returns the summary and, for the first episode, traces
    (joint tracking; the measured and planned CoP (forward, lateral) [m] in the stance sole, NaN off
    single support)."""
    import biped_envs
    from biped_envs.expert_report import cop_in_sole

    from .data import make_env

    env = make_env(config, max_episode_steps=steps, render_mode="rgb_array" if frames else None)
    expert = biped_envs.make_expert(env) if policy is None else None
    u = env.unwrapped
    rows, trace = [], None
    for e in range(episodes):
        obs, _ = env.reset(seed=seed + e)
        x0 = u.frame.hip[0]
        total = square = 0.0
        margins, errors, cop, cop_planned, times, q, q_ref, images = [], [], [], [], [], [], [], []
        fell = False
        for k in range(steps):
            action = expert.predict(obs)[0] if policy is None else policy(normalizer(obs))
            obs, reward, term, trunc, info = env.step(action)
            total += reward
            square += info["torque_square_integral"]
            margins.append(info["zmp_margin"])  # NaN where undefined
            errors.append(info["q_error"])
            if e == 0:
                times.append(u.t)
                q.append(u.observation_layout.get(obs, "joint_position").astype(float))
                q_ref.append(u.gait.sample(np.array([u.t]))[0][0])
                leg = int(u.gait.stance_leg(np.array(u.t)))
                measured, planned = cop_in_sole(u, info, u.t, leg)
                cop.append(measured)
                cop_planned.append(planned)
                if k < frames:
                    images.append(env.render())
            if term or trunc:
                fell = bool(term)
                break
        distance = float(info["hip_centre"][0] - x0)
        margins = np.array(margins)
        defined = np.any(np.isfinite(margins))
        rows.append({"return": total, "steps": k + 1, "distance [m]": distance, "fell": fell,
                     "half steps": (k + 1) * u.dt / u.gait.half_period,
                     # the walk's mean forward speed over the planned one (1: the planned speed)
                     "speed / planned": distance / ((k + 1) * u.dt) / u.gait.speed,
                     # J_r of a run that did not walk (1 mm or less) is undefined, not infinite
                     "J_r [N^2 m s]": square / distance if distance > 1e-3 else float("nan"),
                     "ZMP margin mean [mm]": 1e3 * float(np.nanmean(margins)) if defined else float("nan"),
                     "ZMP margin min [mm]": 1e3 * float(np.nanmin(margins)) if defined else float("nan"),
                     "joint rms error [rad]": float(np.sqrt(np.mean(np.square(errors))))})
        if e == 0:
            trace = {"times": np.array(times), "q": np.array(q), "q_ref": np.array(q_ref),
                     "cop_in_sole": np.array(cop), "cop_planned_in_sole": np.array(cop_planned),
                     "frames": images}
    env.close()
    summary = {key: float(np.mean([r[key] for r in rows])) for key in rows[0] if key != "fell"}
    walked = [r["J_r [N^2 m s]"] for r in rows if np.isfinite(r["J_r [N^2 m s]"])]
    summary["J_r [N^2 m s]"] = float(np.mean(walked)) if walked else float("nan")  # over the runs that walked
    summary["falls per episode"] = float(np.mean([r["fell"] for r in rows]))
    summary["ZMP margin min [mm]"] = float(np.min([r["ZMP margin min [mm]"] for r in rows]))
    return {"summary": summary, "episodes": rows, "trace": trace}
