"""Warm starts for FastSAC (``algo.init_from``): a released holosoma/KungFuAthlete FastSAC ONNX
imported into kfa's actor (a kfa ``fast_sac`` checkpoint loads through ``FastSacLearner.load_networks``).

What a holosoma FastSAC ONNX holds (initialiser names under ``_wrapped_actor.actor.``):

* the observation normaliser: ``obs_normalizer._mean`` and a divisor (std + ε) fed to a ``Div``;
* the actor trunk ``actor.net.{0,3,6}`` Linear and ``actor.net.{1,4,7}`` LayerNorm (ε 1e-5), SiLU
  after each (``Sigmoid`` · x), then ``actor.fc_mu.0`` (the mean head);
* ``actor.action_scale`` and ``actor.action_bias``: PD offset = tanh(μ) · scale + bias (rad).

The log-σ head is not exported: the imported actor gets ``init_log_std`` (default: the midpoint of
[log_std_min, log_std_max], e^−2.5 at the defaults, which is FastSAC's own initial σ).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch

from kfa.errors import ConfigError
from kfa.policies.holosoma_onnx import GAIN_RTOL
from kfa.training.checkpoints import INIT_FROM as KEY

PREFIX = "_wrapped_actor.actor."
SCALE_RTOL = 1e-3  # the authors' action scale is the joint reach rounded to 4 digits
NORMALIZER_PRIOR_COUNT = 1_000_000  # samples an ONNX's statistics count for when they keep updating


@dataclass
class OnnxActor:
    """A FastSAC actor read from an ONNX file, in the file's joint order (float32 arrays)."""

    path: Path
    linears: list[tuple[np.ndarray, np.ndarray]]  # (out, in) weight, (out,) bias per hidden layer
    norms: list[tuple[np.ndarray, np.ndarray]]  # LayerNorm (weight, bias) per hidden layer
    mean_head: tuple[np.ndarray, np.ndarray]  # fc_mu: (J, last hidden), (J,)
    action_scale: np.ndarray  # (J,) rad per unit of tanh
    action_bias: np.ndarray  # (J,) rad
    obs_mean: np.ndarray  # (D,)
    obs_divisor: np.ndarray  # (D,) std + ε

    @property
    def hidden_dims(self) -> list[int]:
        return [int(w.shape[0]) for w, _ in self.linears]

    @property
    def obs_dim(self) -> int:
        return int(self.obs_mean.shape[0])


def read_onnx_actor(path: Path) -> OnnxActor:
    """The actor of a holosoma FastSAC ONNX export; one-line ConfigError for anything else."""
    import onnx
    from onnx import numpy_helper

    try:
        model = onnx.load(str(path))
    except Exception as exc:
        raise ConfigError(f"{KEY}: {path}: not a loadable ONNX model ({type(exc).__name__})") from None
    graph = model.graph
    init = {t.name: numpy_helper.to_array(t) for t in graph.initializer}
    if any(p.key == "obs_layout" for p in model.metadata_props):
        raise ConfigError(f"{KEY}: {path}: a kfa export (policy.onnx); give its run folder or checkpoint instead")
    head = f"{PREFIX}actor.fc_mu.0.weight"
    if head not in init:
        raise ConfigError(f"{KEY}: {path}: not a holosoma FastSAC actor export (no initialiser {head})")
    layers = sorted({int(k[len(f"{PREFIX}actor.net."):].split(".")[0]) for k in init if k.startswith(f"{PREFIX}actor.net.")})
    get = lambda i, part: init.get(f"{PREFIX}actor.net.{i}.{part}")  # noqa: E731
    linears = [(get(i, "weight"), get(i, "bias")) for i in layers if get(i, "weight") is not None and get(i, "weight").ndim == 2]
    norms = [(get(i, "weight"), get(i, "bias")) for i in layers if get(i, "weight") is not None and get(i, "weight").ndim == 1]
    ops = [n.op_type for n in graph.node]
    if not linears or len(norms) != len(linears) or ops.count("Sigmoid") != len(linears):
        raise ConfigError(f"{KEY}: {path}: the actor is not FastSAC's Linear-LayerNorm-SiLU blocks "
                          f"({len(linears)} Linear, {len(norms)} LayerNorm, {ops.count('Sigmoid')} SiLU)")
    mean, divisor = _normalizer(graph, init, path)
    actor = OnnxActor(path=path, linears=linears, norms=norms,
                      mean_head=(init[head], init[f"{PREFIX}actor.fc_mu.0.bias"]),
                      action_scale=np.asarray(init[f"{PREFIX}actor.action_scale"]).reshape(-1),
                      action_bias=np.asarray(init[f"{PREFIX}actor.action_bias"]).reshape(-1),
                      obs_mean=mean, obs_divisor=divisor)
    if actor.linears[0][0].shape[1] != actor.obs_dim:
        raise ConfigError(f"{KEY}: {path}: the first layer reads {actor.linears[0][0].shape[1]} inputs, the "
                          f"normaliser {actor.obs_dim}")
    return actor


