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
    s = AdaptiveSampler(AdaptiveParams(alpha=0.05, kernel_size=3), 500, 50.0, np.random.default_rng(0))  # 10 bins
    assert s.num_bins == 10
    np.testing.assert_allclose(s.probabilities(), 0.1)
    for _ in range(200):
        s.update(np.array([320, 330, 349]))  # failures in bin 6
    p = s.probabilities()
    assert np.isclose(p.sum(), 1.0)
    assert p.argmax() == 6 and p[6] > 0.3
    # BeyondMimic's kernel looks forward: the bins before the failures gain, the ones after do not
    assert p[5] > p[4] > p[0] and np.isclose(p[7], p[0])
    assert p.min() >= 0.1 / 10 - 1e-12  # 10 % uniform floor
    t = s.sample(5000)
    assert 0.25 < np.mean((t >= 300) & (t < 350)) < 0.45 and t.max() < 500


def test_adaptive_ema_rate():
    s = AdaptiveSampler(AdaptiveParams(alpha=0.001), 100, 50.0, np.random.default_rng(0))
    s.update(np.array([10]))
    np.testing.assert_allclose(s.failures, [0.001, 0.0])
    s.update(np.array([], dtype=int))
    np.testing.assert_allclose(s.failures, [0.001 * 0.999, 0.0])


def test_default_kernel_does_not_smooth():
    s = AdaptiveSampler(AdaptiveParams(alpha=1.0), 500, 50.0, np.random.default_rng(0))
    s.update(np.array([120]))
    p = s.probabilities()
    assert p.argmax() == 2 and np.allclose(np.delete(p, 2), p[0])


def test_env_updates_the_failure_average_every_step(make_env):
    env = make_env(["sampler=beyondmimic_adaptive", "~termination.terms.bad_tracking"], num_envs=2)
    env.sampler.failures[:] = 1.0
    for _ in range(3):
        res = env.step(np.zeros((2, 29)))
        assert not (res.terminated | res.truncated).any()
    np.testing.assert_allclose(env.sampler.failures, 0.999 ** 3)
