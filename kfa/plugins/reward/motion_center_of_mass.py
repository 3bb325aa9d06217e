"""exp(−‖c_xy − f_min,xy‖ / σ²) · 1_unbalanced (method.md §5): the whole-robot centre of mass c
(``state.com_w``) over the lower of the two feet f_min (the foot body with the smaller world z),
horizontal distance in m (world frame); σ in √m as the paper writes it. ``squared: true`` uses
‖·‖² (σ in m) as the authors' code does.

1_unbalanced, "a single foot supports the robot", by ``unbalanced``:
- ``contact`` (default): exactly one foot is loaded, its vertical contact force |F_z| > ``threshold``
  (N; MuJoCo's net contact force on the foot body);
- ``height``: the feet's heights differ by more than ``height_gap`` (m), the authors' rule (0.05 m).
Zero otherwise (both feet or none on the ground). Positive weight (paper 2.0, authors' 0203 1.0)."""

from dataclasses import dataclass, field

import numpy as np

from kfa.errors import ConfigError
from kfa.plugins.reward._common import exp_kernel
from kfa.ranges import ranged
from kfa.registry import register
from kfa.xp import namespace

RULES = ("contact", "height")


@dataclass
class Params:
    std: float = ranged(0.4, gt=0, unit="m")  # σ_COM (the authors' value)
    unbalanced: str = "contact"  # 1_unbalanced rule: contact | height
    threshold: float = ranged(8.0, ge=0, unit="N")  # N, vertical contact force of a loaded foot ("contact")
    height_gap: float = ranged(0.05, ge=0, unit="m")  # m, foot height difference of single support ("height")
    squared: bool = False  # False: the paper's ‖c − f‖; True: the authors' ‖c − f‖²
    feet: list[str] = field(default_factory=list)  # [left, right]; empty: robot.feet_bodies


@register("reward", "motion_center_of_mass", params=Params)
def motion_center_of_mass(state, p: Params) -> np.ndarray:
    xp = namespace(state.joint_pos)
    feet = p.feet or state.feet_bodies
    if len(feet) != 2:
        raise ConfigError(f"feet: expected two feet bodies, got {list(feet)}")
    if p.unbalanced not in RULES:
        raise ConfigError(f"unbalanced: expected one of {list(RULES)}, got {p.unbalanced!r}")
    f = xp.take(state.body_pos_w, state.body_index(feet), axis=1)  # (N, 2, 3)
    z0, z1 = f[:, 0, 2], f[:, 1, 2]
    lower = xp.where((z1 < z0)[:, None], f[:, 1, :2], f[:, 0, :2])  # ties: the first foot
    d = state.com_w[:, :2] - lower
    err = xp.sum(d * d, axis=-1)
    err = err if p.squared else xp.sqrt(err)
    if p.unbalanced == "contact":
        fz = xp.abs(xp.take(state.contact_force_w[:, :, 2], state.contact_index(feet), axis=1))
        loaded = fz > p.threshold
        single = loaded[:, 0] != loaded[:, 1]
    else:
        single = xp.abs(z0 - z1) > p.height_gap
    return xp.where(single, exp_kernel(err, p.std), 0.0)
