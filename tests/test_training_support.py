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
