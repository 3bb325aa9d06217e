"""``python -m kfa.data``: inspect, convert, height-correct, smooth, batch-process, classify and
summarise motion clips. See docs/data.md.

Errors in user input print one line ``kfa.data: error: <file>: <problem>`` and exit with status 2;
batch commands list failing clips and carry on (status 1 when any failed).
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import replace
from functools import partial
from importlib import resources
from pathlib import Path

import numpy as np

from kfa.cli import run_cli
from kfa.data.batch import default_jobs, process_dir, run_many
from kfa.data.classify import FLOOR_MODES, SUPPORT_MODES, ContactParams
from kfa.data.height import (
    FLOOR_TREND_WARN,
    GROUND_AT,
    LANDING,
    TAU_MODES,
    HeightParams,
    HeightResult,
    floor_trend_message,
)
from kfa.data.info import clip_info, format_info, jsonable
from kfa.data.pipeline import (
    FORMATS,
    ProcessOptions,
    check_output,
    classify_clip,
    find_motion_files,
    fix_clip,
    get_robot,
    load_clip,
    stats_clip,
    write_clip,
    written_fps,
)
from kfa.data.plot import plot_height
from kfa.data.quality import PENETRATION_LIMIT, smoothing_quality
from kfa.data.smoothing import ROOT_QUAT_MODES, SmoothParams, adaptive_window, smooth
from kfa.data.stats import clips_csv, group_table, markdown, to_csv, write_text
from kfa.errors import KfaError
from kfa.motion.ground import GROUND_MODES, ground_heights
from kfa.motion.io import detect_format
from kfa.motion.library import MANIFEST_NAME, ClipEntry, write_manifest
from kfa.motion.motion import Motion
from kfa.policies.holosoma_onnx import write_extracted_motion

PROG = "kfa.data"
SAME_FORMAT = {"gmr_qpos": "gmr", "beyondmimic": "beyondmimic", "lafan_csv": "lafan_csv"}
DOC = resources.files("kfa") / "docs" / "data.md"  # packaged copy of docs/data.md


class CliError(KfaError):
    """A bad command-line value."""


# -- argument groups --------------------------------------------------------------------------
def _add_contact(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("contact (airborne test, Ground/Jump)")
    g.add_argument("--contact-threshold", type=float, help="m above the floor for 'off the floor' (default 0.05)")
    g.add_argument("--release", type=float, help="m, hysteresis: a flight extends while above this (default 0.01)")
    g.add_argument("--support", choices=SUPPORT_MODES, help="'any': nothing within the threshold (default); 'feet': both feet above it")
    g.add_argument("--floor", choices=FLOOR_MODES, help="'local': opening of the lowest point, follows drift and slopes (default); 'flat': z = 0")
    g.add_argument("--floor-window", type=float, help="s, window of the local floor, longer than any flight (default 1.0)")
    g.add_argument("--min-airborne-frames", type=int, help="shortest airborne run counted (default 2)")


def _add_height(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("height correction (Algorithm 1)")
    g.add_argument("--preset", choices=("kfa", "paper", "authors"), default="kfa",
                   help="starting values (default kfa); in process also the smoothing preset")
    g.add_argument("--tau", type=float, help="velocity threshold τ, m/s (default 0.05)")
    g.add_argument("--tau-mode", choices=TAU_MODES, help="'abs': |Ṗ|>τ (default); 'signed': Ṗ>τ (paper); 'none'")
    g.add_argument("--no-threshold", action="store_true", help="propagate Ṗ unconditionally (= --tau-mode none)")
    g.add_argument("--gravity", type=float, help="m/s² (default 9.81)")
    g.add_argument("--skip", type=_frames, help="comma-separated frame indices removed from the extrema sets")
    g.add_argument("--auto-skip", action=argparse.BooleanOptionalAction, default=None,
                   help="a max–min pair is a jump only if the robot is airborne in between (default on)")
    g.add_argument("--ground", choices=GROUND_MODES, help="z_min from 'collision' geometry (default) or body origins ('bodies')")
    g.add_argument("--ground-at", choices=GROUND_AT, help="ground every 'contact' frame (default) or only local 'minima'")
    g.add_argument("--landing", choices=LANDING, help="parabola ends at touchdown ('contact', default) or next 'minimum'")
    g.add_argument("--prominence", type=float, help="m, minimal prominence of an extremum, 0 = all (default 0.03)")
    _add_contact(p)


def _add_smooth(p: argparse.ArgumentParser, preset: bool = True) -> None:
    g = p.add_argument_group("Savitzky–Golay smoothing")
    if preset:
        g.add_argument("--preset", choices=("kfa", "paper", "authors"), default="kfa",
                       help="kfa: 0.2 s window, contacts kept (default); paper: ≈ T/10 window, plain filter; "
                            "authors: paper + piecewise")
    g.add_argument("--window", type=int, help="frames (odd, ≥ order+2, ≤ T; default 0.2 s, see --window-s)")
    g.add_argument("--window-s", type=float, help="window in seconds when --window is not given (default 0.2)")
    g.add_argument("--order", type=int, help="polynomial order (default 3)")
    g.add_argument("--piecewise", action="store_true", default=None,
                   help="authors' variant: split where |Δ²z| > k·σ, fixed window")
    g.add_argument("--piecewise-window", type=int, help="window of the piecewise variant (default 24)")
    g.add_argument("--split-sigma", type=float, help="k of the piecewise split (default 4)")
    g.add_argument("--root-quat", choices=ROOT_QUAT_MODES, help="smooth the root orientation ('tangent', default) or not ('none')")
    g.add_argument("--keep-contact", action=argparse.BooleanOptionalAction, default=None,
                   help="put the input's support frames back on the floor, lift frames below it (default on); "
                        "--no-keep-contact: the paper's plain filter")
    g.add_argument("--support-tol", type=float, help="m: input frames this close to the floor are support frames (default 0.01)")
    g.add_argument("--floor-guard", action="store_true", default=None,
                   help="with --no-keep-contact: still lift frames that smoothing pushed below the floor")


def _frames(text: str) -> tuple[int, ...]:
    try:
        return tuple(int(x) for x in text.split(",") if x.strip())
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated frame indices, got {text!r}") from None


def _contact_params(a: argparse.Namespace, base: ContactParams | None = None) -> ContactParams:
    names = {"contact_threshold": "threshold", "release": "release", "support": "support", "floor": "floor",
             "floor_window": "window", "min_airborne_frames": "min_frames"}
    c = replace(base or ContactParams(), **{v: getattr(a, k) for k, v in names.items() if getattr(a, k) is not None})
    _checked(c)
    return c


def _height_params(a: argparse.Namespace) -> HeightParams:
    keys = ("tau", "tau_mode", "gravity", "skip", "auto_skip", "ground", "ground_at", "landing", "prominence")
    over = {k: getattr(a, k) for k in keys if getattr(a, k) is not None}
    if a.no_threshold:
        over["tau_mode"] = "none"
    p = HeightParams.preset(a.preset, **over)
    p = replace(p, contact=_contact_params(a, p.contact))
    return _checked(p)


def _smooth_params(a: argparse.Namespace) -> SmoothParams:
    keys = ("window", "window_s", "order", "piecewise", "piecewise_window", "split_sigma", "root_quat", "keep_contact",
            "support_tol", "floor_guard")
    over = {k: getattr(a, k) for k in keys if getattr(a, k) is not None}
    if a.window is not None:
        over["window_s"] = None
    try:
        params = SmoothParams.preset(a.preset, **over)
    except ValueError as exc:
        raise CliError(str(exc)) from None
    _checked(params)
    for flag, asked in (("--window", params.window), ("--piecewise-window", params.piecewise_window if params.piecewise else None)):
        used = adaptive_window(10 ** 9, params.order, asked) if asked is not None else None
        if used is not None and used != asked:
            _warn(f"{flag} {asked} → {used} frames (a Savitzky–Golay window is odd and at least order + 2 = {params.order + 2})")
    return params


def _warn(text: str, kind: str = "note") -> None:
    print(f"{PROG}: {kind}: {text}", file=sys.stderr)


def _checked(params):
    try:
        params.check()
    except ValueError as exc:
        raise CliError(str(exc)) from None
    return params


def _out_format(a: argparse.Namespace, inp: str) -> str:
    if a.to:
        return a.to
    return "lafan_csv" if Path(a.output).suffix.lower() == ".csv" else SAME_FORMAT.get(detect_format(inp), "beyondmimic")


# -- commands ---------------------------------------------------------------------------------
def cmd_info(a: argparse.Namespace) -> int:
    for i, f in enumerate(a.files):
        info = clip_info(f, get_robot(a.robot), a.in_format, _contact_params(a))
        if a.json:
            print(json.dumps(jsonable(info)))
        else:
            print(("\n" if i else "") + format_info(info, a.names))
    return 0


def cmd_convert(a: argparse.Namespace) -> int:
    check_output(a.input, a.output)
    robot = get_robot(a.robot)
    source = load_clip(a.input, robot, fmt=a.in_format)
    motion = source if a.fps is None else source.resample(a.fps)
    motion.validate(min_frames=3)
    write_clip(motion, a.output, robot, a.to)
    written = load_clip(a.output, robot, fmt=FORMATS[a.to])  # a format may resample (LAFAN CSV: 30 fps)
    print(f"{a.output}: {a.to}, {written.num_frames} frames at {written.fps:g} fps")
    _warn_resampled(a.input, a.output, robot, source, written)
    return 0


def _warn_resampled(inp: str, out: str, robot, source: Motion, written: Motion) -> None:
    """One warning line when resampling put the robot deeper than the penetration limit below the
    floor while the input was within it: interpolated poses between two frames on the floor can
    dip below it (fast joint motion over a planted foot)."""
    if written.num_frames == source.num_frames and written.fps == source.fps:
        return
    before, after = (max(0.0, -float(ground_heights(robot, m).lowest.min())) for m in (source, written))
    if before <= PENETRATION_LIMIT < after:
        _warn(f"{out}: resampling from {source.fps:g} to {written.fps:g} fps puts the robot {1e3 * after:.1f} mm below "
              f"the floor ({inp}: {1e3 * before:.1f} mm; limit {1e3 * PENETRATION_LIMIT:g} mm); process, or fix-height "
              f"and smooth, at the target rate (--fps {written.fps:g}) keep the limits", "warning")


def cmd_fix_height(a: argparse.Namespace) -> int:
    check_output(a.input, a.output)
    params = _height_params(a)
    robot = get_robot(a.robot)
    fmt = _out_format(a, a.input)
    res = fix_clip(robot, load_clip(a.input, robot, fmt=a.in_format, fps=written_fps(fmt)), params)
    _warn_floor_trend(a.input, res)
    write_clip(res.motion, a.output, robot, fmt)
    dz = res.P_hat - res.P
    print(f"{a.output}: {res.P.size} frames; {res.maxima.size} maxima, {res.minima.size} minima, "
          f"{len(res.jumps)} jump(s) {res.jumps.tolist()}, skipped {res.skipped.tolist()}; "
          f"root z change {dz.min():+.4f} .. {dz.max():+.4f} m; lowest point now "
          f"{res.heights.lowest.min():.4f} .. {res.heights.lowest.max():.4f} m")
    return 0


def _warn_floor_trend(path: str, res: HeightResult, threshold: float = FLOOR_TREND_WARN) -> None:
    """One warning line when the input's supported lowest point trends by more than ``threshold`` m."""
    message = floor_trend_message(res, threshold)
    if message:
        _warn(f"{path}: {message}", "warning")


