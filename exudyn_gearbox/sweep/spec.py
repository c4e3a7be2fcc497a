"""The sweep specification (TOML): base set, fixed overrides, axes, outputs; its cases, validated.

A spec file (``docs/sweeps.md`` has the full grammar)::

    base = "default"                 # a shipped set, or a TOML or result-file path relative to this file
    combine = "product"              # or "zip"
    seed = 1                         # for random axes
    [set]                            # fixed overrides of every case (dotted parameter paths)
    "solver.t_end" = 0.5
    [axes]
    "operating.input_speed" = [30.0, 40.0]
    "bearings.1.radial_clearance" = {start = 5e-6, stop = 20e-6, num = 4}
    "operating.load_torque" = {distribution = "uniform", low = 20.0, high = 40.0, n = 3}
    [outputs]
    channels = ["a_r1", "delta_a"]
    sample_rate = 20000.0            # [Hz]; (1/dt) / sample_rate must be an integer
    transient = 0.1                  # [s] dropped before the features
    features = ["rms", "kurtosis", "line:f_m"]

Axis values (a list, a ``{start, stop, num}`` or ``{start, stop, step}`` range, a random
``{distribution, ..., n}`` table) and how they are combined (``product`` or ``zip``, random axes
zipped with each other): :mod:`exudyn_gearbox.sweep.axes`.

``solver.t_end``, ``solver.dt`` and the sample rate are not axes: every case shares one time
axis. The case count is computed from the axes' lengths before any value is drawn or
materialised, and a spec of more than :data:`MAX_CASES` cases is refused with its count. Every
case's parameter set is built and validated (:func:`with_overrides`, the backend's solver
method and options, the gear-pair checks of
:func:`exudyn_gearbox.physics.validity.check_gear_pair`) when the spec is loaded, 1.5-5 ms
per case with ``progress`` told every :data:`PROGRESS_EVERY` cases: one invalid case stops the
sweep before anything runs, with a message naming the case and the parameter. (Not once per
axis value instead: a value can be valid only together with another axis's value, e.g. a
profile shift that avoids an undercut of fewer teeth.)
"""

from __future__ import annotations

import hashlib
import json
import math
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from exudyn_gearbox.errors import ParameterError
from exudyn_gearbox.results import json_default
from exudyn_gearbox.sweep.axes import FIXED_PATHS, axis_combinations, finite_number, joint_keys, parse_axes
from exudyn_gearbox.sweep.axes import JOINT_TABLES as JOINT_TABLES  # re-exported: importable from here as before

_TOP_KEYS = ("name", "base", "combine", "seed", "backend", "set", "axes", "outputs")
_OUTPUT_KEYS = ("channels", "sample_rate", "transient", "features")
#: Most cases a sweep may have; more are refused before anything is materialised. Validation
#: takes 1.5 ms per case on the project's 2-core machine when quiet, up to 5 ms when shared
#: (2026-12-23): 100,000 cases validate in 2.5-8 min, with a progress line; the client's work
#: per run is about 56 ms more, and the manifest and features.csv are rewritten from all cases
#: every 2 s.
MAX_CASES = 100_000
#: Validation progress is reported every this many cases.
PROGRESS_EVERY = 500


@dataclass(frozen=True)
class Case:
    """One run of a sweep: its index and the swept values (dotted path -> value).

    ``setup`` is built on demand from the shared ``base`` run setup (``with_overrides``, 1.5-5
    ms), so that a spec holds only the swept values of its cases: a few hundred bytes per
    case instead of about 15 kB (1.5 GB at :data:`MAX_CASES`). A case whose values are solver
    settings only shares the base's physics object (so its runs share one system:
    :func:`~exudyn_gearbox.simulation.system_for`)."""

    case_id: int
    values: dict
    base: object = field(repr=False, compare=False)  # RunSetup: the base set with [set]

    @property
    def setup(self):
        """The case's :class:`~exudyn_gearbox.parameters.run_setup.RunSetup` (built anew each call)."""
        from exudyn_gearbox.simulation import with_overrides

        return with_overrides(self.base, self.values)

    @property
    def params(self):
        """The physics of the case (:attr:`setup`'s ``params``)."""
        return self.setup.params

    def label(self) -> str:
        """``case 3 (operating.input_speed=40, ...)`` for messages."""
        inner = ", ".join(f"{k}={v!r}" for k, v in self.values.items())
        return f"case {self.case_id} ({inner})" if inner else f"case {self.case_id}"


