"""Input and output files: checks of a path before any work is done (what is really there: a
file, a folder, a FIFO, a dangling symbolic link), the user's file mode, and atomic writes
(temporary file in the same folder, renamed into place: whole or nothing).

The checks raise :class:`~exudyn_gearbox.errors.GearboxError` with a one-line message that
names the option (``--out``, ``--mesh-stiffness``) and what it accepts; an ``OSError`` of a
write (a full disk, a file larger than ``ulimit -f``, a name too long) becomes one such line
naming the path and the OS's reason (:func:`os_error_text`).
"""

from __future__ import annotations

import errno
import os
import stat
import tempfile
from pathlib import Path

from exudyn_gearbox.errors import GearboxError

_OS_ERROR_HINTS = {
    errno.EFBIG: "the file would exceed this process's file-size limit, ulimit -f",
    errno.ENOSPC: "the file system is full: free some space or write elsewhere",
    errno.EDQUOT: "the disk quota is used up",
    errno.ENAMETOOLONG: "a name longer than the file system allows: shorten it",
    errno.EROFS: "a read-only file system",
}

TMP_NAME_CHARS = 40
"""Characters of the target's name kept in a temporary file's name (``.NAME.XXXXXXXX.tmp``)."""

_NON_FILE_KINDS = (
    (stat.S_ISDIR, "a directory"),
    (stat.S_ISFIFO, "a FIFO (named pipe)"),
    (stat.S_ISSOCK, "a socket"),
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
)


def os_error_text(exc: OSError) -> str:
    """The OS's reason for ``exc`` ("File too large"), with what it means where that is known."""
    reason = exc.strerror or str(exc)
    hint = _OS_ERROR_HINTS.get(exc.errno)
    return f"{reason} ({hint})" if hint else reason


def path_kind(path, option: str, error: type[GearboxError] = GearboxError) -> str | None:
    """What is at ``path``: ``"a file"`` (also through a symbolic link), ``"a directory"``,
    ``"a FIFO (named pipe)"``, ..., ``"a dangling symbolic link to '...'"``; None if nothing is.

    An ``OSError`` other than "not found" (a name too long, a permission) raises ``error``
    naming ``option`` and the path.
    """
    try:
        st = os.lstat(path)
        if stat.S_ISLNK(st.st_mode):
            try:
                st = os.stat(path)
            except FileNotFoundError:
                return f"a dangling symbolic link to {os.readlink(path)!r}"
    except FileNotFoundError:
        return None
    except OSError as exc:
        raise error(f"{option} {str(path)!r}: {os_error_text(exc)}") from None
    if stat.S_ISREG(st.st_mode):
        return "a file"
    return next((name for test, name in _NON_FILE_KINDS if test(st.st_mode)), "not a regular file")


def check_input_file(path, option: str, error: type[GearboxError] = GearboxError, wanted: str = "a file") -> Path:
    """An existing regular file to read (or a symbolic link to one), as a :class:`Path`; else
    ``error`` saying what the path is (empty, missing, a directory, a FIFO...) and that
    ``wanted`` (``"a TOML file"``) is needed."""
    if str(path) == "":
        raise error(f"{option} '': the name is empty; give {wanted}")
    kind = path_kind(path, option, error)
    if kind is None:
        raise error(f"{option} {str(path)!r} not found")
    if kind != "a file":
        raise error(f"{option} {str(path)!r} is {kind}, not {wanted}")
    return Path(path)


def _umask() -> int:
    """The process's umask (read by setting it and setting it back)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def default_file_mode() -> int:
    """Mode a new regular file gets from the user's umask, 0o666 & ~umask (as ``open`` gives)."""
    return 0o666 & ~_umask()


def default_folder_mode() -> int:
    """Mode a new folder gets from the user's umask, 0o777 & ~umask (as ``os.mkdir`` gives)."""
    return 0o777 & ~_umask()


def _check_parent(path: Path, option: str) -> None:
    """The folder ``path`` goes into must exist and be writable."""
    parent = path.parent
    if not parent.is_dir():
        raise GearboxError(f"{option} {str(path)!r}: folder {str(parent)!r} does not exist")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise GearboxError(f"{option} {str(path)!r}: folder {str(parent)!r} is not writable")


