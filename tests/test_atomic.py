"""Outputs are written whole or not at all."""

import pytest

from tnapf_sim.atomic import write_files
from tnapf_sim.errors import TnapfError


def test_a_failure_half_way_leaves_neither_new_files_nor_temporaries(tmp_path):
    (tmp_path / "keep.txt").write_text("earlier")
    blocker = tmp_path / "file"
    blocker.write_text("x")
    files = {tmp_path / "a.txt": "one", tmp_path / "keep.txt": "new", blocker / "b.txt": "two"}
    with pytest.raises(TnapfError, match="cannot write"):
        write_files(files)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file", "keep.txt"]
    assert (tmp_path / "keep.txt").read_text() == "earlier"


def test_all_files_land_with_ordinary_permissions(tmp_path):
    write_files({tmp_path / "x" / "a.bin": b"\x00\x01", tmp_path / "b.txt": "text"})
    assert (tmp_path / "x" / "a.bin").read_bytes() == b"\x00\x01" and (
        tmp_path / "b.txt"
    ).read_text() == "text"
    assert (tmp_path / "b.txt").stat().st_mode & 0o644 == 0o644
    assert not [p for p in tmp_path.rglob("*.tmp")]