@dataclass(frozen=True)
class SweepSpec:
    """A parsed and validated sweep specification.

    Attributes
    ----------
    name : str
    base : str
        Shipped set name, or the resolved path of the base TOML file.
    combine : str
        ``"product"`` or ``"zip"``.
    seed : int or None
    backend : str
        Backend every case runs on (``numpy`` default).
    fixed : dict
        ``[set]``: dotted path -> value for every case.
    axes : dict
        Dotted path -> tuple of values (random axes drawn), in file order.
    random_axes : tuple of str
        The paths of ``axes`` that are random.
    channels : tuple of str
    sample_rate : float or None
        [Hz]; None: every step.
    transient : float
        [s] dropped before the features.
    features : tuple of str
        Feature names (:mod:`exudyn_gearbox.sweep.features`).
    cases : tuple of Case
    spec_hash : str
        SHA-256 of the normalised spec, the base set's values and the package version.
    text : str
        The spec file's text.
    """

    name: str
    base: str
    combine: str
    seed: int | None
    backend: str
    fixed: dict
    axes: dict
    random_axes: tuple
    channels: tuple
    sample_rate: float | None
    transient: float
    features: tuple
    cases: tuple = field(repr=False)
    spec_hash: str = ""
    text: str = field(default="", repr=False)

    @property
    def swept_paths(self) -> tuple[str, ...]:
        return tuple(self.axes)

    @property
    def t_end(self) -> float:
        """[s] of every case (``solver.t_end`` is no axis)."""
        return self.cases[0].base.solver.t_end

    @property
    def dt(self) -> float:
        """[s] of every case (``solver.dt`` is no axis)."""
        return self.cases[0].base.solver.dt

    def normalised(self) -> dict:
        """The spec as plain JSON data (what the hash and the dataset attributes store)."""
        return {"name": self.name, "base": self.base, "combine": self.combine, "seed": self.seed,
                "backend": self.backend, "set": self.fixed,
                "axes": {k: list(v) for k, v in self.axes.items()}, "random_axes": list(self.random_axes),
                "outputs": {"channels": list(self.channels), "sample_rate": self.sample_rate,
                            "transient": self.transient, "features": list(self.features)}}


def parameter_hash(setup) -> str:
    """SHA-256 (16 hex digits) of a run setup's complete parameter document (every value,
    model option, solver setting and the ``[outputs]`` table:
    :func:`~exudyn_gearbox.parameters.document.parameters_document`), as canonical JSON."""
    from exudyn_gearbox.parameters.document import parameters_document

    text = json.dumps(parameters_document(setup), sort_keys=True, default=json_default)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _read(path: Path) -> tuple[dict, str]:
    from exudyn_gearbox.files import check_input_file

    check_input_file(path, "sweep spec", ParameterError, "a TOML file")  # a folder, a FIFO, a name too long: said so
    try:
        text = path.read_text(encoding="utf-8")
        return tomllib.loads(text), text
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"sweep spec {str(path)!r}: TOML syntax error: {exc}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ParameterError(f"sweep spec {str(path)!r} cannot be read: {exc}") from None


def _base(raw: dict, folder: Path) -> str:
    from exudyn_gearbox.parameters import SHIPPED_SETS

    base = raw.get("base", "default")
    if not isinstance(base, str) or not base:
        raise ParameterError(f"base = {base!r}: must be a shipped set ({', '.join(SHIPPED_SETS)}) or a TOML path")
    from exudyn_gearbox.parameters.loading import SHIPPED_TRAINS

    if base in SHIPPED_SETS or base in SHIPPED_TRAINS:  # a shipped set or gear train
        return base
    path = Path(base)
    if not path.is_absolute():
        path = folder / path
    from exudyn_gearbox.parameters.document import RESULT_SUFFIXES

    if path.suffix not in (".toml", *RESULT_SUFFIXES):
        raise ParameterError(f"base = {base!r}: neither a shipped set ({', '.join(SHIPPED_SETS)}), a .toml file "
                             f"nor a result file ({', '.join(RESULT_SUFFIXES)}) whose parameters to sweep")
    return str(path.resolve())


def _outputs(raw) -> tuple[tuple, float | None, float | None, tuple]:
    from exudyn_gearbox.sweep.features import parse_feature

    if not isinstance(raw, dict):
        raise ParameterError("[outputs] must be a table with channels = [...] (and sample_rate, transient, features)")
    for key in raw:
        if key not in _OUTPUT_KEYS:
            raise ParameterError(f"outputs: unknown key {key!r}; the keys are {', '.join(_OUTPUT_KEYS)}")
    channels = raw.get("channels")
    if not (isinstance(channels, list) and channels and all(isinstance(c, str) for c in channels)):
        raise ParameterError("outputs.channels: must be a non-empty list of channel names "
                             "(exudyn-gearbox info --channels lists them)")
    rate = raw.get("sample_rate")
    rate = None if rate is None else finite_number(rate, "outputs.sample_rate")
    transient = raw.get("transient")
    if transient is not None:
        transient = finite_number(transient, "outputs.transient")
        if transient < 0:
            raise ParameterError(f"outputs.transient = {transient!r} s: must be >= 0")
    features = raw.get("features", ["rms"])
    if not (isinstance(features, list) and all(isinstance(f, str) for f in features)):
        raise ParameterError("outputs.features: must be a list of feature names, e.g. [\"rms\", \"line:f_m\"]")
    for name in features:
        parse_feature(name)  # unknown names and bad line grammar fail here
    return tuple(dict.fromkeys(channels)), rate, transient, tuple(dict.fromkeys(features))


