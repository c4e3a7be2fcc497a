"""Solver backends and the contract they implement.

A backend is a module with

* ``NAME``: its name (``"numpy"``, ``"exudyn"``);
* ``METHODS``: the ``solver.method`` values it runs;
* ``simulate(system, settings, progress=None, outputs=None, **options) -> SimulationResult``,
  integrating with the :class:`~exudyn_gearbox.parameters.run_setup.SolverSettings` ``settings``
  (required: the system holds the physics only) and honouring the
  :class:`~exudyn_gearbox.outputs.OutputSpec`. Its options are listed in
  :data:`REGISTRY` (they are also the keys of the ``[solver.<name>]`` table of a parameter set);
  :func:`resolve_options` refuses any other with a clear error, not a ``TypeError``.

:data:`REGISTRY` lists them with their methods and a line of help, so that the command line's
``--backend`` and ``--method`` choices come from here; importing a backend is left to
:func:`get_backend` (the Exudyn one imports Exudyn).

* ``numpy``: :mod:`exudyn_gearbox.backends.numpy_backend` (compiled reference, scipy stiff solvers)
* ``exudyn``: :mod:`exudyn_gearbox.backends.exudyn_backend` (with its ``exudyn_*`` modules, the only
  ones importing Exudyn)
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass

from exudyn_gearbox.errors import ParameterError


@dataclass(frozen=True)
class BackendInfo:
    """A backend's name, module, methods and options, known without importing it."""

    name: str
    module: str
    methods: tuple[str, ...]
    help: str
    options: tuple[str, ...] = ()
    """Keyword options of its ``simulate`` (also the keys of ``[solver.<name>]`` in a set)."""


REGISTRY: dict[str, BackendInfo] = {
    "numpy": BackendInfo("numpy", "exudyn_gearbox.backends.numpy_backend",
                         ("rk4", "rk4-aligned", "radau", "bdf"),
                         "compiled numba/numpy reference: fixed-step RK4 (plain or mesh-aligned), "
                         "scipy's Radau and BDF for stiff sets",
                         ("engine", "check_stability", "store_every")),
    "exudyn": BackendInfo("exudyn", "exudyn_gearbox.backends.exudyn_backend",
                          ("rk4", "generalized-alpha"),
                          "the Exudyn multibody engine: explicit RK44 or implicit generalized-alpha, "
                          "fixed step",
                          ("spectral_radius", "state_access", "check_stability", "connectors")),
}
BACKENDS = tuple(REGISTRY)
ALL_METHODS = tuple(dict.fromkeys(m for info in REGISTRY.values() for m in info.methods))


def backends_with_method(method: str, backend: str) -> str:
    """The error message for ``method`` on ``backend``: which backends have it."""
    having = [name for name, info in REGISTRY.items() if method in info.methods]
    if not having:
        return (f"solver.method = {method!r} is not a solver of any backend; "
                f"methods: {', '.join(ALL_METHODS)}")
    own = REGISTRY[backend].methods
    return (f"solver.method = {method!r} is not supported by the {backend} backend; use "
            f"{' or '.join(repr(m) for m in own)} with it (--method {' | --method '.join(own)}), "
            f"or {method!r} with the {' or '.join(having)} backend (--backend {having[0]})")


def get_backend(name: str):
    """The backend module called ``name``."""
    if name not in REGISTRY:
        raise ParameterError(f"backend = {name!r}: must be one of {', '.join(BACKENDS)}")
    return importlib.import_module(REGISTRY[name].module)


def resolve_options(name: str, from_parameters: dict, explicit: dict) -> dict:
    """The options a run passes to backend ``name``: its ``[solver.<name>]`` table of the
    parameter set, overridden by ``explicit`` keyword options; every table must name a backend
    and every key must be one of that backend's options (one-line errors with the valid ones)."""
    import difflib

    for table in from_parameters:
        if table not in REGISTRY:
            raise ParameterError(f"[solver.{table}]: there is no backend {table!r}; backend tables are "
                                 f"{', '.join(f'[solver.{b}]' for b in BACKENDS)}")
    options = {**from_parameters.get(name, {}), **explicit}
    valid = REGISTRY[name].options
    for key in options:
        if key not in valid:
            near = difflib.get_close_matches(key, valid, n=1, cutoff=0.5)
            hint = f" (did you mean {near[0]!r}?)" if near else ""
            raise ParameterError(f"solver.{name}.{key}: the {name} backend has no option {key!r}{hint}; "
                                 f"its options: {', '.join(valid)}")
    return options
