"""Shared training helpers: keeping a resumed checkpoint."""

from kfa.training.checkpoints import keep_checkpoint


def test_keep_checkpoint_copies_once_and_tolerates_its_own_folder(tmp_path):
    src = tmp_path / "old" / "train"
    src.mkdir(parents=True)
    ckpt = src / "model_7.pt"
    ckpt.write_bytes(b"weights")
    keep_checkpoint(ckpt, src)  # resuming from the run's own folder: nothing to copy, no SameFileError
    assert ckpt.read_bytes() == b"weights"
    new = tmp_path / "new" / "train"
    new.mkdir(parents=True)
    keep_checkpoint(ckpt, new)
    assert (new / "model_7.pt").read_bytes() == b"weights"


def test_a_logged_iteration_is_on_disk_before_the_next_one_starts(tmp_path):
    """kfa's loops call flush_row once an iteration is logged, so a kill loses no row."""
    import json

    from kfa.training.log_writers import JsonlLogWriter

    w = JsonlLogWriter(str(tmp_path))
    w.add_scalar("a", 1.0, 0)
    w.add_scalar("b", 2.0, 0)
    assert not (tmp_path / "metrics.jsonl").exists()  # a row in progress
    w.flush_row()
    rows = [json.loads(x) for x in (tmp_path / "metrics.jsonl").read_text().splitlines()]
    assert [(r["iteration"], r["a"], r["b"]) for r in rows] == [(0, 1.0, 2.0)]
    w.flush_row()  # nothing new: no empty row
    w.add_scalar("a", 3.0, 1)
    w.stop()
    assert [json.loads(x)["iteration"] for x in (tmp_path / "metrics.jsonl").read_text().splitlines()] == [0, 1]


