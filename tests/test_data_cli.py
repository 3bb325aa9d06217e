"""``python -m kfa.data`` end to end: every subcommand, batch resume and failure summary, and a
one-line error (exit 2, no traceback) for each kind of bad input."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from kfa.data.__main__ import main
from kfa.data.synthetic import corrupt, jump_clip
from kfa.motion.convention import G1_JOINT_ORDER
from kfa.motion.default_motion import SHIPPED
from kfa.motion.io import read_npz, save_motion

QPOS = read_npz(SHIPPED)["qpos"]


def cli(capsys, *args) -> tuple[int, str, str]:
    code = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture(scope="module")
def clips(tmp_path_factory, robot):
    d = tmp_path_factory.mktemp("raw")
    from kfa.motion.io import load_motion

    base = load_motion(SHIPPED, robot)
    save_motion(corrupt(base, seed=0), d / "stand.npz", "gmr_qpos")
    save_motion(corrupt(jump_clip(robot).motion, drift=0.1, seed=1), d / "sub" / "jump.npz", "gmr_qpos")
    return d


def test_info_convert_roundtrip(capsys, tmp_path, robot):
    code, out, _ = cli(capsys, "info", SHIPPED)
    assert code == 0
    assert "format:        gmr_qpos" in out and "frames:        576" in out and "class:         Ground" in out
    bm = tmp_path / "bm.npz"
    assert cli(capsys, "convert", SHIPPED, bm, "--to", "beyondmimic")[0] == 0
    a = read_npz(bm)
    assert list(a["joint_names"]) == robot.joint_names
    assert list(a["body_names"]) == robot.body_names[1:]
    assert a["body_pos_w"].shape == (576, len(robot.body_names) - 1, 3)
    np.testing.assert_allclose(a["joint_pos"], QPOS, atol=1e-12)
    code, out, _ = cli(capsys, "info", bm, "--json")
    assert '"format": "beyondmimic"' in out and '"frames": 576' in out
    back = tmp_path / "back.npz"
    assert cli(capsys, "convert", bm, back, "--to", "gmr", "--fps", 25)[0] == 0
    b = read_npz(back)
    assert float(b["fps"]) == 25.0 and b["qpos"].shape == (288, 36)
    np.testing.assert_allclose(b["qpos"][::1, 7:], QPOS[::2, 7:], atol=1e-9)
    csv = tmp_path / "clip.csv"
    assert cli(capsys, "convert", SHIPPED, csv, "--to", "lafan_csv")[0] == 0
    assert np.loadtxt(csv, delimiter=",").shape[1] == 36


def test_fix_height_smooth_plot(capsys, tmp_path, clips):
    src = clips / "sub" / "jump.npz"
    before = src.read_bytes()
    fixed, smoothed, fig = tmp_path / "fixed.npz", tmp_path / "smooth.npz", tmp_path / "h.png"
    code, out, _ = cli(capsys, "fix-height", src, fixed)
    assert code == 0 and "1 jump(s)" in out
    assert set(read_npz(fixed)) >= {"qpos", "fps"}  # same format as the input by default
    code, out, _ = cli(capsys, "smooth", fixed, smoothed, "--to", "beyondmimic", "--piecewise")
    assert code == 0 and "body_pos_w" in read_npz(smoothed)
    code, out, _ = cli(capsys, "plot", src, "--compare", smoothed, "-o", fig)
    assert code == 0 and fig.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    code, out, _ = cli(capsys, "fix-height", src, tmp_path / "authors.npz", "--preset", "authors", "--skip", "3,9",
                       "--no-threshold", "--ground", "bodies", "--no-auto-skip")
    assert code == 0
    assert src.read_bytes() == before  # inputs are never modified


def test_process_resume_and_failures(capsys, tmp_path, clips):
    raw = tmp_path / "raw"
    raw.mkdir()
    for f in clips.rglob("*.npz"):
        dst = raw / f.relative_to(clips)
        dst.parent.mkdir(parents=True, exist_ok=True)
        dst.write_bytes(f.read_bytes())
    (raw / "broken.npz").write_bytes(b"not a zip file")
    out = tmp_path / "out"
    code, text, err = cli(capsys, "process", raw, out, "--jobs", 2, "--quiet")
    assert code == 1
    assert "2 written (0 flagged), 0 already done (skipped), 1 failed" in text
    assert "broken.npz" in err and "not a readable .npz" in err
    assert sorted(p.relative_to(out).as_posix() for p in out.rglob("*.npz")) == ["stand.npz", "sub/jump.npz"]
    assert not list(out.rglob(".*"))  # no temporary files left
    a = read_npz(out / "sub" / "jump.npz")
    assert {"body_pos_w", "joint_names", "body_names"} <= set(a)
    mtime = (out / "stand.npz").stat().st_mtime_ns
    code, text, _ = cli(capsys, "process", raw, out, "--jobs", 1, "--quiet")
    assert "0 written (0 flagged), 2 already done (skipped), 1 failed" in text
    assert (out / "stand.npz").stat().st_mtime_ns == mtime

    code, text, _ = cli(capsys, "classify", out, "--quiet")
    assert code == 0
    assert "stand.npz\tGround" in text and "jump.npz\tJump" in text and "1 Ground, 1 Jump, 0 failed" in text
    table = tmp_path / "t.csv"
    code, text, _ = cli(capsys, "stats", out, "--quiet", "--csv", table, "--clips-csv", tmp_path / "c.csv")
    assert code == 0
    assert "| Ground | 1 | 50.0 |" in text and "| Jump | 1 | 50.0 |" in text and "| All | 2 | 50.0 |" in text
    rows = table.read_text().splitlines()
    assert rows[0].split(",")[:3] == ["group", "clips", "fps"] and len(rows) == 4


def _qpos_file(path: Path, **over) -> Path:
    arrays = {"fps": np.array(50.0), "qpos": QPOS[:100].copy()}
    arrays.update(over)
    np.savez(path, **arrays)
    return path


def _bad_inputs(tmp: Path) -> dict[str, tuple[Path, str]]:
    trunc = tmp / "truncated.npz"
    _qpos_file(trunc)
    trunc.write_bytes(trunc.read_bytes()[:500])
    text = tmp / "text.npz"
    text.write_text("hello")
    q_norm = QPOS[:100].copy()
    q_norm[:, 3:7] *= 2.0
    q_nan = QPOS[:100].copy()
    q_nan[10, 20] = np.nan
    names = np.array(G1_JOINT_ORDER[:-1] + ["tail_joint"])
    return {
        "truncated": (trunc, "not a readable .npz"),
        "non-npz": (text, "not a readable .npz"),
        "missing keys": (_missing(tmp), "match no known layout"),
        "wrong shape": (_qpos_file(tmp / "shape.npz", qpos=QPOS[:100, :30]), "columns"),
        "non-unit quaternion": (_qpos_file(tmp / "norm.npz", qpos=q_norm), "unit length"),
        "nan": (_qpos_file(tmp / "nan.npz", qpos=q_nan), "NaN"),
        "fps": (_qpos_file(tmp / "fps.npz", fps=np.array(0.0)), "fps must be > 0"),
        "frames": (_qpos_file(tmp / "short.npz", qpos=QPOS[:2]), "at least 3"),
        "joint names": (_qpos_file(tmp / "names.npz", joint_names=names), "tail_joint"),
    }


def _missing(tmp: Path) -> Path:
    p = tmp / "nokey.npz"
    np.savez(p, fps=np.array(50.0), positions=QPOS[:10])
    return p


def test_bad_inputs_one_line_exit_2(capsys, tmp_path):
    for kind, (path, needle) in _bad_inputs(tmp_path).items():
        code, out, err = cli(capsys, "fix-height", path, tmp_path / "out.npz")
        lines = err.strip().splitlines()
        assert code == 2, kind
        assert len(lines) == 1 and lines[0].startswith("kfa.data: error: "), (kind, err)
        assert path.name in lines[0] and needle in lines[0], (kind, lines[0])
    code, _, err = cli(capsys, "smooth", SHIPPED, SHIPPED)
    assert code == 2 and "output path is the input" in err
    assert not (tmp_path / "out.npz").exists()


def test_batch_lists_bad_inputs_and_carries_on(capsys, tmp_path):
    raw = tmp_path / "raw"
    raw.mkdir()
    bad = _bad_inputs(raw)
    _qpos_file(raw / "good.npz")
    code, text, err = cli(capsys, "process", raw, tmp_path / "out", "--jobs", 1, "--quiet")
    assert code == 1 and f"1 written (0 flagged), 0 already done (skipped), {len(bad)} failed" in text
    for path, needle in bad.values():
        assert any(path.name in line and needle in line for line in err.splitlines()), path.name


def test_module_entry_point_and_argparse_errors(tmp_path):
    r = subprocess.run([sys.executable, "-m", "kfa.data", "info", tmp_path / "missing.npz"], capture_output=True, text=True)
    assert r.returncode == 2
    assert r.stderr.strip() == f"kfa.data: error: {tmp_path / 'missing.npz'}: no such motion file"
    r = subprocess.run([sys.executable, "-m", "kfa.data", "convert", SHIPPED, tmp_path / "x.npz", "--to", "bvh"],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert "kfa.data convert: error: argument --to: invalid choice: 'bvh'" in r.stderr