def cmd_smooth(a: argparse.Namespace) -> int:
    check_output(a.input, a.output)
    params = _smooth_params(a)
    robot = get_robot(a.robot)
    fmt = _out_format(a, a.input)
    motion = load_clip(a.input, robot, fmt=a.in_format, fps=written_fps(fmt))
    out = smooth(motion, params, robot)
    window = out.meta["smooth_window"]
    if params.window is not None and not params.piecewise and window < adaptive_window(10 ** 9, params.order, params.window):
        _warn(f"--window {params.window} → {window} frames (the clip has {motion.num_frames})")
    write_clip(out, a.output, robot, fmt)
    dq = np.abs(out.joint_pos - motion.joint_pos)
    t, j = np.unravel_index(np.argmax(dq), dq.shape)
    quality = smoothing_quality(robot, motion, out, params.support_tol)
    print(f"{a.output}: {out.num_frames} frames smoothed, window {window} frames ({window / motion.fps:.2f} s); "
          f"max joint change {dq.max():.4f} rad ({motion.joint_names[j]}, t = {t / motion.fps:.2f} s), RMS "
          f"{np.sqrt(np.mean(dq ** 2)):.4f} rad; max root change {np.abs(out.root_pos - motion.root_pos).max():.4f} m; "
          f"{quality.summary()}")
    if dq.max() > a.warn_joint_change:
        _warn(f"{a.input}: smoothing moved {motion.joint_names[j]} by {dq.max():.3f} rad at t = {t / motion.fps:.2f} s "
              f"(> {a.warn_joint_change:g} rad); a smaller --window keeps fast motions", "warning")
    return 0


