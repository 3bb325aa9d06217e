"""What the get-up assist does with no policy at all: the evaluation's held-out fallen states (GRSI,
``eval.recovery_seed``), held at the default pose (zero action, the PD targets of the standing
pose) in training environments with ``assist=hoist`` at full scale, one run per weight fraction.
A fraction under which the zero action stands up makes a get-up easy to find; one under which it
does not leaves it to exploration. Counted as the evaluation counts (kfa.evaluation.recovery:
``stood``, ``recovered`` within ``eval.recovery_time_s``), but with the assist on. Writes
``assist_zero_action.md`` and ``.json`` beside this file.

    python experiments/cpu_long/assist_zero_action.py [--motion PATH] [--fractions 0 0.3 0.6 1.0 1.5]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
CLIP = HERE.parents[1].parent / "shared" / "motions" / "kfa969_single_leg_stance_qpos.npz"


def measure(motion_path: str, fraction: float) -> dict:
    """Recovery trials of the zero action with the hoist at ``fraction`` of m·g and scale 1."""
    from hydra import compose, initialize_config_module

    from kfa.evaluation.recovery import evaluate_recovery, heldout_states
    from kfa.launch.context import RunContext
    from kfa.launch.schema import register_schema, validate_config
    from kfa.motion import load_motion
    from kfa.robot import robot_from_config

    register_schema()
    overrides = ["+experiment=recover_tracking_first", "compute=cpu", "domain_rand=none", "assist=hoist",
                 f"assist.weight_fraction={fraction}", "assist.anneal_steps=1000000000",
                 "recovery.fallen_starts_after_steps=0", f"motion.path={motion_path}"]
    with initialize_config_module(version_base="1.3", config_module="kfa.conf"):
        cfg = compose("config", overrides=overrides)
    robot = robot_from_config(cfg.robot)
    spec = validate_config(cfg)
    ctx = RunContext(spec=spec, robot=robot, motion=load_motion(motion_path, robot), run_dir=None, progress=False)
    qpos, source, _ = heldout_states(robot, spec.eval, spec.recovery, progress=False)

    def zero(env) -> np.ndarray:
        return np.zeros((env.num_envs, env.num_actions))

    result = evaluate_recovery(lambda n: ctx.make_env(n, training=True), zero, spec.eval, qpos, source, progress=False)
    gaps = [t["final_shoulder_gap_m"] for t in result["trials"]]
    lowest = [t["min_shoulder_gap_m"] for t in result["trials"]]  # the evaluation's own, from the fallen start on
    return {"weight_fraction": fraction, "trials": result["num_trials"], "stood": result["stood"],
            "recovered": result["recovered"], "median_stood_s": result["median_stood_s"],
            "final_shoulder_gap_m": {"median": float(np.median(gaps)), "max": float(np.max(gaps))},
            "smallest_shoulder_gap_m": {"median": float(np.median(lowest)), "min": float(np.min(lowest))},
            "time_limit_s": result["time_limit_s"]}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--motion", default=str(CLIP), help="the reference clip (default: the 969 clip in ../shared)")
    ap.add_argument("--fractions", type=float, nargs="+", default=[0.0, 0.3, 0.6, 1.0, 1.5])
    args = ap.parse_args()
    if not Path(args.motion).is_file():
        raise SystemExit(f"--motion: {args.motion} is not a file (expected a motion, e.g. ../shared/motions/*.npz)")
    rows = [measure(args.motion, f) for f in args.fractions]
    lines = [f"# The zero action with the assist at full scale ({Path(args.motion).name}; measured by kfa)", "",
             f"The evaluation's {rows[0]['trials']} held-out fallen states, {rows[0]['time_limit_s']:g} s each, in training "
             "environments (no domain randomisation) with `assist=hoist` at scale 1 on pelvis and torso; "
             "action 0 (the standing pose's PD targets).", "",
             "| assist (m·g) | stood up | back to tracking | median time to stand (s) | smallest shoulder gap (m), median / min | final gap (m), median / max |",
             "| ---: | --- | --- | ---: | ---: | ---: |"]
    for r in rows:
        t = "–" if r["median_stood_s"] is None else f"{r['median_stood_s']:.2f}"
        g, low = r["final_shoulder_gap_m"], r["smallest_shoulder_gap_m"]
        lines.append(f"| {r['weight_fraction']:g} | {r['stood']}/{r['trials']} | {r['recovered']}/{r['trials']} | {t} "
                     f"| {low['median']:.2f} / {low['min']:.2f} | {g['median']:.2f} / {g['max']:.2f} |")
    (HERE / "assist_zero_action.md").write_text("\n".join(lines) + "\n")
    (HERE / "assist_zero_action.json").write_text(json.dumps({"motion": args.motion, "rows": rows}, indent=1) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