def check_output_file(path, force: bool, suffixes: tuple[str, ...], option: str = "--out") -> Path:
    """Check an output file path before anything is computed; returns it as a :class:`Path`.

    Refused: a suffix not in ``suffixes``, a directory (or a FIFO, a device...), an existing
    path of any kind without ``force`` (a dangling symbolic link too: ``--force`` replaces the
    link itself, never the file it points to), a missing or read-only parent folder, a name
    the file system cannot hold.
    """
    path = Path(path)
    allowed = suffixes[0] if len(suffixes) == 1 else f"{', '.join(suffixes[:-1])} or {suffixes[-1]}"
    kind = path_kind(path, option)
    if kind == "a directory":
        raise GearboxError(f"{option} {str(path)!r} is a directory; give a file name ending in {allowed}")
    if path.suffix not in suffixes:
        raise GearboxError(f"{option} {str(path)!r}: the suffix must be {allowed}")
    if kind is not None and not (kind == "a file" or kind.startswith("a dangling")):
        raise GearboxError(f"{option} {str(path)!r} is {kind}; give a file name ending in {allowed}")
    if kind is not None and not force:
        what = "exists" if kind == "a file" else f"exists ({kind})"
        raise GearboxError(f"{option} {str(path)!r} {what}; add --force to overwrite it")
    _check_parent(path, option)
    return path


def check_output_folder(path, force: bool, option: str = "--out") -> Path:
    """Check an output folder before anything is computed; returns it as a :class:`Path`.

    Refused: an existing non-folder (a dangling symbolic link too), a non-empty folder without
    ``force``, a missing or read-only parent folder, a name the file system cannot hold.
    """
    path = Path(path)
    kind = path_kind(path, option)
    if kind is not None:
        if kind != "a directory":
            raise GearboxError(f"{option} {str(path)!r} exists and is not a folder ({kind}); give a folder name")
        if any(path.iterdir()) and not force:
            raise GearboxError(f"{option} {str(path)!r} exists and is not empty; add --force to replace it")
    _check_parent(path, option)
    return path


def write_atomically(path, write, force: bool = False, option: str = "--out", mode: int | None = None) -> Path:
    """Call ``write(binary_file)`` on a temporary file beside ``path``, give it the user's file
    mode (or ``mode``) and rename it to ``path``: the file is written whole or not at all.

    An existing path (a dangling symbolic link too) is kept unless ``force``; check the path
    first with :func:`check_output_file`. An ``OSError`` (a full disk, a file larger than
    ``ulimit -f``: Python ignores SIGXFSZ, so the write fails with EFBIG) leaves the old file as
    it was and no temporary file, and raises :class:`GearboxError` naming ``option``, the path
    and the OS's reason.
    """
    path = Path(path)
    if os.path.lexists(path) and not force:
        raise GearboxError(f"{option} {str(path)!r} exists; add --force to overwrite it")
    tmp = None
    try:  # the temporary name stays short: a name near the file system's limit must still fit
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name[:TMP_NAME_CHARS]}.", suffix=".tmp", dir=path.parent)
        with os.fdopen(fd, "wb") as fh:
            write(fh)
        os.chmod(tmp, default_file_mode() if mode is None else mode)
        os.replace(tmp, path)
    except BaseException as exc:
        if tmp is not None and os.path.exists(tmp):
            os.unlink(tmp)
        if isinstance(exc, OSError):
            raise GearboxError(f"{option} {str(path)!r} cannot be written: {os_error_text(exc)}") from None
        raise
    return path


def write_text_atomically(path, text: str, force: bool = False, option: str = "--out",
                          mode: int | None = None) -> Path:
    """Write ``text`` (UTF-8) to ``path`` as :func:`write_atomically` does."""
    return write_atomically(path, lambda fh: fh.write(text.encode("utf-8")), force, option, mode)


def write_private_file(path, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically with mode 0600 (a cache file), replacing it."""
    return write_atomically(path, lambda fh: fh.write(data), force=True, option="cache", mode=0o600)
