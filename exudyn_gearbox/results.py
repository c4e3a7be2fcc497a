"""One result type for every backend: time, named channels, their units, provenance metadata.

The channels and their units come from the system's channel registry (built from its
components, :mod:`exudyn_gearbox.model.components`); for the paper's gearbox they are every
DOF displacement under its DOF name [m] or [rad], every DOF velocity with a ``v_`` prefix
[m/s] or [rad/s], the resonator accelerations ``a_r1`` ... [m/s^2] (``a_r1`` is the paper's
signal), and the force terms' outputs: ``delta_a`` [m], ``misalignment`` [rad],
``mesh_stiffness`` [N/m], ``mesh_force`` [N], ``mesh_phase`` [-], the bearing forces
``F_x1`` ... ``F_y4`` [N]. ``metadata["channels"]`` holds ``{name: {"unit", "description"}}``.

The complete input of a run is in its metadata: ``"parameters"``, the parameter document
(:func:`~exudyn_gearbox.parameters.document.parameters_document`: every value, model option,
the solver settings and the ``[outputs]`` table of what the file holds), ``"parameters_format"``,
``"overrides"`` (the dotted paths and values the user set: ``--set`` and flags), the package
versions and ``"git_commit"`` (None outside a git checkout). ``exudyn-gearbox simulate --params
RUN.npz`` (or ``.csv``) runs it again (:func:`read_metadata` reads it without the channels).

Saved files, written to a temporary file in the same folder and renamed into place (whole or
not at all; an existing file is kept unless ``force=True``), with the user's file mode:

* ``.npz``, readable with plain numpy: ``time``, one array per channel, ``metadata`` as a
  JSON string (with the channel units);
* ``.csv``: a ``#`` line with the metadata JSON, a header line of names, a second header line
  of units (``s`` for time), then one row per sample, every number with 17 significant digits
  so that ``load(save(r))`` gives back the same float64 values.
"""

from __future__ import annotations

import functools
import json
import math
import platform
import zipfile
import zlib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from exudyn_gearbox.errors import GearboxError