def test_training_curves_before_any_episode_ended_keep_integer_ticks_and_say_so():
    """FastSAC's first rows (compute=smoke) log losses but no episode yet."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    from kfa.training.curves import training_figure

    rows = [{"iteration": it, "Perf/total_env_steps": 8.0 * it} for it in (5, 10, 15, 20)]
    fig = training_figure(rows, "fast_sac")
    FigureCanvasAgg(fig).draw()
    panels = [ax for ax in fig.axes if ax.get_xlabel() == "iteration"]
    assert len(panels) == 4
    for ax in panels:
        lo, hi = ax.get_xlim()
        ticks = [t for t in ax.get_xticks() if lo <= t <= hi]
        assert (lo, hi) == (5, 20) and ticks and all(float(t).is_integer() for t in ticks), ticks
        assert [t.get_text() for t in ax.texts] == ["no episode has ended yet"]


def test_training_curves_have_integer_ticks_a_legend_beside_them_and_a_colour_per_term(tmp_path):
    """train/metrics.jsonl of a real run (+experiment=kfa compute=smoke algo.max_iterations=5: 18 reward terms)."""
    from pathlib import Path

    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.colors import to_hex

    from kfa.training.curves import LEGEND_FONTSIZE, plot_training, read_metrics, training_figure

    data = Path(__file__).parent / "data" / "kfa_smoke_train_metrics.jsonl"
    rows = read_metrics(data)
    rewards = sorted({k for r in rows for k in r if k.startswith("Episode_Reward/")})
    assert len(rows) == 5 and len(rewards) >= 14
    fig = training_figure(rows, "kfa: rsl_ppo training")
    canvas = FigureCanvasAgg(fig)
    canvas.draw()  # lays the figure out
    plotted = [ax for ax in fig.axes if ax.lines]
    assert len(plotted) == 4
    for ax in plotted:
        lo, hi = ax.get_xlim()
        ticks = [t for t in ax.get_xticks() if lo <= t <= hi]
        assert ticks == [0, 1, 2, 3, 4], ax.get_ylabel()
    reward_ax = next(ax for ax in plotted if ax.get_ylabel().startswith("reward term"))
    colours = [to_hex(line.get_color()) for line in reward_ax.lines]
    assert len(colours) == len(rewards) and len(set(colours)) == len(colours)
    legends = [ax.get_legend() for ax in fig.axes if ax.get_legend() is not None]
    labels = [t.get_text() for lg in legends for t in lg.get_texts()]
    assert set(labels) >= {k.split("/", 1)[1] for k in rewards}
    renderer = canvas.get_renderer()
    for lg in legends:
        box = lg.get_window_extent(renderer)
        assert all(t.get_fontsize() >= LEGEND_FONTSIZE >= 8 for t in lg.get_texts())
        assert fig.bbox.contains(box.x0, box.y0) and fig.bbox.contains(box.x1, box.y1)  # inside the figure
        assert not any(box.overlaps(ax.get_window_extent(renderer)) for ax in plotted)  # over no curve
    assert plot_training(data, tmp_path / "train_curves.png", "kfa")
    assert (tmp_path / "train_curves.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_training_curves_split_episode_length_and_step_share_by_kind():
    from kfa.training.curves import training_figure

    rows = [{"iteration": it, "Episode/length_s": 1.0 + it, "Episode/length_s/tracking": 0.4 + it,
             "Episode/length_s/recovery": 2.0 + it, "Episode/step_share/tracking": 0.1 * it,
             "Episode/step_share/recovery": 1 - 0.1 * it} for it in range(4)]
    fig = training_figure(rows, "kfa")
    by_label = {ax.get_ylabel(): ax for ax in fig.axes}
    length, share = by_label["episode length (s)"], by_label["share of env-steps"]
    assert [line.get_label() for line in length.lines] == ["all", "tracking episodes", "recovery episodes"]
    assert list(length.lines[1].get_ydata()) == [0.4, 1.4, 2.4, 3.4]
    assert [line.get_label() for line in share.lines] == ["tracking episodes", "recovery episodes"]
    assert share.get_ylim() == (0.0, 1.0) and share.get_legend() is not None


def test_resume_compares_the_motion_by_content_not_by_path(tmp_path):
    """The same clip under another path (a moved run folder or checkout) is no env change; another
    clip is, and so is a record whose file is gone. Records from before the digest compare by the
    content their path names now."""
    import shutil

    from conftest import REPO, compose

    from kfa.training.checkpoints import MOTION_DIGEST, env_config_changes, env_config_record

    default = REPO / "kfa" / "assets" / "motions" / "default_horse_punch_single_leg.npz"
    here, moved = tmp_path / "here" / "clip.npz", tmp_path / "moved" / "clip.npz"
    for p in (here, moved):
        p.parent.mkdir()
        shutil.copy(default, p)
    base = ["+experiment=ablation_beyondmimic", "compute=smoke"]
    saved = env_config_record(compose([*base, f"motion.path={here}"]))
    assert saved[MOTION_DIGEST] is not None
    assert env_config_changes(saved, compose([*base, f"motion.path={moved}"])) == []
    assert env_config_changes(saved, compose(base)) == []  # path null: the shipped default, the same bytes
    other = tmp_path / "other.npz"
    other.write_bytes(default.read_bytes() + b"\0")  # other bytes
    assert env_config_changes(saved, compose([*base, f"motion.path={other}"])) == ["motion"]
    old = {k: v for k, v in saved.items() if k != MOTION_DIGEST}  # a record written before the digest
    assert env_config_changes(old, compose([*base, f"motion.path={moved}"])) == []
    here.unlink()
    assert env_config_changes(old, compose([*base, f"motion.path={moved}"])) == ["motion"]
    assert env_config_changes(saved, compose([*base, "reward.terms.action_rate.weight=-0.5"])) == ["reward"]


def test_a_library_digest_follows_its_clips_not_its_folder(tmp_path):
    import shutil

    from conftest import REPO

    from kfa.motion.library import motion_digest

    default = REPO / "kfa" / "assets" / "motions" / "default_horse_punch_single_leg.npz"
    a, b = tmp_path / "a", tmp_path / "b"
    for d in (a, b):
        (d / "sub").mkdir(parents=True)
        shutil.copy(default, d / "sub" / "one.npz")
    assert motion_digest(a) == motion_digest(b) is not None
    shutil.copy(default, b / "two.npz")
    assert motion_digest(a) != motion_digest(b)
    (b / "manifest.yaml").write_text("clips:\n  - {path: sub/one.npz, weight: 2}\n  - missing.npz\n")
    assert motion_digest(b) is None and motion_digest(b / "manifest.yaml") is None
    assert motion_digest(tmp_path / "nowhere.npz") is None
