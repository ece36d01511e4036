"""Where a scene comes from: a built-in name or a file, its TOML text, ``--set`` overrides.

Every way a file can be unreadable is a :class:`SceneError` naming it: no such file, a
directory, not a regular file, unreadable, larger than ``MAX_BYTES``, not UTF-8 (the
TOML standard's encoding; a UTF-8 byte-order mark is accepted), not valid TOML, or nested
deeper than ``MAX_DEPTH`` tables/lists (a scene needs five).
"""
from __future__ import annotations

import copy
import tomllib
from importlib import resources
from pathlib import Path

from .errors import SceneError, short

MAX_BYTES = 16 * 2**20       # a scene file is a few kB; particle and mesh files are separate
MAX_DEPTH = 32               # nesting of tables and lists


def data_dir() -> Path:
    """Built-in data: ``sphkit/data`` in an installed wheel, ``data/`` in a checkout."""
    installed = resources.files("sphkit") / "data"
    if installed.is_dir():
        return Path(str(installed))
    return Path(__file__).resolve().parents[2] / "data"


def builtin_scenes() -> dict[str, Path]:
    return {p.stem: p for p in sorted((data_dir() / "scenes").glob("*.toml"))}


def _exists(p: Path) -> bool:
    try:
        return p.exists()
    except (OSError, ValueError):          # name too long, embedded NUL byte
        return False


def _is_dir(p: Path) -> bool:
    try:
        return p.is_dir()
    except (OSError, ValueError):
        return False


def resolve_scene(name_or_path: str) -> Path:
    """The scene file a name or path means: an existing file (or any ``.toml`` path), else
    the built-in scene of that name. A directory named like a built-in scene (the default
    output folder of ``sphkit simulate NAME`` is ``runs/NAME``) means the built-in one."""
    p = Path(name_or_path)
    if name_or_path in builtin_scenes() and _is_dir(p):
        return builtin_scenes()[name_or_path]
    if p.suffix == ".toml" or _exists(p):
        if not _exists(p):
            raise SceneError(f"{_plain(str(p))}: no such scene file")
        return p
    scenes = builtin_scenes()
    if name_or_path not in scenes:
        raise SceneError(f"{_plain(name_or_path)}: not a file and not a built-in scene "
                         f"(built-ins: {', '.join(scenes)})")
    return scenes[name_or_path]


def read_scene_file(path: Path) -> dict:
    """The table of a TOML scene file, or a SceneError saying why it cannot be read."""
    if path.is_dir():
        raise SceneError(f"{path}: is a directory, not a scene file (give a .toml file)")
    if not path.is_file():
        raise SceneError(f"{path}: not a regular file (give a .toml file)")
    try:
        with open(path, "rb") as f:
            data = f.read(MAX_BYTES + 1)
    except OSError as exc:
        raise SceneError(f"{path}: cannot read the scene file: {exc.strerror or exc}") from None
    if len(data) > MAX_BYTES:
        raise SceneError(f"{path}: larger than {MAX_BYTES // 2**20} MiB: not a scene file")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        raise SceneError(f"{path}: line {line}: not UTF-8 text (byte 0x{data[exc.start]:02x} at "
                         f"offset {exc.start}); scene files are TOML, which is UTF-8") from None
    return parse_toml(text.removeprefix("\ufeff"), str(path))


def parse_toml(text: str, where: str) -> dict:
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SceneError(f"{where}: not valid TOML: {exc}") from None
    except RecursionError:
        raise SceneError(f"{where}: not a scene: tables or lists nested too deeply to read") from None
    check_depth(raw, where)
    return raw


def check_depth(raw, where: str, limit: int = MAX_DEPTH):
    """A SceneError naming the first key nested deeper than ``limit`` levels."""
    stack = [(raw, "", 0)]
    while stack:
        node, path, depth = stack.pop()
        if depth > limit:
            raise SceneError(f"{where}: {path.split('.')[0].split('[')[0] or '<top>'}: expected "
                             f"at most {limit} nested tables or lists, got more (from {short(path, 80)})")
        if isinstance(node, dict):
            stack += [(v, f"{path}.{k}" if path else str(k), depth + 1) for k, v in node.items()]
        elif isinstance(node, list):
            stack += [(v, f"{path}[{i}]", depth + 1) for i, v in enumerate(node)]


# ---- --set overrides ---------------------------------------------------------------------
def _plain(text) -> str:
    """A --set key or item as typed, unless it is long or unprintable (then shortened)."""
    return text if isinstance(text, str) and len(text) <= 80 and text.isprintable() else short(text, 80)


def _parse_value(text: str, where: str, key: str):
    try:
        table = tomllib.loads(f"v = {text}")
    except tomllib.TOMLDecodeError:
        if "\n" in text or "\r" in text:
            raise SceneError(f"{where}: --set {_plain(key)}: expected one TOML value (or a bare "
                             f"word on one line), got {short(text, 80)}") from None
        return text
    except RecursionError:
        raise SceneError(f"{where}: --set {_plain(key)}: the value is nested too deeply") from None
    if list(table) != ["v"]:
        raise SceneError(f"{where}: --set {_plain(key)}: expected one TOML value, got more after a "
                         f"line break: {short(text, 80)}")
    return table["v"]


def split_override(item, where: str) -> tuple[list[str], str]:
    """``key.path=value`` -> (["key", "path"], "value"), or a SceneError."""
    if not isinstance(item, str) or "=" not in item:
        raise SceneError(f"{where}: --set {short(item, 80)}: expected key=value")
    key, value = item.split("=", 1)
    if "\n" in key or "\r" in key:
        raise SceneError(f"{where}: --set {short(key, 80)}: expected a key on one line")
    parts = [p.strip() for p in key.strip().split(".")]
    if not all(parts):
        raise SceneError(f"{where}: --set {short(item, 80)}: expected a dotted key such as "
                         f"numerics.dx, got an empty part in {_plain(key.strip())}")
    return parts, value.strip()


def override_keys(sets, where: str) -> dict[str, str]:
    """Dotted key -> the ``--set`` text that gave it (for messages)."""
    return {".".join(split_override(item, where)[0]): item for item in sets or ()}


def apply_overrides(raw: dict, sets: list[str], where: str) -> dict:
    """Apply ``key.path=value`` overrides (values in TOML syntax, bare words as strings).

    A ``*`` part stands for every table at that level that exists: ``phases.*.h=grad-h``
    sets ``h`` in every phase."""
    raw = copy.deepcopy(raw)
    for item in sets:
        parts, value = split_override(item, where)
        key = ".".join(parts)
        _set_path(raw, parts, _parse_value(value, where, key), where, key)
    check_depth(raw, where)
    return raw


def _set_path(node: dict, parts: list[str], value, where: str, key: str) -> None:
    head, rest = parts[0], parts[1:]
    if head == "*":
        tables = [v for v in node.values() if isinstance(v, dict)]
        if not rest or not tables:
            raise SceneError(f"{where}: --set {_plain(key)}: '*' must stand for existing tables "
                             f"followed by a key (e.g. phases.*.h)")
        for table in tables:
            _set_path(table, rest, copy.deepcopy(value), where, key)
        return
    if not rest:
        node[head] = value
        return
    child = node.setdefault(head, {})
    if not isinstance(child, dict):
        raise SceneError(f"{where}: --set {_plain(key)}: {head} is not a table")
    _set_path(child, rest, value, where, key)
