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


@pytest.mark.skipif(not hasattr(os, "symlink"), reason="no symbolic links")
def test_missing_reason_tells_a_loop_a_broken_link_and_a_missing_file_apart(tmp_path):
    from bugnav.io.files import missing_reason

    a, b = tmp_path / "a", tmp_path / "b"
    os.symlink(b, a)
    os.symlink(a, b)
    os.symlink(tmp_path / "nothing", tmp_path / "dangling")
    (tmp_path / "file").write_text("x")
    (tmp_path / "dir").mkdir()
    assert missing_reason(a) == "cannot be resolved: symlink loop"
    assert missing_reason(a / "inside.yaml") == "cannot be resolved: symlink loop"  # a path through a loop
    assert missing_reason(tmp_path / "dangling") == \
        f"is a broken symbolic link (to '{tmp_path / 'nothing'}', which does not exist)"
    assert missing_reason(tmp_path / "absent") == "does not exist"
    assert missing_reason(tmp_path / "file" / "x") == "cannot be reached: a part of it is a file, not a folder"
    assert missing_reason("a\0b") == "cannot be reached: a path cannot contain a NUL character"
    assert missing_reason(tmp_path / ("x" * 5000)) == "cannot be reached: name too long"
    assert missing_reason(tmp_path / "file") is None and missing_reason(tmp_path / "dir") is None
    for p, why in ((a, "cannot be resolved: symlink loop"), (tmp_path / "absent", "no such file"),
                   (tmp_path / "dangling", "is a broken symbolic link")):
        with pytest.raises(SceneError) as e:
            open_regular(p, "scene file")
        assert str(e.value).startswith(f"{p}: {why}")
