import numpy as np

from kfa.plugins.sampler.beyondmimic_adaptive import AdaptiveSampler, Params as AdaptiveParams
from kfa.plugins.sampler.uniform import Params as UniformParams, UniformSampler


def test_uniform_covers_every_frame():
    s = UniformSampler(UniformParams(), 100, 50.0, np.random.default_rng(0))
    t = s.sample(20000)
    assert t.min() == 0 and t.max() == 99
    counts = np.bincount(t, minlength=100)
    assert counts.min() > 120 and counts.max() < 290


def test_adaptive_starts_uniform_and_concentrates_on_failures():
    s = AdaptiveSampler(AdaptiveParams(alpha=0.05), 500, 50.0, np.random.default_rng(0))  # 10 bins of 50
    assert s.num_bins == 10
    np.testing.assert_allclose(s.probabilities(), 0.1)
    for _ in range(200):
        s.update(np.array([320, 330, 349]))  # failures in bin 6
    p = s.probabilities()
    assert np.isclose(p.sum(), 1.0)
    assert p.argmax() == 6 and p[6] > 0.3
    assert p[5] > p[0] and p[7] > p[0]  # kernel smoothing spreads to neighbours
    assert p.min() >= 0.1 / 10 - 1e-12  # 10 % uniform floor
    t = s.sample(5000)
    assert 0.3 < np.mean((t >= 300) & (t < 350)) < 0.42 and t.max() < 500


def test_adaptive_ema_rate():
    s = AdaptiveSampler(AdaptiveParams(alpha=0.001), 100, 50.0, np.random.default_rng(0))
    s.update(np.array([10]))
    np.testing.assert_allclose(s.failures, [0.001, 0.0])
    s.update(np.array([], dtype=int))
    np.testing.assert_allclose(s.failures, [0.001 * 0.999, 0.0])