def _report_failures(failed: list[tuple[str, str]]) -> None:
    for f, reason in failed:
        print(f"  FAILED {f}: {reason}", file=sys.stderr)


def cmd_process(a: argparse.Namespace) -> int:
    opts = ProcessOptions(height=_height_params(a), smooth=_smooth_params(a), fmt=a.to or "beyondmimic",
                          fps=a.fps, robot=a.robot)
    res = process_dir(a.input, a.output, opts, jobs=a.jobs, force=a.force, progress=not a.quiet)
    flagged = [(f, q) for f, q in res.results if q.problems()]
    for f, q in res.results:
        print(f"  {f}: {q.summary()}")
    print(f"process: {len(res.results)} written ({len(flagged)} flagged), {len(res.skipped)} already done (skipped), "
          f"{len(res.failed)} failed")
    for f, q in flagged:
        print(f"  FLAGGED {f}: written, but {'; '.join(q.problems())}", file=sys.stderr)
    for f, q in res.results:
        for note in q.notes:
            print(f"  WARNING {f}: {note}", file=sys.stderr)
    _report_failures(res.failed)
    if a.manifest:
        write_library_manifest(a)
    return 1 if res.failed or flagged else 0


def write_library_manifest(a: argparse.Namespace) -> None:
    """``OUT_DIR/manifest.yaml``: every motion file in OUT_DIR, tagged Ground or Jump by ``classify``
    (weight 1), so that ``motion.path=OUT_DIR`` trains over the folder with ``motion.tags``."""
    out = Path(a.output)
    files = find_motion_files([str(out)])
    fn = partial(classify_clip, contact=ContactParams(), robot_name=a.robot)
    res = run_many(fn, [(f,) for f in files], a.jobs, desc="classify", progress=not a.quiet, robot=a.robot)
    entries = [ClipEntry(Path(f), Path(f).relative_to(out).with_suffix("").as_posix(), 1.0, [c.label])
               for f, c in res.results]
    write_manifest(out / MANIFEST_NAME, entries)
    labels = [e.tags[0] for e in entries]
    print(f"{out / MANIFEST_NAME}: {len(entries)} clips ({labels.count('Ground')} Ground, {labels.count('Jump')} Jump)"
          + (f"; {len(res.failed)} not classified, left out" if res.failed else ""))
    _report_failures(res.failed)


