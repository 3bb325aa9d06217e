"""Defects new users hit in ``python -m kfa.data``: the LAFAN quaternion-order fallback, convert's
summary line, fix-height on slopes, plot labels and axis range, progress bars off a terminal, the
packaged docs behind ``--help``, and one-line errors for garbage ``.npz`` files."""

from __future__ import annotations

import zipfile
from dataclasses import replace
from importlib import resources
from pathlib import Path

import numpy as np
import pytest

from kfa.data.__main__ import main
from kfa.data.height import floor_trend
from kfa.data.pipeline import fix_clip
from kfa.data.synthetic import corrupt, jump_clip, squat_clip
from kfa.geometry import quat_angle
from kfa.motion.convention import G1_JOINT_ORDER, wxyz_to_xyzw
from kfa.motion.default_motion import SHIPPED
from kfa.motion.io import load_motion, read_npz, save_motion
from kfa.motion.kinematics import lowest_point
from kfa.motion.motion import Motion

REPO = Path(__file__).resolve().parents[1]
CRAWL = REPO.parent / "shared" / "motions" / "holosoma_crawl_slope.npz"
WARNING = "kfa.data: warning:"


def cli(capsys, *args) -> tuple[int, str, str]:
    code = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return code, out, err


def yaw_quat(deg: float) -> np.ndarray:
    half = np.radians(deg) / 2
    return np.array([np.cos(half), 0.0, 0.0, np.sin(half)])


def standing(robot, yaw_deg: float, frames: int = 40) -> Motion:
    """The default pose, yawed by ``yaw_deg``, standing on the floor (joints in G1 order)."""
    m = Motion(30.0, np.zeros((frames, 3)), np.tile(yaw_quat(yaw_deg), (frames, 1)),
               np.tile(robot.default_joint_pos, (frames, 1)), list(robot.joint_names), source="standing")
    m.root_pos[:, 2] = -lowest_point(robot, m)
    return m.reorder(G1_JOINT_ORDER)


# -- 1. quaternion order ----------------------------------------------------------------------
def _lafan_csv(path: Path, m: Motion, quat_cols: np.ndarray) -> Path:
    np.savetxt(path, np.concatenate([m.root_pos, quat_cols, m.joint_pos], axis=1), delimiter=",", fmt="%.12f")
    return path


def test_lafan_csv_with_wxyz_columns_falls_back_to_the_true_rotation(tmp_path, robot):
    m = standing(robot, 45.0)
    wrong = load_motion(_lafan_csv(tmp_path / "wxyz.csv", m, m.root_quat), robot)  # file should hold xyzw
    assert quat_angle(wrong.root_quat, m.root_quat).max() < 1e-6
    assert wrong.meta["root_quat_order_in_file"] == "wxyz"
    right = load_motion(_lafan_csv(tmp_path / "xyzw.csv", m, wxyz_to_xyzw(m.root_quat)), robot)
    assert quat_angle(right.root_quat, m.root_quat).max() < 1e-6
    assert right.meta["root_quat_order_in_file"] == "xyzw"
    np.testing.assert_allclose(right.root_pos, m.root_pos, atol=1e-9)
    np.testing.assert_allclose(right.reorder(G1_JOINT_ORDER).joint_pos, m.joint_pos, atol=1e-9)


def test_wxyz_formats_still_resolve_both_orders(tmp_path, robot):
    """gmr_qpos (upright test) and beyondmimic (stored bodies) declare wxyz: either order loads right."""
    for yaw in (45.0, 135.0):
        m = standing(robot, yaw).reorder(robot.joint_names)
        save_motion(m, tmp_path / "bm.npz", "beyondmimic", robot)
        a = dict(read_npz(tmp_path / "bm.npz"))
        a["joint_pos"] = a["joint_pos"].copy()
        a["joint_pos"][:, 3:7] = wxyz_to_xyzw(a["joint_pos"][:, 3:7])
        np.savez(tmp_path / "bm_xyzw.npz", **a)
        for name, order in (("bm.npz", "wxyz"), ("bm_xyzw.npz", "xyzw")):
            got = load_motion(tmp_path / name, robot)
            assert quat_angle(got.root_quat, m.root_quat).max() < 1e-6, (yaw, name)
            assert got.meta["root_quat_order_in_file"] == order
    m = standing(robot, 135.0).reorder(robot.joint_names)  # xyzw read as wxyz: tilted by 135°, clearly not upright
    qpos = m.qpos()
    for cols, order in ((qpos[:, 3:7], "wxyz"), (wxyz_to_xyzw(qpos[:, 3:7]), "xyzw")):
        np.savez(tmp_path / "gmr.npz", fps=np.array(30.0), qpos=np.concatenate([qpos[:, :3], cols, qpos[:, 7:]], axis=1),
                 joint_names=np.array(m.joint_names))
        got = load_motion(tmp_path / "gmr.npz", robot)
        assert quat_angle(got.root_quat, m.root_quat).max() < 1e-6 and got.meta["root_quat_order_in_file"] == order


