"""The numpy/numba reference backend: fixed-step RK4 (plain or mesh-aligned) and scipy's stiff solvers.

* ``rk4``: the classical Runge-Kutta method with a fixed step, as in the paper, the whole step
  loop compiled with numba. Stage times are ``t0 + n dt`` (+ dt/2, + dt), not accumulated.
* ``rk4-aligned``: the same, but each step is split where the set of tooth pairs in contact
  changes (located by bisection, with Delta a frozen at the sub-step start), and within each
  sub-step the contact set is frozen. A mesh-stiffness jump then never falls inside a stage,
  which restores fourth order (``docs/model.md``, "Numerics"). Spall edges are located the
  same way, and the state events of separating teeth (a flank closing or opening) by retaking
  the sub-step at bisected lengths (``docs/model.md`` section 8, "Event location").
* ``radau``, ``bdf``: :func:`scipy.integrate.solve_ivp` with the compiled right-hand side,
  for stiff sets such as ``printed``; output sampled every ``dt``.
* ``engine="python"`` runs RK4 on the plain-numpy right-hand side
  (:func:`~exudyn_gearbox.model.equations.acceleration_reference`): slow, for checks and the
  benchmark.

Before an explicit run, the largest eigenvalue of the system linearised at its static
equilibrium is compared with RK4's stability limit; a set that cannot be stable at ``dt`` stops
at once with :class:`StiffSystemError`. During a run, a state that becomes non-finite or leaves
the physical range stops with :class:`SimulationUnstable` naming the time and the DOF.
"""

from __future__ import annotations

import time as _time

import numpy as np

from exudyn_gearbox._compiled import compile_seconds
from exudyn_gearbox.backends import REGISTRY
from exudyn_gearbox.errors import ParameterError, SimulationUnstable
from exudyn_gearbox.model.equations import acceleration_reference
from exudyn_gearbox.model.linear_structure import linear_arguments
from exudyn_gearbox.model.divergence import diverged, state_limits
from exudyn_gearbox.model.stability import require_explicit_stable
from exudyn_gearbox.outputs import OutputSpec, make_result, resolve, rows_from_histories
from exudyn_gearbox.results import SimulationResult

NAME = "numpy"
METHODS = REGISTRY[NAME].methods
"""Solvers of this backend (``solver.method``)."""


def _unstable_message(system, status: int, t: float, dof: int, dt: float) -> str:
    name = system.dof_names[dof]
    what = "became non-finite" if status == 1 else "left the physical range"
    return (
        f"simulation unstable: {name} {what} at t = {t:.6g} s with dt = {dt:.3g} s; "
        f"reduce the step (try --dt {dt / 4:.3g}) or use a stiff solver (--method radau)"
    )


def simulate(system, settings, progress=None, outputs: OutputSpec | None = None,
             store_every: int | None = None, engine: str = "numba",
             check_stability: bool = True) -> SimulationResult:
    """Integrate the gearbox from the zero initial state (as the paper).

    Parameters
    ----------
    system : GearboxSystem
        From :func:`~exudyn_gearbox.model.system.build_system`.
    settings : SolverSettings
        Method, step, end time and tolerances (a run setup's ``solver``; the model options
        are the system's).
    progress : callable, optional
        Called as ``progress(fraction)`` during the run.
    outputs : OutputSpec, optional
        Channels and sample rate to keep (default: every channel at every step).
    store_every : int, optional
        Keep every n-th step (an alternative to ``outputs.sample_rate``).
    engine : {"numba", "python"}
        Compiled loop, or RK4 on the plain-numpy right-hand side (slow reference).
    check_stability : bool
        Refuse an explicit run that cannot be stable (see :func:`stability_check`).
    """
    if settings.method not in METHODS:
        from exudyn_gearbox.backends import backends_with_method

        raise ParameterError(backends_with_method(settings.method, NAME))
    if store_every is not None:
        if not (isinstance(store_every, int) and store_every >= 1):
            raise ParameterError(f"store_every = {store_every!r}: must be an integer >= 1")
        if outputs is not None and outputs.sample_rate is not None:
            raise ParameterError("give store_every or outputs.sample_rate, not both")
        outputs = OutputSpec(None if outputs is None else outputs.channels,
                             1.0 / (store_every * settings.dt))
    refusal = getattr(system, "aligned_refusal", None)
    if settings.method == "rk4-aligned" and refusal:
        raise ParameterError(refusal)
    resolved = resolve(outputs, system, settings)
    if engine not in ("numba", "python"):
        raise ParameterError(f"engine = {engine!r}: must be 'numba' or 'python'")
    start = _time.perf_counter()
    compiled_before = compile_seconds()
    if settings.method in ("radau", "bdf"):
        t, rows, info = _run_scipy(system, settings, progress, resolved)
    else:
        if check_stability:
            require_explicit_stable(system, settings.dt)
        if engine == "python":
            if settings.method != "rk4":
                raise ParameterError("engine='python' supports method 'rk4' only")
            t, rows, info = _run_rk4_python(system, settings, progress, resolved)
        else:
            t, rows, info = _run_rk4_compiled(system, settings, progress, resolved)
    wall = _time.perf_counter() - start
    compile_time = compile_seconds() - compiled_before
    meta = {"backend": NAME, "engine": engine, "solver": settings.method, "dt_s": settings.dt,
            "t_end_s": settings.t_end, "coupling": system.coupling, "wall_time_s": wall,
            "compile_time_s": compile_time, "loop_time_s": wall - compile_time}
    meta.update(info)
    return make_result(system, t, rows, resolved, meta)


