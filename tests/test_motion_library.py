"""Motion libraries (kfa.motion.library): loading folders and manifests and every bad input, the
reference store, episodes over many clips, clip and per-clip frame sampling, evaluation per clip,
the data tool's manifest and the throughput benchmark's library ratio."""

from __future__ import annotations

import json
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import REPO, compose, run_kfa

from kfa.env.library_sampler import LibrarySampler
from kfa.env.reference import Reference
from kfa.errors import MotionFileError
from kfa.motion import load_motion
from kfa.motion.library import MotionLibrary, load_library
from kfa.registry import REGISTRY

DEFAULT = REPO / "kfa" / "assets" / "motions" / "default_horse_punch_single_leg.npz"


def clip(motion, a: int, n: int, name: str):
    """Frames a .. a+n-1 of ``motion`` as a clip of its own."""
    return replace(motion, root_pos=motion.root_pos[a:a + n], root_quat=motion.root_quat[a:a + n],
                   joint_pos=motion.joint_pos[a:a + n], source=name, meta={})


def write_clips(folder: Path, default_motion, robot, specs: dict[str, tuple[int, int]]) -> None:
    """BeyondMimic .npz files ``folder/<name>.npz`` of default-motion slices {name: (start, frames)}."""
    from kfa.motion.io import save_motion

    for name, (a, n) in specs.items():
        path = folder / f"{name}.npz"
        path.parent.mkdir(parents=True, exist_ok=True)
        save_motion(clip(default_motion, a, n, name), path, "beyondmimic", robot)


@pytest.fixture
def lib_dir(tmp_path, default_motion, robot):
    d = tmp_path / "lib"
    write_clips(d, default_motion, robot, {"walk": (0, 60), "sub/kick": (100, 80), "punch": (200, 50)})
    return d


# -- loading -----------------------------------------------------------------------------------
def test_a_folder_is_every_motion_file_below_it_sorted_hidden_skipped(lib_dir, robot, default_motion):
    write_clips(lib_dir / ".cache", default_motion, robot, {"hidden": (0, 20)})
    lib = load_library(lib_dir, robot)
    assert lib.names == ["punch", "sub/kick", "walk"]
    assert [c.num_frames for c in lib.clips] == [50, 80, 60]
    assert lib.weights == [1.0, 1.0, 1.0] and lib.tags == [[], [], []]
    np.testing.assert_allclose(lib.clips[1].joint_pos, default_motion.joint_pos[100:180], atol=1e-6)


def test_a_manifest_lists_clips_with_weights_and_tags_and_tags_select(lib_dir, robot):
    (lib_dir / "clips.yaml").write_text(yaml.safe_dump({"clips": [
        {"path": "walk.npz", "weight": 3.0, "tags": ["Ground"]},
        {"path": "sub/kick.npz", "tags": ["Jump"], "name": "kick"},
        "punch.npz"]}))
    lib = load_library(lib_dir / "clips.yaml", robot)
    assert lib.names == ["walk", "kick", "punch"] and lib.weights == [3.0, 1.0, 1.0]
    assert lib.tags == [["Ground"], ["Jump"], []]
    assert load_library(lib_dir / "clips.yaml", robot, tags=["Jump"]).names == ["kick"]
    assert load_library(lib_dir / "clips.yaml", robot, tags=["Jump", "Ground"]).names == ["walk", "kick"]
    with pytest.raises(MotionFileError, match=r"motion.tags: no clip .* carries any of \['Crawl'\]; tags there: \['Ground', 'Jump'\]"):
        load_library(lib_dir / "clips.yaml", robot, tags=["Crawl"])
    with pytest.raises(MotionFileError, match="motion.tags: .* one file"):
        load_library(DEFAULT, robot, tags=["Ground"])


def test_a_folder_with_a_manifest_uses_it(lib_dir, robot):
    (lib_dir / "manifest.yaml").write_text(yaml.safe_dump([{"path": "walk.npz", "tags": ["Ground"]}]))
    lib = load_library(lib_dir, robot)
    assert lib.names == ["walk"] and lib.tags == [["Ground"]]


def _bad_npz(path: Path) -> None:
    path.write_bytes(b"not a zip archive")


