"""FastSAC's semantics, one test per point of method.md §7, plus the plugin end to end."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import numpy as np
import pytest
import torch

from conftest import run_kfa
from kfa.fastsac.agent import FastSacLearner, LearnerConfig, PolicyModule
from kfa.fastsac.c51 import project
from kfa.fastsac.networks import SquashedGaussianActor
from kfa.fastsac.normalizer import EmpiricalNormalizer
from kfa.fastsac.replay import ReplayBuffer
from kfa.fastsac.sanity import constant_backup, reach_distance, train_reach

REPO = Path(__file__).resolve().parents[1]
SMOKE = ["+experiment=ablation_beyondmimic", "algo=fast_sac", "compute=smoke"]


def small_learner(**kw) -> FastSacLearner:
    cfg = LearnerConfig(actor_hidden_dims=[16, 16], critic_hidden_dims=[16, 16], num_atoms=11, **kw)
    torch.manual_seed(0)
    return FastSacLearner(cfg, obs_dim=5, critic_dim=7, num_actions=3, action_scale=torch.tensor([1.0, 2.0, 0.5]),
                          action_bias=torch.zeros(3))


def batch(n: int = 32, seed: int = 0, terminated: bool | None = None) -> dict[str, torch.Tensor]:
    g = torch.Generator().manual_seed(seed)
    out = {"obs": torch.randn(n, 5, generator=g), "critic_obs": torch.randn(n, 7, generator=g),
           "actions": torch.rand(n, 3, generator=g) - 0.5, "rewards": torch.randn(n, generator=g) * 0.1,
           "next_obs": torch.randn(n, 5, generator=g), "next_critic_obs": torch.randn(n, 7, generator=g),
           "terminated": torch.rand(n, generator=g) < 0.3, "truncated": torch.zeros(n, dtype=torch.bool)}
    if terminated is not None:
        out["terminated"][:] = terminated
    return out


# -- C51 projection -----------------------------------------------------------------------------
def test_c51_projection_matches_a_hand_example():
    support = torch.tensor([-1.0, 0.0, 1.0])
    probs = torch.tensor([[0.2, 0.5, 0.3]])
    # Z' = 0.25 + 0.5·z: atoms -1, 0, 1 land on -0.25, 0.25, 0.75
    out = project(probs, torch.tensor([0.25]), torch.tensor([1.0]), 0.5, support)
    # -0.25 → 0.25 to atom -1, 0.75 to atom 0; 0.25 → 0.75 / 0.25 to atoms 0 / 1; 0.75 → 0.25 / 0.75 to 0 / 1
    want = torch.tensor([[0.2 * 0.25, 0.2 * 0.75 + 0.5 * 0.75 + 0.3 * 0.25, 0.5 * 0.25 + 0.3 * 0.75]])
    torch.testing.assert_close(out, want)


def test_c51_projection_keeps_mass_one_on_exact_atoms_and_clipped_targets():
    support = torch.linspace(-2.0, 2.0, 5)  # atoms every 1.0
    probs = torch.softmax(torch.randn(4, 5, generator=torch.Generator().manual_seed(1)), dim=-1)
    rewards = torch.tensor([1.0, 0.0, 30.0, -30.0])  # exact atoms (γ = 1 keeps them on atoms), then clipped
    out = project(probs, rewards, torch.tensor([0.0, 1.0, 1.0, 1.0]), 1.0, support)
    torch.testing.assert_close(out.sum(-1), torch.ones(4))
    torch.testing.assert_close(out[0], torch.tensor([0.0, 0.0, 0.0, 1.0, 0.0]))  # no bootstrap: all at r = 1
    torch.testing.assert_close(out[1], probs[1])  # shift 0, γ = 1: unchanged, every target exactly on its atom
    torch.testing.assert_close(out[2], torch.tensor([0.0, 0.0, 0.0, 0.0, 1.0]))
    torch.testing.assert_close(out[3], torch.tensor([1.0, 0.0, 0.0, 0.0, 0.0]))


# -- critics ------------------------------------------------------------------------------------
def test_each_critic_is_projected_from_its_own_target_network_without_a_min():
    lr = small_learner()
    with torch.no_grad():
        for p in lr.targets.members[1].parameters():
            p.add_(0.3 * torch.randn_like(p))
    b = batch(terminated=False)
    torch.manual_seed(5)
    targets, next_log_prob = lr.critic_targets(b)
    torch.manual_seed(5)
    next_a, logp = lr.actor.sample(b["next_obs"])
    torch.testing.assert_close(next_log_prob, logp)
    soft_r = b["rewards"] - lr.cfg.gamma * lr.alpha.detach() * logp
    for i, target in enumerate(lr.targets.members):
        probs = torch.softmax(target(b["next_critic_obs"], next_a), -1)
        torch.testing.assert_close(targets[i], project(probs, soft_r, torch.ones(32), lr.cfg.gamma, target.support))
    assert not torch.allclose(targets[0], targets[1])


def test_a_failure_does_not_bootstrap_and_a_time_out_does():
    lr = small_learner()
    failed = batch(terminated=True)
    other = dict(failed, next_obs=failed["next_obs"] + 3.0, next_critic_obs=failed["next_critic_obs"] - 2.0)
    t_fail, _ = lr.critic_targets(failed)
    t_fail_other, _ = lr.critic_targets(other)
    torch.testing.assert_close(t_fail, t_fail_other)  # the next state does not matter after a failure
    support = lr.critics.members[0].support
    torch.testing.assert_close((t_fail[0] * support).sum(-1), failed["rewards"])  # the mean is the reward alone
    timed_out = dict(failed, terminated=torch.zeros(32, dtype=torch.bool), truncated=torch.ones(32, dtype=torch.bool))
    t_out, _ = lr.critic_targets(timed_out)
    t_out_other, _ = lr.critic_targets(dict(timed_out, next_critic_obs=other["next_critic_obs"]))
    assert not torch.allclose(t_out, t_out_other)  # a time-out bootstraps from the stored final observation


def test_the_critic_loss_is_the_cross_entropy_summed_over_critics():
    lr = small_learner()
    b = batch()
    targets, _ = lr.critic_targets(b)
    loss = lr.critic_loss(b, targets)
    manual = sum(-(targets[i] * torch.log_softmax(m(b["critic_obs"], b["actions"]), -1)).sum(-1).mean()
                 for i, m in enumerate(lr.critics.members))
    torch.testing.assert_close(loss, manual)


# -- actor and temperature ---------------------------------------------------------------------
def test_the_squashed_log_prob_is_the_change_of_variables_density():
    torch.manual_seed(0)
    actor = SquashedGaussianActor(4, 3, [8], torch.tensor([1.0, 2.5, 0.3]), torch.tensor([0.1, -0.2, 0.0]))
    with torch.no_grad():
        actor.mean.bias.copy_(torch.tensor([0.3, -0.5, 1.0]))
        actor.log_std.bias.copy_(torch.tensor([0.2, -0.4, 0.7]))
    obs = torch.randn(64, 4)
    torch.manual_seed(1)
    a, logp = actor.sample(obs)
    mean, log_std = actor.distribution(obs)
    dist = torch.distributions.TransformedDistribution(
        torch.distributions.Normal(mean, log_std.exp()),
        [torch.distributions.TanhTransform(), torch.distributions.AffineTransform(actor.action_bias, actor.action_scale)])
    ref = dist.log_prob(a.clamp(-0.999 * actor.action_scale + actor.action_bias,
                                0.999 * actor.action_scale + actor.action_bias)).sum(-1)
    torch.testing.assert_close(logp, ref, atol=2e-3, rtol=1e-3)
    assert ((a - actor.action_bias).abs() <= actor.action_scale).all()


def test_log_std_is_squashed_into_its_bounds():
    actor = SquashedGaussianActor(4, 3, [8], torch.ones(3), torch.zeros(3), log_std_min=-5.0, log_std_max=0.0)
    with torch.no_grad():
        actor.log_std.bias.copy_(torch.tensor([-1e3, 0.0, 1e3]))
    _, log_std = actor.distribution(torch.zeros(1, 4))
    torch.testing.assert_close(log_std[0], torch.tensor([-5.0, -2.5, 0.0]))


def test_the_actor_maximises_the_mean_of_the_critics():
    lr = small_learner()
    b = batch()
    torch.manual_seed(3)
    loss, logp = lr.actor_loss(b)
    torch.manual_seed(3)
    a, logp2 = lr.actor.sample(b["obs"])
    q = torch.stack([m.value(b["critic_obs"], a) for m in lr.critics.members])
    torch.testing.assert_close(loss, (lr.alpha.detach() * logp2 - q.mean(0)).mean())
    assert not torch.allclose(loss, (lr.alpha.detach() * logp2 - q.min(0).values).mean())


@pytest.mark.parametrize("entropy_below_target", [True, False])
def test_the_temperature_rises_when_entropy_is_below_target_and_falls_above(entropy_below_target):
    lr = small_learner()
    before = float(lr.alpha.detach())
    # entropy = −log π; the target is −0.5·|A| = −1.5
    log_prob = torch.full((16,), 5.0 if entropy_below_target else -5.0)
    lr._step(lr.alpha_opt, lr.alpha_loss(log_prob), [lr.log_alpha])
    assert (float(lr.alpha.detach()) > before) == entropy_below_target


def test_targets_follow_with_polyak_rate_tau():
    lr = small_learner(tau=0.25)
    with torch.no_grad():
        for p in lr.critics.parameters():
            p.add_(1.0)
    before = [p.clone() for p in lr.targets.parameters()]
    lr.soft_update()
    for t0, t, c in zip(before, lr.targets.parameters(), lr.critics.parameters()):
        torch.testing.assert_close(t, 0.75 * t0 + 0.25 * c)


def test_optimisers_are_adamw_with_the_authors_settings():
    lr = small_learner()
    for opt in (lr.actor_opt, lr.critic_opt):
        assert isinstance(opt, torch.optim.AdamW)
        g = opt.param_groups[0]
        assert g["lr"] == 3e-4 and tuple(g["betas"]) == (0.9, 0.95) and g["weight_decay"] == 0.001
    assert lr.target_entropy == -1.5 and abs(float(lr.alpha.detach()) - 0.001) < 1e-9


# -- normalisation and replay ------------------------------------------------------------------
def test_the_normaliser_tracks_the_mean_and_variance_of_every_row_seen():
    norm = EmpiricalNormalizer(3)
    rng = np.random.default_rng(0)
    chunks = [rng.normal(2.0, 3.0, size=(n, 3)) for n in (5, 17, 40)]
    for c in chunks:
        norm.update(torch.as_tensor(c, dtype=torch.float32))
    allx = np.concatenate(chunks)
    np.testing.assert_allclose(norm.mean.numpy(), allx.mean(0), rtol=1e-5)
    np.testing.assert_allclose(norm.var.numpy(), allx.var(0), rtol=1e-4)
    x = torch.as_tensor(allx[:4], dtype=torch.float32)
    torch.testing.assert_close(norm(x), (x - norm.mean) / (norm.var.sqrt() + 1e-2))


def test_actor_and_critic_normalisers_are_separate_and_updated_on_sampled_batches():
    lr = small_learner()
    b = batch(n=50)
    out = lr.normalize_batch(b)
    torch.testing.assert_close(lr.obs_norm.mean, b["obs"].mean(0))
    torch.testing.assert_close(lr.critic_norm.mean, b["critic_obs"].mean(0))
    assert int(lr.obs_norm.count) == 50
    torch.testing.assert_close(out["next_obs"], lr.obs_norm(b["next_obs"]))


def test_the_replay_holds_the_last_capacity_transitions_per_env():
    rb = ReplayBuffer(num_envs=2, capacity=3, obs_dim=1, critic_dim=1, num_actions=1)
    for t in range(5):
        v = torch.full((2, 1), float(t))
        rb.add(obs=v, critic_obs=v, actions=v, rewards=v[:, 0], next_obs=v + 1, next_critic_obs=v + 1,
               terminated=torch.zeros(2, dtype=torch.bool), truncated=torch.zeros(2, dtype=torch.bool))
    assert len(rb) == 3
    s = rb.sample(50, torch.Generator().manual_seed(0), batches=2)
    assert s["obs"].shape == (2, 100, 1)
    assert set(s["obs"].flatten().tolist()) == {2.0, 3.0, 4.0}  # the oldest two were overwritten
    torch.testing.assert_close(s["next_obs"], s["obs"] + 1)  # fields stay aligned


# -- checkpoints --------------------------------------------------------------------------------
def test_a_restored_learner_makes_identical_next_updates():
    def run_updates(lr, rb, gen, n):
        for _ in range(n):
            b = {k: v[0] for k, v in lr.normalize_batch(rb.sample(8, gen)).items()}
            lr.update_critics(b)
            if lr.critic_updates % 2 == 0:
                lr.update_actor(b)

    rb = ReplayBuffer(4, 16, 5, 7, 3)
    for t in range(16):
        b = batch(n=4, seed=t)
        rb.add(**b)
    lr, gen = small_learner(), torch.Generator().manual_seed(0)
    run_updates(lr, rb, gen, 3)
    saved = copy.deepcopy({"learner": lr.state_dict(), "torch": torch.get_rng_state(), "gen": gen.get_state(),
                           "replay": rb.state_dict()})
    run_updates(lr, rb, gen, 4)
    torch.manual_seed(123)  # a fresh process: other RNG state, other initial weights
    fresh = FastSacLearner(lr.cfg, 5, 7, 3, torch.tensor([1.0, 2.0, 0.5]), torch.zeros(3))
    fresh.load_state_dict(saved["learner"])
    torch.set_rng_state(saved["torch"])
    gen2 = torch.Generator()
    gen2.set_state(saved["gen"])
    rb2 = ReplayBuffer(4, 16, 5, 7, 3)
    rb2.load_state_dict(saved["replay"])
    run_updates(fresh, rb2, gen2, 4)
    for a, b in zip(lr.state_dict()["actor"].values(), fresh.state_dict()["actor"].values()):
        torch.testing.assert_close(a, b, rtol=0, atol=0)
    for a, b in zip(lr.critics.parameters(), fresh.critics.parameters()):
        torch.testing.assert_close(a, b, rtol=0, atol=0)
    torch.testing.assert_close(lr.log_alpha, fresh.log_alpha, rtol=0, atol=0)
    assert fresh.critic_updates == 7 and fresh.actor_updates == 3


def test_the_export_module_is_the_deterministic_policy_on_raw_observations():
    lr = small_learner()
    lr.normalize_batch(batch(n=40))
    obs = torch.randn(6, 5)
    torch.testing.assert_close(PolicyModule(lr)(obs), lr.act(obs, deterministic=True))


# -- the learner solves small problems (kfa.fastsac.sanity) -------------------------------------
def test_the_learner_solves_a_one_step_point_reach():
    """With γ = 0 the greedy action is optimal: actor, critics and the C51 expectation must work
    together (a sign error in the actor loss or a wrong atom weight would walk away from the goal)."""
    cfg = LearnerConfig(actor_hidden_dims=[128, 128], critic_hidden_dims=[128, 128], num_atoms=51, gamma=0.0)
    start, final = reach_distance(train_reach(cfg, env_steps=300))  # 600 critic updates; seeds 0-2 end at 0.07-0.10 m
    assert start > 0.9, start
    assert final < 0.25 * start, (start, final)


def test_the_critics_back_up_a_constant_reward_to_r_over_one_minus_gamma():
    cfg = LearnerConfig(critic_hidden_dims=[64, 64], actor_hidden_dims=[16], num_atoms=51, gamma=0.5,
                        obs_normalization=False, autotune_alpha=False)
    (n, mean, std), = constant_backup(cfg, updates=500, reward=1.0, every=500)
    assert n == 500
    assert abs(mean - 2.0) < 0.1, mean
    assert std < 0.6, std  # the initial spread on [-20, 20] is about 11.5


# -- the plugin end to end ----------------------------------------------------------------------
@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    out = tmp_path_factory.mktemp("fastsac") / "run"
    res = run_kfa([*SMOKE, "algo.save_replay=true", "env.episode_length_s=0.3", "eval.video=false",
                   f"hydra.run.dir={out}"], cwd=REPO)
    assert res.returncode == 0, res.stderr[-3000:]
    return out


@pytest.mark.slow
def test_fast_sac_trains_evaluates_and_records_its_budget(trained):
    m = json.loads((trained / "metrics.json").read_text())
    assert m["algorithm"] == "fast_sac"
    b = m["budget"]
    assert b["env_steps"] == 20 and b["total_env_steps"] == 160
    assert b["gradient_updates"] == 20 and b["actor_updates"] == 10  # 2 per step after 10 steps; actor every 2nd
    assert b["ran"]["batch_size"] == 64 and b["ran"]["num_atoms"] == 11
    rows = [json.loads(x) for x in (trained / "train" / "metrics.jsonl").read_text().splitlines()]
    assert [r["iteration"] for r in rows] == [5, 10, 15, 20]
    assert "Loss/critic" in rows[-1] and "Training/mean_reward" in rows[-1]
    assert 0 <= rows[-1]["C51/target_mass_v_min"] <= 1 and 0 <= rows[-1]["C51/target_mass_v_max"] <= 1
    assert b["c51_support"] == [-20.0, 20.0]
    assert (trained / "train" / "model_10.pt").is_file() and (trained / "train_curves.png").is_file()
    ckpt = torch.load(trained / "train" / "model_20.pt", weights_only=False)
    assert set(ckpt["learner"]) >= {"actor", "critics", "targets", "log_alpha", "actor_optimizer", "critic_optimizer",
                                    "alpha_optimizer", "obs_normalizer", "critic_obs_normalizer"}


@pytest.mark.slow
def test_time_outs_store_the_true_final_observation(trained):
    """Episodes of 0.3 s (15 steps) time out inside the 20 steps: the stored next observation of a
    time-out is the pre-reset one, elsewhere it is the next transition's observation."""
    rb = torch.load(trained / "train" / "replay_20.pt", weights_only=False)
    d, n = rb["data"], rb["added"]
    trunc = d["truncated"][:, : n - 1]
    assert trunc.any() and not (d["terminated"][:, : n - 1] & trunc).any()
    same = (d["next_obs"][:, : n - 1] == d["obs"][:, 1:n]).all(-1)
    done = trunc | d["terminated"][:, : n - 1]
    assert same[~done].all()
    assert not same[trunc].any()


