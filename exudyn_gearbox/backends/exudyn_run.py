"""One run of a built gearbox with Exudyn's solver, and its result.

:func:`run` is :meth:`ExudynGearbox.simulate <exudyn_gearbox.backends.exudyn_builder.ExudynGearbox.simulate>`:
it sets up Exudyn's fixed-step solver (:func:`simulation_settings`), installs the fast form of
the force user functions for the run, solves, and turns the three state sensors into the
shared :class:`~exudyn_gearbox.results.SimulationResult` (:func:`stored_states`,
:func:`~exudyn_gearbox.outputs.make_result`).

Solvers: ``"rk4"`` is Exudyn's explicit RK44 with a fixed step; ``"generalized-alpha"`` is
Exudyn's implicit generalized-alpha method with a fixed step. Any other method raises
:class:`~exudyn_gearbox.errors.ParameterError` naming the methods this backend has and the
backend that has the one asked for (:func:`exudyn_solver_type`). A state that becomes
non-finite or leaves the physical range (1 mm, 1 rad; the numpy backend's bounds,
:mod:`exudyn_gearbox.model.divergence`) stops the run from inside the user function and raises
:class:`~exudyn_gearbox.errors.SimulationUnstable` naming the time, the DOF and a step to try
(:func:`unstable_message`); a failure of Exudyn's solver itself raises the same error.
"""

from __future__ import annotations

import math
import signal
import time as _time

import exudyn as exu
import numpy as np

from exudyn_gearbox._compiled import compile_seconds
from exudyn_gearbox.backends import REGISTRY, backends_with_method
from exudyn_gearbox.backends.exudyn_user_functions import (
    INT_OFFSET as _I,
    RUN_COUNTERS,
    Diverged,
    Interrupted,
)
from exudyn_gearbox.errors import ParameterError, SimulationUnstable

# the numpy backend's divergence bounds, so that both backends call the same run unstable
from exudyn_gearbox.model.divergence import diverged
from exudyn_gearbox.model.stability import largest_step_estimate, require_explicit_stable
from exudyn_gearbox.outputs import OutputSpec, make_result, resolve, rows_from_histories
from exudyn_gearbox.results import SimulationResult

NAME = "exudyn"
METHODS = REGISTRY[NAME].methods
"""Solvers of this backend (``solver.method``)."""

DEFAULT_SPECTRAL_RADIUS = 0.9
"""Spectral radius at infinite frequency of the generalized-alpha method (Exudyn's default)."""