@dataclass
class SimulationResult:
    """Time histories of a simulation with their provenance.

    Attributes
    ----------
    time : np.ndarray
        Sample times [s].
    channels : dict[str, np.ndarray]
        Named signals, each of the length of ``time``.
    metadata : dict
        Parameters, backend, solver, versions, wall time (JSON-serialisable).
    """

    time: np.ndarray
    channels: dict[str, np.ndarray]
    metadata: dict = field(default_factory=dict)

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.channels[name]
        except KeyError:
            raise KeyError(
                f"no channel {name!r}; available: {', '.join(sorted(self.channels))}"
            ) from None

    @property
    def sample_rate(self) -> float:
        """Samples per second [Hz] (uniform sampling)."""
        return 1.0 / float(self.time[1] - self.time[0])

    def decimate(self, sample_rate: float) -> SimulationResult:
        """Keep every n-th sample so that the rate is at most ``sample_rate`` [Hz].

        No anti-alias filter is applied: the resonator signal is kept as simulated.
        """
        if sample_rate <= 0:
            raise GearboxError(f"sample_rate = {sample_rate!r} Hz: must be > 0")
        step = max(1, int(round(self.sample_rate / sample_rate)))
        meta = dict(_with_outputs(self.metadata, sample_rate=float(sample_rate)), decimation=step)
        return SimulationResult(
            self.time[::step].copy(), {k: v[::step].copy() for k, v in self.channels.items()}, meta
        )

    def after(self, t_start: float) -> SimulationResult:
        """The part of the result from ``t_start`` [s] on (to discard a start-up transient)."""
        keep = self.time >= t_start - 1e-12
        return SimulationResult(
            self.time[keep], {k: v[keep] for k, v in self.channels.items()}, dict(self.metadata)
        )

    def rms(self, name: str, t_start: float = 0.0) -> float:
        """Root mean square of a channel from ``t_start`` on, about zero [channel unit]."""
        x = self[name][self.time >= t_start - 1e-12]
        return float(np.sqrt(np.mean(x * x)))

    def spectrum(self, name: str = "a_r1", **kwargs):
        """Amplitude spectrum of a channel; see :func:`exudyn_gearbox.signal.amplitude_spectrum`."""
        from exudyn_gearbox.signal import amplitude_spectrum

        return amplitude_spectrum(self, name, **kwargs)

    def plot(self, names=("a_r1",), ax=None):
        """Time plot of some channels; see :func:`exudyn_gearbox.plotting.plot_time`."""
        from exudyn_gearbox.plotting import plot_time

        return plot_time(self, names, ax=ax)

    # --- units and selections ------------------------------------------------------------
    @property
    def units(self) -> dict[str, str]:
        """Channel -> SI unit, from the channel registry in the metadata (``"?"`` where absent)."""
        return {name: self.unit(name) for name in self.channels}

    def unit(self, name: str) -> str:
        """SI unit of channel ``name``: the registry's, or for results saved without one (files
        of earlier versions) the unit the package's naming gives it."""
        entry = self.metadata.get("channels", {}).get(name)
        if entry is not None:
            return entry["unit"]
        from exudyn_gearbox.plotting import unit_of

        return unit_of(name)

    def select(self, names) -> SimulationResult:
        """A result with only the channels ``names`` (unknown names raise ``KeyError``)."""
        names = list(dict.fromkeys(names))
        for name in names:
            self[name]
        meta = _with_outputs(self.metadata, channels=names)
        if "channels" in meta:
            meta["channels"] = {n: meta["channels"][n] for n in names if n in meta["channels"]}
        return SimulationResult(self.time, {n: self.channels[n] for n in names}, meta)

    def to_xarray(self):
        """The result as an ``xarray.Dataset``: one variable per channel over ``time`` [s], with
        ``attrs["units"]`` and ``attrs["long_name"]`` per variable and the metadata (as JSON
        strings where nested) in the dataset's attributes. Needs the optional ``xarray``."""
        try:
            import xarray as xr
        except ImportError:
            raise GearboxError("to_xarray needs xarray: pip install xarray") from None
        registry = self.metadata.get("channels", {})
        data_vars = {
            name: ("time", values, {"units": self.unit(name),
                                    "long_name": registry.get(name, {}).get("description", name)})
            for name, values in self.channels.items()
        }
        attrs = {key: value if isinstance(value, (str, int, float)) else json.dumps(value, default=json_default)
                 for key, value in self.metadata.items() if value is not None}
        return xr.Dataset(data_vars, coords={"time": ("time", self.time, {"units": "s", "long_name": "time"})},
                          attrs=attrs)

    # --- files ---------------------------------------------------------------------------
    def save(self, path: str | Path, force: bool = False) -> Path:
        """Write to ``.npz`` or ``.csv`` (by suffix), atomically; refuse to overwrite unless ``force``."""
        from exudyn_gearbox.files import check_output_file, write_atomically

        path = check_output_file(path, force, (".npz", ".csv"), option="output file")
        meta_json = json.dumps(self.metadata, default=json_default)

        def write(fh):
            if path.suffix == ".npz":
                np.savez(fh, time=self.time, metadata=np.array(meta_json), **self.channels)
                return
            names = list(self.channels)
            fh.write(("# " + meta_json + "\n").encode())
            fh.write((",".join(["time"] + names) + "\n").encode())
            fh.write((",".join(["s"] + [self.unit(n) for n in names]) + "\n").encode())
            table = np.column_stack([self.time] + [self.channels[n] for n in names])
            np.savetxt(fh, table, delimiter=",", fmt="%.17g")

        return write_atomically(path, write, force=force, option="output file")

    @classmethod
    def load(cls, path: str | Path) -> SimulationResult:
        """Read a ``.npz`` or ``.csv`` written by :meth:`save`, checked once, here, before
        anything uses it (:func:`check_result_arrays`).

        Anything else (a missing path, a folder, a CSV renamed ``.npz``, object arrays, which
        are never unpickled, metadata that is not a JSON object, a time axis or a channel no
        analysis can use, NaN or inf values) raises :class:`GearboxError` with one line that
        names the file and what is wrong.
        """
        path, where, (time, channels, meta_text) = _read_result_file(path, _read_csv, _read_npz)
        metadata = _parse_metadata(meta_text, where)
        check_result_arrays(time, channels, metadata, where)
        return cls(time, channels, metadata)


# --- the load path: reading and checking a saved result -----------------------------------
UNIFORM_STEP_RTOL = 1e-6
"""Largest deviation of a time step from the mean step of a result, relative to that step [-]
(a fixed-step run's times deviate by rounding only, about 1e-10 of a step)."""

METADATA_NUMBERS = ("input_speed_hz", "output_speed_hz", "mesh_frequency_hz", "dt_s", "t_end_s")
"""Metadata entries the analysis reads as numbers: each, if present, a finite number or null."""

BEARING_FREQUENCY_KEYS = ("ftf", "bpfo", "bpfi", "bsf")

