"""What a stand is worth to a row: the discounted return of episodes started fallen, under the row's
own reward, terminations and γ, for several policies from the same states, and what the row's critic
expects of them.

Every target runs in the environments of the row's run folder (its ``resolved_config.yaml``: reward,
termination, recovery gates, observation), as training episodes run there, without observation noise or
domain randomisation: each episode starts at rest in a fallen state at the evaluation's start frame and
runs until the row's terminations end it, the clip ends (a time-out) or ``--time`` s pass. Its return is
G_0 = Σ_t γ^t r_t (r_t: the env's reward of step t, dt included, as the learner gets it; γ: the row's
``algo.runner.algorithm.gamma``). ``--critic`` (a checkpoint of the row) gives V(s_t) on every step of
every target's episodes; the table compares V(s_0) with the realised G_0 and, over the steps while 1_rc,
the mean of V(s_t) − G_t (G_t: the realised discounted return from step t, without bootstrapping, so
the tail past ``--time`` is missing: γ^T of it).

Starts: the evaluation's 16 held-out GRSI states (``heldout``) and states along the released policy's
get-ups (``getup_states.py``'s file; ``lying``: progress 0, ``late``: progress >= 0.75); and, for what
standing is worth to a policy, ``reference``: tracking episodes started exactly on the reference.

    python experiments/cpu_long/stand_value.py ROW_RUN_FOLDER TARGET [TARGET ...] [--critic CKPT]
        [--starts heldout lying late] [--per-share 24] [--time 10] [--out FILE.md]

TARGET: a checkpoint of the row's networks (``model_N.pt``, of the row or a branch of it: its deterministic
actions, as evaluation runs it; ``sample:model_N.pt``: actions sampled from its training distribution, as
rollouts collect them, so the exploration noise's cost is in the return), an ONNX policy
(the released one: its own PD gains, as kfa.eval runs it; the physics therefore differs from the row's by
those gains), or ``zero`` (the standing pose's PD targets). Writes ``--out`` (default ``stand_value.md``
beside this script) and a ``.json`` beside it.
"""

from __future__ import annotations

import argparse
import json
import pickle
from pathlib import Path
from typing import Any

import numpy as np

HERE = Path(__file__).resolve().parent
STATES = HERE / "getup_states" / "kfa969_single_leg_stance_getups.npz"
STARTS = ("heldout", "lying", "late", "reference")
OTHER_GAMMAS = (0.995, 0.998)  # G_0 of the same rewards at longer horizons (the row's critic knows only its own γ)


def row_spec(row: Path, target: str):
    """The checked spec of the row's run folder, with the ONNX policy ``target`` as its algorithm."""
    from omegaconf import OmegaConf

    from kfa.launch.schema import validate_config

    cfg = OmegaConf.load(row / "resolved_config.yaml")
    OmegaConf.update(cfg, "resume", None, force_add=True)
    OmegaConf.update(cfg, "logger", {"name": "none"}, merge=False, force_add=True)
    if target.endswith(".onnx"):
        OmegaConf.update(cfg, "algo", {"name": "onnx_policy", "path": str(Path(target).resolve()),
                                       "use_policy_gains": True}, merge=False)
    return validate_config(cfg)


def load_target(row: Path, target: str):
    """(run context, ``act(env) -> actions``) of ``target`` in the row's config, built once per target."""
    from kfa.launch.app import setup

    ctx, algo = setup(row_spec(row, target), None, progress=False)
    return ctx, make_policy(target, algo)


def make_policy(target: str, algo: Any):
    """``act(env) -> actions`` of ``target`` (see the module doc) on the row's algorithm ``algo``."""
    if target == "zero":
        return lambda env: np.zeros((env.num_envs, env.num_actions))
    if target.endswith(".onnx"):
        algo.train()
        return algo.policy()
    algo.load_checkpoint(Path(checkpoint_of(target)))
    if not target.startswith("sample:"):
        return algo.policy()
    import torch
    from tensordict import TensorDict

    actor = algo.runner.alg.actor

    def act(env) -> np.ndarray:  # the training distribution's samples, as rollouts collect them
        obs = TensorDict({k: torch.as_tensor(v, dtype=torch.float32) for k, v in env.obs.items()},
                         batch_size=[env.num_envs])
        with torch.inference_mode():
            return actor(obs, stochastic_output=True).cpu().numpy().astype(np.float64)

    return act