def _normalizer(graph: Any, init: dict[str, np.ndarray], path: Path) -> tuple[np.ndarray, np.ndarray]:
    """(mean, divisor) of ``(obs − mean) / divisor``, the graph's first operation on ``obs``."""
    sub = next((n for n in graph.node if n.op_type == "Sub" and n.input[0] == "obs" and n.input[1] in init), None)
    div = next((n for n in graph.node if sub is not None and n.op_type == "Div" and n.input[0] == sub.output[0]
                and n.input[1] in init), None)
    if div is None:
        raise ConfigError(f"{KEY}: {path}: no observation normaliser ((obs − mean) / std) at the graph's input")
    mean, divisor = (np.asarray(init[name], dtype=np.float32).reshape(-1) for name in (sub.input[1], div.input[1]))
    for node in graph.node:  # holosoma slices the normalised observation; it must keep every column
        if node.op_type == "Slice" and node.input[0] == div.output[0]:
            consts = {n.output[0]: _constant(n) for n in graph.node if n.op_type == "Constant"}
            start, end = (int(np.asarray(consts.get(node.input[i], [-1])).reshape(-1)[0]) for i in (1, 2))
            if start != 0 or end < mean.shape[0]:
                raise ConfigError(f"{KEY}: {path}: the actor reads observation columns {start}..{end} only, "
                                  f"not the whole {mean.shape[0]}-d observation")
    return mean, divisor


def _constant(node: Any) -> np.ndarray:
    from onnx import numpy_helper

    return numpy_helper.to_array(node.attribute[0].t)


def check_onnx_fits(actor: OnnxActor, policy: Any, robot: Any, env: Any, cfg: Any, kfa_scale: np.ndarray) -> None:
    """Every field kfa's run must share with the released policy (one line naming the first that
    differs): joint order, default pose, PD gains, control period, observation layout and width,
    actor sizes, action scale and bias. ``policy`` is the file loaded by kfa.policies.holosoma_onnx."""
    path = actor.path
    names = list(robot.joint_names)
    if list(policy.dof_names) != names:
        i = next((k for k, (a, b) in enumerate(zip(policy.dof_names, names)) if a != b), min(len(names), policy.num_joints))
        raise ConfigError(f"{KEY}: {path}: dof_names differ from robot {robot.cfg.name}'s joint order at index {i} "
                          f"({policy.dof_names[i] if i < policy.num_joints else None!r} vs "
                          f"{names[i] if i < len(names) else None!r})")
    off = np.abs(policy.default_joint_pos - robot.default_joint_pos)
    if off.max() > 1e-6:
        j = int(off.argmax())
        raise ConfigError(f"{KEY}: {path}: default_joint_angles[{names[j]}] is {policy.default_joint_pos[j]:.6g} rad, "
                          f"robot {robot.cfg.name}'s default pose {robot.default_joint_pos[j]:.6g}")
    for field, theirs, ours in (("kp", policy.kp, robot.kp), ("kd", policy.kd, robot.kd)):
        bad = np.flatnonzero(~np.isclose(theirs, ours, rtol=GAIN_RTOL, atol=1e-9))
        if bad.size:
            j = int(bad[0])
            raise ConfigError(f"{KEY}: {path}: {field}[{names[j]}] is {theirs[j]:.6g}, robot {robot.cfg.name}'s "
                              f"{ours[j]:.6g} (the policy was trained with other PD gains)")
    if abs(policy.control_dt - env.dt) > 1e-9:
        raise ConfigError(f"{KEY}: {path}: control period {policy.control_dt:g} s, this env's env.physics_dt · "
                          f"env.decimation = {env.dt:g} s")
    _check_layout(actor, policy, env, cfg)
    hidden = list(cfg.algo.actor_hidden_dims)
    if hidden != actor.hidden_dims or not bool(cfg.algo.layer_norm):
        raise ConfigError(f"{KEY}: {path}: the actor has hidden layers {actor.hidden_dims} with LayerNorm; set "
                          f"algo.actor_hidden_dims={actor.hidden_dims} and algo.layer_norm=true (now {hidden}, "
                          f"{bool(cfg.algo.layer_norm)})")
    if not bool(cfg.algo.obs_normalization):
        raise ConfigError(f"{KEY}: {path}: the policy normalises its observations; set algo.obs_normalization=true")
    env_scale = np.broadcast_to(np.asarray(env.action_scale, dtype=float), actor.action_scale.shape)
    bad = np.flatnonzero(~np.isclose(actor.action_scale, kfa_scale * env_scale, rtol=SCALE_RTOL))
    if bad.size:
        j = int(bad[0])
        raise ConfigError(f"{KEY}: {path}: action_scale[{names[j]}] is {actor.action_scale[j]:.6g} rad, kfa's "
                          f"{kfa_scale[j] * env_scale[j]:.6g} (the joint's reach from the default pose to its farthest "
                          f"limit: a different robot description or joint limits)")
    if np.abs(actor.action_bias).max() > 1e-6:
        j = int(np.abs(actor.action_bias).argmax())
        raise ConfigError(f"{KEY}: {path}: action_bias[{names[j]}] is {actor.action_bias[j]:.6g} rad; kfa's actions "
                          f"are centred on the default pose (bias 0)")