# -- 2. convert summary -----------------------------------------------------------------------
def test_convert_to_lafan_reports_the_written_frames_and_rate(capsys, tmp_path):
    csv = tmp_path / "clip.csv"
    code, out, _ = cli(capsys, "convert", SHIPPED, csv, "--to", "lafan_csv")  # 576 frames at 50 fps
    rows = np.loadtxt(csv, delimiter=",").shape[0]
    assert code == 0 and rows != 576
    assert out.strip() == f"{csv}: lafan_csv, {rows} frames at 30 fps"
    code, out, _ = cli(capsys, "convert", SHIPPED, tmp_path / "g.npz", "--to", "gmr", "--fps", 25)
    assert out.strip().endswith("gmr, 288 frames at 25 fps")


# -- 3. fix-height on slopes ------------------------------------------------------------------
def _ramped(m: Motion, rise: float) -> Motion:
    root = m.root_pos.copy()
    root[:, 2] += np.linspace(0.0, rise, m.num_frames)
    return replace(m, root_pos=root)


def _warnings(err: str) -> list[str]:
    return [line for line in err.splitlines() if line.startswith(WARNING)]


def test_fix_height_warns_on_a_rising_floor(capsys, tmp_path, robot):
    src = tmp_path / "ramp.npz"
    save_motion(_ramped(corrupt(squat_clip(robot).motion, drift=0.0, seed=3), 0.3), src, "gmr_qpos")
    code, out, err = cli(capsys, "fix-height", src, tmp_path / "fixed.npz")
    assert code == 0 and (tmp_path / "fixed.npz").is_file()
    assert err.count("\n") == 1 and len(_warnings(err)) == 1
    assert str(src) in err and "rises by 0.2" in err and "flat floor" in err


def test_fix_height_is_silent_on_flat_ground(capsys, tmp_path, robot):
    clips = {"shipped.npz": None,
             "squat.npz": corrupt(squat_clip(robot).motion, drift=0.0, jitter=0.004, seed=1),
             "jump.npz": corrupt(jump_clip(robot).motion, drift=0.0, jitter=0.004, seed=2)}
    for name, m in clips.items():
        src = SHIPPED if m is None else tmp_path / name
        if m is not None:
            save_motion(m, src, "gmr_qpos")
        code, out, err = cli(capsys, "fix-height", src, tmp_path / f"fixed_{name}")
        assert code == 0 and err == "", (name, err)


def test_floor_trend_ignores_jitter_spikes_and_flights():
    rng = np.random.default_rng(0)
    T, fps = 600, 50.0
    z = rng.normal(0.0, 0.004, T)
    z[rng.choice(T, 30, replace=False)] -= 0.05  # 5 % downward glitches
    air = np.zeros(T, bool)
    air[:20], air[-20:] = True, True  # flights at both ends, high above the floor
    z[air] += 0.5
    assert abs(floor_trend(z, air, fps)) < 0.005
    assert floor_trend(z + np.linspace(0, 0.3, T), air, fps) > 0.2
    assert floor_trend(z - np.linspace(0, 0.3, T), air, fps) < -0.2
    assert floor_trend(np.zeros(T), np.ones(T, bool), fps) == 0.0


@pytest.mark.skipif(not CRAWL.is_file(), reason="../shared/motions is absent")
def test_fix_height_warns_on_the_real_crawl_slope(capsys, tmp_path):
    code, _, err = cli(capsys, "fix-height", CRAWL, tmp_path / "crawl.npz", "--to", "gmr")
    assert code == 0 and len(_warnings(err)) == 1
    assert str(CRAWL) in err and "rises by 0.4" in err


