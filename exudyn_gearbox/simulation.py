"""The one entry point of the data flow: parameters -> system -> backend -> result.

A run is a pure function of its inputs (parameters, backend, solver settings), so runs can be
farmed out to a process pool or a cluster as they are.
"""

from __future__ import annotations

from collections.abc import Mapping

from exudyn_gearbox.backends import REGISTRY, backends_with_method, get_backend, resolve_options
from exudyn_gearbox.errors import ParameterError
from exudyn_gearbox.model.system import build_system
from exudyn_gearbox.outputs import OutputSpec
from exudyn_gearbox.parameters import GearboxParameters, load_parameters, override_parameters
from exudyn_gearbox.results import SimulationResult


#: The keyword shortcuts of :func:`with_overrides` (and the CLI flags ``--speed-hz`` ...) and
#: the parameter path each one sets.
OVERRIDE_ALIASES: dict[str, str] = {
    "speed_hz": "operating.input_speed",
    "load_nm": "operating.load_torque",
    "t_end": "solver.t_end",
    "dt": "solver.dt",
    "coupling": "solver.coupling",
    "method": "solver.method",
}


def with_overrides(params: GearboxParameters, overrides: Mapping[str, object] | None = None, *,
                   speed_hz=None, load_nm=None, t_end=None, dt=None, coupling=None,
                   method=None) -> GearboxParameters:
    """Copy of ``params`` with values set by dotted path, validated as the TOML loader does.

    ``overrides`` maps TOML paths to values, e.g. ``{"bearings.1.radial_clearance": 2e-5,
    "operating.input_speed": 40.0, "solver.t_end": 0.5}``; angles only under their ``_deg``
    key. The keywords are shortcuts for the paths of :data:`OVERRIDE_ALIASES`; a keyword and
    its path given together raise :class:`ParameterError`. Bad paths and values raise a
    one-line :class:`ParameterError` (the nearest valid path for an unknown one).
    """
    paths = dict(overrides or {})
    given = {"speed_hz": speed_hz, "load_nm": load_nm, "t_end": t_end, "dt": dt,
             "coupling": coupling, "method": method}
    for keyword, value in given.items():
        if value is None:
            continue
        path = OVERRIDE_ALIASES[keyword]
        if path in paths:
            raise ParameterError(f"{keyword}={value!r} and {path!r} = {paths[path]!r} both given: "
                                 "they set the same value; give one")
        paths[path] = float(value) if keyword in ("speed_hz", "load_nm", "t_end", "dt") else value
    return override_parameters(params, paths)


def check_backend(params: GearboxParameters, backend: str, explicit: Mapping[str, object] | None = None) -> dict:
    """The options a run of ``params`` passes to ``backend`` (:func:`resolve_options`: its
    ``[solver.<backend>]`` table under ``explicit``), after checking that the backend exists and
    runs ``params.solver.method``. One-line :class:`ParameterError` otherwise; the backend is not
    imported (a sweep checks each case with this before anything runs)."""
    if backend not in REGISTRY:
        raise ParameterError(f"backend = {backend!r}: must be one of {', '.join(REGISTRY)}")
    options = resolve_options(backend, params.solver.backend_options or {}, dict(explicit or {}))
    if params.solver.method not in REGISTRY[backend].methods:
        raise ParameterError(backends_with_method(params.solver.method, backend))
    return options


def simulate(params: GearboxParameters | str = "default", backend: str = "numpy",
             progress=None, outputs: OutputSpec | None = None, **backend_options) -> SimulationResult:
    """Simulate a parameter set on a backend; returns the shared :class:`SimulationResult`.

    ``params`` may be a :class:`GearboxParameters` or a set name / TOML path / result file;
    ``outputs`` chooses the channels and sample rate kept (default: the set's ``[outputs]``
    table, every channel at every step unless the set says otherwise); ``backend_options`` are
    the backend's own,
    over those of the set's ``[solver.<backend>]`` table (checked: an unknown one is an error
    naming the valid ones).
    """
    if not isinstance(params, GearboxParameters):
        params = load_parameters(params)
    if outputs is None:  # the set's [outputs] table (a result file's: the same channels again)
        outputs = OutputSpec(params.outputs.channels, params.outputs.sample_rate)
    module = get_backend(backend)
    options = check_backend(params, backend, backend_options)
    system = build_system(params)
    return module.simulate(system, params.solver, progress=progress, outputs=outputs, **options)