def checkpoint_of(target: str) -> str:
    """The checkpoint file of a ``.pt`` or ``sample:.pt`` target."""
    return target[len("sample:"):] if target.startswith("sample:") else target


def critic_of(row: Path, checkpoint: str):
    """``values(obs) -> (N,)`` of the row's critic at ``checkpoint``."""
    import torch
    from tensordict import TensorDict

    from kfa.launch.app import setup

    ctx, algo = setup(row_spec(row, checkpoint), None, progress=False)
    algo.load_checkpoint(Path(checkpoint))
    critic = algo.runner.alg.critic

    def values(obs: dict[str, np.ndarray]) -> np.ndarray:
        n = len(next(iter(obs.values())))
        td = TensorDict({k: torch.as_tensor(v, dtype=torch.float32) for k, v in obs.items()}, batch_size=[n])
        with torch.inference_mode():
            return critic(td).reshape(-1).cpu().numpy().astype(np.float64)

    return values


def episodes(ctx, policy, qpos: np.ndarray | None, n: int, time_s: float, values) -> dict[str, np.ndarray]:
    """Run ``policy`` (of :func:`load_target`) for one episode each in ``n`` of the row's environments,
    started fallen from ``qpos`` (n, nq, at rest; recovery episodes) or, with ``qpos`` None, on the
    reference (tracking episodes); per step (T, n): reward, alive (the episode had not ended before the
    step), 1_rc, V(s_t) (before the step); per episode: how it ended and whether the shoulders came
    within ε. Sampled actions start from the run's seed in every start group."""
    import torch

    torch.manual_seed(ctx.seed)
    env = ctx.recovery_trial_env(n)
    try:
        t0 = np.full(n, ctx.spec.eval.start_frame)
        if qpos is None:
            env.reset(np.arange(n), t0, noise_scale=0.0)
        else:
            start = qpos.copy()
            start[:, 0:2] += env.ref.root_pos[t0, 0:2]
            env.reset(np.arange(n), t0, states=(start, np.zeros((n, env.robot.model.nv))))
        steps = int(round(time_s / env.dt))
        alive = np.ones(n, dtype=bool)
        end = np.full(n, "horizon", dtype=object)
        stood = np.zeros(n, dtype=bool)
        rec: dict[str, list] = {"reward": [], "alive": [], "recovering": [], "value": []}
        for _ in range(steps):
            rec["value"].append(values(env.obs) if values is not None else np.zeros(n))
            rc = np.asarray(env.state.recovering, dtype=bool).copy()
            res = env.step(policy(env))
            gap = np.asarray(env.state.shoulder_gap, dtype=float)
            rec["reward"].append(np.where(alive, np.asarray(res.reward, dtype=float), 0.0))
            rec["alive"].append(alive.copy())
            rec["recovering"].append(rc & alive)
            done = np.asarray(res.terminated, dtype=bool) | np.asarray(res.truncated, dtype=bool)
            # the step that ends an episode is followed by a reset: its gap is the new episode's
            stood |= alive & ~done & (gap <= env.state.stand_epsilon)
            end = np.where(alive & np.asarray(res.terminated, dtype=bool), "terminated",
                           np.where(alive & np.asarray(res.truncated, dtype=bool), "time-out", end))
            alive &= ~done
            if not alive.any():
                break
        out = {k: np.array(v) for k, v in rec.items()}
        out.update(end=end, stood=stood, dt=env.dt, critic=values is not None)
        return out
    finally:
        env.close()


