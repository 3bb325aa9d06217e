"""What the no-training algorithm plugins share: a fixed policy, nothing to train."""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Any, Callable

import numpy as np


class FixedPolicy(ABC):
    """An algorithm plugin whose policy is ``action(env) -> (N, J)`` in env action units."""

    trains = False

    def __init__(self, params: Any, ctx: Any) -> None:
        self.ctx = ctx

    def train(self) -> dict[str, Any]:
        return {}

    def policy(self) -> Callable[[Any], np.ndarray]:
        return self.action

    @abstractmethod
    def action(self, env: Any) -> np.ndarray:
        """(N, J) actions for ``env``'s current state."""
