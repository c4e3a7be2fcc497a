"""Exudyn's view of a built gearbox at one state: linearised matrices and accelerations.

:func:`linearize` is Exudyn's ``ComputeLinearizedSystem`` (forward differences of its own
residual, step :data:`LINEARIZATION_EPSILON`) and :func:`accelerations` its mass matrix and ODE2
right-hand side solved for the accelerations, both permuted into DOF order. They serve the
cross-validation against the numpy model (:mod:`exudyn_gearbox.compare`, the modal analysis);
:class:`~exudyn_gearbox.backends.exudyn_builder.ExudynGearbox` has them as methods.
"""

from __future__ import annotations

import exudyn as exu
import numpy as np

LINEARIZATION_EPSILON = 2e-11
"""[m] Step of Exudyn's forward-difference Jacobian in :meth:`ExudynGearbox.linearize`.

Exudyn differentiates with ``eps = relativeEpsilon * max(minimumCoordinateSize, |q_i|)``, the
same eps for the derivatives by q_i and by its velocity. With ``minimumCoordinateSize = 1e-4``
every translation (all below 0.1 mm) gets eps = 2e-11 m. Two errors compete:

* truncation, about eps f''/2: for Hertz contact (F ~ delta^1.5, ball deflections of some
  1e-6 m) eps / (4 delta) of a ball's tangent; it grows with eps: 1.2e-6 of the stiffness
  matrix norm at eps = 1e-10, 2.3e-7 at 2e-11;
* round-off in the velocity derivatives (the mesh damping force is linear in v, so only
  round-off is left): ulp(F_M) / (R eps) ~ 6e-14 N / (R eps) against a damping norm of
  ~4e3 N s/m; it grows as eps shrinks: 6e-8 of the damping matrix norm at eps = 1e-10,
  4.5e-7 at 2e-11, 1.3e-6 at 1e-11.

2e-11 balances the two (both below 1e-6 of the respective norm, eigenfrequencies within
4.4e-7; the sweep is in ``docs/exudyn_backend.md``). Steps above ~1e-9 m let a perturbation of
an inner ring move the contact-ratio jump of the mesh stiffness across the static equilibrium
at t = 0 (phase 0 is a jump phase), and the tangent becomes meaningless.
"""
_LIN_MIN_COORDINATE = 1e-4


def accelerations(gearbox, q=None, v=None, t: float = 0.0) -> np.ndarray:
    """Exudyn's accelerations (n,) in DOF order at (t, q, v); see :meth:`ExudynGearbox.accelerations`."""
    saved = None
    if q is not None or v is not None:
        saved = gearbox.initial_state()
        gearbox.set_initial_state(q, v)
    try:
        gearbox.select_user_function("plain")
        return _rhs_accelerations(gearbox, t)
    finally:
        if saved is not None:
            gearbox.set_initial_state(*saved)


def _rhs_accelerations(gearbox, t: float) -> np.ndarray:
    mbs = gearbox.mbs
    if not mbs.systemIsConsistent:
        mbs.Assemble()
    solver = exu.MainSolverExplicit()
    ss = exu.SimulationSettings()
    ss.solution.file.write = False
    ss.solution.sensors.active = False
    ss.timeIntegration.verboseMode = 0
    ss.timeIntegration.startTime = float(t)
    ss.timeIntegration.endTime = float(t) + 1.0
    ss.timeIntegration.solverType = exu.DynamicSolverType.RK44
    solver.InitializeSolver(mbs, ss)
    solver.ComputeMassMatrix(mbs)
    solver.ComputeODE2RHS(mbs)
    n2 = solver.GetODE2size()
    mass = np.asarray(solver.GetSystemMassMatrix())[:n2, :n2]
    rhs = np.asarray(solver.GetSystemResidual())[:n2]
    solver.FinalizeSolver(mbs, ss)
    acc = np.linalg.solve(mass, rhs)
    return acc[gearbox.ode2_index_of_dof()]


def linearize(gearbox, q=None, v=None, t: float = 0.0, epsilon: float | None = None
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(M, K, D) in DOF order at (t, q, v); see :meth:`ExudynGearbox.linearize`."""
    saved = gearbox.initial_state()
    gearbox.set_initial_state(q, v)
    gearbox.select_user_function("plain")
    try:
        ss = exu.SimulationSettings()
        ss.staticSolver.loadStepStart = float(t)
        nd = ss.staticSolver.newton.numericalDifferentiation
        nd.minimumCoordinateSize = _LIN_MIN_COORDINATE
        nd.relativeEpsilon = (LINEARIZATION_EPSILON if epsilon is None else epsilon) / _LIN_MIN_COORDINATE
        nd.addReferenceCoordinatesToEpsilon = False
        m, k, d = gearbox.mbs.ComputeLinearizedSystem(ss)
    finally:
        gearbox.set_initial_state(*saved)
    idx = gearbox.ode2_index_of_dof()
    sel = np.ix_(idx, idx)
    return np.asarray(m)[sel].copy(), np.asarray(k)[sel].copy(), np.asarray(d)[sel].copy()