def _qpos(frames: int, joints: int, nan_at: tuple[int, int] | None = None) -> np.ndarray:
    """A standing GMR qpos array: root xyz, root quaternion wxyz, ``joints`` angles."""
    q = np.zeros((frames, 7 + joints))
    q[:, 2], q[:, 3] = 0.79, 1.0
    if nan_at is not None:
        q[nan_at] = np.nan
    return q


def _nan_clip(folder: Path) -> None:
    """A GMR qpos clip (29 joints) with one NaN joint angle."""
    np.savez(folder / "nan.npz", fps=np.array(30.0), qpos=_qpos(30, 29, nan_at=(5, 10)))


@pytest.mark.parametrize("break_it, expected", [
    (lambda d, m, r: _bad_npz(d / "broken.npz"), r"broken.npz: not a motion file .*clip 'broken' of .*motion.skip_bad=true"),
    (lambda d, m, r: _nan_clip(d), r"nan.npz.*NaN.*clip 'nan'"),
    (lambda d, m, r: (d / "clips.yaml").write_text(yaml.safe_dump(["walk.npz", "gone.npz"])),
     r"clip 'gone': motion file .*gone.npz not found"),
])
def test_a_bad_clip_refuses_the_whole_library_naming_it(lib_dir, robot, default_motion, break_it, expected):
    break_it(lib_dir, default_motion, robot)
    target = lib_dir / "clips.yaml" if (lib_dir / "clips.yaml").exists() else lib_dir
    with pytest.raises(MotionFileError, match=expected) as err:
        load_library(target, robot)
    assert "\n" not in str(err.value)


def test_wrong_joints_name_the_clip(lib_dir, robot):
    np.savez(lib_dir / "short.npz", fps=np.array(30.0), qpos=_qpos(20, 23))
    with pytest.raises(MotionFileError, match=r"short.npz.*(23|joint).*clip 'short'"):
        load_library(lib_dir, robot)


def test_skip_bad_drops_bad_clips_and_reports_them(lib_dir, robot):
    _bad_npz(lib_dir / "broken.npz")
    with pytest.warns(UserWarning, match=r"skipped 1 of 4 clip\(s\).*broken"):
        lib = load_library(lib_dir, robot, skip_bad=True)
    assert lib.names == ["punch", "sub/kick", "walk"]
    assert len(lib.skipped) == 1 and lib.skipped[0].startswith("broken: ")


@pytest.mark.parametrize("manifest, expected", [
    ([], r"expected a non-empty list of clips"),
    ([{"path": "walk.npz", "weight": 0}], r"clip 0 \(walk.npz\): weight must be a number > 0"),
    ([{"path": "walk.npz", "wieght": 2}], r"clip 0: unknown key\(s\) \['wieght'\]"),
    ([{"path": "walk.npz", "tags": [1]}], r"tags must be a list of strings"),
    (["walk.npz", "walk.npz"], r"clip 1: clip name 'walk' appears twice"),
    ([{"weight": 1}], r"clip 0: expected a path"),
])
def test_bad_manifests_are_one_line_errors(lib_dir, robot, manifest, expected):
    (lib_dir / "m.yaml").write_text(yaml.safe_dump(manifest))
    with pytest.raises(MotionFileError, match=expected):
        load_library(lib_dir / "m.yaml", robot)


def test_an_empty_folder_and_a_missing_path_are_one_line_errors(tmp_path, robot):
    (tmp_path / "empty").mkdir()
    with pytest.raises(MotionFileError, match=r"empty: no motion files in this folder"):
        load_library(tmp_path / "empty", robot)
    with pytest.raises(MotionFileError, match="not found"):
        load_library(tmp_path / "nothing.yaml", robot)
    (tmp_path / "bad.yaml").write_text("clips: [unclosed")
    with pytest.raises(MotionFileError, match=r"bad.yaml: not a readable YAML manifest"):
        load_library(tmp_path / "bad.yaml", robot)