@pytest.mark.slow
def test_resume_continues_at_the_saved_step(trained, tmp_path):
    out = tmp_path / "resumed"
    res = run_kfa([*SMOKE, f"resume={trained}", "algo.max_steps=30", "eval.video=false", "eval.recovery_trials=0",
                   f"hydra.run.dir={out}"], cwd=REPO)
    assert res.returncode == 0, res.stderr[-3000:]
    b = json.loads((out / "metrics.json").read_text())["budget"]
    assert b["resumed_from"] == 20 and b["env_steps"] == 30 and b["gradient_updates"] == 40  # the replay came back
    assert "with its replay buffer" in (out / "run.log").read_text()


@pytest.mark.slow
def test_resume_without_the_replay_refills_it_before_updating(trained, tmp_path):
    src = tmp_path / "src"
    (src / "train").mkdir(parents=True)
    (src / "train" / "model_20.pt").write_bytes((trained / "train" / "model_20.pt").read_bytes())
    out = tmp_path / "resumed"
    res = run_kfa([*SMOKE, f"resume={src}", "algo.max_steps=32", "eval.video=false", "eval.recovery_trials=0",
                   f"hydra.run.dir={out}"], cwd=REPO)
    assert res.returncode == 0, res.stderr[-3000:]
    b = json.loads((out / "metrics.json").read_text())["budget"]
    assert b["env_steps"] == 32 and b["gradient_updates"] == 20 + 2 * 2  # 10 steps refill, then 2 updates per step
    assert "replay buffer refilled from scratch" in (out / "run.log").read_text()


