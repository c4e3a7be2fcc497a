"""The Exudyn backend: the gearbox as an Exudyn multibody system.

This module is the backend's contract (``NAME``, ``METHODS``, :func:`simulate`) and its public
names; the work is done by four modules, the only ones of the package (with the native-beam
validation case, :mod:`~exudyn_gearbox.backends.exudyn_native_beam`) that import
:mod:`exudyn`, so Exudyn's CamelCase idiom stays in them:

* :mod:`~exudyn_gearbox.backends.exudyn_builder`: :func:`build_gearbox` and
  :class:`ExudynGearbox`, the Exudyn items of a
  :class:`~exudyn_gearbox.model.system.GearboxSystem` (no physics is recomputed);
* :mod:`~exudyn_gearbox.backends.exudyn_user_functions`: the force user functions, their
  packed buffers and the events (progress, divergence, Ctrl-C) they hand to Python;
* :mod:`~exudyn_gearbox.backends.exudyn_run`: one run with Exudyn's solver and its result;
* :mod:`~exudyn_gearbox.backends.exudyn_linear`: Exudyn's linearised matrices and accelerations
  at a state.

Item mapping (``docs/exudyn_backend.md`` has the full table), from the system's components:

* each model :class:`~exudyn_gearbox.model.components.Node` becomes one Exudyn node and body:
  ``rigid2d`` (the gear bodies) ``NodeRigidBody2D`` + ``ObjectRigidBody2D`` with coordinates
  (x, y, phi) and the reference point at the centre of mass (mass matrix diag(m, m, J), no
  velocity-dependent terms, as in the lumped model); ``point2d`` (bearing rings)
  ``NodePoint2D`` + ``ObjectMassPoint2D``; ``coordinate`` (resonators) ``Node1D`` +
  ``ObjectMass1D``; ``rotation`` (rotor inertias) ``Node1D`` + ``ObjectRotationalMass1D``;
* every :class:`~exudyn_gearbox.model.components.LinearLink`: one
  ``ObjectConnectorCoordinateSpringDamper`` between two ``MarkerNodeCoordinate`` (the ground
  side: a coordinate marker on a ``NodePointGround``); the shaft links are added by
  ``exudyn_builder._add_shafts`` alone;
* every :class:`~exudyn_gearbox.model.components.ElementBlock`: one ``ObjectGenericODE2``
  with its M_e, K_e and C_e + spin G_e over the nodes of its DOFs;
* loads: ``LoadCoordinate`` on the DOF's marker;
* all nonlinear force terms (Hertz ball contact, the mesh force with its Delta a / theta
  feedback): ONE ``ObjectGenericODE2`` with a zero mass matrix whose ``forceUserFunction``
  calls the compiled kernel generated for the system's terms (:mod:`exudyn_gearbox.model.kernel`).
  It spans every node so that its ``Coordinates``, ``Coordinates_t`` and ``Coordinates_tt``
  sensors record the whole state with three sensors. Exudyn adds the user force to the
  right-hand side, ``M q'' + D q' + K q = f + f_user`` (checked by a test).

Solvers: ``"rk4"`` is Exudyn's explicit RK44 with a fixed step; ``"generalized-alpha"`` is
Exudyn's implicit generalized-alpha method with a fixed step. Any other method (scipy's
``"radau"``, ``"bdf"``, the numpy backend's ``"rk4-aligned"``) raises
:class:`~exudyn_gearbox.errors.ParameterError` naming the methods this backend has and the
backend that has the one asked for: nothing is swapped behind the user's back. A state that
becomes non-finite or leaves the physical range (1 mm, 1 rad) stops the run from inside the
user function and raises :class:`~exudyn_gearbox.errors.SimulationUnstable` naming the time,
the DOF and a step to try; a failure of Exudyn's solver itself raises the same error.

Speed (the paper case, 2e5 RK44 steps): the Python callback is the cost, so the user function
does one call of a compiled wrapper with five packed arguments (numba's dispatcher costs about
0.2 us per argument), returns a preallocated array, reads the stage state for RK44 through
no-copy views of Exudyn's current ODE2 vectors instead of converting the two lists Exudyn
passes (0.3 instead of 1 us each; a test checks that both give identical results), and answers
RK44's end-of-step evaluation, which is the next step's first stage, from a one-entry cache.
Measured figures: ``docs/exudyn_backend.md``.
"""

from __future__ import annotations

from exudyn_gearbox.backends.exudyn_builder import CONNECTOR_BUILDS, ExudynGearbox, build_gearbox
from exudyn_gearbox.backends.exudyn_linear import LINEARIZATION_EPSILON
from exudyn_gearbox.backends.exudyn_run import (
    DEFAULT_SPECTRAL_RADIUS,
    METHODS,
    NAME,
    exudyn_solver_type,
)

# the numpy backend's divergence test, which the run uses (exudyn_run), so that both backends
# call the same run unstable
from exudyn_gearbox.model.divergence import diverged
from exudyn_gearbox.outputs import OutputSpec
from exudyn_gearbox.results import SimulationResult

__all__ = ["CONNECTOR_BUILDS", "DEFAULT_SPECTRAL_RADIUS", "LINEARIZATION_EPSILON", "METHODS", "NAME",
           "ExudynGearbox", "build_gearbox", "diverged", "simulate"]


def simulate(system, settings, progress=None, outputs: OutputSpec | None = None,
             spectral_radius: float = DEFAULT_SPECTRAL_RADIUS, state_access: str = "auto",
             check_stability: bool = True, connectors: str = "fused") -> SimulationResult:
    """Build the gearbox in a new Exudyn system and integrate it (the backend contract).

    The options are those of :meth:`ExudynGearbox.simulate` and ``connectors`` of
    :func:`build_gearbox`.
    """
    exudyn_solver_type(settings.method)  # reject before building
    gearbox = build_gearbox(system, connectors=connectors)
    return gearbox.simulate(settings, progress, outputs, spectral_radius=spectral_radius,
                            state_access=state_access, check_stability=check_stability)
