"""``python -m kfa.export RUN --clip NAME [--out FILE]``: one clip of a motion-library run baked
into a holosoma-format ONNX policy (kfa.training.export), so that holosoma's inference stack runs
the library policy on that clip.

RUN is a run folder trained over a motion library (its newest checkpoint) or a checkpoint inside
one. The file is written atomically, by default as ``RUN/policy_<clip>.onnx`` (``/`` in clip
names becomes ``_``); an existing file is refused. Its metadata records the clip's own motion file
(``kfa_motion``) and ``kfa_clip`` (the clip's name and library), so ``python -m kfa.eval FILE``
evaluates it on that clip. The run's own ``policy.onnx`` (written after training) takes the
reference command through ``obs`` instead (docs/motion_library.md).
"""

from __future__ import annotations

import argparse
import logging
import sys
from pathlib import Path

from omegaconf import OmegaConf

from kfa.cli import run_cli
from kfa.errors import ConfigError, KfaError

PROG = "kfa.export"


def export_clip(target: Path, clip: str, out: Path | None = None) -> Path:
    """Write ``target``'s policy with clip ``clip`` of its library baked in; returns the file."""
    from kfa.launch.app import algo_provenance, motion_record, setup  # torch, rsl-rl: not for --help
    from kfa.launch.eval import resolve_target
    from kfa.launch.schema import validate_config
    from kfa.training.export import export_policy

    target = Path(target)
    if not target.exists():
        raise ConfigError(f"{target}: no such run folder or checkpoint")
    if target.suffix == ".onnx":
        raise ConfigError(f"{target}: expected a run folder or a checkpoint of a motion-library run, not an ONNX file")
    cfg, checkpoint, run, _ = resolve_target(target, [])
    if checkpoint is None:
        raise ConfigError(f"{target}: the run folder has no checkpoint (train/model_*.pt) to export")
    OmegaConf.update(cfg, "resume", None, force_add=True)
    OmegaConf.update(cfg, "logger", {"name": "none"}, merge=False, force_add=True)
    ctx, algo = setup(validate_config(cfg), None, progress=False)
    if ctx.library is None:
        raise ConfigError(f"{run}: trained on one clip ({ctx.motion.source}); its policy.onnx already bakes it in")
    c = ctx.library.index(clip, "--clip")
    make = getattr(algo, "onnx_module", None)
    if make is None:
        raise ConfigError(f"{run}: algorithm {cfg.algo.name} has no ONNX export (onnx_module)")
    out = Path(out) if out is not None else run / f"policy_{clip.replace('/', '_')}.onnx"
    if out.exists():
        raise ConfigError(f"--out {out}: exists; choose a new file (kfa.export never overwrites)")
    algo.load_checkpoint(checkpoint)
    record = {**motion_record(ctx.library.clips[c]), "format": str(cfg.motion.get("format", "auto"))}
    env = ctx.make_env(num_envs=1, training=False, clip=c)
    try:
        return export_policy(out, make(), env, cfg, str(cfg.algo.name),
                             extra_metadata={**algo_provenance(algo), "kfa_motion": record,
                                             "kfa_clip": {"name": clip, "library": str(ctx.library.source),
                                                          "checkpoint": str(Path(checkpoint).resolve())}})
    finally:
        env.close()


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n\n")[0].replace("``", ""),
                                epilog="Example: python -m kfa.export outputs/ablation_beyondmimic/2026-12-20_10-00-00 "
                                       "--clip ground/horse_stance")
    p.add_argument("target", metavar="RUN", type=Path, help="run folder or checkpoint (.pt) of a motion-library run")
    p.add_argument("--clip", required=True, metavar="NAME", help="the library clip to bake in (its name in the run)")
    p.add_argument("--out", type=Path, metavar="FILE", help="ONNX file to write (new); default RUN/policy_<clip>.onnx")
    p.set_defaults(func=_cmd)
    return p


def _cmd(a: argparse.Namespace) -> int:
    path = export_clip(a.target, a.clip, a.out)
    print(f"{PROG}: {path}: clip {a.clip!r} baked in (holosoma format; python -m kfa.eval {path} evaluates it)")
    return 0


def main(argv: list[str] | None = None) -> int:
    return run_cli(build_parser, argv, PROG)


def cli() -> None:
    """``python -m kfa.export``: one line and exit 2 for bad input."""
    logging.getLogger("kfa").addHandler(logging.StreamHandler())
    try:
        sys.exit(main())
    except KfaError as exc:
        print(f"{PROG}: error: {exc}", file=sys.stderr)
        sys.exit(2)
