"""How much does smoothing change a clip, how much jitter does it remove, and does it keep the
contacts? Measured for the paper's ≈ T/10 window (plain filter, ``--preset paper``) and kfa's
default (0.3 s, contact-preserving) on the shipped motion, the real clips in ../shared/motions
(when present) and synthetic clips with known truth; plus a window sweep on the synthetic clips.

    python experiments/smoothing/measure_window.py [--out experiments/smoothing/README.md]

Every clip first goes through ``fix-height`` (kfa preset), as in ``process``; changes are measured
against that height-corrected clip. Columns: joint change max / RMS (rad); jitter = RMS of the
second difference of all body positions (world, mm/frame²) after / before; support = the largest
height of the lowest collision point over the input's support frames (mm); float = support frames
more than 5 mm up; pen = deepest penetration (mm); truth = body-position RMSE to the clean truth
(mm, synthetic clips only).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from kfa.data.pipeline import fix_clip, get_robot, load_clip
from kfa.data.smoothing import SmoothParams, smooth
from kfa.data.synthetic import corrupt, fast_clip, jump_clip
from kfa.motion.default_motion import SHIPPED
from kfa.motion.ground import ground_heights
from kfa.motion.kinematics import forward_kinematics

REPO = Path(__file__).resolve().parents[2]
SHARED = REPO.parent / "shared" / "motions"
SETTINGS = {"paper T/10": SmoothParams.preset("paper"), f"kfa {SmoothParams().window_s:g} s": SmoothParams()}
WINDOWS = (0.1, 0.15, 0.2, 0.25, 0.3, 0.4, 0.6)


def clips(robot) -> list[tuple[str, object, object]]:
    """(name, clip after fix-height, truth motion or None)."""
    out = [("shipped default (clean)", fix_clip(robot, load_clip(SHIPPED, robot)).motion, None)]
    for f in sorted(SHARED.glob("*.npz")) if SHARED.is_dir() else []:
        out.append((f"real: {f.name}", fix_clip(robot, load_clip(f, robot)).motion, None))
    fast = fast_clip(robot, duration=40.0)
    out.append(("synthetic 40 s fast, jittered", fix_clip(robot, corrupt(fast.motion, 0.12, 0.004, 0, joint_jitter=0.01)).motion,
                fast.motion))
    jump = jump_clip(robot, flight=0.4)
    out.append(("synthetic 0.4 s jump, jittered", fix_clip(robot, corrupt(jump.motion, 0.10, 0.004, 0, joint_jitter=0.01)).motion,
                jump.motion))
    return out


def measure(robot, inp, out, truth) -> dict[str, float]:
    pin, pout = forward_kinematics(robot, inp).pos[:, 1:], forward_kinematics(robot, out).pos[:, 1:]
    jit = lambda p: np.sqrt(np.mean(np.diff(p, 2, axis=0) ** 2)) * 1e3  # noqa: E731
    low_in, low_out = ground_heights(robot, inp).lowest, ground_heights(robot, out).lowest
    sup = low_in <= 0.01
    dq = out.joint_pos - inp.joint_pos
    row = {"window": out.meta.get("smooth_window", 0), "joint_max": np.abs(dq).max(), "joint_rms": np.sqrt(np.mean(dq ** 2)),
           "jitter_in": jit(pin), "jitter_out": jit(pout),
           "support": 1e3 * max(0.0, low_out[sup].max()) if sup.any() else 0.0,
           "float": int(np.sum(low_out[sup] > 0.005)), "pen": 1e3 * max(0.0, -low_out.min()), "truth": np.nan}
    if truth is not None:
        row["truth"] = 1e3 * np.sqrt(np.mean(np.sum((pout - forward_kinematics(robot, truth).pos[:, 1:]) ** 2, -1)))
    return row


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", type=Path, help="also write the tables to this markdown file")
    args = ap.parse_args()
    robot = get_robot()
    data = clips(robot)
    lines = ["| clip | frames | setting | window | joint max | joint RMS | jitter after / before | support | float | pen | truth |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for name, inp, truth in data:
        for label, params in SETTINGS.items():
            r = measure(robot, inp, smooth(inp, params, robot), truth)
            tr = "" if np.isnan(r["truth"]) else f"{r['truth']:.1f}"
            lines.append(f"| {name} | {inp.num_frames} | {label} | {r['window']} | {r['joint_max']:.3f} | {r['joint_rms']:.4f} | "
                         f"{r['jitter_out']:.2f} / {r['jitter_in']:.2f} | {r['support']:.1f} | {r['float']} | {r['pen']:.1f} | {tr} |")
    synth = [(n, inp, t) for n, inp, t in data if t is not None]
    real = [(n, inp) for n, inp, t in data if t is None]
    truth_jit = {n: measure(robot, t, t, t)["jitter_in"] for n, _, t in synth}
    lines += ["", "Window sweep, kfa's contact-preserving filter. Synthetic clips: body-position RMSE to the truth (mm) "
              "and jitter relative to the clean truth's (1.00 = as smooth as the truth); real clips: joint change max (rad).", "",
              "| window (s) | " + " | ".join(f"{n}: RMSE, jitter/truth" for n, _, _ in synth) + " | "
              + " | ".join(f"{n}: joint max" for n, _ in real) + " |",
              "|---|" + "---|" * (len(synth) + len(real))]
    chosen = None
    for w in WINDOWS:
        p = SmoothParams(window_s=w)
        rows = [measure(robot, inp, smooth(inp, p, robot), t) for _, inp, t in synth]
        ratios = [r["jitter_out"] / truth_jit[n] for r, (n, _, _) in zip(rows, synth)]
        if chosen is None and max(ratios) <= 1.05:
            chosen = w
        cells = [f"{r['truth']:.1f}, {q:.2f}" for r, q in zip(rows, ratios)]
        cells += [f"{measure(robot, inp, smooth(inp, p, robot), None)['joint_max']:.3f}" for _, inp in real]
        lines.append(f"| {w:g} | " + " | ".join(cells) + " |")
    lines += ["", f"Smallest window whose jitter is within 5 % of the truth's on every synthetic clip: {chosen} s "
              f"(kfa's default window_s is {SmoothParams().window_s} s)."]
    text = "\n".join(lines)
    print(text)
    if args.out:
        args.out.write_text(text + "\n")


if __name__ == "__main__":
    main()
