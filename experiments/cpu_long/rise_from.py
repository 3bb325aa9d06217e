"""How far along a get-up a policy can take over: recovery trials started from states along the
released policy's get-ups (``getup_states.py``'s file), counted per share of the get-up a state
comes from (0: lying, 1: at the stand), the way the evaluation counts its held-out trials
(kfa.evaluation.recovery: ``stood``, ``recovered``, the smallest shoulder gap). A policy that
stands from the last quarter but not from lying has the end of a rise and lacks its beginning; one
that stands from none lacks even the end. The states start at rest (zero velocity), as they are
trained on, so a state taken mid-rise has lost the momentum it had there.

    python experiments/cpu_long/rise_from.py TARGET [TARGET ...] [--states FILE.npz] [--per-share 24]
        [--time 5] [--seed 0] [--motion CLIP.npz] [--out FILE.md]

TARGET: a checkpoint (``train/model_N.pt`` of a kfa run), an ONNX policy (the released one: its own
gains, as kfa.eval runs it, on ``--motion``), or ``zero:RUN`` for the zero action (the standing pose's PD targets) in
the environments of the kfa run folder RUN. Writes a table (``--out``, default
``rise_from.md`` beside this script) and a ``.json`` beside it.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
STATES = HERE / "getup_states" / "kfa969_single_leg_stance_getups.npz"
CLIP = HERE.parents[1].parent / "shared" / "motions" / "kfa969_single_leg_stance_qpos.npz"
SHARES = [("0 (lying)", 0.0, 1e-9), ("(0, 0.25)", 1e-9, 0.25), ("[0.25, 0.5)", 0.25, 0.5), ("[0.5, 0.75)", 0.5, 0.75),
          ("[0.75, 1]", 0.75, 1.0 + 1e-9)]


def pick(progress: np.ndarray, per_share: int, seed: int) -> list[np.ndarray]:
    """Up to ``per_share`` state rows of each share of the get-up (SHARES), drawn without replacement."""
    rng = np.random.default_rng(seed)
    out = []
    for _, lo, hi in SHARES:
        rows = np.flatnonzero((progress >= lo) & (progress < hi))
        out.append(np.sort(rng.choice(rows, size=min(per_share, len(rows)), replace=False)))
    return out


def trials_of(target: str, qpos: np.ndarray, time_s: float, motion: str) -> dict:
    """Recovery trials of ``target`` (see the module doc) from ``qpos`` (n, nq) in evaluation environments."""
    from kfa.errors import ConfigError
    from kfa.evaluation.recovery import evaluate_recovery
    from kfa.launch.app import setup
    from kfa.launch.eval import resolve_target
    from kfa.launch.schema import validate_config

    zero = target.startswith("zero:")
    path = Path(target[5:] if zero else target)
    overrides = [f"eval.recovery_time_s={time_s}", "resume=null"]
    if path.suffix == ".onnx":  # a run's checkpoint knows its clip; a released policy is run on --motion
        overrides.append(f"motion.path={motion}")
    cfg, checkpoint, _, _ = resolve_target(path, overrides)
    spec = validate_config(cfg)
    ctx, algo = setup(spec, None, progress=False)
    if zero:
        def policy(env) -> np.ndarray:
            return np.zeros((env.num_envs, env.num_actions))
    else:
        if getattr(algo, "trains", True):
            if checkpoint is None:
                raise ConfigError(f"{target}: no checkpoint (train/model_*.pt) to run")
            algo.load_checkpoint(checkpoint)
        else:
            algo.train()  # an ONNX policy: its gains and reference, as kfa.eval runs it
        policy = algo.policy()
    return evaluate_recovery(ctx.recovery_trial_env,
                             policy, spec.eval, qpos, np.zeros(len(qpos), dtype=np.int8), progress=True)


def display_name(target: str) -> str:
    """A target as the table names it: no machine's paths."""
    if target.startswith("zero:"):
        return f"zero action ({Path(target[5:]).name}'s environments)"
    path = Path(target)
    return f"{path.parent.parent.name}/{path.name}" if path.suffix == ".pt" else path.name


