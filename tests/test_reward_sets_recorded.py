"""Every shipped reward set gives, term by term, the rewards recorded on 20 × 12 tracking states
(tests/data/reward_states.npz, written by tests/data/record_reward_states.py from a seeded
kfa_authors_969 rollout with fallen, rising and standing robots). A refactoring of the reward terms
or their gates must leave these numbers unchanged."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from conftest import compose

DATA = Path(__file__).resolve().parent / "data" / "reward_states.npz"
REWARD_SETS = ("beyondmimic", "beyondmimic_recovery", "kfa_paper", "kfa_authors_969", "kfa_authors_0203")


@pytest.fixture(scope="module")
def recorded():
    with np.load(DATA) as z:
        return {k: z[k] for k in z.files}


def states(recorded):
    from kfa.env.state import TrackingState

    constants = json.loads(str(recorded["constants"]))
    fixed = {k: tuple(v) if isinstance(v, list) else v for k, v in constants.items()}
    fixed.update({k.split("/", 1)[1]: v for k, v in recorded.items() if k.startswith("const/")})
    per_env = {k.split("/", 1)[1]: v for k, v in recorded.items() if k.startswith("state/")}
    count = len(next(iter(per_env.values())))
    return [TrackingState(**fixed, **{k: v[i] for k, v in per_env.items()}) for i in range(count)]


@pytest.mark.parametrize("reward_set", REWARD_SETS)
def test_every_term_gives_its_recorded_rewards(recorded, reward_set):
    from kfa.env.terms import RewardManager

    cfg = compose(["compute=smoke", f"reward={reward_set}"]).reward
    expected = {k.split("/")[2]: v for k, v in recorded.items() if k.startswith(f"reward/{reward_set}/")}
    got: dict[str, list] = {}
    for state in states(recorded):
        manager = RewardManager.from_config(cfg, state.num_envs, state.dt, training=False)
        total = manager.compute(state)
        np.testing.assert_allclose(total, sum(manager.episode_sums.values()), rtol=0, atol=1e-12)
        for name, value in manager.episode_sums.items():
            got.setdefault(name, []).append(np.array(value))
    assert sorted(got) == sorted(expected)  # the same term names
    for name, values in got.items():
        np.testing.assert_allclose(np.stack(values), expected[name], rtol=1e-12, atol=1e-15, err_msg=name)


def test_the_recorded_states_open_and_close_every_gate(recorded):
    gap, rc = recorded["state/shoulder_gap"], recorded["state/recovering"]
    assert 0.2 < rc.mean() < 0.9 and (gap > 0.1).any() and (gap <= 0.01).any() and ((gap > 0.01) & (gap <= 0.1)).any()
    assert recorded["state/recovery_episode"].any() and (~recorded["state/recovery_episode"]).any()


# reward entries as runs recorded them before the stand gates moved into the manager (the former
# before/after-stand plugins by name, their ε a plugin parameter): kfa_authors_969 in full
LEGACY_969 = {
    "motion_global_anchor_position": {"weight": 1.0, "std": 0.3},
    "motion_global_anchor_orientation": {"weight": 0.5, "std": 0.4},
    "motion_relative_body_position": {"weight": 4.0, "std": 0.3},
    "motion_relative_body_orientation": {"weight": 2.0, "std": 0.4},
    "motion_global_body_linear_velocity": {"weight": 1.0, "std": 1.0},
    "motion_global_body_angular_velocity": {"weight": 1.0, "std": 3.14},
    "action_rate": {"weight": -1.0},
    "action_acceleration": {"weight": -0.5},
    "dof_position_limits": {"weight": -100.0, "soft_ratio": 0.9},
    "undesired_contacts": {"weight": -0.5, "threshold": 1.0},
    "penalty_relative_shoulder_height": {"weight": -2.0},
    "penalty_relative_root_orientation": {"weight": -0.25},
    "penalty_xy_root_movement_before_stand": {"weight": -1.0, "stand_epsilon": 0.1, "body": "torso_link"},
    "penalty_action_rate_before_stand": {"weight": -2.0, "stand_epsilon": 0.1},
    "feet_slip_after_stand": {"weight": -1.0, "stand_epsilon": 0.1, "threshold": 5.0},
    "penalty_xy_root_movement_after_stand": {"weight": -1.0, "stand_epsilon": 0.01, "body": "torso_link"},
}
LEGACY_RC = {  # recovery_terms as composed into kfa_paper
    "penalty_xy_root_movement_before_stand": {"weight": -1.0, "gate": "recovering"},
    "penalty_action_rate_before_stand": {"weight": -2.0, "gate": "recovering"},
}


@pytest.mark.parametrize("reward_set,terms", [("kfa_authors_969", LEGACY_969), ("kfa_paper", LEGACY_RC)])
def test_runs_recorded_with_the_former_stand_plugins_give_the_same_rewards(recorded, reward_set, terms):
    """A resolved_config.yaml written before the change still builds, term for term the same."""
    from omegaconf import OmegaConf

    from kfa.env.terms import RewardManager

    cfg = OmegaConf.create({"terms": terms})
    expected = {k.split("/")[2]: v for k, v in recorded.items() if k.startswith(f"reward/{reward_set}/")}
    for i, state in enumerate(states(recorded)):
        manager = RewardManager.from_config(cfg, state.num_envs, state.dt, training=False)
        manager.compute(state)
        for name in terms:
            np.testing.assert_allclose(manager.episode_sums[name], expected[name][i], rtol=1e-12, atol=1e-15,
                                       err_msg=name)
