"""Hoist: the whole assist force on every recovery episode (started fallen) while 1_rc, i.e. while
its shoulders are more than τ_h below the reference (``recovery.shoulder_threshold``); nothing in
tracking episodes, and nothing once a fallen start is nearly up. Forces, bodies and the anneal:
:class:`kfa.env.assist.AssistParams` (``conf/assist/hoist.yaml``)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from kfa.env.assist import AssistParams
from kfa.registry import register
from kfa.xp import namespace


@dataclass
class Params(AssistParams):
    pass


@register("assist", "hoist", params=Params)
def hoist(state, p: Params) -> np.ndarray:
    """(N,) 1 in recovery episodes while 1_rc, else 0."""
    xp = namespace(state.recovering)
    return xp.astype(state.recovery_episode & state.recovering, state.joint_pos.dtype)
