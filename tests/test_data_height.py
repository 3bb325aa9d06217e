"""Root height drift correction (Algorithm 1) on clips with known truth built by FK."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from kfa.motion.ground import ground_heights
from kfa.data.height import HeightParams, fix_height
from kfa.data.smoothing import smooth
from kfa.data.synthetic import TruthClip, corrupt, jump_clip, squat_clip
from kfa.motion.default_motion import SHIPPED
from kfa.motion.io import load_motion


@pytest.fixture(scope="module")
def standing(robot):
    m = load_motion(SHIPPED, robot)
    return TruthClip(m, np.zeros(m.num_frames, bool))


@pytest.fixture(scope="module")
def jump(robot):
    return jump_clip(robot, flight=0.4)


@pytest.fixture(scope="module")
def squat(robot):
    return squat_clip(robot, depth=0.20)


def run(robot, motion, params=None):
    return fix_height(motion, ground_heights(robot, motion), params or HeightParams())


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_standing_drift_and_jitter(robot, standing, seed):
    raw = corrupt(standing.motion, drift=0.12, jitter=0.004, seed=seed)
    before = ground_heights(robot, raw).lowest
    assert before.max() - before.min() > 0.10  # the drift is really there
    res = run(robot, raw)
    low = res.heights.lowest
    assert np.abs(low).max() < 0.005  # every frame is a support frame
    assert low.min() > -0.001
    assert res.jumps.size == 0
    sm = smooth(res.motion, robot=robot)
    low_s = ground_heights(robot, sm).lowest
    assert low_s.min() > -0.001
    assert np.abs(low_s).max() < 0.005


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_jump_is_ballistic(robot, jump, seed):
    raw = corrupt(jump.motion, drift=0.10, jitter=0.004, seed=seed)
    res = run(robot, raw)
    truth = jump.motion.root_pos[:, 2]
    air = jump.airborne
    assert 0.4 * 50 - 1 <= air.sum() <= 0.4 * 50
    rmse = np.sqrt(np.mean((res.P_hat[air] - truth[air]) ** 2))
    assert rmse < 0.02
    assert len(res.jumps) == 1
    take_off = np.flatnonzero(air)[0] - 1
    landing = np.flatnonzero(air)[-1] + 1
    low = res.heights.lowest
    assert abs(low[take_off]) < 0.005 and abs(low[landing]) < 0.005
    assert np.abs(low[~air]).max() < 0.005
    assert low.min() > -0.001
    assert low[air].max() > 0.15  # the flight is kept, not flattened


def test_jump_without_artefacts_is_exact(robot, jump):
    res = run(robot, jump.motion)
    assert np.abs(res.P_hat - jump.motion.root_pos[:, 2]).max() < 1e-9


@pytest.mark.parametrize("seed", [0, 1])
def test_squat_is_not_a_jump(robot, squat, seed):
    truth = squat.motion.root_pos[:, 2]
    assert truth.max() - truth.min() == pytest.approx(0.20, abs=1e-3)
    raw = corrupt(squat.motion, drift=0.12, jitter=0.004, seed=seed)
    res = run(robot, raw)
    assert res.jumps.size == 0
    assert res.skipped.size >= 1  # the standing maximum between the squats was judged no jump
    assert np.abs(res.P_hat - truth).max() < 0.005  # not flattened
    assert res.P_hat.max() - res.P_hat.min() == pytest.approx(0.20, abs=0.005)


def test_squat_without_auto_skip_gets_a_parabola(robot, squat):
    res = run(robot, squat.motion, HeightParams(auto_skip=False))
    assert len(res.jumps) >= 1
    explicit = HeightParams(auto_skip=False, skip=tuple(int(t) for t in res.jumps[:, 0]))
    res2 = run(robot, squat.motion, explicit)
    assert res2.jumps.size == 0
    assert set(res.jumps[:, 0]) <= set(res2.skipped)


def algorithm1_reference(P, zmin, tau, gravity, skip, maxima, minima):
    """Literal Algorithm 1 (authors' reading: no contact test, given extrema), one frame at a time."""
    T = P.size
    maxima = [t for t in maxima if t not in skip]
    minima = [t for t in minima if t not in skip]
    dP = np.diff(P)
    Ph = np.zeros(T)
    Ph[0] = P[0] - zmin[0]
    for t in range(1, T):
        if t in minima:
            Ph[t] = P[t] - zmin[t]
            continue
        Ph[t] = Ph[t - 1] + (dP[t - 1] if tau is None or dP[t - 1] > tau else 0.0)
    for ts in maxima:
        nxt = [te for te in minima if te > ts and Ph[ts] > Ph[te] + 1e-9]
        if not nxt:
            continue
        te = nxt[0]
        N = te - ts - 1
        Tf = np.sqrt(2 * (Ph[ts] - Ph[te]) / gravity)
        for k in range(1, N + 1):
            Ph[ts + k] = Ph[ts] - 0.5 * gravity * (k / (N + 1) * Tf) ** 2
    for t in range(T):
        if Ph[t] - P[t] + zmin[t] < 0:
            Ph[t] = P[t] - zmin[t]
    return Ph


@pytest.mark.parametrize("preset,tau", [("authors", None), ("paper", 0.05)])
def test_presets_reproduce_literal_algorithm(robot, jump, preset, tau):
    raw = corrupt(jump.motion, drift=0.10, jitter=0.004, seed=5)
    h = ground_heights(robot, raw)
    skip = (7, 40)
    params = HeightParams.preset(preset, skip=skip, auto_skip=False)
    res = fix_height(raw, h, params)
    ref = algorithm1_reference(res.P, h.bodies, None if tau is None else tau / raw.fps, 9.81, set(skip),
                               list(res.maxima), list(res.minima))
    np.testing.assert_allclose(res.P_hat, ref, atol=1e-9)
    assert not set(skip) & set(res.maxima) and not set(skip) & set(res.minima)


def test_authors_variant_by_flags_differs_from_default(robot, squat):
    raw = corrupt(squat.motion, drift=0.12, jitter=0.004, seed=0)
    authors = run(robot, raw, HeightParams(tau_mode="none", ground="bodies", ground_at="minima", landing="minimum",
                                           prominence=0.0, auto_skip=False))
    assert np.array_equal(authors.P_hat, run(robot, raw, HeightParams.preset("authors")).P_hat)
    default = run(robot, raw)
    assert np.abs(authors.P_hat - default.P_hat).max() > 0.01


def test_gravity_scales_parabola_duration(robot, jump):
    r1 = run(robot, jump.motion, HeightParams(landing="contact"))
    r2 = run(robot, jump.motion, HeightParams(landing="contact", gravity=2 * 9.81))
    ts, te = r1.jumps[0]
    mid = (ts + te) // 2
    # same end points, the drop at frame k is g·(k/(N+1))²·T_f²/2 = (k/(N+1))²·Δh: independent of g
    assert r1.P_hat[mid] == pytest.approx(r2.P_hat[mid], abs=1e-9)


def test_threshold_modes(robot, standing):
    raw = corrupt(standing.motion, drift=0.12, jitter=0.004, seed=0)
    base = HeightParams(ground_at="minima", prominence=0.0, auto_skip=False)
    res = {m: run(robot, raw, replace(base, tau_mode=m)).P_hat for m in ("abs", "signed", "none")}
    assert not np.array_equal(res["abs"], res["none"])
    assert not np.array_equal(res["signed"], res["abs"])
    big = run(robot, raw, replace(base, tau=1e6, tau_mode="abs")).P_hat
    # nothing propagates: each frame holds the last grounded minimum or is lifted by the guard
    G = raw.root_pos[:, 2] - ground_heights(robot, raw).lowest
    assert np.all(big >= G - 1e-12)


def test_bad_parameters_are_named():
    with pytest.raises(ValueError, match="tau_mode"):
        HeightParams(tau_mode="sometimes").check()
    with pytest.raises(ValueError, match="preset"):
        HeightParams.preset("nope")
