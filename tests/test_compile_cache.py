"""numba's cache folder follows the sources (sphkit.compile_cache): an edit of any module,
not only of the compiled function's own file, gives a new folder."""
from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import numba

import sphkit
from sphkit import compile_cache

ROOT = Path(__file__).resolve().parents[1]


def _tree(tmp_path):
    (tmp_path / "pkg" / "sub").mkdir(parents=True)
    (tmp_path / "pkg" / "a.py").write_text("x = 1\n")
    (tmp_path / "pkg" / "sub" / "b.py").write_text("y = 2\n")
    return tmp_path / "pkg"


def test_the_digest_changes_with_any_source_file(tmp_path):
    root = _tree(tmp_path)
    first = compile_cache.source_digest(root)
    assert compile_cache.source_digest(root) == first
    (root / "sub" / "b.py").write_text("y = 3\n")            # a callee's file
    second = compile_cache.source_digest(root)
    assert second != first
    (root / "sub" / "c.py").write_text("")                   # a new module
    assert compile_cache.source_digest(root) not in (first, second)
    (root / "notes.txt").write_text("not a source")          # not a .py file
    third = compile_cache.source_digest(root)
    (root / "notes.txt").write_text("changed")
    assert compile_cache.source_digest(root) == third


def test_the_digest_tells_a_moved_body_from_its_old_place(tmp_path):
    root = _tree(tmp_path)
    (root / "sub" / "b.py").write_text("")
    (root / "a.py").write_text("x = 1\ny = 2\n")
    moved = compile_cache.source_digest(root)
    (root / "a.py").write_text("x = 1\n")
    (root / "sub" / "b.py").write_text("y = 2\n")
    assert compile_cache.source_digest(root) != moved


def test_numba_caches_in_this_versions_folder():
    folder = Path(numba.core.config.CACHE_DIR)
    assert folder.name == f"sphkit-{sphkit.__version__}-{compile_cache.source_digest()}"
    assert folder.is_dir()


def test_numba_cache_dir_is_the_base_when_set(tmp_path):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path),
               PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))
    out = subprocess.run([sys.executable, "-c", "import sphkit, numba; print(numba.core.config.CACHE_DIR)"],
                         env=env, capture_output=True, text=True, check=True)
    folder = Path(out.stdout.strip())
    assert folder.parent == tmp_path
    assert folder.name.startswith("sphkit-") and folder.is_dir()


def test_only_stale_folders_of_other_versions_are_pruned(tmp_path):
    keep = tmp_path / "sphkit-0.1.0-aaaaaaaaaaaa"
    old = tmp_path / "sphkit-0.1.0-bbbbbbbbbbbb"
    recent = tmp_path / "sphkit-0.1.0-cccccccccccc"
    other = tmp_path / "someone-else"
    for d in (keep, old, recent, other):
        d.mkdir()
    past = time.time() - (compile_cache.STALE_DAYS + 1) * 86400
    for d in (keep, old, other):
        os.utime(d, (past, past))
    compile_cache._prune(tmp_path, keep)
    assert keep.exists() and recent.exists() and other.exists()
    assert not old.exists()


def test_the_folder_survives_numba_rereading_its_environment():
    """numba reloads its configuration from os.environ whenever that changed; a fused
    module compiled after such a reload must still cache in this version's folder."""
    from numba.core import config
    ours = config.CACHE_DIR
    os.environ["SPHKIT_TEST_ENV_CHANGE"] = str(time.time())
    try:
        config.reload_config()
        assert config.CACHE_DIR == ours
    finally:
        del os.environ["SPHKIT_TEST_ENV_CHANGE"]
        config.reload_config()


def test_a_child_process_uses_the_parents_folder():
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))
    out = subprocess.run([sys.executable, "-c", "import sphkit, numba; print(numba.core.config.CACHE_DIR)"],
                         env=env, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == numba.core.config.CACHE_DIR
