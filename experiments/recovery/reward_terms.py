"""Which reward terms pull a fallen robot up? Per-term reward of a fallen, motionless robot (zero
action) and of the released 969 policy during its get-up, from the held-out GRSI states of the
evaluation, under several reward sets at once.

Each policy runs from the same 16 held-out fallen states (the reference at frame 0, as in the
recovery trials). At every control step each reward set's terms are computed on the same state;
a trial's window runs from the fallen start until its shoulders first come within ε of the
reference (standing up) or ``--time`` seconds. The table gives each term's mean contribution per
second (weight · gate · r) over all trials' windows, and the share of those steps each gate was
open.

    python experiments/recovery/reward_terms.py [--policy ../shared/policies/kfa969_single_leg_stance.onnx]
        [--sets kfa_paper kfa_authors_969 beyondmimic_recovery] [--time 3.0] [--out experiments/recovery]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
from omegaconf import OmegaConf

REPO = Path(__file__).resolve().parents[2]
DEFAULT_POLICY = REPO.parent / "shared" / "policies" / "kfa969_single_leg_stance.onnx"


def compose(overrides: list[str]):
    from hydra import compose as hydra_compose
    from hydra import initialize_config_module

    from kfa.launch.schema import register_schema

    register_schema()
    with initialize_config_module(version_base="1.3", config_module="kfa.conf"):
        return hydra_compose(config_name="config", overrides=overrides)


def rollout(ctx, policy, sets: dict, qpos: np.ndarray, seconds: float) -> dict:
    """Per-term mean contribution per second for each reward set over every trial's window."""
    from kfa.env.terms import RewardManager

    n = len(qpos)
    env = ctx.recovery_trial_env(n)
    try:
        t0 = np.zeros(n, dtype=int)
        start = qpos.copy()
        start[:, 0:2] += env.ref.root_pos[t0, 0:2]
        env.reset(np.arange(n), t0, states=(start, np.zeros((n, env.robot.model.nv))))
        managers = {name: RewardManager.from_config(cfg, n, env.dt, training=False) for name, cfg in sets.items()}
        sums = {name: {t.name: 0.0 for t in m.terms} for name, m in managers.items()}
        gates = {"recovering": 0.0, "below_reference": 0.0}
        active = np.ones(n, dtype=bool)
        steps_in = 0
        stood_at = np.full(n, -1.0)
        for k in range(int(round(seconds / env.dt))):
            env.advance(policy(env))
            s = env.state
            for name, m in managers.items():
                before = {t: v.copy() for t, v in m.episode_sums.items()}
                m.compute(s)
                for t in sums[name]:
                    sums[name][t] += float((m.episode_sums[t] - before[t])[active].sum())
            for g in gates:
                gates[g] += float(np.asarray(s.gate(g))[active].sum())
            steps_in += int(active.sum())
            env.observe()
            up = active & (s.shoulder_gap <= s.stand_epsilon)
            stood_at[up] = (k + 1) * env.dt
            active &= ~up
            if not active.any():
                break
        seconds_in = max(steps_in * env.dt, 1e-9)
        return {"per_second": {name: {t: v / seconds_in for t, v in terms.items()} for name, terms in sums.items()},
                "gate_open_share": {g: v / max(steps_in, 1) for g, v in gates.items()},
                "stood": int((stood_at > 0).sum()), "trials": n, "window_s": seconds_in / n,
                "stood_s": [float(x) for x in stood_at], "motion": str(ctx.motion.source)}
    finally:
        env.close()


def context(overrides: list[str], run_dir: Path):
    from kfa.launch.app import setup
    from kfa.launch.schema import validate_config

    cfg = compose(overrides)
    ctx, algo = setup(validate_config(cfg), run_dir, progress=False)
    return ctx, algo, cfg


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--policy", default=str(DEFAULT_POLICY), help="a released holosoma ONNX policy")
    ap.add_argument("--sets", nargs="+", default=["kfa_paper", "kfa_authors_969", "beyondmimic_recovery"])
    ap.add_argument("--time", type=float, default=3.0, help="longest window per trial (s)")
    ap.add_argument("--out", default=str(REPO / "experiments" / "recovery"))
    args = ap.parse_args()

    from kfa.env.recovery import recovery_config
    from kfa.evaluation.config import EvalConfig
    from kfa.evaluation.recovery import heldout_states
    from kfa.registry import validate_params

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    sets = {name: OmegaConf.to_container(compose([f"reward={name}"]).reward, resolve=True) for name in args.sets}
    results = {}
    base = ["+experiment=kfa", "compute=cpu"]
    ctx, _, cfg = context(base, out / ".scratch")
    eval_cfg = validate_params(EvalConfig, cfg.eval, "eval")
    qpos, _, states_file = heldout_states(ctx.robot, eval_cfg, recovery_config(cfg.recovery), progress=True)
    zero = lambda env: np.zeros((env.num_envs, env.num_actions))  # noqa: E731
    results["zero action (lying still)"] = rollout(ctx, zero, sets, qpos, args.time)
    if Path(args.policy).is_file():
        ctx, algo, _ = context(["+experiment=eval_onnx_policy", f"algo.path={Path(args.policy).resolve()}",
                                "compute=cpu"], out / ".scratch")
        algo.train()
        results[f"released {Path(args.policy).stem}"] = rollout(ctx, algo.policy(), sets, qpos, args.time)
    else:
        print(f"{args.policy}: not found; only the zero action is reported")

    lines = ["# Reward terms during a get-up", "",
             f"Held-out fallen states: {len(qpos)} (`{Path(states_file).name}`), the reference at frame 0; "
             f"window: from the fallen start until the shoulders are within ε of the reference, at most "
             f"{args.time:g} s. Mean contribution per second (weight · gate · r) over all trials' windows. "
             "Command: `python experiments/recovery/reward_terms.py`.", ""]
    for name, res in results.items():
        lines += [f"## {name}", "",
                  f"reference: `{Path(res['motion']).name}` at frame 0; "
                  f"stood up in the window: {res['stood']}/{res['trials']}; mean window {res['window_s']:.2f} s; "
                  f"1_rc open {100 * res['gate_open_share']['recovering']:.0f} % of the window's steps, "
                  f"below_reference {100 * res['gate_open_share']['below_reference']:.0f} %", "",
                  "| term | " + " | ".join(res["per_second"]) + " |", "| --- | " + " | ".join("---:" for _ in res["per_second"]) + " |"]
        terms = sorted({t for per in res["per_second"].values() for t in per})
        for t in terms:
            cells = [f"{per[t]:+.3f}" if t in per else "" for per in res["per_second"].values()]
            lines.append(f"| {t} | " + " | ".join(cells) + " |")
        totals = [f"{sum(per.values()):+.3f}" for per in res["per_second"].values()]
        lines += ["| **sum** | " + " | ".join(totals) + " |", ""]
    (out / "reward_terms.md").write_text("\n".join(lines))
    (out / "reward_terms.json").write_text(json.dumps(results, indent=2) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
