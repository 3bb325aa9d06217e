"""The low-kinetic-energy sampler (method.md §3) on synthetic E(t) whose answer is known."""

from types import SimpleNamespace

import numpy as np
import pytest

from kfa.errors import ConfigError
from kfa.plugins.sampler.low_kinetic_energy import LowKineticEnergySampler, Params, local_minima
from kfa.registry import REGISTRY


def _sampler(energy, **params):
    """A sampler whose reference has one joint with |q̇| = ``energy`` (so E(t) = energy)."""
    ref = SimpleNamespace(joint_vel=np.stack([np.asarray(energy, float), np.zeros(len(energy))], axis=1))
    return LowKineticEnergySampler(Params(**params), len(energy), 50.0, np.random.default_rng(0), reference=ref)


def test_energy_sums_absolute_joint_velocities():
    ref = SimpleNamespace(joint_vel=np.array([[1.0, -2.0], [0.5, 0.5], [-3.0, 0.0]]))
    s = LowKineticEnergySampler(Params(), 3, 50.0, np.random.default_rng(0), reference=ref)
    np.testing.assert_allclose(s.energy, [3.0, 1.0, 3.0])
    assert s.anchors.tolist() == [1]


def test_anchors_are_the_local_minima_of_a_cosine():
    t = np.arange(400)
    energy = 2.0 + np.cos(2 * np.pi * t / 100)  # minima at 50, 150, 250, 350
    assert local_minima(energy).tolist() == [50, 150, 250, 350]


def test_flat_runs_count_once_and_the_last_frame_is_never_an_anchor():
    energy = [0.0, 0.0, 0.0, 1.0, 2.0, 1.0, 1.0, 3.0, 2.0, 0.0]
    assert local_minima(energy).tolist() == [0, 5]


def test_a_failure_raises_its_nearest_preceding_anchor_and_weights_clip():
    s = _sampler(2.0 + np.cos(2 * np.pi * np.arange(400) / 100), alpha=0.5, w_min=1.0, w_max=2.0)
    s.update(np.array([149, 150, 151, 399]))  # anchors 50, 150, 150, 350
    np.testing.assert_allclose(s.weights, [1.5, 2.0, 1.0, 1.5])  # 150 got +1.0 and was clipped at w_max
    assert s.failures.tolist() == [1, 2, 0, 1]
    s.update(np.array([10]))  # before the first anchor: the first anchor
    assert s.weights[0] == 2.0 and s.failures[0] == 2


def test_samples_are_anchor_frames_in_proportion_to_the_weights():
    s = _sampler(2.0 + np.cos(2 * np.pi * np.arange(400) / 100), w_max=10.0)
    s.weights[:] = [1.0, 2.0, 3.0, 4.0]
    draws = s.sample(40_000)
    assert set(np.unique(draws)) == {50, 150, 250, 350}
    freq = np.array([(draws == a).mean() for a in (50, 150, 250, 350)])
    np.testing.assert_allclose(freq, [0.1, 0.2, 0.3, 0.4], atol=0.01)


def test_history_and_snapshot_record_the_weights():
    s = _sampler(2.0 + np.cos(2 * np.pi * np.arange(400) / 100), history_every=2)
    for _ in range(4):
        s.update(np.array([260]))
    snap = s.snapshot()
    assert snap["frames"] == [50, 150, 250, 350]
    assert [h["step"] for h in snap["history"]] == [0, 2, 4]
    np.testing.assert_allclose(snap["history"][-1]["weights"], [1.0, 1.0, 1.4, 1.0])


@pytest.mark.parametrize("values,expected", [
    ({"w_min": 5.0, "w_max": 2.0}, "sampler.w_min: must be <= w_max"),
    ({"alpha": -1.0}, "sampler.alpha: must be >= 0"),
    ({"w_min": 0.0}, "sampler.w_min: must be > 0"),
])
def test_bad_parameters_are_one_line_errors(values, expected):
    with pytest.raises(ConfigError, match=expected.replace(".", r"\.")) as exc:
        REGISTRY.named("sampler", {"name": "low_kinetic_energy", **values}, "sampler")
    assert "\n" not in str(exc.value)


def test_in_an_env_episodes_start_at_anchors(make_env):
    env = make_env(["sampler=low_kinetic_energy"], num_envs=8)
    anchors = set(env.sampler.anchors.tolist())
    assert len(anchors) >= 2 and set(env.state.time_idx.tolist()) <= anchors
    np.testing.assert_allclose(env.sampler.energy, np.abs(env.ref.joint_vel).sum(axis=1))