PROGRESS_STEP_ADAPTIVE = 1e-3
"""An adaptive run reports progress every this fraction of its simulated time [-]: often enough
for :class:`~exudyn_gearbox.runtime.RunRate` to rate a stiff run a few seconds in."""


def _n_steps(settings) -> int:
    return int(round(settings.t_end / settings.dt))


def _selections(system, resolved):
    return tuple(resolved.select(source, system) for source in ("q", "v", "a", "aux"))


def _times(n: int, every: int, dt: float) -> np.ndarray:
    """Sample times [s] of every ``every``-th step: (step index) * dt, as the integrators use."""
    return (np.arange(n) * every) * dt


def _run_rk4_compiled(system, settings, progress, resolved):
    kernel = system.kernel
    n_steps = _n_steps(settings)
    dt = settings.dt
    every = resolved.store_every
    lin = linear_arguments(system)
    data, idx = system.force_data, system.force_index
    n = system.n_dof
    aligned = settings.method == "rk4-aligned"
    n_store = n_steps // every + 1
    q_sel, v_sel, a_sel, aux_sel = _selections(system, resolved)
    out_q = np.empty((q_sel.size, n_store))
    out_v = np.empty((v_sel.size, n_store))
    out_a = np.empty((a_sel.size, n_store))
    out_aux = np.empty((aux_sel.size, n_store))
    q = np.zeros(n)
    v = np.zeros(n)
    limits = state_limits(system)
    chunk = max(1, min(n_steps, 20000))
    done = 0
    advance = kernel.rk4_aligned_chunk if aligned else kernel.rk4_chunk
    advance(0.0, dt, 0, 0, q, v, lin, data, idx, limits, every, q_sel, v_sel,
            a_sel, aux_sel, out_q, out_v, out_a, out_aux, 0)  # compiles, or loads the cache
    loop_start = _time.perf_counter()
    while done < n_steps:
        m = min(chunk, n_steps - done)
        status, step, dof = advance(0.0, dt, done, m, q, v, lin, data, idx, limits,
                                    every, q_sel, v_sel, a_sel, aux_sel, out_q, out_v,
                                    out_a, out_aux, (done + every - 1) // every)
        if status:
            raise SimulationUnstable(_unstable_message(system, status, step * dt, dof, dt))
        done += m
        if progress:
            progress(done / n_steps)
    # final state
    acc = np.empty(n)
    aux = np.empty(kernel.N_AUX)
    kernel.acceleration(n_steps * dt, q, v, lin, data, idx, -1, acc, aux)
    if n_steps % every == 0:
        out_q[:, -1], out_v[:, -1], out_a[:, -1], out_aux[:, -1] = (
            q[q_sel], v[v_sel], acc[a_sel], aux[aux_sel])
    loop_time = _time.perf_counter() - loop_start
    rows = {"q": out_q, "v": out_v, "a": out_a, "aux": out_aux}
    return _times(n_store, every, dt), rows, {"steps": n_steps, "loop_time_s": loop_time}


def _run_rk4_python(system, settings, progress, resolved):
    n_steps = _n_steps(settings)
    dt = settings.dt
    every = resolved.store_every
    n = system.n_dof
    n_store = n_steps // every + 1
    out_q = np.empty((n_store, n))
    out_v = np.empty_like(out_q)
    out_a = np.empty_like(out_q)
    q = np.zeros(n)
    v = np.zeros(n)
    limits = state_limits(system)
    f = acceleration_reference
    for step in range(n_steps + 1):
        t = step * dt
        a1 = f(system, t, q, v)
        if step % every == 0:
            out_q[step // every], out_v[step // every] = q, v
            out_a[step // every] = a1
        if step == n_steps:
            break
        q2, v2 = q + 0.5 * dt * v, v + 0.5 * dt * a1
        a2 = f(system, t + 0.5 * dt, q2, v2)
        q3, v3 = q + 0.5 * dt * v2, v + 0.5 * dt * a2
        a3 = f(system, t + 0.5 * dt, q3, v3)
        q4, v4 = q + dt * v3, v + dt * a3
        a4 = f(system, t + dt, q4, v4)
        q = q + dt / 6 * (v + 2 * v2 + 2 * v3 + v4)
        v = v + dt / 6 * (a1 + 2 * a2 + 2 * a3 + a4)
        bad = diverged(q, v, limits)
        if bad.any():
            i = int(np.argmax(bad))
            status = 1 if not (np.isfinite(q[i]) and np.isfinite(v[i])) else 2
            raise SimulationUnstable(_unstable_message(system, status, (step + 1) * dt, i, dt))
        if progress and step % 1000 == 0:
            progress(step / n_steps)
    t = _times(n_store, every, dt)
    aux = system.kernel.aux_history(t, out_q, out_v, system.force_data, system.force_index)
    return t, rows_from_histories(system, resolved, t, out_q, out_v, out_a, aux), {"steps": n_steps}


def _run_scipy(system, settings, progress, resolved):
    from scipy.integrate import solve_ivp

    kernel = system.kernel
    lin = linear_arguments(system)
    data, idx = system.force_data, system.force_index
    n = system.n_dof
    acc = np.empty(n)
    aux = np.empty(kernel.N_AUX)
    t_end = settings.t_end
    last = [0.0]

    def rhs(t, y):
        kernel.acceleration(t, y[:n].copy(), y[n:].copy(), lin, data, idx, -1, acc, aux)
        if progress and t - last[0] > PROGRESS_STEP_ADAPTIVE * t_end:
            last[0] = t
            progress(min(t / t_end, 1.0))
        return np.concatenate([y[n:], acc])

    n_out = _n_steps(settings) // resolved.store_every + 1
    t_eval = _times(n_out, resolved.store_every, settings.dt)
    t_eval = t_eval[t_eval <= t_end * (1 + 1e-12)]
    sol = solve_ivp(rhs, (0.0, float(t_eval[-1])), np.zeros(2 * n), method=settings.method.upper()
                    if settings.method == "bdf" else "Radau", t_eval=t_eval, rtol=settings.rtol,
                    atol=settings.atol)
    if not sol.success:
        raise SimulationUnstable(f"stiff solver {settings.method} failed: {sol.message}")
    y = sol.y.T
    if not np.all(np.isfinite(y)):
        raise SimulationUnstable(f"stiff solver {settings.method} produced non-finite values")
    q, v = np.ascontiguousarray(y[:, :n]), np.ascontiguousarray(y[:, n:])
    a = np.empty_like(q)
    aux_all = np.empty((q.shape[0], kernel.N_AUX))
    for i, t in enumerate(sol.t):
        kernel.acceleration(t, q[i], v[i], lin, data, idx, -1, acc, aux_all[i])
        a[i] = acc
    if progress:
        progress(1.0)
    return sol.t, rows_from_histories(system, resolved, sol.t, q, v, a, aux_all), {
        "steps": int(sol.t.size - 1), "rhs_evaluations": int(sol.nfev),
        "jacobian_evaluations": int(sol.njev)}
