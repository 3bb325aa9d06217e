"""An observation term that several groups list with the same type and parameters is computed once
per step and shared; each group still adds its own noise."""

from dataclasses import dataclass

import numpy as np

from conftest import exact_reset
from kfa.env.terms import ObservationManager
from kfa.registry import REGISTRY

CALLS: list[float] = []


@dataclass
class P:
    offset: float = 0.0


def _counting(state, p: P):
    CALLS.append(p.offset)
    return state.joint_pos[:, :3] + p.offset


REGISTRY.register("observation", "test_counting", params=P)(_counting)


def _groups(critic_offset: float, noise: float = 0.0) -> dict:
    return {"groups": {"policy": {"terms": {"c": {"type": "test_counting", "noise": noise}}},
                       "critic": {"terms": {"c": {"type": "test_counting", "offset": critic_offset}}}}}


def test_a_term_in_two_groups_is_computed_once_with_equal_values(make_env):
    s = exact_reset(make_env(num_envs=3), 50)
    CALLS.clear()
    out = ObservationManager.from_config(_groups(0.0), np.random.default_rng(0)).compute(s, noise=False)
    assert CALLS == [0.0]
    assert np.array_equal(out["policy"], out["critic"])
    assert np.array_equal(out["policy"], s.joint_pos[:, :3].astype(np.float32))


def test_other_parameters_are_another_term(make_env):
    s = exact_reset(make_env(num_envs=3), 50)
    CALLS.clear()
    out = ObservationManager.from_config(_groups(1.0), np.random.default_rng(0)).compute(s, noise=False)
    assert CALLS == [0.0, 1.0]
    assert np.allclose(out["critic"] - out["policy"], 1.0)


def test_each_group_adds_its_own_noise_to_the_shared_value(make_env):
    s = exact_reset(make_env(num_envs=3), 50)
    CALLS.clear()
    out = ObservationManager.from_config(_groups(0.0, noise=0.1), np.random.default_rng(0)).compute(s, noise=True)
    assert CALLS == [0.0]
    clean = s.joint_pos[:, :3].astype(np.float32)
    assert np.array_equal(out["critic"], clean)  # the critic's entry has no noise
    diff = out["policy"] - clean
    assert np.all(np.abs(diff) <= 0.1 + 1e-6) and np.abs(diff).max() > 0
