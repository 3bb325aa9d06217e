"""The previous policy action (J, policy units)."""

import numpy as np

from kfa.registry import register


@register("observation", "last_action")
def last_action(state, p: None) -> np.ndarray:
    return state.action