def load_spec(path, progress=None) -> SweepSpec:
    """Read, parse and validate a sweep spec file; every case's parameters are built here.

    Raises :class:`ParameterError` (one line) for a syntax error, an unknown key, a bad axis,
    an axis that may not vary, more than :data:`MAX_CASES` cases, an unknown channel or
    feature, or an invalid case (naming the case and the parameter). ``progress(done, total)``
    is called while the cases are validated (every :data:`PROGRESS_EVERY` cases).
    """
    path = Path(path)
    raw, text = _read(path)
    return spec_from_dict(raw, folder=path.resolve().parent, text=text, name=path.stem, progress=progress)


def spec_from_dict(raw: dict, folder: Path | None = None, text: str = "", name: str = "sweep",
                   progress=None) -> SweepSpec:
    """:func:`load_spec` on an already parsed TOML dict; relative base paths from ``folder``."""
    from exudyn_gearbox import __version__
    from exudyn_gearbox.backends import BACKENDS
    from exudyn_gearbox.parameters import load_run, to_toml_dict
    from exudyn_gearbox.simulation import with_overrides

    for key in raw:
        if key not in _TOP_KEYS:
            raise ParameterError(f"sweep spec: unknown top-level key {key!r}; the keys are {', '.join(_TOP_KEYS)}")
    combine = raw.get("combine", "product")
    if combine not in ("product", "zip"):
        raise ParameterError(f"combine = {combine!r}: must be 'product' or 'zip'")
    seed = raw.get("seed")
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, int) or seed < 0):
        raise ParameterError(f"seed = {seed!r}: must be an integer >= 0")
    backend = raw.get("backend", "numpy")
    if backend not in BACKENDS:
        raise ParameterError(f"backend = {backend!r}: must be one of {', '.join(BACKENDS)}")
    fixed = raw.get("set", {})
    if not isinstance(fixed, dict):
        raise ParameterError("[set] must be a table of dotted path = value")
    axes, random_paths = parse_axes(raw.get("axes"), seed, combine, MAX_CASES)
    for path in axes:
        if path in fixed:
            raise ParameterError(f"{path!r} is both in [set] and in [axes]: give it in one")
    channels, rate, transient, features = _outputs(raw.get("outputs"))
    base = _base(raw, folder or Path.cwd())
    joint = joint_keys(fixed, axes)
    base_run = with_overrides(load_run(base), {k: v for k, v in fixed.items() if k not in joint})
    t_end = base_run.solver.t_end
    if transient is None:
        from exudyn_gearbox.signal import default_transient

        transient = default_transient(t_end)
    if transient >= t_end:
        raise ParameterError(f"outputs.transient = {transient!r} s: must be shorter than solver.t_end = {t_end!r} s")
    _check_outputs(channels, rate, float(transient), features, base_run)  # once, before the cases
    _check_structures(channels, rate, base_run, axes)
    combinations = [{**{k: fixed[k] for k in joint}, **c}
                    for c in axis_combinations(axes, random_paths, combine)]
    cases = _validated_cases(base_run, combinations, backend, progress)
    spec = SweepSpec(name=str(raw.get("name", name)), base=base, combine=combine, seed=seed, backend=backend,
                     fixed=dict(fixed), axes=axes, random_axes=random_paths, channels=channels,
                     sample_rate=rate, transient=float(transient), features=features, cases=cases,
                     text=text)
    digest = hashlib.sha256(json.dumps(
        {"spec": spec.normalised(), "base": to_toml_dict(load_run(base)), "version": __version__},
        sort_keys=True, default=json_default).encode()).hexdigest()
    return _replace_hash(spec, digest)


def _replace_hash(spec: SweepSpec, digest: str) -> SweepSpec:
    import dataclasses

    return dataclasses.replace(spec, spec_hash=digest)


def _validated_cases(base_run, combinations: list[dict], backend: str, progress=None) -> tuple[Case, ...]:
    """Every case's run setup built and checked (:func:`_check_case`), in case order.

    1.5-5 ms per case (:data:`MAX_CASES`): 100,000 cases take minutes, so
    ``progress(done, total)`` is called every :data:`PROGRESS_EVERY` cases and at the end.
    The first invalid case raises, naming the case and the parameter."""
    total = len(combinations)
    cases = []
    for i, values in enumerate(combinations):
        case = Case(i, values, base_run)
        try:
            _check_case(case.setup, backend)
        except ParameterError as exc:
            raise ParameterError(f"{case.label()}: {exc}") from None
        cases.append(case)
        if progress is not None and ((i + 1) % PROGRESS_EVERY == 0 or i + 1 == total):
            progress(i + 1, total)
    return tuple(cases)