_JSON_KINDS = {list: "a JSON array", str: "a JSON string", bool: "true or false", int: "a number",
               float: "a number", type(None): "null"}


def _read_npz(path: Path, where: str) -> tuple[np.ndarray, dict, str]:
    """(time, channels, metadata text) of an ``.npz`` of :meth:`SimulationResult.save`; never
    unpickles (``allow_pickle=False``) and never passes numpy's advice to do so on."""
    _require_zip(path, where)
    arrays = {}
    try:
        with np.load(path, allow_pickle=False) as data:
            for key in data.files:
                try:
                    arrays[key] = data[key]
                except ValueError:  # an object array (numpy would have to unpickle it), a damaged header
                    arrays[key] = None
    except (zipfile.BadZipFile, zlib.error, EOFError) as exc:
        raise GearboxError(f"{where} is damaged: {exc}") from None
    missing = [key for key in ("time", "metadata") if key not in arrays]
    if missing:
        raise GearboxError(f"{where} is not a saved result: it has no {' and no '.join(map(repr, missing))} array")
    odd = [key for key, value in arrays.items() if not isinstance(value, np.ndarray)]
    if odd:
        raise GearboxError(f"{where} is not a saved result: {', '.join(map(repr, odd))} "
                           "not a plain array of numbers or text (object arrays are never loaded)")
    return arrays.pop("time"), arrays, _metadata_text(arrays.pop("metadata"), where)


def _read_csv(path: Path, where: str) -> tuple[np.ndarray, dict, str]:
    """(time, channels, metadata text) of a ``.csv`` of :meth:`SimulationResult.save`."""
    not_ours = f"{where} is not a CSV written by simulate --out (or SimulationResult.save)"
    try:
        with open(path, encoding="utf-8") as fh:
            first = fh.readline()
            names = fh.readline().strip().split(",")
            fh.readline()  # units: also in the metadata
            if not first.startswith("# ") or names[0] != "time":
                raise GearboxError(not_ours)
            table = np.loadtxt(fh, delimiter=",", ndmin=2)
    except ValueError as exc:  # not UTF-8 text, a value that is not a number, rows of unequal length
        raise GearboxError(f"{not_ours}: {exc}") from None
    if len(set(names)) != len(names):
        raise GearboxError(f"{where}: a column name appears twice in its header")
    if table.size == 0:
        table = np.zeros((0, len(names)))
    if table.shape[1] != len(names):
        raise GearboxError(f"{where}: {len(names)} column names, but rows of {table.shape[1]} values")
    return (np.ascontiguousarray(table[:, 0]),
            {n: np.ascontiguousarray(table[:, i + 1]) for i, n in enumerate(names[1:])}, first[2:])


def _parse_metadata(text: str, where: str) -> dict:
    """The metadata JSON object of a saved result."""
    try:
        meta = json.loads(text)
    except ValueError as exc:
        raise GearboxError(f"{where}: the metadata is not JSON ({exc})") from None
    if not isinstance(meta, dict):
        kind = _JSON_KINDS.get(type(meta), type(meta).__name__)
        raise GearboxError(f"{where}: the metadata is {kind}, not a JSON object {{...}} as simulate writes")
    return meta


def _array_text(x: np.ndarray) -> str:
    return f"an array of {x.dtype} of shape {x.shape}"


def _is_real_array(x: np.ndarray) -> bool:
    return np.issubdtype(x.dtype, np.integer) or np.issubdtype(x.dtype, np.floating)


def _is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def check_result_arrays(time: np.ndarray, channels: dict, metadata: dict, where: str = "result") -> None:
    """Refuse what no saved result holds and no analysis can use, with one line naming
    ``where`` and the array (:class:`GearboxError`).

    ``time`` [s]: 1-D, at least 2 samples, finite, from t >= 0 on, strictly increasing with a
    uniform step (within :data:`UNIFORM_STEP_RTOL`). Each channel: a 1-D array of real numbers
    with the samples of ``time``, finite (every channel with NaN or inf is named). The
    metadata entries the analysis reads: :data:`METADATA_NUMBERS` numbers, ``channels`` a map
    of ``{"unit": ...}`` objects, ``bearing_frequencies_hz`` a list of numbers [Hz] per bearing.
    """
    _check_time(time, where)
    _check_channels(channels, time.size, where)
    _check_metadata(metadata, where)


