"""bugnav.geometry.jit: numba when it is there, plain Python when it is not."""

from __future__ import annotations

import subprocess
import sys

from bugnav.geometry import jit


def test_the_decorators_compile_with_numba():
    assert jit.HAVE_NUMBA  # a dependency of the package

    @jit.jit
    def add(a, b):
        return a + b

    assert add(2, 3) == 5 and hasattr(add, "py_func")  # a numba dispatcher


def test_without_numba_the_functions_stay_python():
    code = ("import sys; sys.modules['numba'] = None\n"
            "from bugnav.geometry import jit\n"
            "f = jit.jit(lambda a: a + 1)\n"
            "print(jit.HAVE_NUMBA, f(1), jit.prange is range, hasattr(f, 'py_func'))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.split() == ["False", "2", "True", "False"]


# numba's cache locators limited to the two that need no package folder, and the user's cache folder
# unwritable even by root (under /proc): a read-only install run by a user without a writable home
_NO_CACHE = {"NUMBA_CACHE_LOCATOR_CLASSES": "UserProvidedCacheLocator,UserWideCacheLocator",
             "XDG_CACHE_HOME": "/proc/nonexistent/cache", "HOME": "/proc/nonexistent", "BUGNAV_QUIET": ""}
_PROBE = ("import bugnav\n"
          "from bugnav.geometry import jit\n"
          "from bugnav.world.arrays import SceneArrays\n"
          "sc = bugnav.Scene((0, 0), (10, 0), [[(4, -1), (6, -1), (6, 1), (4, 1)]])\n"
          "a = SceneArrays.of(sc)\n"  # one small kernel (_extent_pass), compiled or loaded
          "print(jit.FALLBACK_CACHE_DIR, a.scale)\n")


def _probe(tmp_path, **extra):
    import os

    env = {**os.environ, **_NO_CACHE, "TMPDIR": str(tmp_path), **extra}
    env.pop("NUMBA_CACHE_DIR", None)
    return subprocess.run([sys.executable, "-c", _PROBE], capture_output=True, text=True, env=env, timeout=300)


def test_without_a_cache_folder_for_numba_bugnav_gives_it_a_private_one(tmp_path):
    import os

    first = _probe(tmp_path)
    assert first.returncode == 0, first.stderr[-2000:]  # was: RuntimeError: cannot cache function ...
    folder, scale = first.stdout.split()
    assert folder == str(tmp_path / f"bugnav-numba-{os.getuid()}") and float(scale) > 1.0
    assert os.stat(folder).st_mode & 0o777 == 0o700
    assert any(name.endswith(".nbi") for _, _, names in os.walk(folder) for name in names)
    again = _probe(tmp_path)  # the next process loads the kernel from there: no compile notice
    assert again.returncode == 0 and again.stdout.split()[0] == folder
    assert "compiling" not in again.stderr, again.stderr


def test_a_shared_cache_folder_that_others_can_write_is_not_used(tmp_path):
    import os

    planted = tmp_path / f"bugnav-numba-{os.getuid()}"
    planted.mkdir(mode=0o777)
    os.chmod(planted, 0o777)  # anyone could put a kernel there: never load from it
    res = _probe(tmp_path)
    assert res.returncode == 0, res.stderr[-2000:]
    folder = res.stdout.split()[0]
    assert folder != str(planted) and folder.startswith(str(tmp_path / "bugnav-numba-"))
    assert os.stat(folder).st_mode & 0o777 == 0o700 and not os.listdir(planted)


def test_where_numba_has_a_cache_folder_bugnav_leaves_it_alone():
    assert jit.FALLBACK_CACHE_DIR is None and jit.ensure_cache_dir() is None


def test_a_link_in_place_of_the_cache_folder_is_not_followed(tmp_path):
    import os

    target = tmp_path / "elsewhere"
    target.mkdir(mode=0o700)
    (tmp_path / f"bugnav-numba-{os.getuid()}").symlink_to(target)  # a private folder, but through a link
    res = _probe(tmp_path)
    assert res.returncode == 0, res.stderr[-2000:]
    folder = res.stdout.split()[0]
    assert not os.path.islink(folder) and folder.startswith(str(tmp_path / "bugnav-numba-"))
    assert not os.listdir(target)
