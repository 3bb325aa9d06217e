"""Initial state = a gravity-settled fallen state (GRSI, method.md §4; docs/grsi.md), drawn
uniformly from a state file; root xy placed at the reference root xy of t0, the stored root height
and orientation (yaw included) kept, zero velocities.

The file is ``path``, or (``path: null``) the cached set of ``num_states`` states for ``seed``
generated on first use with the :class:`kfa.grsi.GrsiParams` overrides in ``generate``.
The states are loaded and validated when the plugin is built, before any run folder is written.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Dict, Optional

import numpy as np

from kfa.grsi import ensure_states, load_states, params_from_config
from kfa.ranges import ranged
from kfa.registry import register


@dataclass
class Params:
    path: Optional[str] = None  # a GRSI .npz; None: the cached set for num_states/seed/generate
    num_states: int = ranged(1024, ge=1)  # states of the cached set (the authors' sizes: 1024, 8192)
    seed: int = ranged(0, ge=0, lt=2**32)  # generation seed of the cached set
    generate: Dict[str, Any] = field(default_factory=dict)  # GrsiParams overrides for the cached set


def grsi_params(p: Params, key: str = "init_state") -> Any:
    """The :class:`GrsiParams` of the cached set ``p`` selects (``key`` names the config node)."""
    return params_from_config(p.generate, p.num_states, p.seed, key)


@register("init_state", "grsi", params=Params)
class GrsiInitState:
    def __init__(self, params: Params, robot, reference, rng: np.random.Generator, key: str = "init_state") -> None:
        self.p = params
        self.robot = robot
        self.ref = reference
        self.rng = rng
        path = params.path if params.path else ensure_states(robot, grsi_params(params, key))
        self.states = load_states(path, robot)

    @staticmethod
    def generation(params: Params) -> tuple[dict, int]:
        """What evaluation's held-out fallen states copy (the GRSI generation overrides) and must not
        repeat (the training set's seed)."""
        return dict(params.generate), params.seed

    def sample(self, t0: np.ndarray, noise_scale: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
        """(qpos (n, nq), qvel (n, nv)) for reference frames t0 (n,). The states carry no noise, so
        ``noise_scale`` (the env's init-state noise factor) changes nothing."""
        idx = self.rng.integers(0, self.states.num_states, size=len(t0))
        qpos = self.states.qpos[idx].copy()
        qpos[:, 0:2] = self.ref.root_pos[t0, :2]
        return qpos, np.zeros((len(t0), self.robot.model.nv))