def returns_to_go(reward: np.ndarray, gamma: float) -> np.ndarray:
    """(T, n) realised discounted returns G_t = Σ_{k>=t} γ^(k-t) r_k (0 past an episode's end)."""
    g = np.zeros_like(reward)
    acc = np.zeros(reward.shape[1])
    for t in range(len(reward) - 1, -1, -1):
        acc = reward[t] + gamma * acc
        g[t] = acc
    return g


def gae(run: dict[str, np.ndarray], gamma: float, lam: float) -> np.ndarray:
    """(T, n) GAE advantages of the recorded steps with the critic's values, as rsl-rl's PPO computes
    them: the next step's value where the episode goes on, none after a termination, and γ·V(s_t)
    added to the reward of a time-out's (or the horizon's) last step."""
    alive, value, reward = run["alive"], run["value"], run["reward"]
    last = alive & ~np.vstack([alive[1:], np.zeros((1, alive.shape[1]), dtype=bool)])
    bootstrap = last & (run["end"] != "terminated")[None, :]
    nxt = np.vstack([value[1:], np.zeros((1, value.shape[1]))]) * (alive & ~last)
    delta = (reward + gamma * value * bootstrap + gamma * nxt - value) * alive
    adv = np.zeros_like(delta)
    acc = np.zeros(delta.shape[1])
    for t in range(len(delta) - 1, -1, -1):
        acc = delta[t] + gamma * lam * acc * (alive[t] & ~last[t])
        adv[t] = acc
    return adv


def summary(run: dict[str, np.ndarray], gamma: float, lam: float) -> dict[str, Any]:
    """Per-target numbers of one start group (see the table's header)."""
    g = returns_to_go(run["reward"], gamma)
    rc = run["recovering"]
    stood, length = run["stood"], run["alive"].sum(axis=0) * run["dt"]
    err = (run["value"] - g)[rc]
    all_adv = gae(run, gamma, lam)
    adv = all_adv[rc]
    adv_stood, adv_not = all_adv[rc & stood[None, :]], all_adv[rc & ~stood[None, :]]
    return {"num": int(len(stood)), "stood": int(stood.sum()), "G0_mean": float(g[0].mean()),
            "G0_std": float(g[0].std()),
            "G0_stood": float(g[0][stood].mean()) if stood.any() else None,
            "G0_not_stood": float(g[0][~stood].mean()) if (~stood).any() else None,
            "undiscounted": float(run["reward"].sum(axis=0).mean()), "length_s": float(length.mean()),
            "terminated": int((run["end"] == "terminated").sum()), "time_out": int((run["end"] == "time-out").sum()),
            "rc_steps": int(rc.sum()), **critic_columns(run, err, adv, adv_stood, adv_not),
            "G0_other_gamma": {str(o): float(returns_to_go(run["reward"], o)[0].mean()) for o in OTHER_GAMMAS},
            "G0": g[0].round(4).tolist(), "V0": run["value"][0].round(4).tolist() if run["critic"] else None,
            "stood_each": stood.tolist()}


def critic_columns(run: dict[str, np.ndarray], err: np.ndarray, adv: np.ndarray, adv_stood: np.ndarray,
                   adv_not: np.ndarray) -> dict[str, float | None]:
    """The critic's columns of a summary (None without ``--critic``)."""
    def mean(a: np.ndarray) -> float | None:
        return float(a.mean()) if a.size and run["critic"] else None

    return {"V0_mean": mean(run["value"][0]), "V_minus_G_rc": mean(err), "A_rc_mean": mean(adv),
            "A_rc_std": float(adv.std()) if adv.size and run["critic"] else None,
            "A_rc_stood": mean(adv_stood), "A_rc_not_stood": mean(adv_not)}


def _f(x: float | None, fmt: str = "+.2f") -> str:
    return "–" if x is None else format(x, fmt)


