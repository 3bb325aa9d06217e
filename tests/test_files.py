"""kfa.files: an output is whole or absent, never half-written."""

from __future__ import annotations

import json

import pytest

from kfa.files import atomic_output, atomic_write, file_sha256, write_json


def test_atomic_output_renames_the_written_file_into_place(tmp_path):
    path = tmp_path / "new" / "dir" / "table.md"
    with atomic_output(path) as tmp:
        assert tmp.parent == path.parent and tmp != path and not path.exists()
        tmp.write_text("| a |\n")
    assert path.read_text() == "| a |\n"
    assert sorted(p.name for p in path.parent.iterdir()) == ["table.md"]  # no temporary file left


@pytest.mark.parametrize("write", ["context", "callable"])
def test_a_failed_write_keeps_the_old_file_and_leaves_no_temporary_file(tmp_path, write):
    path = tmp_path / "metrics.json"
    path.write_text("old")

    def half(tmp):
        tmp.write_text("half")
        raise RuntimeError("disk full")

    with pytest.raises(RuntimeError, match="disk full"):
        if write == "context":
            with atomic_output(path) as tmp:
                half(tmp)
        else:
            atomic_write(path, half)
    assert path.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["metrics.json"]


def test_write_json_and_file_sha256(tmp_path):
    path = tmp_path / "a.json"
    write_json(path, {"x": [1, 2]})
    assert json.loads(path.read_text()) == {"x": [1, 2]} and path.read_text().endswith("\n")
    other = tmp_path / "b.json"
    write_json(other, {"x": [1, 2]})
    assert file_sha256(path) == file_sha256(other)
    write_json(other, {"x": [1, 3]})
    assert file_sha256(path) != file_sha256(other)