@pytest.mark.slow
def test_the_same_seed_gives_the_same_evaluation(trained, tmp_path):
    out = tmp_path / "again"
    res = run_kfa([*SMOKE, "algo.save_replay=true", "env.episode_length_s=0.3", "eval.video=false",
                   f"hydra.run.dir={out}"], cwd=REPO)
    assert res.returncode == 0, res.stderr[-3000:]
    a, b = (json.loads((d / "metrics.json").read_text()) for d in (trained, out))
    assert a["e_mpboe"] == b["e_mpboe"] and a["trials"] == b["trials"] and a["recovery"]["trials"] == b["recovery"]["trials"]


@pytest.mark.slow
def test_resume_from_a_ppo_checkpoint_names_the_mismatch(tmp_path, smoke_run):
    out = tmp_path / "sac"
    res = run_kfa([*SMOKE, f"resume={smoke_run}", f"hydra.run.dir={out}"], cwd=REPO)  # smoke_run: an rsl_ppo run
    assert res.returncode != 0
    assert "is a rsl-rl checkpoint" in res.stderr and "not a fast_sac one" in res.stderr
    assert not out.exists()


@pytest.mark.slow
@pytest.mark.parametrize("override, message", [
    ("algo.batch_size=100000", "algo.batch_size: 100000 is larger than the replay can hold"),
    ("algo.v_min=20", "algo.v_min: must be < v_max (20.0), got 20.0"),
    ("algo.num_atoms=1", "algo.num_atoms: must be >= 2"),
    ("algo.device=tpu", "algo.device"),
    ("algo.device=cuda", "algo.device: 'cuda' requested but torch"),
])
def test_bad_fast_sac_settings_fail_in_one_line_before_anything_is_written(tmp_path, override, message):
    out = tmp_path / "bad"
    res = run_kfa([*SMOKE, override, f"hydra.run.dir={out}"], cwd=REPO)
    assert res.returncode != 0
    err = res.stderr.strip().splitlines()
    assert any(message in line for line in err), res.stderr[-2000:]
    assert "Traceback" not in res.stderr
    assert not out.exists()


