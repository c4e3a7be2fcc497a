"""Stability of explicit integration (the bounds that declare a run diverged are
:mod:`~exudyn_gearbox.model.divergence`).

Shared by every backend, so that the same parameter set is refused, or stopped, with the same
message whichever engine runs it.
"""

from __future__ import annotations

import numpy as np

from exudyn_gearbox.errors import GearboxError, StiffSystemError
from exudyn_gearbox.model.linearization import (
    NonFiniteForces,
    check_start_range,
    linearized_matrices,
    nonfinite_forces_text,
    reference_time,
    state_matrix,
    static_equilibrium,
)

RK4_STABILITY_LIMIT = 2.78
"""|lambda dt| bound of classical RK4 on the negative real axis (2.785) and imaginary axis (2.83)."""

def stability_check(system, dt: float) -> dict:
    """Largest |lambda| of the linearised system and whether RK4 at ``dt`` [s] can be stable.

    The linearisation is taken at the static equilibrium, where the balls are in contact
    (:func:`~exudyn_gearbox.model.linearization.linearized_matrices`), or, if none is found, at
    the zero state (key ``linearised_at`` says which). Raises
    :class:`~exudyn_gearbox.model.linearization.NonFiniteForces` (a one-line GearboxError naming
    the cause) where the forces are not finite at the equilibrium or in the linearisation, or a
    run from rest would overshoot out of the mesh-stiffness table
    (:func:`~exudyn_gearbox.model.linearization.check_start_range`).
    """
    from exudyn_gearbox import derived_cache

    stored = derived_cache.cached("stability", (system.fingerprint,), lambda: _largest_eigenvalue(system),
                                   code=derived_cache.SYSTEM_CODE)
    largest = float(stored["max_abs_eigenvalue"])
    return {"max_abs_eigenvalue": largest, "max_stable_dt": RK4_STABILITY_LIMIT / largest,
            "stable": largest * dt <= RK4_STABILITY_LIMIT, "linearised_at": str(stored["linearised_at"])}


def _largest_eigenvalue(system) -> dict:
    """Largest |lambda| [1/s] of the linearised system and where it was linearised."""
    try:
        t0, q0 = static_equilibrium(system)
        at = "static equilibrium"
        check_start_range(system, t0, q0)
    except NonFiniteForces:
        raise  # a state outside the force models' range: the zero state would hide it
    except GearboxError:
        # without an equilibrium, the zero state: the ball contacts then add no stiffness,
        # so the estimate is a lower bound of |lambda| (dampings and links are all in it)
        t0, q0 = reference_time(system), np.zeros(len(system.masses))
        at = "zero state (no static equilibrium found)"
    m, k, c = linearized_matrices(system, q0, np.zeros_like(q0), t0)
    if not (np.all(np.isfinite(k)) and np.all(np.isfinite(c))):
        raise NonFiniteForces(f"the linearised system at the {at} is not finite: "
                              f"{nonfinite_forces_text(system, t0, q0)}")
    lam = np.linalg.eigvals(state_matrix(m, k, c))
    return {"max_abs_eigenvalue": float(np.max(np.abs(lam))), "linearised_at": at}


def require_start_in_range(system) -> None:
    """Refuse a run from rest that would leave the force models' range, for any integrator.

    Raises :class:`~exudyn_gearbox.model.linearization.NonFiniteForces` where the static
    equilibrium meets non-finite forces, or a run from rest would overshoot it out of the
    mesh-stiffness table or the divergence bounds
    (:func:`~exudyn_gearbox.model.linearization.check_start_range`). A set without a static
    equilibrium for another reason passes (the run itself tells). Part of
    :func:`require_explicit_stable`; implicit runs call it alone.
    """
    try:
        t0, q0 = static_equilibrium(system)
    except NonFiniteForces:
        raise
    except GearboxError:
        return
    check_start_range(system, t0, q0)


def largest_step_estimate(system) -> float:
    """Largest stable RK4 step [s] from the linearisation at static equilibrium."""
    return stability_check(system, 1.0)["max_stable_dt"]


SIMULATE_ADVICE = ("use an implicit solver (--method radau or bdf on numpy, generalized-alpha on exudyn) "
                   "or a smaller --dt")
"""What to do about a set too stiff for RK4, in ``simulate`` (the default advice)."""


def require_explicit_stable(system, dt: float, advice: str = SIMULATE_ADVICE) -> None:
    """Raise :class:`StiffSystemError` if RK4 at ``dt`` [s] cannot be stable for ``system``.

    ``advice`` ends the message: what the calling command offers (its own options), by default
    :data:`SIMULATE_ADVICE`; ``{max_dt}`` in it is replaced by the largest stable step [s].
    """
    from exudyn_gearbox.model.profile import peak_speed_system

    check = stability_check(system, dt)
    at = ""
    peak = peak_speed_system(system) if check["stable"] else None
    if peak is not None:  # a speed profile: the step must also be stable at its highest speed
        system, check = peak, stability_check(peak, dt)
        at = f" at the speed profile's highest speed, {peak.input_speed:.4g} Hz"
    if not check["stable"]:
        p = system.params
        raise StiffSystemError(
            f"parameter set {p.name!r} is too stiff for RK4 at dt = {dt:.3g} s{at}: the largest "
            f"eigenvalue of the linearised system is |lambda| = {check['max_abs_eigenvalue']:.3g} 1/s "
            f"({_largest_dampings(system)}), so RK4 needs "
            f"dt < {check['max_stable_dt']:.3g} s; " + advice.replace("{max_dt}", f"{check['max_stable_dt']:.3g}")
        )


def _largest_dampings(system) -> str:
    """The largest translational and rotational link dampings, named (for the message)."""
    parts = []
    for rotation, unit in ((False, "N s/m"), (True, "N m s/rad")):
        links = [link for link in system.links if system.dofs.is_rotation(link.dof_i) == rotation]
        if links:
            worst = max(links, key=lambda link: link.damping)
            parts.append(f"largest damping {worst.damping:.3g} {unit} ({worst.name})")
    return ", ".join(parts) or "no link damping"
