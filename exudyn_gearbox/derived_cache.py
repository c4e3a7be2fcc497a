"""On-disk cache of the derived physics that depends only on the inputs.

What a run derives before it integrates (the mesh-stiffness table and its nominal summary,
the Hertz constants of the bearings, the static equilibrium and the stability verdict of the
linearised system) is a pure function of the parameters and of the package's code. Computing
it needs numba and scipy (about 1.5 s of imports and 0.7 s of work on a 2-core machine), which
is as long as the paper case's whole integration. So each result is stored once, as an
``.npz`` file of float64 arrays, in ``<cache home>/derived/``
(:func:`exudyn_gearbox.cache_folders.cache_home`, mode 0700):

* the key of an entry is a SHA-256 over a canonical encoding of every input (dataclass fields
  by name, floats by their exact hexadecimal form, arrays by dtype, shape and bytes) and of the
  sources of the code that computes it (``code``: the modules or subpackages named by each
  call site, :func:`code_digest`), so an edit of that code, or of any input, misses the
  cache, and an edit elsewhere (CLI, report, analysis) does not;
* entries are written atomically (temporary file, then rename): a reader sees a whole entry or
  none; an unreadable entry is recomputed and replaced;
* a value read back is the value stored bit for bit, so results with and without the cache are
  identical (test);
* ``EXUDYN_GEARBOX_CACHE=off`` (or ``0``) turns the cache off for the process.
"""

from __future__ import annotations

import dataclasses
import hashlib
import os
import tempfile
from pathlib import Path

import numpy as np

from exudyn_gearbox.cache_folders import cache_home, check_trusted, private_folder

PACKAGE_ROOT = Path(__file__).resolve().parent


def enabled() -> bool:
    """False when the environment variable ``EXUDYN_GEARBOX_CACHE`` is ``off``, ``0`` or ``no``."""
    return os.environ.get("EXUDYN_GEARBOX_CACHE", "on").strip().lower() not in ("off", "0", "no", "false")


def folder() -> Path:
    """The folder of the derived-physics entries."""
    return cache_home() / "derived"


_CODE_DIGESTS: dict[tuple, str] = {}


def code_digest(code: tuple[str, ...]) -> str:
    """SHA-256 (32 hex digits) of the sources of ``code``: paths relative to the package
    folder, each a module file (``"layout.py"``) or a subpackage (``"physics"``: every ``.py``
    file in it)."""
    if code not in _CODE_DIGESTS:
        digest = hashlib.sha256()
        for part in code:
            root = PACKAGE_ROOT / part
            if not root.exists():
                raise ValueError(f"derived_cache code {part!r}: no such module or subpackage")
            for path in sorted(root.rglob("*.py")) if root.is_dir() else [root]:
                digest.update(path.relative_to(PACKAGE_ROOT).as_posix().encode() + b"\0")
                digest.update(path.read_bytes())
        _CODE_DIGESTS[code] = digest.hexdigest()[:32]
    return _CODE_DIGESTS[code]


PHYSICS_CODE = ("physics",)
"""The code of the per-component derived physics (mesh tables, Hertz constants)."""
SYSTEM_CODE = ("physics", "model", "layout.py", "_compiled.py")
"""The code of what is derived from an assembled system (static equilibrium, stability)."""


def _encode(value, out: list) -> None:
    """Append a canonical, type-tagged encoding of ``value`` to ``out`` (bytes)."""
    if value is None or isinstance(value, (bool, int, str)):
        out.append(f"{type(value).__name__}:{value!r};".encode())
    elif isinstance(value, float):
        out.append(f"float:{value.hex()};".encode())
    elif isinstance(value, np.ndarray):
        arr = np.ascontiguousarray(value)
        out.append(f"array:{arr.dtype.str}:{arr.shape};".encode())
        out.append(arr.tobytes())
    elif isinstance(value, np.generic):
        _encode(value.item(), out)
    elif dataclasses.is_dataclass(value) and not isinstance(value, type):
        out.append(f"{type(value).__qualname__}{{".encode())
        for f in dataclasses.fields(value):
            out.append(f"{f.name}=".encode())
            _encode(getattr(value, f.name), out)
        out.append(b"}")
    elif isinstance(value, dict):
        out.append(b"dict{")
        for k in sorted(value, key=repr):
            _encode(k, out)
            _encode(value[k], out)
        out.append(b"}")
    elif isinstance(value, (tuple, list)):
        out.append(f"{type(value).__name__}[{len(value)}](".encode())
        for item in value:
            _encode(item, out)
        out.append(b")")
    else:
        raise TypeError(f"derived_cache cannot key a {type(value).__name__}")


def fingerprint(*parts) -> str:
    """SHA-256 (32 hex digits) of the canonical encoding of ``parts``."""
    chunks: list = []
    for part in parts:
        _encode(part, chunks)
    digest = hashlib.sha256()
    for chunk in chunks:
        digest.update(chunk)
    return digest.hexdigest()[:32]


def _path(kind: str, key: str) -> Path:
    return folder() / f"{kind}-{key}.npz"


def load(kind: str, key: str) -> dict[str, np.ndarray] | None:
    """The arrays stored under (kind, key), or None (absent, unreadable, or cache off)."""
    if not enabled():
        return None
    path = _path(kind, key)
    check_trusted(path.parent)
    check_trusted(path)
    try:
        with np.load(path, allow_pickle=False) as entry:
            return {name: entry[name] for name in entry.files}
    except FileNotFoundError:
        return None
    except Exception:  # a torn or foreign file: recompute, and store() replaces it
        return None


def store(kind: str, key: str, arrays: dict) -> None:
    """Write the arrays under (kind, key) atomically; a cache that cannot be written is skipped."""
    if not enabled():
        return
    path = _path(kind, key)
    try:
        private_folder(path.parent)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=".npz", dir=path.parent)
        try:
            with os.fdopen(fd, "wb") as handle:
                np.savez(handle, **{k: np.asarray(v) for k, v in arrays.items()})
            os.replace(tmp, path)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
    except OSError:
        return  # read-only home, full disk: the cache is an optimisation only


def cached(kind: str, key_parts: tuple, compute, *, code: tuple[str, ...]) -> dict[str, np.ndarray]:
    """The arrays of ``compute()`` for these inputs, from the cache or computed and stored.

    Parameters
    ----------
    kind : str
        Entry type (file-name prefix), e.g. ``"mesh-table"``.
    key_parts : tuple
        Every input the result depends on (see :func:`fingerprint`).
    compute : callable
        ``() -> dict[str, array_like]``; its values are stored as numpy arrays.
    code : tuple of str
        The modules and subpackages whose code computes it (:func:`code_digest`), e.g.
        :data:`PHYSICS_CODE`.
    """
    key = fingerprint(kind, code_digest(code), *key_parts)
    hit = load(kind, key)
    if hit is not None:
        return hit
    arrays = {name: np.asarray(value) for name, value in compute().items()}
    store(kind, key, arrays)
    return arrays
