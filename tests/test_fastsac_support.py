"""FastSAC's C51 support against the reward scale: the share of target mass clipped at either end,
the warning above 5 %, ``algo.support_from_reward`` and the metric in a real training's rows."""

from __future__ import annotations

import json
import logging
from pathlib import Path

import pytest
import torch

from conftest import compose
from kfa.fastsac.agent import FastSacLearner, LearnerConfig
from kfa.fastsac.c51 import clipped_mass, project, support_from_rewards
from kfa.plugins.algorithm._fast_sac import SupportWatch

SUPPORT = torch.linspace(-2.0, 2.0, 5)  # atoms every 1.0


def test_the_clipped_share_is_the_target_mass_beyond_the_support():
    probs = torch.tensor([[0.1, 0.2, 0.3, 0.2, 0.2], [0.3, 0.1, 0.2, 0.2, 0.2], [0.2, 0.2, 0.2, 0.2, 0.2]])
    rewards = torch.tensor([-2.5, 10.0, 0.5])
    bootstrap = torch.tensor([1.0, 1.0, 0.0])
    # row 0: atoms land on -4.5, -3.5, -2.5 (below -2), -1.5, -0.5; row 1: all above 2; row 2: all at 0.5
    low, high = clipped_mass(probs, rewards, bootstrap, 1.0, SUPPORT)
    torch.testing.assert_close(low, torch.tensor((0.1 + 0.2 + 0.3) / 3))
    torch.testing.assert_close(high, torch.tensor(1.0 / 3))
    out = project(probs, rewards, bootstrap, 1.0, SUPPORT)
    torch.testing.assert_close(out[0, 0], torch.tensor(0.1 + 0.2 + 0.3 + 0.5 * 0.2))  # clipped + -1.5's half
    torch.testing.assert_close(out[1, -1], torch.tensor(1.0))


def test_a_target_on_an_end_atom_is_not_clipped():
    probs = torch.full((1, 5), 0.2)
    low, high = clipped_mass(probs, torch.tensor([0.0]), torch.tensor([1.0]), 1.0, SUPPORT)  # Z' = Z
    assert float(low) == 0.0 and float(high) == 0.0


def _learner(**kw) -> FastSacLearner:
    cfg = LearnerConfig(actor_hidden_dims=[8], critic_hidden_dims=[8], num_atoms=11, **kw)
    torch.manual_seed(0)
    return FastSacLearner(cfg, obs_dim=3, critic_dim=4, num_actions=2, action_scale=torch.ones(2),
                          action_bias=torch.zeros(2))


def _failed_batch(reward: float, n: int = 16) -> dict[str, torch.Tensor]:
    """Failures only: every target is the reward itself."""
    g = torch.Generator().manual_seed(0)
    return {"obs": torch.randn(n, 3, generator=g), "critic_obs": torch.randn(n, 4, generator=g),
            "actions": torch.rand(n, 2, generator=g) - 0.5, "rewards": torch.full((n,), reward),
            "next_obs": torch.randn(n, 3, generator=g), "next_critic_obs": torch.randn(n, 4, generator=g),
            "terminated": torch.ones(n, dtype=torch.bool), "truncated": torch.zeros(n, dtype=torch.bool)}


@pytest.mark.parametrize("reward, want", [(5.0, (0.0, 1.0)), (-5.0, (1.0, 0.0)), (0.1, (0.0, 0.0))])
def test_every_critic_update_reports_the_clipped_shares(reward, want):
    lr = _learner(v_min=-1.0, v_max=1.0)
    stats = lr.update_critics(_failed_batch(reward))
    got = (float(stats["C51/target_mass_v_min"]), float(stats["C51/target_mass_v_max"]))
    assert got == pytest.approx(want)


def test_the_warning_fires_once_per_end_above_five_percent_and_not_below(caplog):
    watch = SupportWatch(gamma=0.99, margin=1.5, from_reward=False)
    rewards = torch.tensor([[-0.3, 0.1], [0.2, -0.1]])
    with caplog.at_level(logging.WARNING, logger="kfa"):
        assert watch.check({"C51/target_mass_v_min": 0.04, "C51/target_mass_v_max": 0.05}, (-20.0, 20.0), rewards, 5) == []
        first = watch.check({"C51/target_mass_v_min": 0.06, "C51/target_mass_v_max": 0.0}, (-20.0, 20.0), rewards, 10)
        again = watch.check({"C51/target_mass_v_min": 0.5, "C51/target_mass_v_max": 0.0}, (-20.0, 20.0), rewards, 15)
    assert len(first) == 1 and again == []
    assert [r.getMessage() for r in caplog.records] == first
    msg = first[0]
    assert "\n" not in msg and "6.0 %" in msg and "algo.v_min=-20" in msg
    assert "algo.v_min=-45" in msg and "algo.support_from_reward=true" in msg  # 1.5 · -0.3 / 0.01


def test_the_warning_for_a_derived_support_names_the_margin():
    watch = SupportWatch(gamma=0.99, margin=1.5, from_reward=True)
    msg, = watch.check({"C51/target_mass_v_max": 0.2}, (-45.0, 30.0), torch.tensor([-0.3, 0.2]), 5)
    assert "algo.v_max=30" in msg and "algo.support_margin (now 1.5)" in msg


def test_the_support_from_rewards_bounds_every_discounted_return_with_a_margin():
    assert support_from_rewards(torch.tensor([-0.3, 0.05, 0.2]), 0.99, 1.5) == pytest.approx((-45.0, 30.0))
    assert support_from_rewards(torch.tensor([0.1, 0.2]), 0.5, 1.0) == pytest.approx((0.0, 0.4))  # 0 stays inside
    with pytest.raises(ValueError, match="every reward is 0"):
        support_from_rewards(torch.zeros(3), 0.99, 1.5)


def test_a_moved_support_is_the_critics_and_targets_and_survives_a_checkpoint():
    lr = _learner()
    lr.set_support(-45.0, 30.0)
    for net in (*lr.critics, *lr.targets):
        torch.testing.assert_close(net.support, torch.linspace(-45.0, 30.0, 11))
    fresh = _learner()
    fresh.load_state_dict(lr.state_dict())
    assert fresh.support_range == pytest.approx((-45.0, 30.0))


def test_a_short_training_logs_the_clipped_shares_and_derives_its_support(tmp_path, caplog):
    from kfa.launch.app import setup
    from kfa.launch.schema import validate_config

    cfg = compose(["+experiment=ablation_beyondmimic", "algo=fast_sac", "compute=smoke", "env.num_envs=4",
                   "algo.max_steps=12", "algo.support_from_reward=true", "algo.batch_size=16", "algo.num_updates=1"])
    ctx, algo = setup(validate_config(cfg), tmp_path / "run", progress=False)
    with caplog.at_level(logging.INFO, logger="kfa"):
        summary = algo.train()
    rows = [json.loads(x) for x in (tmp_path / "run" / "train" / "metrics.jsonl").read_text().splitlines()]
    last = rows[-1]
    assert last["iteration"] == 12
    assert 0.0 <= last["C51/target_mass_v_min"] <= 1.0 and 0.0 <= last["C51/target_mass_v_max"] <= 1.0
    v_min, v_max = summary["c51_support"]
    assert (v_min, v_max) != (-20.0, 20.0) and v_min < v_max
    assert any(r.getMessage().startswith("algo.support_from_reward: C51 support") for r in caplog.records)
    ckpt = torch.load(Path(tmp_path / "run" / "train" / "model_12.pt"), weights_only=False)
    assert (ckpt["params"]["v_min"], ckpt["params"]["v_max"]) == pytest.approx((v_min, v_max))