# -- the reference store -----------------------------------------------------------------------
def test_the_store_is_each_clips_reference_one_after_another(lib_dir, robot):
    lib = load_library(lib_dir, robot)
    ref = Reference.build_library(robot, lib, 0.02)
    np.testing.assert_array_equal(ref.clip_start, [0, 50, 130])
    np.testing.assert_array_equal(ref.clip_frames, [50, 80, 60])
    np.testing.assert_array_equal(ref.clip_of([0, 49, 50, 129, 130, 189]), [0, 0, 1, 1, 2, 2])
    for c, m in enumerate(lib.clips):
        one = Reference.build(robot, m, 0.02)
        a, n = ref.clip_start[c], ref.clip_frames[c]
        view = ref.clip(c)
        for k in ("joint_pos", "joint_vel", "body_pos", "body_quat", "body_lin_vel"):
            np.testing.assert_array_equal(getattr(ref, k)[a:a + n], getattr(one, k))
            np.testing.assert_array_equal(getattr(view, k), getattr(one, k))
        assert view.num_clips == 1 and view.clip_names == [lib.names[c]] and np.shares_memory(view.body_pos, ref.body_pos)
    np.savez(lib_dir / "gmr30.npz", fps=np.array(30.0), qpos=_qpos(31, 29))  # 1 s at 30 fps: 51 frames at 50 Hz
    mixed = Reference.build_library(robot, load_library(lib_dir, robot), 0.02)
    assert mixed.clip_names[0] == "gmr30" and mixed.clip_frames[0] == 51 and mixed.num_frames == 51 + 190
    single = Reference.build_library(robot, MotionLibrary.single(lib.clips[0]), 0.02)
    np.testing.assert_array_equal(single.body_pos, Reference.build(robot, lib.clips[0], 0.02).body_pos)
    assert single.num_clips == 1 and ref.nbytes() > single.nbytes()


# -- the env over many clips -------------------------------------------------------------------
def _library_env(robot, lib, overrides=(), num_envs=16, clip_sampler=None, training=True,
                 experiment="ablation_beyondmimic"):
    from kfa.env.tracking_env import TrackingEnv, env_config

    cfg = compose([f"+experiment={experiment}", f"compute.num_envs={num_envs}", "compute.sim_threads=1", *overrides])
    return TrackingEnv.from_config(robot, lib, env_config(cfg.env), cfg.reward, cfg.termination, cfg.observation, cfg.sampler,
                                   cfg.init_state, seed=0, training=training, recovery=cfg.recovery,
                                   clip_sampler=clip_sampler or cfg.clip_sampler)


def test_episodes_stay_inside_their_clip_and_its_end_ends_them(lib_dir, robot):
    lib = load_library(lib_dir, robot)
    env = _library_env(robot, lib, ["env.end_of_motion=timeout"])
    try:
        ref, s = env.ref, env.state
        seen = set()
        ended_at_end = 0
        for _ in range(120):
            before = s.time_idx.copy()
            res = env.step(np.zeros((env.num_envs, env.num_actions)))
            assert np.array_equal(s.clip, ref.clip_of(s.time_idx))
            assert np.all(s.time_idx >= ref.clip_start[s.clip]) and np.all(s.time_idx <= ref.clip_last[s.clip])
            done = res.truncated | res.terminated
            at_last = before + 1 >= ref.clip_last[ref.clip_of(before)]
            ended_at_end += int((done & at_last).sum())
            assert not np.any(done & ~at_last & ~res.terminated)  # time-outs come only at a clip's last frame here
            seen |= set(s.clip.tolist())
        assert seen == {0, 1, 2} and ended_at_end > 0
    finally:
        env.close()


def test_frame_zero_starts_and_holds_are_at_each_clips_first_frame(lib_dir, robot):
    lib = load_library(lib_dir, robot)
    env = _library_env(robot, lib, ["env.start_at_frame_zero_prob=1.0", "env.freeze_at_frame_zero_prob=0.9"],
                       num_envs=32)
    try:
        s, ref = env.state, env.ref
        assert np.array_equal(s.time_idx, ref.clip_start[s.clip]) and len(set(s.clip.tolist())) == 3
        env.step(np.zeros((env.num_envs, env.num_actions)))
        held = s.time_idx == ref.clip_start[s.clip]
        assert held.sum() > 20 and np.all(s.time_idx - ref.clip_start[s.clip] <= 1)  # held at, or one past, frame 0
    finally:
        env.close()


def test_restart_draws_a_new_clip_and_frame_and_keeps_the_kind(lib_dir, robot):
    lib = load_library(lib_dir, robot)
    env = _library_env(robot, lib, ["env.end_of_motion=restart"])
    try:
        s = env.state
        for _ in range(100):
            env.step(np.zeros((env.num_envs, env.num_actions)))
            assert np.array_equal(s.clip, env.ref.clip_of(s.time_idx))
            assert not s.recovery_episode.any()
    finally:
        env.close()