def _check_time(time: np.ndarray, where: str) -> None:
    if time.ndim != 1 or not _is_real_array(time):
        raise GearboxError(f"{where}: 'time' is {_array_text(time)}; it must be a 1-D array of times [s]")
    if time.size < 2:
        raise GearboxError(f"{where}: 'time' holds {time.size} sample(s); a result needs at least 2")
    bad = int(np.count_nonzero(~np.isfinite(time)))
    if bad:
        raise GearboxError(f"{where}: 'time' holds {bad} NaN or infinite value(s) of {time.size}; "
                           "a saved result's time is finite")
    if time[0] < 0:
        raise GearboxError(f"{where}: 'time' starts at {time[0]:.6g} s; a saved result starts at t >= 0 s")
    steps = np.diff(time)
    if not np.all(steps > 0):
        i = int(np.argmax(steps <= 0))
        raise GearboxError(f"{where}: 'time' is not strictly increasing: sample {i + 1} is t = {time[i + 1]:.9g} s "
                           f"after {time[i]:.9g} s")
    mean = (float(time[-1]) - float(time[0])) / (time.size - 1)
    if float(np.max(np.abs(steps - mean))) > UNIFORM_STEP_RTOL * mean:
        raise GearboxError(f"{where}: the time step is not uniform (steps from {steps.min():.6g} to "
                           f"{steps.max():.6g} s); spectra need a fixed sampling step")


def _check_channels(channels: dict, n: int, where: str) -> None:
    for name, x in channels.items():
        if x.shape != (n,) or not _is_real_array(x):
            raise GearboxError(f"{where}: channel {name!r} is {_array_text(x)}; each channel must be a 1-D "
                               f"array of numbers with the {n} samples of 'time'")
    bad = {name: int(np.count_nonzero(~np.isfinite(x))) for name, x in channels.items()}
    bad = {name: count for name, count in bad.items() if count}
    if bad:
        listed = ", ".join(f"{name} ({count} of {n} samples)" for name, count in bad.items())
        raise GearboxError(f"{where}: NaN or infinite values in channel{'s' if len(bad) > 1 else ''} {listed}; "
                           "simulate writes finite results only, so the file was changed or damaged")


def _check_metadata(meta: dict, where: str) -> None:
    for key in METADATA_NUMBERS:
        if meta.get(key) is not None and not _is_number(meta[key]):
            raise GearboxError(f"{where}: metadata {key!r} = {meta[key]!r}: must be a finite number or null")
    table = meta.get("channels")
    if table is not None and not (isinstance(table, dict) and all(
            isinstance(entry, dict) and isinstance(entry.get("unit"), str) for entry in table.values())):
        raise GearboxError(f"{where}: metadata 'channels' must map each channel name to "
                           '{"unit": ..., "description": ...}')
    freqs = meta.get("bearing_frequencies_hz")
    if freqs is not None and not (isinstance(freqs, list) and all(
            isinstance(f, dict) and all(_is_number(f.get(k)) for k in BEARING_FREQUENCY_KEYS) for f in freqs)):
        raise GearboxError(f"{where}: metadata 'bearing_frequencies_hz' must be a list of one "
                           f"{{{', '.join(BEARING_FREQUENCY_KEYS)}}} object of numbers [Hz] per bearing")


def json_default(obj):
    """``json.dumps(default=...)`` for numpy scalars and arrays and tuples; anything else as str."""
    if isinstance(obj, (np.floating, np.integer)):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, tuple):
        return list(obj)
    return str(obj)


def package_versions(extra: tuple[str, ...] = ()) -> dict:
    """Versions of Python and the packages that decide the numbers, and of the ``extra`` ones
    (None for a package not installed)."""
    from importlib.metadata import PackageNotFoundError, version

    out = {"python": platform.python_version()}
    for name in ("exudyn_gearbox", "numpy", "scipy", "numba", "exudyn") + tuple(extra):
        try:
            out[name] = version(name)
        except PackageNotFoundError:
            out[name] = None
    return out


# --- the complete input of a result -------------------------------------------------------
def _with_outputs(metadata: dict, **entries) -> dict:
    """A copy of ``metadata`` whose parameter document's ``[outputs]`` table has ``entries``
    (``channels``, ``sample_rate``): what a selected or decimated result holds. Metadata
    without a parameter document (files of earlier versions) is copied as it is."""
    meta = dict(metadata)
    document = meta.get("parameters")
    if isinstance(document, dict):
        table = document.get("outputs")
        meta["parameters"] = dict(document, outputs={**(table if isinstance(table, dict) else {}), **entries})
    return meta


