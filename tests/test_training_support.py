"""Shared training helpers: keeping a resumed checkpoint."""

from kfa.training_support import keep_checkpoint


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

    from kfa.log_writers import JsonlLogWriter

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