def test_recovery_starts_draw_a_clip_too(lib_dir, robot):
    lib = load_library(lib_dir, robot)
    env = _library_env(robot, lib, ["recovery.p_reference=0.0", "compute.grsi_states=32"], num_envs=32,
                       experiment="ablation_recover")
    try:
        s = env.state
        assert s.recovery_episode.all()
        assert set(s.clip.tolist()) == {0, 1, 2}
        # a fallen start lies under its own clip's reference root xy
        np.testing.assert_allclose(env.sim.qpos[:, :2], env.ref.root_pos[s.time_idx, :2], atol=1e-9)
    finally:
        env.close()


# -- sampling ----------------------------------------------------------------------------------
def _clip_sampler(name, frames=(50, 80, 60), weights=(1.0, 1.0, 1.0), **params):
    p = REGISTRY.get("clip_sampler", name)
    return p.obj(p.make_params(params, "clip_sampler"), np.array(frames), np.array(weights), 50.0,
                 np.random.default_rng(0))


def test_uniform_and_manifest_weights():
    u = _clip_sampler("uniform")
    counts = np.bincount(u.sample(30000), minlength=3) / 30000
    np.testing.assert_allclose(counts, 1 / 3, atol=0.015)
    w = _clip_sampler("weights", weights=(3.0, 1.0, 0.5))
    np.testing.assert_allclose(w.probabilities(), np.array([3.0, 1.0, 0.5]) / 4.5)
    counts = np.bincount(w.sample(30000), minlength=3) / 30000
    np.testing.assert_allclose(counts, np.array([3.0, 1.0, 0.5]) / 4.5, atol=0.015)


def test_failure_adaptive_follows_a_synthetic_failure_pattern():
    s = _clip_sampler("failure_adaptive", decay=0.82, floor=1.0, ceiling=20.0)
    # one round: clip 0 fails, clip 1 succeeds, clip 2 ends nothing; ratios 1/0.82 : 0.82 : 1, mean 1
    s.episodes_ended(np.array([0, 1]), np.array([True, False]), np.zeros(2))
    raw = np.array([1 / 0.82, 0.82, 1.0])
    np.testing.assert_allclose(s.weights, raw / raw.mean())
    # clip 0 always fails, clip 1 never, clip 2 half the time
    for _ in range(5):
        s.episodes_ended(np.array([0, 1, 2, 2]), np.array([True, False, True, False]), np.zeros(4))
    p = s.probabilities()
    assert p[0] > p[2] > p[1] and s.weights[1] == pytest.approx(1 / 3)  # the floor, 1/K of the mean weight
    np.testing.assert_allclose(s.failure_rate(), [1.0, 0.0, 0.5])
    # many clips, one that keeps failing: it stops at the ceiling (20 x the mean weight)
    many = _clip_sampler("failure_adaptive", frames=[100] * 50, weights=[1.0] * 50, ceiling=20.0)
    for _ in range(2000):
        many.episodes_ended(np.array([0]), np.array([True]), np.zeros(1))
    assert many.weights[0] == pytest.approx(20.0) and np.allclose(many.weights[1:], many.weights[1])
    # drawn from its own probabilities, a clip's weight follows its failure share, not its draws
    pattern = _clip_sampler("failure_adaptive", frames=[100] * 6, weights=[1.0] * 6)
    rng, share = np.random.default_rng(1), np.array([1.0, 0.5, 0.5, 0.5, 0.5, 0.2])
    for _ in range(3000):
        c = pattern.sample(8)
        pattern.episodes_ended(c, rng.random(8) < share[c], np.zeros(8))
    p = pattern.probabilities()
    assert p.argmax() == 0 and p[0] > 0.5 and p[5] == pytest.approx(p.min())


def test_duration_adaptive_favours_clips_that_end_early():
    s = _clip_sampler("duration_adaptive", alpha=0.5, epsilon=0.0, uniform_ratio=0.0)
    np.testing.assert_allclose(s.probabilities(), 1 / 3)
    s.episodes_ended(np.array([0, 1, 1]), np.zeros(3, dtype=bool), np.array([0.2, 1.0, 1.0]))
    # clip 0: one EMA step to 0.8; clip 1: two steps towards 0 (1 → 0.25); clip 2 unseen stays 1
    np.testing.assert_allclose(s.untracked, [0.5 * 1 + 0.5 * 0.8, 0.25, 1.0])
    p = s.probabilities()
    assert p[2] > p[0] > p[1]


