"""Exudyn's view of a built gearbox at one state: linearised matrices and accelerations.

:func:`linearize` is Exudyn's ``ComputeLinearizedSystem`` (differences of its own residual,
central by default: :data:`LINEARIZATION_SCHEME`, step :data:`LINEARIZATION_EPSILON`) and
:func:`accelerations` its mass matrix and ODE2 right-hand side solved for the accelerations,
both permuted into DOF order. They serve the cross-validation against the numpy model
(:mod:`exudyn_gearbox.compare`, the modal analysis);
:class:`~exudyn_gearbox.backends.exudyn_builder.ExudynGearbox` has them as methods.
"""

from __future__ import annotations

import exudyn as exu
import numpy as np

SCHEMES = ("central", "forward")
"""Difference schemes of :func:`linearize`."""

LINEARIZATION_SCHEME = "central"
"""Default scheme of :func:`linearize`: the mean of Exudyn's forward-difference Jacobian with
step +eps and the same with step -eps (a backward difference), that is a central difference.

Exudyn's ``ComputeLinearizedSystem`` differentiates forwards only: (f(q + eps e_i) - f(q)) / eps
with ``eps = relativeEpsilon * max(minimumCoordinateSize, |q_i|)``, the same eps for the
derivatives by q_i and by its velocity. Its truncation error, eps f''/2, is first order in eps;
on the Hertz contacts (F ~ delta^1.5, ball deflections of some 1e-6 m) it is eps / (4 delta) of
a ball's tangent: 1.5e-7 of K's norm at eps = 2e-11 m (the default set), and the lower modes of
a train amplify it about 20 times in their frequencies (two_stage: 3.7e-6; the first-order
shift df/f = x^T dK x / (2 x^T K x) of a mode x whose modal stiffness is small beside K's
norm). A negative ``relativeEpsilon`` makes the same routine difference backwards (Exudyn's
range check on that setting is switched off for the one assignment); the mean of the two cancels
the first-order term and leaves eps^2 f'''/6. Measured against the numpy tangents (central,
step 1e-10 m) at the static equilibrium, max |A_ex - A_np| / max |A_np|, at eps = 2e-10 m: K
5.4e-11 (default), 1.5e-10 (two_stage), 5.5e-11 (flexible), 2.5e-11 (printed); D 3.2e-8,
1.3e-7, 4.0e-8, 2.8e-10; eigenfrequencies 9.4e-11, 2.8e-9, 4.4e-10, 7.1e-11. Forward at
2e-11 m: K 1.5e-7 and 1.7e-7, D 4.5e-7 and 7.1e-7, eigenfrequencies 4.4e-7 and 3.7e-6 (default,
two_stage). The price: a second ``ComputeLinearizedSystem``.
"""

LINEARIZATION_EPSILON = 2e-10
"""[m] Step of the central scheme for coordinates below 1e-4 (larger ones get
``epsilon * |q_i| / 1e-4``).

Two errors compete: truncation, eps^2 f'''/6 (K: 2.6e-11 of its norm at 1e-10 m, 5.4e-11 at
2e-10, 1.1e-10 at 5e-10 on the default set; 1.2e-9 at 5e-10 on two_stage), and round-off in the
velocity derivatives (the mesh damping force is linear in v, so only round-off is left):
ulp(F_M) / (R eps) against a damping norm of ~4e3 N s/m, which grows as eps shrinks (D: 2.6e-7
at 2e-11 m, 3.2e-8 at 2e-10 on the default set). 2e-10 keeps both far below 1e-6 of the norms
on every shipped set. It is not numpy's step (1e-10 m): at that step both backends would take
the same difference quotients at the same states, and the comparison would not see the
differentiation error at all. Steps above ~1e-9 m let a perturbation of an inner ring move the
contact-ratio jump of the mesh stiffness across the static equilibrium at t = 0 (phase 0 is a
jump phase), and the tangent becomes meaningless.
"""

FORWARD_EPSILON = 2e-11
"""[m] Default step of ``scheme="forward"`` (Exudyn's own forward differences): there the
truncation (K 2.3e-7 of its norm, proportional to eps) and the round-off (D 4.5e-7, growing as
eps shrinks) balance on the default set (the sweep is in ``docs/exudyn_backend.md``)."""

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



def _set_relative_epsilon(nd, value: float) -> None:
    """Set ``relativeEpsilon``; a negative value (a backward difference) passes Exudyn's range
    check, which is switched off for this one assignment and then restored."""
    if value >= 0.0:
        nd.relativeEpsilon = value
        return
    checks = exu.special.exceptions.parameterRangeChecks
    exu.special.exceptions.parameterRangeChecks = False
    try:
        nd.relativeEpsilon = value
    finally:
        exu.special.exceptions.parameterRangeChecks = checks


def _linearized(gearbox, t: float, step: float):
    """One ``ComputeLinearizedSystem`` at the gearbox's initial state, signed ``step`` [m]."""
    ss = exu.SimulationSettings()
    ss.staticSolver.loadStepStart = float(t)
    nd = ss.staticSolver.newton.numericalDifferentiation
    nd.minimumCoordinateSize = _LIN_MIN_COORDINATE
    _set_relative_epsilon(nd, step / _LIN_MIN_COORDINATE)
    nd.addReferenceCoordinatesToEpsilon = False
    m, k, d = gearbox.mbs.ComputeLinearizedSystem(ss)
    return np.asarray(m), np.asarray(k), np.asarray(d)


def linearize(gearbox, q=None, v=None, t: float = 0.0, epsilon: float | None = None,
              scheme: str | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(M, K, D) in DOF order at (t, q, v); see :meth:`ExudynGearbox.linearize`.

    ``scheme``: ``"central"`` (default, :data:`LINEARIZATION_SCHEME`) or ``"forward"``
    (Exudyn's own); ``epsilon`` [m]: the step, default :data:`LINEARIZATION_EPSILON` (central)
    or :data:`FORWARD_EPSILON` (forward)."""
    scheme = LINEARIZATION_SCHEME if scheme is None else scheme
    if scheme not in SCHEMES:
        raise ValueError(f"scheme = {scheme!r}: must be one of {', '.join(SCHEMES)}")
    if epsilon is None:
        epsilon = LINEARIZATION_EPSILON if scheme == "central" else FORWARD_EPSILON
    if not (np.isfinite(epsilon) and epsilon > 0):
        raise ValueError(f"epsilon = {epsilon!r} m: must be a finite number > 0")
    saved = gearbox.initial_state()
    gearbox.set_initial_state(q, v)
    gearbox.select_user_function("plain")
    try:
        m, k, d = _linearized(gearbox, t, epsilon)
        if scheme == "central":  # the mean of the forward and the backward difference
            _, k_back, d_back = _linearized(gearbox, t, -epsilon)
            k, d = 0.5 * (k + k_back), 0.5 * (d + d_back)
    finally:
        gearbox.set_initial_state(*saved)
    idx = gearbox.ode2_index_of_dof()
    sel = np.ix_(idx, idx)
    return m[sel].copy(), k[sel].copy(), d[sel].copy()
