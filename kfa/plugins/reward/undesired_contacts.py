"""Σ_b 1[‖F_b‖ > threshold] over bodies with collision geometry except ``exclude`` (MuJoCo net
contact force per body, N). Use a negative weight."""

from dataclasses import dataclass, field

import numpy as np

from kfa.registry import register


@dataclass
class Params:
    threshold: float = 1.0  # N
    exclude: list[str] = field(default_factory=lambda: ["left_ankle_roll_link", "right_ankle_roll_link",
                                                        "left_wrist_yaw_link", "right_wrist_yaw_link"])


@register("reward", "undesired_contacts", params=Params)
def undesired_contacts(state, p: Params) -> np.ndarray:
    keep = [n for n in state.contact_body_names if n not in set(p.exclude)]
    f = np.linalg.norm(state.contact_force_w[:, state.contact_index(keep)], axis=-1)
    return np.sum(f > p.threshold, axis=-1).astype(float)
