"""Where the package keeps its caches, and the checks that make them safe to load from.

Every cache of the package (numba's compiled objects, the generated kernel modules, the
derived-physics entries) lives under one folder, :func:`cache_home`:

* ``$EXUDYN_GEARBOX_CACHE_DIR`` when it is set (CI images, clusters, tests);
* otherwise ``$XDG_CACHE_HOME/exudyn_gearbox`` (``~/.cache/exudyn_gearbox``).

Trust model (``docs/architecture.md``, "Caches"): numba's cache files are pickles and the
generated kernels are Python modules, so whoever can write into the cache folder can run code
in the user's process. The package therefore treats the folder as ssh treats ``~/.ssh``: it
creates its folders with mode 0700, and it refuses, with one line, a folder or a file in it
that is owned by another user or that group or others can write (:class:`UnsafeCacheError`).
Only the owner can then plant a file, and the owner can run code anyway.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

from exudyn_gearbox.errors import GearboxError

CACHE_DIR_VARIABLE = "EXUDYN_GEARBOX_CACHE_DIR"


class UnsafeCacheError(GearboxError, PermissionError):
    """A cache folder or file that another user could have written: refused, never loaded."""


def cache_home() -> Path:
    """The package's cache folder: ``$EXUDYN_GEARBOX_CACHE_DIR``, else
    ``$XDG_CACHE_HOME/exudyn_gearbox`` (``~/.cache/exudyn_gearbox``)."""
    chosen = os.environ.get(CACHE_DIR_VARIABLE, "").strip()
    if chosen:
        return Path(chosen).expanduser()
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "exudyn_gearbox"


_GROUP_OTHER_WRITE = stat.S_IWGRP | stat.S_IWOTH
_GROUP_OTHER_SEARCH = stat.S_IXGRP | stat.S_IXOTH


def _refusal(path: Path, info: os.stat_result, writable_ok: bool = False) -> str | None:
    """Why ``path`` (with its ``lstat`` result) is not safe to load from, or None.
    ``writable_ok``: group/other write bits do not matter (the folder above admits nobody)."""
    if info.st_uid != os.getuid():
        return f"it is owned by user id {info.st_uid}, not by you ({os.getuid()})"
    if stat.S_ISLNK(info.st_mode):
        return "it is a symbolic link"
    if info.st_mode & _GROUP_OTHER_WRITE and not writable_ok:
        return f"group or others can write it (mode {stat.S_IMODE(info.st_mode):o})"
    return None


def check_trusted(path: Path, *, entries: bool = False) -> None:
    """Raise :class:`UnsafeCacheError` unless ``path`` (and, with ``entries``, every file in
    it) is owned by this user and writable by nobody else. A missing path passes.

    A file's own group/other write bits are ignored inside a folder that grants group and
    others no search permission (mode 0700: nobody else can reach the file), since numba
    writes its cache files with the mode the umask gives."""
    try:
        info = path.lstat()
    except FileNotFoundError:
        return
    why = _refusal(path, info)
    if why is None and entries and stat.S_ISDIR(info.st_mode):
        sealed = not info.st_mode & _GROUP_OTHER_SEARCH
        for child in os.scandir(path):
            why = _refusal(Path(child.path), child.stat(follow_symlinks=False), writable_ok=sealed)
            if why is not None:
                path = Path(child.path)
                break
    if why is not None:
        raise UnsafeCacheError(
            f"cache {path}: refused, {why}; its files would run as code in this process. "
            f"Remove it, or set {CACHE_DIR_VARIABLE} to a folder of your own (created with mode 0700)")


def private_folder(path: Path) -> Path:
    """Create ``path`` and its missing parents with mode 0700 (whatever the umask), check the
    chain from :func:`cache_home` down to it with :func:`check_trusted`, and return it."""
    home = cache_home()
    missing = []
    probe = path
    while not probe.exists() and probe != probe.parent:
        missing.append(probe)
        probe = probe.parent
    for folder in reversed(missing):
        try:
            folder.mkdir(mode=0o700)
        except FileExistsError:
            pass
        os.chmod(folder, 0o700)  # mkdir's mode is masked by the umask
    chain = [path] + [p for p in path.parents if p == home or p.is_relative_to(home)]
    for folder in chain:
        check_trusted(folder)
    return path