def table(results: dict[str, dict[str, dict]], row: Path, gamma: float, lam: float, time_s: float,
          critic: str | None) -> str:
    lines = ["# What a stand is worth to the row (measured by kfa)", "",
             f"Episodes in the environments of `{row.name}` (its reward, terminations and recovery gates; no observation "
             "noise or domain randomisation), started at rest from fallen states (recovery episodes: `heldout`, the "
             "evaluation's held-out GRSI states; `lying` and `late`, states of the released policy's get-ups at progress "
             "0 and >= 0.75) or on the reference (`reference`: tracking episodes), until a termination, the clip's end or "
             f"{time_s:g} s; γ = {gamma:g}. G_0: the discounted return from the start (the learner's reward, dt included). "
             f"V: the row's critic ({critic or 'none'}). V − G (1_rc): the critic's mean error over the steps while "
             f"1_rc, against the realised discounted return from that step. A (1_rc): the GAE advantages (λ = {lam:g}) that "
             "the row's PPO would give those steps with this critic, before its standardisation; stood / not: over the "
             "episodes whose shoulders came within ε of the reference at some step (no hold, unlike the evaluation's "
             "count) and over the others. "
             "Command: `python experiments/cpu_long/stand_value.py` (the cpu_long README gives the arguments).", "",
             "| starts | policy | stood | G_0 (std) | G_0 stood / not | undiscounted | length (s) | terminated / time-out | "
             f"G_0 at γ = {' / '.join(map(str, OTHER_GAMMAS))} | V(s_0) | V − G (1_rc) | A (1_rc), mean ± std | "
             "A (1_rc) stood / not |",
             "| --- | --- | --- | ---: | --- | ---: | ---: | --- | --- | ---: | ---: | ---: | --- |"]
    for starts, per in results.items():
        for name, s in per.items():
            lines.append(f"| {starts} | {name} | {s['stood']}/{s['num']} | {_f(s['G0_mean'])} ({s['G0_std']:.2f}) | "
                         f"{_f(s['G0_stood'])} / {_f(s['G0_not_stood'])} | {_f(s['undiscounted'])} | "
                         f"{s['length_s']:.2f} | {s['terminated']} / {s['time_out']} | "
                         f"{' / '.join(_f(v) for v in s['G0_other_gamma'].values())} | {_f(s['V0_mean'])} | "
                         f"{_f(s['V_minus_G_rc'])} | {_f(s['A_rc_mean'])} ± {_f(s['A_rc_std'], '.2f')} | "
                         f"{_f(s['A_rc_stood'])} / {_f(s['A_rc_not_stood'])} |")
    return "\n".join(lines) + "\n"


def display_name(target: str) -> str:
    """A target as the table names it: no machine's paths."""
    path = Path(checkpoint_of(target))
    if target == "zero":
        return "zero action"
    if path.suffix != ".pt":
        return path.name
    return f"{path.parent.parent.name}/{path.name}" + (" (sampled)" if target.startswith("sample:") else "")