def read_metadata(path: str | Path) -> dict:
    """The metadata of a result file (``.npz`` or ``.csv`` of :meth:`SimulationResult.save`),
    read without its channels; one-line :class:`GearboxError` for a path that is no such file
    (a CSV renamed ``.npz``, an archive without metadata, metadata that is not a JSON object)."""
    path, where, text = _read_result_file(path, _csv_metadata_text, _npz_metadata_text)
    return _parse_metadata(text, where)


def _read_result_file(path, read_csv, read_npz):
    """(path, where, what ``read_csv`` / ``read_npz`` (by suffix) read from it): the path
    checked to be a file, and an ``OSError`` of reading it turned into one line."""
    from exudyn_gearbox.files import check_input_file, os_error_text

    path = check_input_file(path, "result file")
    where = f"result file {str(path)!r}"
    try:
        return path, where, (read_csv if path.suffix == ".csv" else read_npz)(path, where)
    except OSError as exc:
        raise GearboxError(f"{where} cannot be read: {os_error_text(exc)}") from None


def _require_zip(path: Path, where: str) -> None:
    """Refuse a file that is no zip archive (a CSV renamed .npz) before numpy, which would
    advise to load it unsafely (as a pickle), sees it."""
    if not zipfile.is_zipfile(path):
        raise GearboxError(f"{where} is not a saved result: not an .npz (zip) archive as simulate --out writes")


def _npz_metadata_text(path: Path, where: str) -> str:
    """The ``metadata`` entry of an ``.npz`` (only that member is read; nothing is unpickled)."""
    _require_zip(path, where)
    try:
        with np.load(path, allow_pickle=False) as data:
            if "metadata" not in data.files:
                raise GearboxError(f"{where} is not a saved result: it has no 'metadata' array")
            meta = data["metadata"]
    except (ValueError, zipfile.BadZipFile, zlib.error, EOFError) as exc:
        raise GearboxError(f"{where} is damaged or not a saved result: {exc}") from None
    return _metadata_text(meta, where)


def _metadata_text(meta: np.ndarray, where: str) -> str:
    """The JSON text of an ``.npz``'s ``metadata`` array: one string (0-d), nothing else."""
    if meta.ndim != 0 or meta.dtype.kind not in "US":
        raise GearboxError(f"{where}: 'metadata' is {_array_text(meta)}, not one JSON text")
    return str(meta)


def _csv_metadata_text(path: Path, where: str) -> str:
    """The ``# {...}`` first line of a ``.csv`` of :meth:`SimulationResult.save`."""
    try:
        with open(path, encoding="utf-8") as fh:
            first = fh.readline()
    except ValueError as exc:  # not UTF-8 text
        raise GearboxError(f"{where} is not a CSV written by simulate --out: {exc}") from None
    if not first.startswith("# "):
        raise GearboxError(f"{where} is not a CSV written by simulate --out: its first line is not "
                           "'# {metadata}'")
    return first[2:]


@functools.lru_cache(maxsize=1)
def source_commit() -> str | None:
    """The git commit (40 hex digits) of the source tree this package runs from, or None.

    Read from the ``.git`` folder beside the package (an editable install in a git checkout of
    this project, or a run from the source tree), without running git; None for an installed
    package or anything unreadable. Changes not committed are not seen.
    """
    root = Path(__file__).resolve().parent.parent
    git = root / ".git"
    try:
        if not (root / "pyproject.toml").is_file():
            return None
        if git.is_file():  # a worktree or submodule: "gitdir: <path>"
            text = git.read_text(encoding="utf-8").strip()
            if not text.startswith("gitdir:"):
                return None
            git = (root / text[len("gitdir:"):].strip()).resolve()
        head = (git / "HEAD").read_text(encoding="utf-8").strip()
        if not head.startswith("ref:"):
            return _commit_or_none(head)  # a detached HEAD
        ref = head[len("ref:"):].strip()
        common = git
        if (git / "commondir").is_file():
            common = (git / (git / "commondir").read_text(encoding="utf-8").strip()).resolve()
        for folder in dict.fromkeys((git, common)):
            if (folder / ref).is_file():
                return _commit_or_none((folder / ref).read_text(encoding="utf-8").strip())
        packed = common / "packed-refs"
        if packed.is_file():
            for line in packed.read_text(encoding="utf-8").splitlines():
                sha, _, name = line.partition(" ")
                if name.strip() == ref:
                    return _commit_or_none(sha)
    except (OSError, UnicodeDecodeError):
        return None
    return None


def _commit_or_none(text: str) -> str | None:
    return text if len(text) == 40 and all(c in "0123456789abcdef" for c in text) else None
