"""Where numba keeps sphkit's compiled machine code: one folder per version of the sources.

Numba's on-disk cache (``cache=True``) checks only the source file of the function it
compiled. A cached function keeps the code of every function it calls compiled into it,
so after an edit of a callee in another file (a kernel called by a generated stage, a
wall-geometry helper called by the wall integrals) numba would load the old machine code
without a word. sphkit therefore points numba's cache at a folder named by a digest of all
of its Python sources,

    <base>/sphkit-<version>-<sha256 of sphkit/**/*.py, 12 hex digits>

with ``<base>`` = ``$NUMBA_CACHE_DIR`` if set, else ``$SPHKIT_CACHE_DIR/numba`` (default
``~/.cache/sphkit/numba``); ``$NUMBA_CACHE_DIR`` is then set to that folder (numba
re-reads its settings from the environment, and child processes inherit it). Any change of the sources starts an empty folder (one cold
start); folders of other versions unused for :data:`STALE_DAYS` days are removed. Hashing
the ~150 files takes about 20 ms at import.
"""
from __future__ import annotations

import hashlib
import os
import shutil
import time
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent
STALE_DAYS = 30


def source_digest(root: Path = PACKAGE) -> str:
    """12 hex digits of the SHA-256 of every ``*.py`` under ``root`` (paths and bytes)."""
    h = hashlib.sha256()
    for p in sorted(root.rglob("*.py")):
        h.update(p.relative_to(root).as_posix().encode())
        h.update(b"\0")
        h.update(p.read_bytes())
    return h.hexdigest()[:12]


def cache_base() -> Path:
    """The folder that holds one numba cache folder per source version."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return Path(os.environ["NUMBA_CACHE_DIR"])
    return Path(os.environ.get("SPHKIT_CACHE_DIR", Path.home() / ".cache" / "sphkit")) / "numba"


def _prune(base: Path, keep: Path) -> None:
    """Remove the other versions' folders not touched for STALE_DAYS days."""
    limit = time.time() - STALE_DAYS * 86400
    try:
        for d in base.glob("sphkit-*"):
            if d != keep and d.is_dir() and d.stat().st_mtime < limit:
                shutil.rmtree(d, ignore_errors=True)
    except OSError:
        pass


def configure(version: str) -> Path:
    """Point numba's cache at this source version's folder (before any sphkit function is
    decorated: numba picks a function's cache folder when it is decorated)."""
    from numba.core import config

    name = f"sphkit-{version}-{source_digest()}"
    inherited = os.environ.get("NUMBA_CACHE_DIR", "")
    if inherited and Path(inherited).name == name:       # set by a parent sphkit process
        base, folder = Path(inherited).parent, Path(inherited)
    else:
        base = cache_base()
        folder = base / name
    try:
        fresh = not folder.exists()
        folder.mkdir(parents=True, exist_ok=True)
        os.utime(folder)                   # marks the version as in use (see _prune)
    except OSError:
        return folder                      # unwritable: numba falls back to its own places
    if fresh:
        _prune(base, folder)
    # numba re-reads its configuration from the environment whenever the environment has
    # changed, so the folder goes there too (and child processes inherit it)
    os.environ["NUMBA_CACHE_DIR"] = str(folder)
    config.CACHE_DIR = str(folder)
    return folder