def _files(a: argparse.Namespace) -> list[Path]:
    files = find_motion_files(a.paths)
    if not files:
        raise CliError(f"{', '.join(a.paths)}: no motion files (.npz, .csv) found")
    return files


def cmd_classify(a: argparse.Namespace) -> int:
    fn = partial(classify_clip, contact=_contact_params(a), robot_name=a.robot, fmt=a.in_format)
    res = run_many(fn, [(f,) for f in _files(a)], a.jobs, desc="classify", progress=not a.quiet, robot=a.robot)
    for f, c in res.results:
        print(f"{f}\t{c.label}\tairborne_frames={c.airborne_frames}\tlongest_flight={c.longest_flight:.2f}s")
    labels = [c.label for _, c in res.results]
    print(f"classify: {labels.count('Ground')} Ground, {labels.count('Jump')} Jump, {len(res.failed)} failed")
    _report_failures(res.failed)
    return 1 if res.failed else 0


def cmd_stats(a: argparse.Namespace) -> int:
    fn = partial(stats_clip, contact=_contact_params(a), robot_name=a.robot, fmt=a.in_format)
    res = run_many(fn, [(f,) for f in _files(a)], a.jobs, desc="stats", progress=not a.quiet, robot=a.robot)
    clips = [s for _, s in res.results]
    rows = group_table(clips)
    print(markdown(rows))
    if a.csv:
        write_text(a.csv, to_csv(rows))
    if a.clips_csv:
        write_text(a.clips_csv, clips_csv(clips))
    if res.failed:
        print(f"stats: {len(res.failed)} clip(s) failed and are not counted", file=sys.stderr)
        _report_failures(res.failed)
    return 1 if res.failed else 0