def test_frame_samplers_are_kept_per_clip_and_idle_steps_are_deferred_faithfully(lib_dir, robot):
    lib = load_library(lib_dir, robot)
    ref = Reference.build_library(robot, lib, 0.02)
    for name, params in (("beyondmimic_adaptive", {"alpha": 0.1, "bin_s": 0.2}),
                         ("low_kinetic_energy", {"alpha": 0.5, "history_every": 3})):
        choice = REGISTRY.named("sampler", {"name": name, **params}, "sampler")
        lazy = LibrarySampler(choice, None, ref, None, 50.0, np.random.default_rng(1))
        # the same per-clip samplers, updated every step the way one clip's sampler is
        eager = LibrarySampler(choice, None, ref, None, 50.0, np.random.default_rng(1))
        rng = np.random.default_rng(2)
        for step in range(40):
            frames = rng.integers(ref.clip_start[1], ref.clip_last[1] + 1, size=int(step % 5 == 0))
            lazy.update(frames)
            local = frames - ref.clip_start[1]
            for c, f in enumerate(eager.frames):
                f.update(local if c == 1 else np.zeros(0, dtype=int))
        snap_lazy, snap_eager = lazy.snapshot()["frame_samplers"], [f.snapshot() for f in eager.frames]
        for a, b in zip(snap_lazy, snap_eager):  # the same up to float rounding ((1 − α)^k against k products)
            assert a.keys() == b.keys()
            for k in a:
                if k == "history":
                    assert [h["step"] for h in a[k]] == [h["step"] for h in b[k]]
                    np.testing.assert_allclose([h["weights"] for h in a[k]], [h["weights"] for h in b[k]], rtol=1e-12)
                elif k != "sampler":
                    np.testing.assert_allclose(a[k], b[k], rtol=1e-12)
        fails = [np.asarray(s["failures"], dtype=float).sum() for s in snap_lazy]
        assert fails[1] > 0 and fails[0] == 0 and fails[2] == 0  # only clip 1 failed
        starts = lazy.sample(3000)
        assert np.all(ref.clip_of(starts) == ref.clip_of(starts))  # global frames, inside the store
        assert starts.max() < ref.num_frames


def test_one_clip_draws_exactly_what_the_frame_sampler_draws(default_motion, robot):
    ref = Reference.build(robot, default_motion, 0.02)
    choice = REGISTRY.named("sampler", {"name": "beyondmimic_adaptive"}, "sampler")
    lib = LibrarySampler(choice, None, ref, None, 50.0, np.random.default_rng(5))
    plain = choice.plugin.obj(choice.params, ref.num_frames, 50.0, np.random.default_rng(5), reference=ref)
    for _ in range(5):
        lib.update(np.array([100, 101]))
        plain.update(np.array([100, 101]))
        np.testing.assert_array_equal(lib.sample(64), plain.sample(64))
    np.testing.assert_allclose(lib.probabilities(), plain.probabilities())  # attributes reach the frame sampler