# -- 4. plot ----------------------------------------------------------------------------------
def test_plot_labels_the_compared_file_and_keeps_a_readable_floor_axis(capsys, tmp_path, robot, default_motion):
    from kfa.data.plot import height_figure

    res = fix_clip(robot, default_motion)
    fig = height_figure(res, default_motion.fps, res.P_hat + 0.01, default_motion.fps, after_label="smooth.npz")
    ax, low = fig.axes
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert {"root height, input", "root height, corrected", "root height, smooth.npz"} <= set(labels)
    assert np.ptp(res.heights.lowest) < 1e-9  # the shipped clip is on the floor throughout
    y0, y1 = low.get_ylim()
    assert y1 - y0 >= 0.02 - 1e-12 and y0 < 0 < y1
    other = tmp_path / "other.npz"
    save_motion(default_motion, other, "gmr_qpos")
    code, _, _ = cli(capsys, "plot", SHIPPED, "--compare", other, "-o", tmp_path / "h.png")
    assert code == 0 and (tmp_path / "h.png").read_bytes()[:4] == b"\x89PNG"


# -- 5. progress bars -------------------------------------------------------------------------
def test_batch_commands_draw_no_progress_bar_off_a_terminal(capsys, tmp_path):
    raw = tmp_path / "raw"
    raw.mkdir()
    np.savez(raw / "a.npz", fps=np.array(50.0), qpos=read_npz(SHIPPED)["qpos"][:60])
    for args in (("process", raw, tmp_path / "out", "--jobs", 1), ("classify", raw, "--jobs", 1)):
        code, out, err = cli(capsys, *args)
        assert code == 0 and out, args
        assert "clip/s" not in err and "%|" not in err and "\r" not in err, (args, err)


# -- 6. packaged docs -------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["data.md", "grsi.md"])
def test_packaged_docs_are_byte_identical_to_docs(name):
    assert (REPO / "kfa" / "docs" / name).read_bytes() == (REPO / "docs" / name).read_bytes(), \
        f"copy docs/{name} to kfa/docs/{name}"
    tomllib = pytest.importorskip("tomllib")
    cfg = tomllib.loads((REPO / "pyproject.toml").read_text())
    assert "docs/*.md" in cfg["tool"]["setuptools"]["package-data"]["kfa"]


@pytest.mark.parametrize("module,doc", [("kfa.data.__main__", "data.md"), ("kfa.grsi.__main__", "grsi.md")])
def test_help_names_the_installed_doc(capsys, module, doc):
    import importlib

    with pytest.raises(SystemExit) as exc:
        importlib.import_module(module).main(["--help"])
    assert exc.value.code == 0
    path = Path(str(resources.files("kfa") / "docs" / doc))
    assert path.is_file() and f"Reference: {path}\n" in capsys.readouterr().out


# -- 7. garbage .npz --------------------------------------------------------------------------
def _garbage(tmp: Path) -> dict[str, Path]:
    files = {k: tmp / f"{k}.npz" for k in ("random", "no_arrays", "empty_zip", "objects")}
    files["random"].write_bytes(np.random.default_rng(0).bytes(2000))
    with zipfile.ZipFile(files["no_arrays"], "w") as z:
        z.writestr("readme.txt", "hello")
    zipfile.ZipFile(files["empty_zip"], "w").close()
    np.savez(files["objects"], fps=np.array(50.0), qpos=np.array([{"x": 1}, None], dtype=object))
    return files


def test_garbage_npz_is_not_a_motion_file(capsys, tmp_path):
    for kind, path in _garbage(tmp_path).items():
        code, out, err = cli(capsys, "info", path)
        lines = err.strip().splitlines()
        assert code == 2 and out == "", kind
        assert len(lines) == 1 and lines[0].startswith(f"kfa.data: error: {path}: not a motion file ("), (kind, err)
        assert "allow_pickle" not in err and "pickle" not in err, (kind, err)


def test_output_into_a_closed_pipe_ends_quietly(tmp_path):
    """`kfa.data ... | head -1` with more output than a pipe holds: no BrokenPipeError traceback."""
    import subprocess
    import sys

    script = ("import argparse, sys\n"
              "from kfa.cli import run_cli\n"
              "def build():\n"
              "    p = argparse.ArgumentParser()\n"
              "    p.set_defaults(func=lambda a: [print('x' * 99) for _ in range(20000)] and 0)\n"
              "    return p\n"
              "sys.exit(run_cli(build, [], 'kfa.test'))\n")
    res = subprocess.run(["bash", "-c", f"{sys.executable} -c \"$KFA_SCRIPT\" | head -1"], capture_output=True, text=True,
                         cwd=tmp_path, timeout=120, env={**__import__("os").environ, "KFA_SCRIPT": script})
    assert res.stdout == "x" * 99 + "\n"
    assert "Traceback" not in res.stderr and "BrokenPipe" not in res.stderr, res.stderr