def cmd_plot(a: argparse.Namespace) -> int:
    out = a.output or f"{Path(a.input).stem}_height.png"
    check_output(a.input, out)
    robot = get_robot(a.robot)
    motion = load_clip(a.input, robot, fmt=a.in_format)
    res = fix_clip(robot, motion, _height_params(a))
    after, after_fps, label = None, None, None
    if a.compare:
        other = load_clip(a.compare, robot)
        after, after_fps, label = other.root_pos[:, 2], other.fps, Path(a.compare).name
    plot_height(res, motion.fps, out, after, after_fps, title=Path(a.input).name, after_label=label)
    print(f"{out}: root height plot ({len(res.jumps)} jump(s), {res.maxima.size} maxima, {res.minima.size} minima)")
    return 0


def cmd_extract_motion(a: argparse.Namespace) -> int:
    check_output(a.policy, a.output)
    motion = write_extracted_motion(a.policy, a.output, get_robot(a.robot))
    print(f"{a.output}: reference baked into {a.policy}, {motion.num_frames} frames at {motion.fps:g} fps")
    return 0


# -- parser -----------------------------------------------------------------------------------
def build_parser() -> argparse.ArgumentParser:
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--robot", default="g1_29dof", help="robot config conf/robot/<name>.yaml (default g1_29dof)")
    common.add_argument("--in-format", default="auto", help="input motion_format plugin (default: detect)")
    batch = argparse.ArgumentParser(add_help=False)
    batch.add_argument("--jobs", "-j", type=int, default=default_jobs(), help="worker processes (default 2)")
    batch.add_argument("--quiet", "-q", action="store_true", help="no progress bar (none is drawn unless stderr is a terminal)")
    fmt_help = "output format (default: the input's; .csv → lafan_csv)"

    p = argparse.ArgumentParser(prog=PROG, description=f"Motion data pipeline for kfa.\nReference: {DOC}",
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    s = sub.add_parser("info", parents=[common], help="format, fps, frames, names, height ranges, class")
    s.add_argument("files", nargs="+", metavar="FILE")
    s.add_argument("--json", action="store_true", help="one JSON object per file")
    s.add_argument("--names", action="store_true", help="list every joint and body name stored in the file")
    _add_contact(s)
    s.set_defaults(func=cmd_info)

    s = sub.add_parser("convert", parents=[common], help="convert between formats (BeyondMimic body states by FK)")
    s.add_argument("input", metavar="IN")
    s.add_argument("output", metavar="OUT")
    s.add_argument("--to", required=True, choices=sorted(FORMATS))
    s.add_argument("--fps", type=float, help="resample to this rate (lerp/slerp)")
    s.set_defaults(func=cmd_convert)

    s = sub.add_parser("fix-height", parents=[common], help="root height drift correction (Algorithm 1)")
    s.add_argument("input", metavar="IN")
    s.add_argument("output", metavar="OUT")
    s.add_argument("--to", choices=sorted(FORMATS), help=fmt_help)
    _add_height(s)
    s.set_defaults(func=cmd_fix_height)

    s = sub.add_parser("smooth", parents=[common], help="Savitzky–Golay smoothing")
    s.add_argument("input", metavar="IN")
    s.add_argument("output", metavar="OUT")
    s.add_argument("--to", choices=sorted(FORMATS), help=fmt_help)
    s.add_argument("--warn-joint-change", type=float, default=0.2, help="rad: warn when smoothing moves a joint more (default 0.2)")
    _add_smooth(s)
    s.set_defaults(func=cmd_smooth)

    s = sub.add_parser("process", parents=[common, batch], help="batch: fix-height → smooth → BeyondMimic .npz")
    s.add_argument("input", metavar="IN_DIR")
    s.add_argument("output", metavar="OUT_DIR")
    s.add_argument("--to", choices=sorted(FORMATS), help="output format (default beyondmimic; lafan_csv writes .csv at 30 fps)")
    s.add_argument("--fps", type=float, help="resample the input to this rate first")
    s.add_argument("--force", action="store_true", help="redo clips whose output exists")
    s.add_argument("--manifest", action="store_true",
                   help=f"also write OUT_DIR/{MANIFEST_NAME}: a motion library of the written clips, tagged Ground/Jump")
    _add_height(s)  # its --preset also picks the smoothing preset
    _add_smooth(s, preset=False)
    s.set_defaults(func=cmd_process)

    s = sub.add_parser("classify", parents=[common, batch], help="Ground vs Jump per clip")
    s.add_argument("paths", nargs="+", metavar="FILES|DIR")
    _add_contact(s)
    s.set_defaults(func=cmd_classify)

    s = sub.add_parser("stats", parents=[common, batch], help="Table-2 statistics, split Ground/Jump")
    s.add_argument("paths", nargs="+", metavar="FILES|DIR")
    s.add_argument("--csv", type=Path, help="write the table as CSV")
    s.add_argument("--clips-csv", type=Path, help="write per-clip statistics as CSV")
    _add_contact(s)
    s.set_defaults(func=cmd_stats)

    s = sub.add_parser("plot", parents=[common], help="root height before/after, extrema and flights (PNG)")
    s.add_argument("input", metavar="IN")
    s.add_argument("--compare", metavar="OUT", help="a processed file whose root height is drawn too, labelled with its name")
    s.add_argument("-o", "--output", metavar="FIG.png", help="default: <IN stem>_height.png")
    _add_height(s)
    s.set_defaults(func=cmd_plot)

    s = sub.add_parser("extract-motion", parents=[common],
                       help="write the reference motion baked into a holosoma ONNX policy (.npz, GMR qpos layout)")
    s.add_argument("policy", metavar="POLICY")
    s.add_argument("output", metavar="OUT")
    s.set_defaults(func=cmd_extract_motion)
    return p


def main(argv: list[str] | None = None) -> int:
    return run_cli(build_parser, argv, PROG)


if __name__ == "__main__":
    sys.exit(main())
