"""A resumed PPO run continues bit-exactly: the env's state (kfa.env.snapshot), the random
generators and the logger's statistics travel in the checkpoint."""

import json

import numpy as np
import pytest
import torch
from conftest import compose, run_kfa

pytestmark = pytest.mark.slow


def _env(robot, default_motion, cfg):
    from kfa.env.tracking_env import TrackingEnv, env_config

    return TrackingEnv.from_config(robot, default_motion, env_config(cfg.env, num_envs=16, num_threads=1), cfg.reward,
                                   cfg.termination, cfg.observation, cfg.sampler, cfg.init_state, seed=3,
                                   training=True, recovery=cfg.recovery, domain_rand=cfg.domain_rand)


def test_a_restored_env_steps_exactly_as_the_one_it_was_taken_from(robot, default_motion):
    """Recovery starts, the adaptive sampler, domain randomisation (model variants, pushes, delays)
    and observation noise: 60 steps after the snapshot are identical, and differ without it."""
    cfg = compose(["+experiment=kfa", "compute=smoke", "domain_rand=kfa_authors", "domain_rand.num_variants=4",
                   "recovery.fallen.num_states=4", "recovery.fallen.seed=7"])
    a, b, c = (_env(robot, default_motion, cfg) for _ in range(3))
    try:
        rng = np.random.default_rng(0)
        actions = rng.uniform(-0.5, 0.5, size=(120, 16, a.num_actions))
        resets = 0
        for k in range(60):
            resets += int((lambda r: (r.terminated | r.truncated).sum())(a.step(actions[k])))
        c.step(actions[0])
        b.restore(a.snapshot())
        assert resets > 0  # episodes ended and restarted before the snapshot
        differs = False
        for k in range(60, 120):
            ra, rb, rc = a.step(actions[k]), b.step(actions[k]), c.step(actions[k])
            assert np.array_equal(ra.reward, rb.reward) and np.array_equal(ra.terminated, rb.terminated), k
            for group in ra.obs:
                assert np.array_equal(ra.obs[group], rb.obs[group]), (k, group)
            differs |= not np.array_equal(ra.reward, rc.reward)
        assert np.array_equal(a.sim.state, b.sim.state) and np.array_equal(a.events.variant, b.events.variant)
        assert differs  # an env that was not restored goes its own way
    finally:
        for env in (a, b, c):
            env.close()


def test_config_is_no_resumable_state_and_an_older_checkpoint_s_record_of_it_is_passed_over(robot, default_motion):
    """The recovery node is config: a snapshot does not hold it, and a checkpoint of an older kfa that
    did (its values, the fallen node as a dict) restores without overriding the new run's own."""
    from kfa.env.snapshot import restore

    cfg = compose(["+experiment=kfa", "compute=smoke", "recovery.fallen.num_states=4", "recovery.fallen.seed=7"])
    env = _env(robot, default_motion, cfg)
    try:
        snap = env.snapshot()
        assert snap and not any(p[0] == "recovery" or p[:2] == ("start_mix", "cfg") for p in snap)
        old = {**snap, ("recovery", "p_reference"): ("value", 0.9), ("recovery", "fallen", "name"): ("value", "grsi"),
               ("recovery", "fallen", "num_states"): ("value", 4)}
        restore(env, old)
        assert env.recovery.p_reference == cfg.recovery.p_reference != 0.9
        assert env.recovery.fallen.plugin.name == "grsi" and env.start_mix.cfg is env.recovery
    finally:
        env.close()


def test_a_snapshot_of_another_config_is_refused_naming_what_is_missing(robot, default_motion):
    from kfa.env.snapshot import restore

    cfg = compose(["+experiment=ablation_beyondmimic", "compute=smoke"])
    env = _env(robot, default_motion, cfg)
    try:
        snap = env.snapshot()
        snap[("no_such_part", "values")] = ("ndarray", np.zeros(3))
        with pytest.raises(ValueError, match="no 'no_such_part.values'"):
            restore(env, snap)
    finally:
        env.close()


# wall-clock values, and the reward-scale report that each run (a resumed one too) measures over its own first iteration
TIMING = ("time", "fps", "per_second", "Perf", "RewardScale/")