def run(gearbox, settings, progress=None, outputs: OutputSpec | None = None,
        spectral_radius: float = DEFAULT_SPECTRAL_RADIUS,
        state_access: str = "auto", check_stability: bool = True) -> SimulationResult:
    """Integrate ``gearbox`` (an ExudynGearbox) from its initial state; the parameters are
    those of :meth:`ExudynGearbox.simulate`."""
    system = gearbox.system
    solver_type = exudyn_solver_type(settings.method)
    resolved = resolve(outputs, system, settings)
    if not 0.0 <= spectral_radius <= 1.0:
        raise ParameterError(f"spectral_radius = {spectral_radius!r}: must be in [0, 1]")
    n_steps = round(settings.t_end / settings.dt)
    dt = settings.dt
    t_end = n_steps * dt
    ss = simulation_settings(solver_type, n_steps, t_end, dt, spectral_radius)

    if state_access not in ("auto", "views", "plain"):
        raise ParameterError(f"state_access = {state_access!r}: must be auto, views or plain")
    explicit = solver_type == exu.DynamicSolverType.RK44
    if explicit and check_stability:
        require_explicit_stable(system, dt)
    if state_access == "auto":
        state_access = "views" if explicit else "plain"
    # Exudyn's explicit solvers store zero accelerations with the initial values
    a0 = gearbox.accelerations(t=0.0) if explicit else None
    gearbox.select_user_function(state_access)
    forces = gearbox._force_objects
    for force in forces:
        for key in RUN_COUNTERS:
            force.ints[_I[key]] = 0
    gearbox._views[0] = gearbox._views[1] = None
    events = gearbox._events
    events.diverged_at = None
    events.progress = progress
    events.t_end = t_end
    if progress is not None:
        calls = 5 if solver_type == exu.DynamicSolverType.RK44 else 3
        interval = max(1, (n_steps * calls) // 100)
        first = forces[0].ints  # one object reports progress
        first[_I["countdown"]] = first[_I["interval"]] = interval
    start = _time.perf_counter()
    compiled_before = compile_seconds()
    failure = None
    printing = exu.config.printToConsole
    exu.config.printToConsole = False  # the solver's "DYNAMIC SOLVER FAILED" banner
    events.interrupted = False
    previous_handler = events.catch_interrupt(forces if gearbox.nonlinear else ())
    try:
        ok = gearbox.mbs.SolveDynamic(ss, solverType=solver_type, storeSolver=False)
        if not ok:
            failure = "Exudyn's solver reported failure"
    except exu.ExudynError as err:
        cause = err.__cause__
        if cause is not None and not isinstance(cause, (Diverged, Interrupted)):
            raise  # an error in some Python user function: a bug, not an instability
        failure = str(err).splitlines()[0]
    finally:
        exu.config.printToConsole = printing
        events.progress = None
        if previous_handler is not None:
            signal.signal(signal.SIGINT, previous_handler)
    if events.interrupted:
        gearbox.select_user_function("plain")
        raise KeyboardInterrupt("Exudyn run interrupted")
    wall = _time.perf_counter() - start
    compiled = compile_seconds() - compiled_before
    # back to the plain form: the views are valid for this run only, and a later solve
    # of this mbs (by the user, or by another gearbox built into it) must not read them
    gearbox.select_user_function("plain")
    calls = sum(int(f.ints[_I["calls"]]) for f in forces)

    limits = gearbox._limits
    if events.diverged_at is not None:
        t_bad, i_bad = events.diverged_at
        raise SimulationUnstable(unstable_message(system, settings, t_bad, i_bad, "diverged"))
    q, v, a, time = stored_states(gearbox)
    if failure is not None:
        t_fail = float(time[-1]) if time.size else 0.0
        i_bad = _worst_dof(q[-1], limits) if time.size else 0
        raise SimulationUnstable(unstable_message(system, settings, t_fail, i_bad, failure))
    bad = _first_bad(q, v, limits)
    if bad is not None:
        row, i_bad = bad
        raise SimulationUnstable(unstable_message(system, settings, float(time[row]), i_bad, "diverged"))
    if time.size != n_steps + 1:
        raise SimulationUnstable(
            f"Exudyn stored {time.size} samples for {n_steps} steps of dt = {dt:.3g} s; "
            "the solver stopped early"
        )
    if a0 is not None:
        a[0] = a0
    if progress is not None:
        progress(1.0)
    meta = {
        "backend": "exudyn",
        "solver": "rk4" if explicit else "generalized-alpha",
        "exudyn_solver": str(solver_type).split(".")[-1],
        "dt_s": dt,
        "t_end_s": t_end,
        "coupling": system.coupling,
        "steps": n_steps,
        "wall_time_s": wall,
        "compile_time_s": compiled,
        "loop_time_s": wall - compiled,
        "us_per_step": 1e6 * wall / max(n_steps, 1),
        "user_function_calls": calls,
        "user_function_cache_hits": sum(int(f.ints[_I["hits"]]) for f in forces),
        "connectors": gearbox.connectors,
        "exudyn_version": exu.__version__,
    }
    if solver_type == exu.DynamicSolverType.GeneralizedAlpha:
        meta["spectral_radius"] = spectral_radius
    every = resolved.store_every
    q, v, a, time = q[::every], v[::every], a[::every], time[::every]
    rows = rows_from_histories(system, resolved, time, q, v, a)
    return make_result(system, time, rows, resolved, meta)


def stored_states(gearbox):
    """(q, v, a, time) in DOF order from the three state sensors of ``gearbox``."""
    cols = 1 + gearbox._local
    mbs = gearbox.mbs
    data = [mbs.GetSensorStoredData(gearbox.sensors[key]) for key in ("q", "v", "a")]
    rows = min(d.shape[0] if np.ndim(d) == 2 else 0 for d in data)
    if rows == 0:
        empty = np.zeros((0, gearbox.system.n_dof))
        return empty, empty, empty, np.zeros(0)
    time = np.array(data[0][:rows, 0])
    q, v, a = (np.take(d[:rows], cols, axis=1) for d in data)
    return q, v, a, time


def exudyn_solver_type(method: str):
    """Exudyn solver for a SolverSettings.method; other methods are refused, naming who has them."""
    if method == "rk4":
        return exu.DynamicSolverType.RK44
    if method == "generalized-alpha":
        return exu.DynamicSolverType.GeneralizedAlpha
    message = backends_with_method(method, NAME)
    if method == "rk4-aligned":
        message += (" (Exudyn's fixed-step solvers cannot split steps at the mesh-stiffness jumps)")
    raise ParameterError(message)


def simulation_settings(solver_type, n_steps: int, t_end: float, dt: float, spectral_radius: float):
    """Exudyn's ``SimulationSettings`` of a fixed-step run of ``n_steps`` steps of ``dt`` [s] to
    ``t_end`` [s], sensors written every step, one thread, no files."""
    ss = exu.SimulationSettings()
    ti = ss.timeIntegration
    ti.numberOfSteps = n_steps
    ti.startTime = 0.0
    ti.endTime = t_end
    ti.verboseMode = 0
    ti.stepInformation = 0
    ti.automaticStepSize = False
    ti.adaptiveStep = False  # fixed steps: samples on the dt grid, failures reported, not hidden
    ti.explicit.computeEndOfStepAccelerations = True  # a at the stored states (5 calls per step)
    ti.explicit.useLieGroupIntegration = False
    ti.generalizedAlpha.spectralRadius = spectral_radius
    ti.generalizedAlpha.computeInitialAccelerations = True
    ss.solution.file.write = False
    ss.solution.sensors.writePeriod = dt
    ss.parallel.numberOfThreads = 1
    ss.show.computationTime = False
    return ss


def unstable_message(system, settings, t: float, dof: int, what: str) -> str:
    """The one-line error of a run that became unstable at ``t`` [s] in DOF number ``dof``, with
    a step to try (a quarter of the step, or half the linearised system's RK4 limit)."""
    name = system.dof_names[dof]
    dt = settings.dt
    suggestion = dt / 4
    if settings.method == "rk4":
        try:  # the largest stable RK4 step of the linearised system, if it can be had
            limit = largest_step_estimate(system)
        except Exception:  # noqa: BLE001 - only a hint; dt / 4 then
            limit = math.inf
        suggestion = min(suggestion, 0.5 * limit)
        alternative = "or use the implicit solver (--method generalized-alpha)"
    else:
        alternative = "or check the parameter set"
    if what == "diverged":
        what = "became non-finite or left the physical range"
    return (
        f"simulation unstable (Exudyn {settings.method}): {name} {what} at t = {t:.6g} s "
        f"with dt = {dt:.3g} s; reduce the step (try --dt {_round_down(suggestion):.3g}) "
        f"{alternative}"
    )


def _first_bad(q: np.ndarray, v: np.ndarray, limits: np.ndarray):
    """(row, dof) of the first stored state that is non-finite or out of range, or None."""
    bad = diverged(q, v, limits)
    if not bad.any():
        return None
    row = int(np.argmax(bad.any(axis=1)))
    return row, int(np.argmax(bad[row]))


def _worst_dof(q: np.ndarray, limits: np.ndarray) -> int:
    ratio = np.where(np.isfinite(q), np.abs(q) / limits, np.inf)
    return int(np.argmax(ratio))


def _round_down(x: float) -> float:
    """x rounded down to 1, 2 or 5 times a power of ten (a readable step suggestion)."""
    if not (x > 0 and math.isfinite(x)):
        return x
    e = math.floor(math.log10(x))
    for m in (5.0, 2.0, 1.0):
        if m * 10**e <= x:
            return m * 10**e
    return 10**e
