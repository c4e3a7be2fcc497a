"""The axes of a sweep specification (``[axes]``, :mod:`exudyn_gearbox.sweep.spec`): each
axis's values parsed and checked, the case count computed before any value is drawn or
materialised, and the swept values of every case.

Axis values: a list; ``{start, stop, num}`` (numpy.linspace, stop included); ``{start, stop,
step}`` (start + k step up to stop, stop included when (stop - start) / step is an integer to
within 1e-9); a random axis ``{distribution = "uniform", low, high, n}`` or ``{distribution =
"normal", mean, std, n}``, drawn with ``numpy.random.default_rng(seed)`` axis after axis in
file order. The deterministic axes are combined as a ``product`` (the last axis varies
fastest) or zipped (``zip``: equal lengths). Random axes are zipped with each other (one
joint sample of n values, equal n); with ``product`` every deterministic case is run with
each of the n samples (the same n samples for every case), with ``zip`` the samples are zipped
with the other axes (n equal to their length).

The case limit is the spec's :data:`~exudyn_gearbox.sweep.spec.MAX_CASES`, passed in by
:func:`~exudyn_gearbox.sweep.spec.spec_from_dict` (``max_cases``) when it is called, so that
the limit has one place (and a test that changes it changes it for the axes).
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from exudyn_gearbox.errors import ParameterError

#: Paths that cannot be axes: every case of a sweep shares one time axis.
FIXED_PATHS = ("solver.t_end", "solver.dt")
#: Tables whose keys are valid only together (a profile's times and values, of equal length):
#: a [set] key of one of them that an axis shares is applied with each case's values, not to
#: the base alone (docs/sweeps.md, "A profile as an axis").
JOINT_TABLES = ("operating.speed_profile", "operating.load_profile")
_RANGE_TOL = 1e-9


def finite_number(value, where: str) -> float:
    """``value`` as a float; a one-line :class:`ParameterError` naming ``where`` unless it is a
    finite int or float (not a bool)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ParameterError(f"{where} = {value!r}: must be a finite number")
    return float(value)


