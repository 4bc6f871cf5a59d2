"""Settings of pipeline runs and panels short enough for tests."""

SHORT = {"ppo_n_envs": 1, "ppo_timesteps": 1024, "ppo_n_steps": 512, "critic_warmup_timesteps": 512,
         "dataset_steps": 100, "dagger_steps": 100, "bc_epochs": 4, "eval_steps": 60, "scratch_timesteps": 0}
"""A pipeline run of seconds (TrainConfig overrides)."""
PANEL = {"seeds": 2, "push_phases": [0.0], "dv_max": 0.2, "resolution": 0.1, "survive_after": 1,
         "curve_half_steps": 2, "factors": {"friction_scale": [0.2, 1.0]}}
"""A panel of seconds (PanelSettings fields)."""