def start_states(row: Path, which: str, states_file: Path, per_share: int, seed: int) -> tuple[np.ndarray | None, int]:
    """(qpos rows or None for the reference, count) of one start group (module doc)."""
    if which == "reference":
        return None, per_share
    if which == "heldout":
        from kfa.evaluation.recovery import heldout_states
        from kfa.launch.app import setup

        ctx, _ = setup(row_spec(row, "zero"), None, progress=False)
        qpos = heldout_states(ctx.robot, ctx.spec.eval, ctx.spec.recovery, progress=False)[0]
        return qpos, len(qpos)
    with np.load(states_file, allow_pickle=False) as f:
        if "progress" not in f.files:
            raise SystemExit(f"--states: {states_file} has no 'progress' array (expected getup_states.py's .npz)")
        qpos, progress = f["qpos"], f["progress"]
    rows = np.flatnonzero(progress == 0) if which == "lying" else np.flatnonzero(progress >= 0.75)
    rng = np.random.default_rng(seed)
    picked = qpos[np.sort(rng.choice(rows, size=min(per_share, len(rows)), replace=False))]
    return picked, len(picked)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("row", help="the row's run folder (its resolved_config.yaml sets the environments)")
    ap.add_argument("targets", nargs="+", help="checkpoints (.pt), ONNX policies, or zero")
    ap.add_argument("--critic", default=None, help="a checkpoint of the row whose critic values the states")
    ap.add_argument("--starts", nargs="+", default=list(STARTS), choices=STARTS, help="start groups (default: all)")
    ap.add_argument("--states", default=str(STATES), help="a getup_states.py file (default: the committed one)")
    ap.add_argument("--per-share", type=int, default=24, help="states of each get-up group (default 24)")
    ap.add_argument("--time", type=float, default=10.0, help="s an episode may last at most (default 10)")
    ap.add_argument("--seed", type=int, default=0, help="which get-up states are drawn (default 0)")
    ap.add_argument("--lam", type=float, default=None, help="GAE λ of the advantages (default: the row's)")
    ap.add_argument("--out", default=str(HERE / "stand_value.md"), help="the table (default stand_value.md here)")
    args = ap.parse_args()
    row = Path(args.row)
    if not (row / "resolved_config.yaml").is_file():
        raise SystemExit(f"{row}: not a kfa run folder (no resolved_config.yaml)")
    if args.per_share < 1 or args.time <= 0:
        raise SystemExit(f"--per-share must be >= 1 and --time > 0, got {args.per_share}, {args.time}")
    if args.lam is not None and not 0 <= args.lam <= 1:
        raise SystemExit(f"--lam must be in [0, 1], got {args.lam}")
    for t in args.targets + ([args.critic] if args.critic else []):
        if t != "zero" and not Path(checkpoint_of(t)).is_file():
            raise SystemExit(f"{t}: no such checkpoint or ONNX policy (or 'zero')")
        if t != "zero" and Path(checkpoint_of(t)).suffix not in (".pt", ".onnx"):
            raise SystemExit(f"{t}: expected a checkpoint (.pt), an ONNX policy (.onnx) or 'zero'")
    if args.critic and not args.critic.endswith(".pt"):
        raise SystemExit(f"--critic {args.critic}: expected a checkpoint of the row (.pt)")
    states_file = Path(args.states)
    if any(s in ("lying", "late") for s in args.starts) and not states_file.is_file():
        raise SystemExit(f"--states: {states_file} is not a file (expected getup_states.py's .npz)")
    from omegaconf import OmegaConf

    from kfa.errors import KfaError
    from kfa.files import atomic_write

    algorithm = OmegaConf.load(row / "resolved_config.yaml").algo.runner.algorithm
    gamma, lam = float(algorithm.gamma), float(algorithm.lam if args.lam is None else args.lam)
    try:
        values = critic_of(row, args.critic) if args.critic else None
        starts = {which: start_states(row, which, states_file, args.per_share, args.seed) for which in args.starts}
        results: dict[str, dict[str, dict]] = {which: {} for which in args.starts}
        for t in args.targets:
            ctx, policy = load_target(row, t)
            for which, (qpos, n) in starts.items():
                results[which][display_name(t)] = summary(episodes(ctx, policy, qpos, n, args.time, values), gamma, lam)
    except KfaError as exc:
        raise SystemExit(f"stand_value.py: {exc}") from None
    except (pickle.UnpicklingError, EOFError) as exc:  # a .pt file that is not a torch checkpoint
        raise SystemExit(f"stand_value.py: a target or --critic is not a readable torch checkpoint ({exc})") from None
    out = Path(args.out)
    critic = display_name(args.critic) if args.critic else None
    text = table(results, row, gamma, lam, args.time, critic)
    record = {"row": row.name, "gamma": gamma, "lam": lam, "time_s": args.time, "critic": critic, "per_share": args.per_share,
              "seed": args.seed, "states": states_file.name, "results": results}
    atomic_write(out, lambda tmp: tmp.write_text(text))
    atomic_write(out.with_suffix(".json"), lambda tmp: tmp.write_text(json.dumps(record, indent=1)))
    print(text)


if __name__ == "__main__":
    main()