def _experiments() -> list[str]:
    names = sorted(p.stem for p in (REPO / "conf" / "experiment").glob("*.yaml"))
    # eval_onnx_policy trains nothing; finetune_969 is fast_sac already and needs algo.init_from (test_warm_start.py);
    # recover_tracking_first sets rsl_ppo's episode-kind options (test_per_kind_advantages.py)
    return [n for n in names if n not in ("eval_onnx_policy", "finetune_969", "recover_tracking_first")]


@pytest.mark.parametrize("experiment", _experiments())
def test_every_experiment_runs_with_fast_sac_as_one_override(experiment, tmp_path):
    from conftest import compose

    from kfa.launch.app import setup
    from kfa.launch.schema import validate_config

    cfg = compose([f"+experiment={experiment}", "algo=fast_sac", "compute=smoke"])
    ctx, algo = setup(validate_config(cfg), tmp_path / "run", progress=False)
    assert cfg.algo.name == "fast_sac" and type(algo).__name__ == "FastSac"
    assert not (tmp_path / "run").exists()


@pytest.mark.slow
def test_kfa_fastsac_is_the_full_method_with_fast_sac(tmp_path):
    from conftest import compose

    full, sac = compose(["+experiment=kfa"]), compose(["+experiment=kfa_fastsac"])
    assert sac.algo.name == "fast_sac" and sac.run_name == "kfa_fastsac"
    assert sac.algo.support_from_reward and not compose(["algo=fast_sac"]).algo.support_from_reward
    for key in ("reward", "termination", "sampler", "recovery", "observation", "env"):
        assert sac[key] == full[key], key
    out = tmp_path / "run"
    res = run_kfa(["+experiment=kfa_fastsac", "compute=smoke", "eval.video=false", f"hydra.run.dir={out}"], cwd=REPO)
    assert res.returncode == 0, res.stderr[-3000:]
    m = json.loads((out / "metrics.json").read_text())
    assert m["algorithm"] == "fast_sac" and m["recovery"]["num_trials"] == 2
    assert m["budget"]["c51_support"] != [-20.0, 20.0]  # derived from the rewards