# -- a training run over three clips, evaluated per clip ---------------------------------------
def test_a_smoke_training_over_three_clips_evaluates_each(lib_dir, tmp_path):
    (lib_dir / "manifest.yaml").write_text(yaml.safe_dump({"clips": [
        {"path": "walk.npz", "weight": 2.0, "tags": ["Ground"]}, {"path": "sub/kick.npz", "tags": ["Jump"]},
        {"path": "punch.npz", "tags": ["Ground"]}]}))
    out = tmp_path / "run"
    res = run_kfa(["+experiment=ablation_beyondmimic", "compute=smoke", f"motion.path={lib_dir}",
                   "clip_sampler=failure_adaptive", "eval.recovery_trials=0", f"hydra.run.dir={out}"], cwd=tmp_path)
    assert res.returncode == 0, res.stderr[-3000:]
    assert "motion library" in res.stderr + res.stdout and "3 clips" in res.stderr + res.stdout
    m = json.loads((out / "metrics.json").read_text())
    assert m["clips"] == ["walk", "sub/kick", "punch"]
    assert set(m["per_clip"]) == {"walk", "sub/kick", "punch"}
    assert m["num_trials"] == 3 * 2 and {t["clip"] for t in m["trials"]} == set(m["clips"])
    assert m["per_clip"]["walk"]["clip_s"] == pytest.approx(59 * 0.02)
    assert m["successes"] == sum(c["successes"] for c in m["per_clip"].values())
    assert m["mean_tracked_s"] == pytest.approx(np.mean([t["tracked_s"] for t in m["trials"]]))
    lib = m["inputs"]["motion"]
    assert lib["library"] and [c["name"] for c in lib["clips"]] == m["clips"] and lib["clips"][0]["weight"] == 2.0
    assert all(len(c["sha256"]) == 64 for c in lib["clips"])
    snap = json.loads((out / "sampler.json").read_text())
    assert snap["sampler"] == "library" and snap["clip_sampler"] == "failure_adaptive" and len(snap["frame_samplers"]) == 3
    assert sum(snap["episodes"]) > 0 and (out / "sampler_weights.png").stat().st_size > 0
    assert "Per clip of rsl_ppo (3 clips" in (out / "eval_table.md").read_text()
    rows = [json.loads(line) for line in (out / "train" / "metrics.jsonl").read_text().splitlines()]
    assert any("ClipSampler/entropy" in r for r in rows) and any("Sampler/top_clip/entropy" in r for r in rows)

    # kfa.eval on that library policy: one named clip; then the tags of the run's library
    ev = subprocess.run([sys.executable, "-m", "kfa.eval", str(out), "eval.clips=[punch]", "--out", str(tmp_path / "e1")],
                        cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert ev.returncode == 0, ev.stderr[-2000:]
    m1 = json.loads((tmp_path / "e1" / "metrics.json").read_text())
    assert m1["clips"] == ["punch"] and m1["num_trials"] == 2
    bad = subprocess.run([sys.executable, "-m", "kfa.eval", str(out), "eval.clips=[nope]", "--out", str(tmp_path / "e2")],
                         cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert bad.returncode == 2 and "eval.clips: no clip named 'nope'" in bad.stderr
    assert not (tmp_path / "e2").exists()
    # policy.onnx takes the reference through obs; kfa.export bakes one clip in, holosoma's format
    from kfa.policies.holosoma_onnx import load_policy

    lib_file = load_policy(out / "policy.onnx")
    assert lib_file.is_library and [i.name for i in lib_file.session.get_inputs()] == ["obs"]
    meta = json.loads(lib_file.metadata["kfa_library"])
    assert meta["reference_input"] == "obs" and [c["name"] for c in meta["clips"]] == m["clips"]
    assert {"motion_command", "motion_anchor_pos_b", "motion_anchor_ori_b"} <= set(meta["reference_terms"])
    assert not {"joint_vel", "last_action", "base_ang_vel"} & set(meta["reference_terms"])
    with pytest.raises(Exception, match="has no baked reference"):
        lib_file.reference()
    exp = subprocess.run([sys.executable, "-m", "kfa.export", str(out), "--clip", "punch"], cwd=tmp_path,
                         capture_output=True, text=True, timeout=600)
    assert exp.returncode == 0, exp.stderr[-2000:]
    baked = load_policy(out / "policy_punch.onnx")
    assert not baked.is_library and baked.reference().num_frames == 50
    again = subprocess.run([sys.executable, "-m", "kfa.export", str(out), "--clip", "punch"], cwd=tmp_path,
                           capture_output=True, text=True, timeout=600)
    assert again.returncode == 2 and "exists" in again.stderr
    unknown = subprocess.run([sys.executable, "-m", "kfa.export", str(out), "--clip", "nope"], cwd=tmp_path,
                             capture_output=True, text=True, timeout=600)
    assert unknown.returncode == 2 and "--clip: no clip named 'nope'" in unknown.stderr
    ev2 = subprocess.run([sys.executable, "-m", "kfa.eval", str(out / "policy_punch.onnx"), "eval.num_trials=2",
                          "eval.recovery_trials=0", "--out", str(tmp_path / "e3")], cwd=tmp_path, capture_output=True,
                         text=True, timeout=600)
    assert ev2.returncode == 0, ev2.stderr[-2000:]
    m3 = json.loads((tmp_path / "e3" / "metrics.json").read_text())
    assert [t["tracked_s"] for t in m3["trials"]] == [t["tracked_s"] for t in m1["trials"]]
    assert m3["e_mpboe"] == pytest.approx(m1["e_mpboe"], rel=1e-5)  # float32 ONNX against the torch policy
    cmp = subprocess.run([sys.executable, "-m", "kfa.compare", str(out), "--per-clip", "--out", str(tmp_path / "cmp")],
                         cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert cmp.returncode == 0, cmp.stderr
    assert "## Per clip" in cmp.stdout and "| sub/kick |" in cmp.stdout


def test_a_single_clip_policy_is_scored_on_a_library(lib_dir, tmp_path):
    out = tmp_path / "one"
    res = run_kfa(["+experiment=ablation_beyondmimic", "compute=smoke", "eval.recovery_trials=0",
                   f"hydra.run.dir={out}"], cwd=tmp_path)
    assert res.returncode == 0, res.stderr[-2000:]
    single = json.loads((out / "metrics.json").read_text())
    assert "per_clip" not in single
    ev = subprocess.run([sys.executable, "-m", "kfa.eval", str(out), f"motion.path={lib_dir}", "eval.clips=2",
                         "--out", str(tmp_path / "e")], cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert ev.returncode == 0, ev.stderr[-2000:]
    m = json.loads((tmp_path / "e" / "metrics.json").read_text())
    assert len(m["clips"]) == 2 and set(m["clips"]) <= {"walk", "sub/kick", "punch"}
    refused = subprocess.run([sys.executable, "-m", "kfa.export", str(out), "--clip", "walk"], cwd=tmp_path,
                             capture_output=True, text=True, timeout=600)
    assert refused.returncode == 2 and "trained on one clip" in refused.stderr


@pytest.mark.parametrize("override, expected", [
    ("eval.clips=5", "eval.clips: 5 clips asked"),
    ("eval.clips=0", "eval.clips: expected all, a number >= 1"),
    ("motion.tags=[Crawl]", "motion.tags: no clip"),
])
def test_bad_library_options_are_one_line_and_leave_nothing(lib_dir, tmp_path, override, expected):
    (lib_dir / "manifest.yaml").write_text(yaml.safe_dump([{"path": "walk.npz", "tags": ["Ground"]}, "punch.npz"]))
    out = tmp_path / "run"
    res = run_kfa(["+experiment=ablation_beyondmimic", "compute=smoke", f"motion.path={lib_dir}", override,
                   f"hydra.run.dir={out}"], cwd=tmp_path)
    assert res.returncode != 0 and expected in res.stderr
    assert not out.exists()


# -- the data tool and the benchmark -----------------------------------------------------------
def test_process_writes_a_library_and_its_manifest(lib_dir, tmp_path, robot):
    out = tmp_path / "processed"
    res = subprocess.run([sys.executable, "-m", "kfa.data", "process", str(lib_dir), str(out), "--manifest", "-q",
                          "--jobs", "1"], cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr[-2000:]
    doc = yaml.safe_load((out / "manifest.yaml").read_text())
    assert sorted(c["name"] for c in doc["clips"]) == ["punch", "sub/kick", "walk"]
    assert all(c["tags"] in (["Ground"], ["Jump"]) for c in doc["clips"])
    lib = load_library(out, robot, tags=["Ground", "Jump"])
    assert lib.num_clips == 3 and all(t for t in lib.tags)


def test_the_throughput_benchmark_prints_the_library_ratio():
    res = subprocess.run([sys.executable, str(REPO / "benchmarks" / "env_throughput.py"), "--library", "5",
                          "--envs", "4", "--steps", "25", "--repeats", "1", "--threads", "1"],
                         cwd=REPO, capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr[-2000:]
    row = res.stdout.strip().splitlines()[-1].split()
    assert row[0] == "4" and float(row[3]) > 0  # envs, one clip, library, ratio, raw
    assert float(row[3]) == pytest.approx(float(row[2]) / float(row[1]), rel=0.01)


def test_load_motion_of_a_single_file_is_unchanged(robot):
    lib = load_library(DEFAULT, robot)
    m = load_motion(DEFAULT, robot)
    assert lib.is_single and np.array_equal(lib.clips[0].joint_pos, m.joint_pos)