def _check_layout(actor: OnnxActor, policy: Any, env: Any, cfg: Any) -> None:
    """The policy group's terms are the file's ``actor_obs`` terms, by name, in holosoma's (sorted)
    order, scale 1, no history; the widths add up to the file's observation."""
    path = actor.path
    group = (((policy.experiment_config.get("observation") or {}).get("groups") or {}).get("actor_obs") or {})
    theirs = sorted((group.get("terms") or {}))
    ours = [str(k) for k in cfg.observation.groups.policy.terms]
    if theirs and ours != theirs:
        raise ConfigError(f"{KEY}: {path}: the policy observes {theirs} (holosoma's order); observation.groups.policy "
                          f"has {ours}; use observation=holosoma_wbt")
    scaled = [k for k, t in (group.get("terms") or {}).items() if float((t or {}).get("scale", 1.0)) != 1.0]
    if scaled or int(group.get("history_length", 1)) != 1:
        raise ConfigError(f"{KEY}: {path}: actor_obs uses term scales {scaled} or history_length "
                          f"{group.get('history_length')}; kfa's holosoma_wbt has scale 1 and no history")
    width = int(env.obs["policy"].shape[1])
    if width != actor.obs_dim:
        raise ConfigError(f"{KEY}: {path}: the actor reads a {actor.obs_dim}-d observation, observation.groups.policy "
                          f"gives {width}")


def log_std_bias(value: float | None, lo: float, hi: float) -> float:
    """Bias of a zero-weight log-σ head that gives log σ = ``value`` under the actor's squash into
    [lo, hi] (None: the midpoint, bias 0)."""
    if value is None:
        return 0.0
    if not lo < value < hi:
        raise ConfigError(f"algo.init_log_std: must be inside (algo.log_std_min, algo.log_std_max) = ({lo:g}, {hi:g}), "
                          f"got {value:g}")
    return math.atanh(2.0 * (value - lo) / (hi - lo) - 1.0)


@torch.no_grad()
def load_onnx_actor(learner: Any, actor: OnnxActor, env_action_scale: Any, init_log_std: float | None,
                    keep_normalizer_updating: bool) -> None:
    """Copy ``actor`` into ``learner.actor`` and ``learner.obs_norm`` (the critics stay fresh)."""
    net = learner.actor
    linear_ids = [i for i, m in enumerate(net.trunk) if isinstance(m, torch.nn.Linear)]
    norm_ids = [i for i, m in enumerate(net.trunk) if isinstance(m, torch.nn.LayerNorm)]
    t = lambda a: torch.as_tensor(np.array(a, dtype=np.float32), device=net.action_scale.device)  # noqa: E731
    for i, (w, b) in zip(linear_ids, actor.linears):
        net.trunk[i].weight.copy_(t(w))
        net.trunk[i].bias.copy_(t(b))
    for i, (w, b) in zip(norm_ids, actor.norms):
        net.trunk[i].weight.copy_(t(w))
        net.trunk[i].bias.copy_(t(b))
    net.mean.weight.copy_(t(actor.mean_head[0]))
    net.mean.bias.copy_(t(actor.mean_head[1]))
    net.log_std.weight.zero_()
    net.log_std.bias.fill_(log_std_bias(init_log_std, net.log_std_min, net.log_std_max))
    env_scale = np.broadcast_to(np.asarray(env_action_scale, dtype=float), actor.action_scale.shape)
    net.action_scale.copy_(t(actor.action_scale / env_scale))
    net.action_bias.copy_(t(actor.action_bias / env_scale))
    norm = learner.obs_norm
    norm.mean.copy_(t(actor.obs_mean))
    norm.var.copy_(t(np.maximum(actor.obs_divisor.astype(np.float64) - norm.eps, 0.0) ** 2))
    norm.count.fill_(NORMALIZER_PRIOR_COUNT if keep_normalizer_updating else 1)
    if (actor.obs_divisor <= norm.eps).any():
        raise ConfigError(f"{KEY}: {actor.path}: the normaliser divides by std + ε ≤ kfa's ε {norm.eps:g} on some "
                          f"columns; kfa's normaliser cannot represent it")
