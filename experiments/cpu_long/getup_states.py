"""States along a policy's get-ups, as a GRSI state file for ``recovery.fallen.path``: the
DeepMimic reference-state-initialisation idea applied to getting up. A policy that stands up (by
default the released 969 policy) starts from states of the recovery rows' *training* GRSI set
(``recovery=grsi``: 1024 states, seed 0; never the evaluation's held-out seed) in evaluation
environments. Of each trial that stands up, the robot's state every ``--every`` control steps
from its fallen start to the step its stand began (that step included) is kept. Kept states are
grounded as GRSI stores them (joints clipped into their limits, root xy 0, lowest collision
point on the floor) and start with zero velocity, like every GRSI state. A recovery row trained
on this file starts its fallen episodes anywhere along a get-up: fully fallen (each trial's first
state), half risen or nearly up, so the later part of a rise is met, and paid, long before a
whole one is found. Its evaluation still starts from the held-out GRSI states, fully fallen.

``source`` is 0 for every state (GRSI's key knows drops and recombinations only; the provenance
says what these are). Beside the GRSI keys the file keeps ``trial`` (the get-up a state came
from), ``progress`` (its time over that get-up's time to stand: 0 the fallen start, 1 the stand)
and ``shoulder_gap`` (m, reference minus robot shoulder height when it was recorded). Its
provenance names the policy (path, SHA-256), the motion, the start set and the counts. Writes the
file (default ``getup_states/<policy>_getups.npz`` beside this script) and a summary ``.md``.

    python experiments/cpu_long/getup_states.py [--policy FILE.onnx] [--motion CLIP.npz]
        [--trials 128] [--every 5] [--time 5] [--seed 0] [--override KEY=VALUE ...] [--out FILE.npz]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
SHARED = HERE.parents[1].parent / "shared"
POLICY = SHARED / "policies" / "kfa969_single_leg_stance.onnx"
CLIP = SHARED / "motions" / "kfa969_single_leg_stance_qpos.npz"


def record(policy: Path, motion: Path, trials: int, every: int, time_s: float, seed: int,
           extra: list[str]) -> dict:
    """Run ``policy`` from ``trials`` training GRSI states for ``time_s`` s each; the states of
    the trials that stood, every ``every`` control steps up to each one's stand. ``extra``: more
    Hydra overrides (e.g. ``recovery.fallen.seed=7``, another training set)."""
    from kfa.evaluation.recovery import evaluate_recovery
    from kfa.grsi import ensure_states, load_states
    from kfa.launch.app import setup
    from kfa.launch.eval import compose_onnx
    from kfa.launch.schema import validate_config
    from kfa.plugins.init_state.grsi import grsi_params

    cfg = compose_onnx(policy, ["recovery=grsi", f"motion.path={motion}", f"eval.recovery_time_s={time_s}",
                                f"seed={seed}", *extra])
    spec = validate_config(cfg)
    ctx, algo = setup(spec, None, progress=False)
    _, params = spec.recovery.fallen
    start_file = ensure_states(ctx.robot, grsi_params(params, "recovery.fallen"), progress=True)
    starts = load_states(start_file, ctx.robot)
    rng = np.random.default_rng(seed)
    rows = np.sort(rng.choice(starts.num_states, size=min(trials, starts.num_states), replace=False))
    inner = algo.policy()
    qpos_trace, gap_trace = [], []

    def recording(env) -> np.ndarray:  # called once per control step with the state it acts on
        qpos_trace.append(env.sim.qpos.copy())
        gap_trace.append(np.asarray(env.state.shoulder_gap, dtype=float).copy())
        return inner(env)

    result = evaluate_recovery(ctx.recovery_trial_env,
                               recording, spec.eval, starts.qpos[rows], starts.source[rows], progress=True)
    dt = spec.env.physics_dt * spec.env.decimation
    qpos_trace, gap_trace = np.array(qpos_trace), np.array(gap_trace)  # (steps, trials, nq), (steps, trials)
    kept = {"qpos": [], "trial": [], "progress": [], "shoulder_gap": []}
    for i, t in enumerate(result["trials"]):
        if not t["stood"]:
            continue
        end = int(round(t["stood_s"] / dt))
        for k in sorted({*range(0, end, every), end}):  # the stand's own state too
            kept["qpos"].append(qpos_trace[k, i])
            kept["trial"].append(i)
            kept["progress"].append(k / max(end, 1))
            kept["shoulder_gap"].append(gap_trace[k, i])
    if not kept["qpos"]:
        raise SystemExit(f"{policy}: stood up in none of {len(rows)} trials within {time_s:g} s; no get-up to keep")
    return {"robot": ctx.robot, "result": result, "start_file": start_file, "rows": rows, "dt": dt,
            **{k: np.asarray(v) for k, v in kept.items()}}


def summary(out: Path, rec: dict, prov: dict) -> str:
    res, progress, gap = rec["result"], rec["progress"], rec["shoulder_gap"]
    times = [t["stood_s"] for t in res["trials"] if t["stood"]]
    lines = [f"# States along {Path(prov['policy']['path']).name}'s get-ups (measured by kfa)", "",
             f"`{out.name}`: {len(progress)} states from the {len(times)} of {res['num_trials']} trials that "
             f"stood up within {res['time_limit_s']:g} s (median time to stand {np.median(times):.2f} s, max "
             f"{max(times):.2f} s), one every {prov['every']} control steps ({prov['every'] * rec['dt']:.2f} s) from "
             f"each fallen start to its stand. Starts: {len(rec['rows'])} states of the training GRSI set "
             f"`{Path(rec['start_file']).name}`; motion `{Path(prov['motion']).name}`.", "",
             "| share of the get-up | states | shoulder gap when recorded (m), median |",
             "| --- | ---: | ---: |"]
    labels = ["0 (the fallen start)", "(0, 0.25)", "[0.25, 0.5)", "[0.5, 0.75)", "[0.75, 1]"]
    edges = [(0, 1e-9), (1e-9, 0.25), (0.25, 0.5), (0.5, 0.75), (0.75, 1.0 + 1e-9)]
    for label, (lo, hi) in zip(labels, edges):
        sel = (progress >= lo) & (progress < hi)
        lines.append(f"| {label} | {sel.sum()} | {np.median(gap[sel]):.2f} |" if sel.any() else f"| {label} | 0 | – |")
    lines += ["", "    python experiments/cpu_long/getup_states.py " + " ".join(prov["argv"]), ""]
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--policy", default=str(POLICY),
                    help="an ONNX policy that stands up (default: the released 969 one)")
    ap.add_argument("--motion", default=str(CLIP), help="the reference clip (default: the 969 clip in ../shared)")
    ap.add_argument("--trials", type=int, default=128, help="training GRSI states to start from (default 128)")
    ap.add_argument("--every", type=int, default=5, help="control steps between kept states (default 5 = 0.1 s)")
    ap.add_argument("--time", type=float, default=5.0, help="s each trial may take to stand (default 5)")
    ap.add_argument("--seed", type=int, default=0, help="which start states are drawn (default 0)")
    ap.add_argument("--override", nargs="*", default=[], metavar="KEY=VALUE",
                    help="more Hydra overrides of the start set, e.g. recovery.fallen.num_states=64")
    ap.add_argument("--out", help="the state file (default getup_states/<policy>_getups.npz beside this script)")
    args = ap.parse_args()
    for name, path in (("--policy", args.policy), ("--motion", args.motion)):
        if not Path(path).is_file():
            raise SystemExit(f"{name}: {path} is not a file")
    if args.trials < 1 or args.every < 1 or args.time <= 0:
        raise SystemExit(f"--trials and --every must be >= 1 and --time > 0, got {args.trials}, {args.every}, "
                         f"{args.time}")
    from kfa.errors import KfaError
    from kfa.files import atomic_write, file_sha256
    from kfa.grsi.poses import ground
    from kfa.grsi.store import load_states, save_states

    policy, motion = Path(args.policy).resolve(), Path(args.motion).resolve()
    out = Path(args.out).resolve() if args.out else HERE / "getup_states" / f"{policy.stem}_getups.npz"
    argv = [f"--trials {args.trials}", f"--every {args.every}", f"--time {args.time:g}", f"--seed {args.seed}",
            *([f"--override {' '.join(args.override)}"] if args.override else [])]
    try:
        rec = record(policy, motion, args.trials, args.every, args.time, args.seed, args.override)
    except KfaError as exc:  # a bad override, policy or start set: kfa's one line
        raise SystemExit(f"getup_states.py: {exc}") from None
    robot = rec["robot"]
    grounded = ground(robot, rec["qpos"])
    prov = {"kind": "states along a policy's get-ups (experiments/cpu_long/getup_states.py)",
            "policy": {"path": str(policy), "sha256": file_sha256(policy)}, "motion": str(motion),
            "start_file": str(rec["start_file"]), "start_rows": rec["rows"].tolist(), "every": args.every,
            "time_s": args.time, "seed": args.seed, "overrides": args.override,
            "trials": int(rec["result"]["num_trials"]), "stood": int(rec["result"]["stood"]),
            "states": len(grounded.qpos), "argv": argv}
    out.parent.mkdir(parents=True, exist_ok=True)
    arrays = {"qpos": grounded.qpos, "source": np.zeros(len(grounded.qpos), dtype=np.int8), "sink": grounded.sink,
              "trial": rec["trial"].astype(np.int64), "progress": rec["progress"], "shoulder_gap": rec["shoulder_gap"]}
    save_states(out, robot, arrays, prov)
    load_states(out, robot)  # what recovery.fallen.path will load: checked before anything trains on it
    text = summary(out, rec, prov)
    atomic_write(out.with_suffix(".md"), lambda tmp: tmp.write_text(text))
    print(text)
    print(json.dumps({"file": str(out), "states": prov["states"], "stood": prov["stood"], "trials": prov["trials"]}))


if __name__ == "__main__":
    main()