def _count(value, where: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise ParameterError(f"{where} = {value!r}: must be an integer >= 1")
    return value


def _range_grid(path: str, table: dict) -> tuple[float, float, int, float | None, bool]:
    """A ``{start, stop, num}`` or ``{start, stop, step}`` axis, checked but not materialised:
    ``(start, stop, number of values, step or None, whether the last value is stop)``."""
    where = f"axes.{path!r}"
    keys = set(table)
    if keys not in ({"start", "stop", "num"}, {"start", "stop", "step"}):
        raise ParameterError(f"{where}: a range is {{start, stop, num}} or {{start, stop, step}}, a random axis "
                             f"{{distribution, ..., n}}; got keys {', '.join(sorted(keys)) or 'none'}")
    start = finite_number(table["start"], f"{where}.start")
    stop = finite_number(table["stop"], f"{where}.stop")
    if "num" in keys:
        return start, stop, _count(table["num"], f"{where}.num"), None, True
    step = finite_number(table["step"], f"{where}.step")
    if step == 0 or (stop - start) * step < 0:
        raise ParameterError(f"{where}.step = {step!r}: must be non-zero and lead from start "
                             f"{start!r} to stop {stop!r}")
    ratio = (stop - start) / step
    if not math.isfinite(ratio):
        raise ParameterError(f"{where}: (stop - start) / step = {ratio!r} values; give a larger step")
    n = round(ratio)
    exact = abs(ratio - n) <= _RANGE_TOL * max(1.0, abs(ratio))
    return start, stop, (n if exact else math.floor(ratio)) + 1, step, exact


def range_values(path: str, table: dict) -> tuple:
    """Values of a ``{start, stop, num}`` (numpy.linspace) or ``{start, stop, step}`` axis."""
    start, stop, num, step, exact = _range_grid(path, table)
    if step is None:
        return tuple(float(v) for v in np.linspace(start, stop, num))
    values = [start + k * step for k in range(num)]
    if exact:
        values[-1] = stop
    return tuple(values)


def axis_length(path: str, value) -> int:
    """Number of values of an axis, from its table (nothing drawn or materialised)."""
    where = f"axes.{path!r}"
    if isinstance(value, list):
        if not value:
            raise ParameterError(f"{where}: give at least one value")
        return len(value)
    if isinstance(value, dict) and "distribution" in value:
        return _count(value.get("n"), f"{where}.n")
    if isinstance(value, dict):
        return _range_grid(path, value)[2]
    raise ParameterError(f"{where} = {value!r}: must be a list, a range table or a random table")


def _case_count(lengths: dict, random_paths: tuple, combine: str) -> int:
    """Number of cases of axes with these lengths (dotted path -> number of values) [exact int].

    Refuses random axes of unequal ``n`` and, with ``zip``, axes of unequal length."""
    rnd = {p: n for p, n in lengths.items() if p in random_paths}
    if len(set(rnd.values())) > 1:
        raise ParameterError("random axes are drawn jointly and need the same n; got "
                             + ", ".join(f"{p}: {n}" for p, n in rnd.items()))
    if combine == "zip":
        if len(set(lengths.values())) > 1:
            raise ParameterError("combine = 'zip' needs axes of equal length; got "
                                 + ", ".join(f"{p}: {n}" for p, n in lengths.items()))
        return next(iter(lengths.values()))
    samples = next(iter(rnd.values())) if rnd else 1
    return math.prod(n for p, n in lengths.items() if p not in random_paths) * samples


def _check_case_count(lengths: dict, random_paths: tuple, combine: str, max_cases: int) -> int:
    """The case count (:func:`_case_count`), refused above ``max_cases`` with the count."""
    count = _case_count(lengths, random_paths, combine)
    if count > max_cases:
        shape = f"{combine} of " + " x ".join(f"{p}: {_big(n)}" for p, n in lengths.items())
        raise ParameterError(f"[axes] give {_big(count)} cases ({shape}); a sweep runs at most {max_cases:,} "
                             f"cases: use fewer values, or split it into several sweeps (one per value "
                             f"of {next(iter(lengths))!r}, say)")
    return count


def _big(n: int) -> str:
    """``1,234,567``; from 1e15 on ``1.23e300`` (a product of axes can have hundreds of digits)."""
    digits = str(n)
    return f"{n:,}" if n < 10**15 else f"{digits[0]}.{digits[1:3]}e{len(digits) - 1}"


def _random_values(path: str, table: dict, rng) -> tuple:
    where = f"axes.{path!r}"
    dist = table.get("distribution")
    n = _count(table.get("n"), f"{where}.n")
    if dist == "uniform":
        if set(table) != {"distribution", "low", "high", "n"}:
            raise ParameterError(f"{where}: a uniform axis has the keys distribution, low, high, n")
        low, high = finite_number(table["low"], f"{where}.low"), finite_number(table["high"], f"{where}.high")
        if not high > low:
            raise ParameterError(f"{where}.high = {high!r}: must be > low = {low!r}")
        return tuple(float(v) for v in rng.uniform(low, high, n))
    if dist == "normal":
        if set(table) != {"distribution", "mean", "std", "n"}:
            raise ParameterError(f"{where}: a normal axis has the keys distribution, mean, std, n")
        mean, std = finite_number(table["mean"], f"{where}.mean"), finite_number(table["std"], f"{where}.std")
        if not std > 0:
            raise ParameterError(f"{where}.std = {std!r}: must be > 0")
        return tuple(float(v) for v in rng.normal(mean, std, n))
    raise ParameterError(f"{where}.distribution = {dist!r}: must be 'uniform' or 'normal'")


def _check_axis_path(path: str, where: str) -> None:
    if not isinstance(path, str) or not path:
        raise ParameterError(f"{where}: a path must be a non-empty string like 'operating.input_speed'")
    if path in FIXED_PATHS or path.startswith("outputs."):
        raise ParameterError(f"{where} {path!r} cannot be an axis: every case shares one time axis "
                             f"(solver.t_end, solver.dt and the sample rate are fixed; set them in [set] "
                             f"and [outputs])")


def parse_axes(raw: dict, seed, combine: str, max_cases: int) -> tuple[dict, tuple]:
    """Dotted path -> tuple of values, and the random paths, in file order.

    The case count is computed from the axes' lengths and checked against ``max_cases``
    (:data:`~exudyn_gearbox.sweep.spec.MAX_CASES`) before any value is drawn or materialised
    (``num = 10000000000`` is refused at once)."""
    if not isinstance(raw, dict) or not raw:
        raise ParameterError("[axes] must be a table with at least one dotted path = values")
    lengths, random_paths = {}, []
    for path, value in raw.items():
        _check_axis_path(path, "axes")
        lengths[path] = axis_length(path, value)
        if isinstance(value, dict) and "distribution" in value:
            if seed is None:
                raise ParameterError(f"axes.{path!r} is random: give a top-level seed = <integer>")
            random_paths.append(path)
    _check_case_count(lengths, tuple(random_paths), combine, max_cases)
    rng = np.random.default_rng(seed)
    axes = {}
    for path, value in raw.items():
        if isinstance(value, list):
            axes[path] = tuple(value)
        elif path in random_paths:
            axes[path] = _random_values(path, value, rng)
        else:
            axes[path] = range_values(path, value)
    return axes, tuple(random_paths)


def axis_combinations(axes: dict, random_paths: tuple, combine: str) -> list[dict]:
    """The swept values of each case (dotted path -> value), in case order (lengths checked
    by :func:`_case_count`)."""
    det = {p: v for p, v in axes.items() if p not in random_paths}
    rnd = {p: v for p, v in axes.items() if p in random_paths}
    samples = [dict(zip(rnd, vals)) for vals in zip(*rnd.values())] if rnd else [{}]
    if combine == "zip":
        return [dict(zip(axes, vals)) for vals in zip(*axes.values())]
    det_cases = [dict(zip(det, vals)) for vals in itertools.product(*det.values())] if det else [{}]
    out = []
    for d in det_cases:
        for s in samples:
            out.append({p: (d | s)[p] for p in axes})
    return out


def joint_keys(fixed: dict, axes: dict) -> tuple[str, ...]:
    """The [set] paths of a :data:`JOINT_TABLES` table that an axis also sets a key of: a
    profile's ``times`` in [set] with its ``speeds`` as an axis is valid only with each case's
    speeds, so those keys go with the cases (and into each case's ``set`` in the manifest)."""
    def table(path: str) -> str:
        return path.rpartition(".")[0]

    swept = {table(p) for p in axes if table(p) in JOINT_TABLES}
    return tuple(k for k in fixed if table(k) in swept)