def _rows(run):
    rows = [json.loads(x) for x in (run / "train" / "metrics.jsonl").read_text().splitlines() if x.strip()]
    return {r["iteration"]: {k: v for k, v in r.items() if not any(t in k for t in TIMING)} for r in rows}


def _whole_and_resumed(tmp_path, args, budget_key, total, first):
    """Run folders of ``args`` trained to ``total`` at once, and to ``first`` then resumed to ``total``."""
    whole, half, resumed = tmp_path / "whole", tmp_path / "half", tmp_path / "resumed"
    for out, extra in ((whole, [f"{budget_key}={total}"]), (half, [f"{budget_key}={first}"]),
                       (resumed, [f"{budget_key}={total}", f"resume={half}"])):
        res = run_kfa([*args, *extra, f"hydra.run.dir={out}"], cwd=tmp_path)
        assert res.returncode == 0, res.stderr[-3000:]
    assert "continue where the checkpoint was (bit-exact" in (resumed / "run.log").read_text()
    return whole, half, resumed


def test_a_resumed_ppo_run_matches_the_uninterrupted_one(tmp_path):
    """2 iterations, then resumed to 4, against 4 at once: the same metrics.jsonl values for
    iterations 2 and 3, the same final networks and the same evaluation."""
    args = ["+experiment=ablation_recover", "compute=smoke", "eval.video=false", "eval.recovery_trials=1",
            ]
    whole, half, resumed = _whole_and_resumed(tmp_path, args, "compute.iterations", 4, 2)
    w, r = _rows(whole), _rows(resumed)
    assert sorted(r) == [2, 3]
    for it in (2, 3):
        assert r[it] == w[it], {k: (w[it].get(k), r[it].get(k)) for k in w[it] if w[it].get(k) != r[it].get(k)}
    a = torch.load(whole / "train" / "model_3.pt", weights_only=False)["actor_state_dict"]
    b = torch.load(resumed / "train" / "model_3.pt", weights_only=False)["actor_state_dict"]
    assert a.keys() == b.keys() and all(torch.equal(a[k], b[k]) for k in a)
    mw, mr = (json.loads((d / "metrics.json").read_text()) for d in (whole, resumed))
    assert mw["trials"] == mr["trials"] and mw["e_mpboe"] == mr["e_mpboe"]
    # a resume with another env config (a reward weight changed) keeps it: fresh envs, and it says why
    changed = tmp_path / "changed"
    res = run_kfa([*args, "compute.iterations=3", "reward.terms.action_rate.weight=-0.5", f"resume={half}",
                   "eval.num_trials=1", f"hydra.run.dir={changed}"], cwd=tmp_path)
    assert res.returncode == 0, res.stderr[-3000:]
    assert "the environments start afresh, not where the checkpoint was: this run's reward differ" \
        in (changed / "run.log").read_text()


def test_a_resumed_fast_sac_run_with_its_replay_matches_the_uninterrupted_one(tmp_path):
    """FastSAC with ``algo.save_replay=true``: 20 env steps then resumed to 30, against 30 at once."""
    args = ["+experiment=ablation_beyondmimic", "algo=fast_sac", "compute=smoke", "algo.save_replay=true",
            "env.episode_length_s=0.3", "eval.video=false", "eval.recovery_trials=0"]
    whole, _, resumed = _whole_and_resumed(tmp_path, args, "algo.max_steps", 30, 20)
    a, b = (torch.load(d / "train" / "model_30.pt", weights_only=False)["learner"] for d in (whole, resumed))

    def tensors(x, path=()):
        if isinstance(x, torch.Tensor):
            yield path, x
        elif isinstance(x, dict):
            for k, v in x.items():
                yield from tensors(v, path + (k,))
        elif isinstance(x, (list, tuple)):
            for i, v in enumerate(x):
                yield from tensors(v, path + (i,))

    ta, tb = dict(tensors(a)), dict(tensors(b))
    assert ta.keys() == tb.keys() and len(ta) > 10
    assert all(torch.equal(ta[k], tb[k]) for k in ta), [k for k in ta if not torch.equal(ta[k], tb[k])][:5]
    mw, mr = (json.loads((d / "metrics.json").read_text()) for d in (whole, resumed))
    assert mw["trials"] == mr["trials"]
