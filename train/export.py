"""A trained policy as one ONNX file: raw observation in, env action out, runnable without torch or SB3.

    python -m train.export runs/spejbl_optimal/ppo --out runs/spejbl_optimal/ppo.onnx

The graph is the whole deterministic policy of a checkpoint (:func:`train.learning.save_checkpoint`):
the fixed observation normalisation (obs - mean) / std (:class:`train.data.Normalizer`), the actor
network's mean action (SB3 ``ActorCriticPolicy``: features -> ``mlp_extractor.policy_net`` ->
``action_net``), and the clip to the action space [-1, 1] that ``model.predict`` applies — so its input
is what the env returns and its output what ``env.step`` takes. The file's metadata names the env id,
the control mode, the observation entries (name, slice, unit) and the checkpoint's config.

:func:`parity` runs the file in onnxruntime against the checkpoint in torch on the same observations.
The export uses torch's TorchScript exporter (``dynamo=False``): the torch.export-based default needs
``onnxscript``, a further dependency for a graph of a few matrix products.
"""
from __future__ import annotations

import argparse
import json
import warnings
from pathlib import Path

import numpy as np
import torch

from .data import Normalizer
from .learning import load_checkpoint

OPSET = 17
"""ONNX opset of the exported graph (onnxruntime runs 7..21)."""


class DeployedPolicy(torch.nn.Module):
    """raw observation (k, d) -> env action (k, n): normalisation, the actor's mean, the clip."""

    def __init__(self, policy, normalizer: Normalizer):
        super().__init__()
        self.policy = policy
        self.register_buffer("mean", torch.as_tensor(normalizer.mean, dtype=torch.float32))
        self.register_buffer("inverse_std", torch.as_tensor(1.0 / normalizer.std, dtype=torch.float32))
        low, high = policy.action_space.low, policy.action_space.high
        self.register_buffer("low", torch.as_tensor(low, dtype=torch.float32))
        self.register_buffer("high", torch.as_tensor(high, dtype=torch.float32))

    def forward(self, obs):
        x = (obs - self.mean) * self.inverse_std
        features = self.policy.extract_features(x, self.policy.pi_features_extractor)
        latent = self.policy.mlp_extractor.forward_actor(features)
        return torch.maximum(torch.minimum(self.policy.action_net(latent), self.high), self.low)


def export(checkpoint, path, env=None) -> Path:
    """Write the ONNX file of ``checkpoint`` (the path given to ``save_checkpoint``) to ``path``; ``env``
    (optional) adds its observation layout to the metadata."""
    import onnx

    checkpoint = Path(checkpoint)
    model, normalizer = load_checkpoint(checkpoint)
    module = DeployedPolicy(model.policy, normalizer).eval()
    d = model.observation_space.shape[0]
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with warnings.catch_warnings():  # the TorchScript exporter's deprecation notice (module docstring)
        warnings.simplefilter("ignore", DeprecationWarning)
        torch.onnx.export(module, (torch.zeros(1, d),), str(path), dynamo=False, opset_version=OPSET,
                          input_names=["observation"], output_names=["action"],
                          dynamic_axes={"observation": {0: "batch"}, "action": {0: "batch"}})
    config_path = checkpoint.with_suffix(".json")
    meta = {"config": config_path.read_text() if config_path.is_file() else "{}",
            "observation": "raw env observation (float32), as env.step returns it",
            "action": "env action in [-1, 1] (float32), as env.step takes it"}
    if env is not None:
        layout = env.unwrapped.observation_layout
        meta["observation_entries"] = json.dumps(
            [[e.name, layout[e.name].start, layout[e.name].stop, e.unit] for e in layout.entries])
        meta["env_id"] = env.spec.id if env.spec is not None else type(env.unwrapped).__name__
        meta["control"] = env.unwrapped.config.control.mode
    graph = onnx.load(str(path))
    for key, value in meta.items():
        graph.metadata_props.add(key=key, value=value)
    onnx.checker.check_model(graph)
    onnx.save(graph, str(path))
    return path


def parity(onnx_path, checkpoint, observations) -> float:
    """max |onnxruntime's action - the checkpoint's deterministic action in torch| over ``observations``
    (k, d) (raw, float32)."""
    import onnxruntime

    model, normalizer = load_checkpoint(Path(checkpoint))
    obs = np.asarray(observations, dtype=np.float32)
    if obs.ndim != 2 or obs.shape[1] != model.observation_space.shape[0]:
        raise ValueError(f"observations must have shape (k, {model.observation_space.shape[0]}), got {obs.shape}")
    session = onnxruntime.InferenceSession(str(onnx_path), providers=["CPUExecutionProvider"])
    ours = session.run(["action"], {"observation": obs})[0]
    theirs, _ = model.predict(normalizer(obs), deterministic=True)
    return float(np.abs(ours - theirs).max())


def main(argv=None) -> None:
    from .config import checkpoint_argument

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("checkpoint", type=checkpoint_argument,
                        help="checkpoint path (without .zip), as save_checkpoint wrote it")
    parser.add_argument("--out", type=Path, default=None, help="the .onnx file (default: beside the checkpoint)")
    args = parser.parse_args(argv)
    from .learning import checkpoint_config

    checkpoint = args.checkpoint
    out = args.out or checkpoint.with_suffix(".onnx")
    config = checkpoint_config(checkpoint)
    from .config import TrainConfig
    from .data import make_env

    env = make_env(TrainConfig.from_dict(config))
    path = export(checkpoint, out, env)
    rng = np.random.default_rng(0)
    starts = np.stack([env.reset(seed=int(rng.integers(1 << 31)))[0] for _ in range(10)])
    rows = rng.integers(len(starts), size=990)  # and perturbed copies of them
    batch = np.concatenate([starts, starts[rows] + rng.normal(0, 0.05, (990, starts.shape[1]))])
    print(f"wrote {path}; parity with the checkpoint on 1000 observations: {parity(path, checkpoint, batch):.2e}")
    env.close()


if __name__ == "__main__":
    main()