def table(results: dict[str, dict], counts: list[int], states: Path, time_s: float) -> str:
    lines = ["# Standing up from part-way along a get-up (measured by kfa)", "",
             f"Recovery trials of {time_s:g} s from the states of `{states.name}`, at rest, drawn per share of the "
             "released policy's get-up they come from; counted as the evaluation counts its held-out trials "
             "(`python experiments/cpu_long/rise_from.py`). Each cell: stood up / back to tracking / trials, and the "
             "median smallest shoulder gap (m).", "",
             "| policy | " + " | ".join(f"{label} ({n})" for (label, _, _), n in zip(SHARES, counts)) + " |",
             "| --- |" + " --- |" * len(SHARES)]
    for name, per in results.items():
        cells = [f"{r['stood']}/{r['recovered']}/{r['num_trials']}, {r['median_min_shoulder_gap_m']:.2f}" for r in per]
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("targets", nargs="+", help="checkpoints (.pt), ONNX policies, or zero:RUN_FOLDER")
    ap.add_argument("--states", default=str(STATES), help="a getup_states.py file (default: the committed one)")
    ap.add_argument("--per-share", type=int, default=24, help="trials per share of the get-up (default 24)")
    ap.add_argument("--time", type=float, default=5.0, help="s each trial may take (default 5)")
    ap.add_argument("--seed", type=int, default=0, help="which states are drawn (default 0)")
    ap.add_argument("--motion", default=str(CLIP), help="the clip of ONNX targets (default: the 969 clip in ../shared)")
    ap.add_argument("--out", default=str(HERE / "rise_from.md"), help="the table (default rise_from.md here)")
    args = ap.parse_args()
    if args.per_share < 1 or args.time <= 0:
        raise SystemExit(f"--per-share must be >= 1 and --time > 0, got {args.per_share}, {args.time}")
    states = Path(args.states)
    if not states.is_file():
        raise SystemExit(f"--states: {states} is not a file (expected getup_states.py's .npz)")
    for t in args.targets:
        p = Path(t[5:] if t.startswith("zero:") else t)
        if not p.exists():
            raise SystemExit(f"{t}: no such checkpoint, ONNX policy or run folder")
    from kfa.errors import KfaError
    from kfa.files import atomic_write

    with np.load(states, allow_pickle=False) as f:
        if "progress" not in f.files:
            raise SystemExit(f"--states: {states} has no 'progress' array (expected getup_states.py's .npz)")
        qpos, progress = f["qpos"], f["progress"]
    groups = pick(progress, args.per_share, args.seed)
    rows = np.concatenate(groups)
    results = {}
    for t in args.targets:
        try:
            res = trials_of(t, qpos[rows], args.time, args.motion)
        except KfaError as exc:
            raise SystemExit(f"rise_from.py: {exc}") from None
        per, at = [], 0
        for g in groups:
            part = res["trials"][at:at + len(g)]
            at += len(g)
            per.append({"num_trials": len(part), "stood": sum(r["stood"] for r in part),
                        "recovered": sum(r["recovered"] for r in part),
                        "median_min_shoulder_gap_m": float(np.median([r["min_shoulder_gap_m"] for r in part]))})
        results[display_name(t)] = per
    out = Path(args.out)
    text = table(results, [len(g) for g in groups], states, args.time)
    record = {"states": states.name, "per_share": args.per_share, "time_s": args.time, "seed": args.seed,
              "shares": [label for label, _, _ in SHARES], "rows": [g.tolist() for g in groups], "results": results}
    atomic_write(out, lambda tmp: tmp.write_text(text))
    atomic_write(out.with_suffix(".json"), lambda tmp: tmp.write_text(json.dumps(record, indent=1)))
    print(text)


if __name__ == "__main__":
    main()