def _check_case(setup, backend: str) -> None:
    """The checks of a case (a run setup) that need no mesh-stiffness table: the backend's
    solver method and options (:func:`~exudyn_gearbox.simulation.check_backend`, in spec keys),
    gear-pair validity."""
    from exudyn_gearbox.physics.validity import check_gear_pair
    from exudyn_gearbox.simulation import check_backend

    try:
        check_backend(setup.solver, backend)
    except ParameterError as exc:
        raise ParameterError(spec_advice(str(exc))) from None
    from exudyn_gearbox.parameters.train_run import is_train

    p = setup.params
    for pair in ([p.pair(m.name) for m in p.meshes] if is_train(p) else [p.gear]):  # a train: every mesh's
        check_gear_pair(pair)


def spec_advice(message: str) -> str:
    """``message`` with the command-line options it advises (``--method radau``, ``--dt 2.5e-06``,
    ``--backend numpy``: the words of ``simulate``) replaced by the spec keys that set the same
    (``"solver.method" = "radau"``): ``sweep`` has no such options. Other text is kept."""
    from exudyn_gearbox.backends import ALL_METHODS, BACKENDS

    keys, used = _spec_keys(), []

    def key(match) -> str:
        path, value = keys[match.group(1)], match.group(2)
        used.append(path)
        name = path if path == "backend" else f'"{path}"'
        if value is None:
            return name
        if _is_number(value):
            return f"{name} = {value}"
        if value in ALL_METHODS or value in BACKENDS:
            return f'{name} = "{value}"'
        return f"{name} {value}"  # a following word, not the option's value

    pattern = r"(" + "|".join(re.escape(o) for o in keys) + r")(?![\w-])(?: ([\w.+-]+))?"
    text = re.sub(pattern, key, message)
    if not used:
        return message
    where = [f'"{p}" in [set]' + ("" if p in FIXED_PATHS else " or [axes]") for p in dict.fromkeys(used)
             if p != "backend"] + (["backend at its top level"] if "backend" in used else [])
    return f"{text} (keys of the sweep spec: {', '.join(where)})"


def _spec_keys() -> dict[str, str]:
    """Command-line option -> the spec key that sets the same: the flags of
    :data:`~exudyn_gearbox.simulation.OVERRIDE_ALIASES` (``--method`` -> ``solver.method``) and
    ``--backend`` -> the spec's top-level ``backend``."""
    from exudyn_gearbox.simulation import OVERRIDE_ALIASES

    return {f"--{k.replace('_', '-')}": path for k, path in OVERRIDE_ALIASES.items()} | {"--backend": "backend"}


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


STRUCTURAL_AXIS = re.compile(r"^planetary\.[^.]+\.planets$")
"""Axes that change a model's DOFs and channels (a stage's planet count): the channels must
exist in each of their values' models, not only in the base's."""


def _check_structures(channels: tuple, rate: float | None, base_run, axes: dict) -> None:
    """Refuse, before any case runs, a channel that one value of a structural axis
    (:data:`STRUCTURAL_AXIS`) does not have: every case stores the same channels."""
    from exudyn_gearbox.outputs import OutputSpec, resolve
    from exudyn_gearbox.simulation import system_for, with_overrides

    for path, values in axes.items():
        if not STRUCTURAL_AXIS.match(path):
            continue
        for value in dict.fromkeys(values):
            run = with_overrides(base_run, {path: value})
            try:
                resolve(OutputSpec(channels, rate), system_for(run.params, run.solver.t_end), run.solver)
            except ParameterError as exc:
                raise ParameterError(f"outputs.channels with {path} = {value!r}: {exc}") from None


def _check_outputs(channels: tuple, rate: float | None, transient: float, features: tuple, base_run) -> None:
    """Channels against the model's registry, the sample rate [Hz] against dt, features against
    both (``transient`` [s] before them), for the run setup ``base_run``."""
    from exudyn_gearbox.frequencies import named_frequencies
    from exudyn_gearbox.outputs import OutputSpec, resolve
    from exudyn_gearbox.simulation import system_for
    from exudyn_gearbox.sweep.features import check_features

    solver = base_run.solver
    system = system_for(base_run.params, solver.t_end)  # kept: a case with the base's physics reuses it
    dt, t_end = solver.dt, solver.t_end
    resolve(OutputSpec(channels, rate), system, solver)
    n_after = int(math.floor((t_end - transient) * (rate or 1.0 / dt) * (1 + 1e-12))) + 1
    check_features(features, channels, n_after, len(base_run.params.bearings), named_frequencies(system).names)