def test_compute_gpu_gives_the_authors_sizes_and_cpu_sizes_that_fit_two_cores():
    from conftest import compose

    gpu = compose(["+experiment=kfa_fastsac", "compute=gpu"]).algo
    assert (gpu.batch_size, gpu.num_updates, gpu.num_atoms, gpu.device, gpu.amp, gpu.compile) == (8192, 4, 501, "cuda", True, True)
    assert list(gpu.actor_hidden_dims) == [512, 256, 128] and list(gpu.critic_hidden_dims) == [768, 384, 192]
    assert 1024 <= compose(["compute=gpu"]).env.num_envs <= 8192
    cpu = compose(["+experiment=kfa_fastsac"]).algo
    assert cpu.device == "cpu" and cpu.batch_size <= 1024 and cpu.num_atoms <= 101
    assert (gpu.gamma, gpu.tau) == (0.99, 0.05)  # the authors' tracking values
    assert (cpu.gamma, cpu.tau) == (0.97, 0.125)  # holosoma's base values: the C51 spread collapses 7.5x faster
    assert (compose(["algo=fast_sac", "compute=cpu", "algo.gamma=0.99"]).algo.gamma) == 0.99
    for a in (gpu, cpu):
        assert (a.alpha_init, a.target_entropy_ratio, a.policy_frequency, a.buffer_size_per_env) == (0.001, 0.5, 2, 1024)
        assert (a.v_min, a.v_max, a.log_std_min, a.log_std_max, a.num_critics) == (-20.0, 20.0, -5.0, 0.0, 2)
