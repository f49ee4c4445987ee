"""bugnav.io.files: user paths are opened only when they are regular files, within the size limit
(the hostile cases through every reader and the CLI: tests/test_hostile_input.py)."""

from __future__ import annotations

import os

import pytest

from bugnav.errors import SceneError
from bugnav.io.files import open_regular, read_regular


def test_a_regular_file_is_read(tmp_path):
    p = tmp_path / "a.yaml"
    p.write_bytes(b"start: [0, 0]\n")
    assert read_regular(p, "scene file") == b"start: [0, 0]\n"
    with open_regular(p, "scene file") as f:
        assert f.read(5) == b"start"


def test_fifo_directory_missing_and_too_big_are_one_line_each(tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    with pytest.raises(SceneError, match=r"pipe: is a FIFO|pipe: is a named pipe|not a regular file"):
        read_regular(fifo, "scene file")  # at once: the open does not block
    with pytest.raises(SceneError, match="is a directory"):
        read_regular(tmp_path, "scene file")
    with pytest.raises(SceneError, match="no such file"):
        read_regular(tmp_path / "none.yaml", "scene file")
    big = tmp_path / "big.yaml"
    big.write_bytes(b"x" * 2000)
    with pytest.raises(SceneError, match=r"larger than the limit of 1000 bytes; raise it") as e:
        read_regular(big, "scene file", max_bytes=1000, limit_hint="raise it")
    assert "\n" not in str(e.value)


def test_a_nul_in_the_path_is_one_line_naming_it():
    """os.open raises a bare ValueError ('embedded null byte'), which named neither file nor reason."""
    with pytest.raises(SceneError, match=r"^'a\\x00b.map': a path cannot contain a NUL character$"):
        read_regular("a\0b.map", "MovingAI file")
