"""Static equilibrium and linearised matrices of the gearbox (numpy side of the cross-checks).

The tangents of the nonlinear forces are taken by central differences of the compiled kernel
with a step of :data:`FD_STEP` (1e-10 m or rad). The balls' deformations at equilibrium are of
order 1e-6 m, so the truncation error is of order (1e-10 / 1e-6)^2 = 1e-8 relative, and the
round-off error about eps |F| / h = 1e-16 * 1e3 N / 1e-10 m = 1e-3 N/m against tangents of
1e7-1e9 N/m: both below 1e-8 relative.
"""

from __future__ import annotations

import numpy as np

from exudyn_gearbox.errors import GearboxError
from exudyn_gearbox.model.divergence import state_limits
from exudyn_gearbox.model.equations import nonlinear_force_vector, nonlinear_forces_and_outputs

FD_STEP = 1e-10
_SCALE = 1e-6  # unknowns solved in micrometres / microradians


def residual(system, t: float, q: np.ndarray, v: np.ndarray | None = None,
             data: np.ndarray | None = None) -> np.ndarray:
    """f0 - K q - C v + f_nl(t, q, v): the unbalanced generalised force (n,)."""
    v = np.zeros_like(q) if v is None else v
    return (system.load_vector - system.stiffness_matrix @ q - system.damping_matrix @ v
            + nonlinear_force_vector(system, t, q, v, data=data))


def reference_time(system) -> float:
    """First time [s] at which the mesh sits in the middle of its longest contact zone.

    Linearising there keeps finite-difference steps away from the mesh-stiffness jumps (a
    linearisation exactly at a jump, e.g. at t = 0, mesh phase 0, depends on the step). A
    system with meshes of several phases (a planetary stage) gives its own time
    (``system.equilibrium_time()``, farthest from every mesh's jumps).
    """
    own = getattr(system, "equilibrium_time", None)
    if own is not None:
        return float(own())
    jumps = np.sort(np.asarray(system.mesh_table.nominal_jump_phases, dtype=float) % 1.0)
    if jumps.size == 0:
        target = 0.5
    else:
        ends = np.append(jumps[1:], jumps[0] + 1.0)
        longest = int(np.argmax(ends - jumps))
        target = 0.5 * (jumps[longest] + ends[longest])
    from exudyn_gearbox.parameters.train_run import first_mesh_phase

    phase0 = first_mesh_phase(system.params)  # a gear train: its first mesh's
    return float(((target - phase0) % 1.0) / system.mesh_frequency)


class NonFiniteForces(GearboxError):
    """The nonlinear forces are not finite at the state a static solution reached: a state
    outside the range of a force model (e.g. the |Delta a| of the mesh-stiffness table)."""


def nonfinite_forces_text(system, t: float, q: np.ndarray) -> str:
    """Why the nonlinear forces are not finite at (t [s], q), v = 0, and what to change (for
    a message): the mesh's Delta a against the range of its table, else the force outputs
    (:func:`~exudyn_gearbox.model.equations.auxiliary_outputs`) that are not finite."""
    from exudyn_gearbox.model.equations import auxiliary_outputs

    aux = auxiliary_outputs(system, t, q, np.zeros_like(q))
    bad = [name for name, value in aux.items() if not np.isfinite(value)]
    if "mesh_stiffness" in bad:
        return (f"the mesh stiffness is undefined: the gear centres moved by Delta a = "
                f"{aux.get('delta_a', float('nan')) * 1e3:.4g} mm (the runout's eccentricities come on top), "
                f"beyond the +-{system.mesh_table.delta_a_max * 1e3:.4g} mm the mesh-stiffness table covers: "
                f"{_deflection_advice(system)}")
    if bad:
        return (f"the force outputs {', '.join(bad)} are not finite: the load or the parameters of "
                "those force terms are outside their models' range")
    return "the nonlinear forces are not finite at or next to that state"


def _deflection_advice(system) -> str:
    """What to change when the load deflects the model too far (for messages)."""
    p = system.params
    if getattr(p, "planetary", ()):  # a planetary stage: its members' and planets' supports
        return ("the load (operating.load_torque = {:.4g} N m) deflects the stage's bearings and supports beyond "
                "the model's range: stiffen them (bearings, planet_bearing, the drive and load torsion) or lower "
                "the load".format(p.operating.load_torque))
    beam = getattr(p, "options", None) is not None and p.options.shaft_model == "beam"
    supports = ("the beam shafts (shafts.input, shafts.output: segments, material) and bearing supports"
                if beam else "the bearing supports")
    return (f"the load (operating.load_torque = {p.operating.load_torque:.4g} N m, tooth force about "
            f"{p.operating.load_torque / system.geometry.base_radius_gear:.4g} N) deflects the shafts and "
            f"bearings too far; give a smaller load or stiffer {supports} (bearings.N.stiffness_*)")


START_OVERSHOOT = 2.0
"""Largest ratio of the peak to the static deflection of a run that starts from rest: the
step response of a linear oscillator, undamped (damping makes it less)."""


def check_start_range(system, t: float, q0: np.ndarray) -> None:
    """Refuse a run from rest whose overshoot of the static Delta a would leave the mesh table.

    A run starts at q = 0 and overshoots the static equilibrium ``q0`` (at ``t`` [s]) by up to
    :data:`START_OVERSHOOT` times; the centre-distance change Delta a of the shafts must stay
    within the table's range for them, :data:`~exudyn_gearbox.model.system.SHAFT_MOTION_RANGE`
    (the runout has its own share of the table). Raises :class:`NonFiniteForces`, the error of
    the NaN mesh stiffness such a run would meet.
    """
    from exudyn_gearbox.model.equations import auxiliary_outputs
    from exudyn_gearbox.model.system import SHAFT_MOTION_RANGE

    change = _deflection_advice(system)
    delta_a = auxiliary_outputs(system, t, q0, np.zeros_like(q0)).get("delta_a")
    if delta_a is not None and START_OVERSHOOT * abs(delta_a) > SHAFT_MOTION_RANGE:
        raise NonFiniteForces(
            f"the static equilibrium moves the gear centres by Delta a = {delta_a * 1e3:.4g} mm, and a run "
            f"from rest overshoots that up to {START_OVERSHOOT:g} times, beyond the "
            f"+-{SHAFT_MOTION_RANGE * 1e3:.4g} mm of shaft motion the mesh-stiffness table covers: {change}")
    limits = state_limits(system)
    worst = int(np.argmax(np.abs(q0) / limits))
    if START_OVERSHOOT * abs(q0[worst]) > limits[worst]:
        unit = "rad" if system.dofs.is_rotation(system.dof_names[worst]) else "m"
        raise NonFiniteForces(
            f"the static equilibrium displaces {system.dof_names[worst]} by {q0[worst]:.4g} {unit}, and a run "
            f"from rest overshoots that up to {START_OVERSHOOT:g} times, beyond the {limits[worst]:g} {unit} at "
            f"which a run counts as diverged (outside this model's physics): {change}")


def _root(*args, **kwargs):
    from scipy.optimize import root  # imported when solved, not when the disk cache answers

    return root(*args, **kwargs)


def static_equilibrium(system, t: float | None = None) -> tuple[float, np.ndarray]:
    """The state q0 (n,) at rest (v = 0) at time ``t`` [s] where all forces balance.

    Solved by :func:`solve_static_equilibrium`, once per system and time: the result is kept in
    the disk cache (:mod:`exudyn_gearbox.derived_cache`, key ``system.fingerprint`` and ``t``).
    """
    from exudyn_gearbox import derived_cache

    t = reference_time(system) if t is None else float(t)
    stored = derived_cache.cached("equilibrium", (system.fingerprint, t),
                                  lambda: {"q0": solve_static_equilibrium(system, t)[1]},
                                  code=derived_cache.SYSTEM_CODE)
    return t, stored["q0"].copy()


def solve_static_equilibrium(system, t: float | None = None) -> tuple[float, np.ndarray]:
    """The state q0 (n,) at rest (v = 0) at time ``t`` [s] where all forces balance.

    ``t`` defaults to :func:`reference_time`. The mesh stiffness, transmission error and cage
    angles are those at time ``t``. A free rigid-body rotation of the drive train (a singular
    linear stiffness) is fixed by holding the last rotational DOF that takes part in it
    (theta_f2 in the paper's order) at 0; its equation is then satisfied when T_in balances T_out (the default).

    Returns
    -------
    (t, q0)
    """
    t = reference_time(system) if t is None else float(t)
    n = system.n_dof
    names = system.dof_names
    # Inside the clearance the balls carry nothing and the rings float, so Newton's method has
    # a singular Jacobian there. Continuation: a linear spring k_reg in parallel with each
    # contact's gap pairs (a bearing's rings), relaxed from stiff to zero, each solve starting
    # from the last.
    ix = system.dofs.index
    ring_pairs = [(ix(a), ix(b)) for term in system.terms for a, b in term.gap_pairs]

    # the path runs with the teeth always in contact (contact loss off); the equilibrium,
    # where the mesh is loaded, is then polished with the system's own forces
    smooth = system.force_data.copy()
    for name in system.force_layout.names:  # every mesh's (a gear train's "mesh_<name>.contact_loss")
        if name.endswith(".contact_loss") and name.split(".")[0].startswith("mesh"):
            smooth[system.force_layout.offset(name)] = 0.0

    def regularised(q, k_reg, data):
        r = residual(system, t, q, data=data)
        for i, j in ring_pairs:
            f = k_reg * (q[i] - q[j])
            r[i] -= f
            r[j] += f
        return r

    # start from the linear problem with each term's linear stand-in (the mesh as a spring of
    # the nominal mean stiffness), so that the teeth are in contact from the first iterate
    # (with gear.contact_loss the mesh carries nothing while they are apart, and Newton's
    # method would stall there)
    k_lin = system.stiffness_matrix.copy()
    for i, j in ring_pairs:
        for a, b, sign in ((i, i, 1), (j, j, 1), (i, j, -1), (j, i, -1)):
            k_lin[a, b] += sign * 1e8
    f_lin = system.load_vector.copy()
    for term in system.terms:
        if term.linear_standin is None:
            continue
        coefficients, k_term, offset = term.linear_standin
        g = np.zeros(n)
        for name, c in zip(term.dofs, coefficients):
            g[ix(name)] += c
        k_lin += k_term * np.outer(g, g)
        f_lin += k_term * offset * g
    # a drive train free to rotate (a singular K) is held by its last rotational DOF
    # (the last rotational DOF that moves in that free rotation: not a beam shaft's slope)
    held = []
    # a planetary stage's free rotation in the carrier frame is held by a stiffness of the order
    # of m Omega^2 R_c^2 (m Omega^2 / k_p), numerically not singular: it says so (free_rotation)
    if getattr(system, "free_rotation", False) or np.linalg.matrix_rank(k_lin) < n:
        free_mode = np.abs(np.linalg.svd(k_lin)[2][-1])
        held = [i for i, name in enumerate(names) if system.dofs.is_rotation(name)
                and free_mode[i] > 1e-6 * free_mode.max()][-1:]
    free = [i for i in range(n) if i not in held]
    x = np.linalg.solve(k_lin[np.ix_(free, free)], f_lin[free]) / _SCALE
    sol = None
    stages = [(k_reg, smooth) for k_reg in (1e8, 1e7, 1e6, 1e5, 1e4, 1e3, 0.0)]
    stages.append((0.0, system.force_data))
    for k_reg, data in stages:
        def fun(xs, k_reg=k_reg, data=data):
            q = np.zeros(n)
            q[free] = xs * _SCALE
            return regularised(q, k_reg, data)[free] / 1e3

        sol = _root(fun, x, method="hybr", options={"xtol": 1e-13})
        x = sol.x
    q0 = np.zeros(n)
    q0[free] = x * _SCALE
    res = np.max(np.abs(residual(system, t, q0)))
    if not np.isfinite(res):
        raise NonFiniteForces("static equilibrium not found: at the solver's last state "
                              f"{nonfinite_forces_text(system, t, q0)}")
    scale = max(1.0, float(np.max(np.abs(system.load_vector))), abs(system.params.operating.load_torque))
    if not sol.success and res > 1e-6 * scale:
        message = " ".join(str(sol.message).split())
        raise GearboxError(f"static equilibrium not found: {message} (residual {res:.3g} N)")
    return t, q0


def linearized_matrices(system, q: np.ndarray, v: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mass, tangent stiffness and tangent damping (n x n each) at (t, q, v), DOF order.

    K = K_links - d f_nl / d q and C = C_links - d f_nl / d v, the derivatives by central
    differences with step :data:`FD_STEP`, the tooth-contact set held at that of (t, q).

    The differences are first taken with each state's own contact set (the kernels' unfrozen
    path). A perturbation of FD_STEP changes the set only where (t, q) lies within about
    FD_STEP of a contact boundary: then a mesh stiffness output jumps (by a pair's share, tens
    of percent, against 1e-7 of smooth change over the step), and the differences are taken
    again with the set frozen at that of (t, q) (``contact_mask_at``). With the same set the
    two paths compute the same operations, so the result is the frozen set's either way; the
    first keeps a plain RK4 run from compiling the contact-set kernel for its stability check
    (2 s of the first run; docs/architecture.md).
    """
    q = np.asarray(q, float)
    v = np.asarray(v, float)
    dq, dv, jumped = _differences(system, q, v, t, -1)
    if jumped and not getattr(system, "aligned_refusal", None):  # several meshes: each from its geometry
        mask = int(system.kernel.contact_mask_at(float(t), np.ascontiguousarray(q), system.force_data,
                                                 system.force_index))
        dq, dv, _ = _differences(system, q, v, t, mask)
    return system.mass_matrix.copy(), system.stiffness_matrix - dq, system.damping_matrix - dv


SET_CHANGE = 1e-3
"""A mesh stiffness output that moves by more than this fraction of itself over one FD_STEP has
changed its tooth-contact set (a pair's share is 0.3-0.5 of k; the smooth change, 1e-7)."""


def _differences(system, q, v, t, mask) -> tuple[np.ndarray, np.ndarray, bool]:
    """(d f_nl / d q, d f_nl / d v, whether a mesh's contact set changed) by central differences."""
    n = system.n_dof
    stiffness = [i for i, name in enumerate(system.aux_names)
                 if name == "mesh_stiffness" or name.startswith("mesh_stiffness_")]
    _, aux0 = nonlinear_forces_and_outputs(system, t, q, v, mask)
    k0 = aux0[stiffness]
    jumped = False

    def forces(qs, vs):
        nonlocal jumped
        f, aux = nonlinear_forces_and_outputs(system, t, qs, vs, mask)
        if stiffness and np.any(np.abs(aux[stiffness] - k0) > SET_CHANGE * np.abs(k0)):
            jumped = True
        return f

    dq = np.zeros((n, n))
    dv = np.zeros((n, n))
    for i in range(n):
        e = np.zeros(n)
        e[i] = FD_STEP
        dq[:, i] = (forces(q + e, v) - forces(q - e, v)) / (2 * FD_STEP)
        dv[:, i] = (forces(q, v + e) - forces(q, v - e)) / (2 * FD_STEP)
    return dq, dv, jumped


def state_matrix(mass: np.ndarray, stiffness: np.ndarray, damping: np.ndarray) -> np.ndarray:
    """First-order system matrix [[0, I], [-M^-1 K, -M^-1 C]] (2n x 2n)."""
    n = mass.shape[0]
    a = np.zeros((2 * n, 2 * n))
    a[:n, n:] = np.eye(n)
    if np.count_nonzero(mass - np.diag(np.diag(mass))) == 0:
        inv = 1.0 / mass.diagonal()[:, None]
        a[n:, :n] = -stiffness * inv
        a[n:, n:] = -damping * inv
    else:
        a[n:, :n] = -np.linalg.solve(mass, stiffness)
        a[n:, n:] = -np.linalg.solve(mass, damping)
    return a


def eigenfrequencies(mass: np.ndarray, stiffness: np.ndarray, drop_rigid: bool = True) -> np.ndarray:
    """Undamped natural frequencies [Hz], ascending, of M x'' + K x = 0 (K symmetrised).

    With ``drop_rigid`` the rigid-body rotation (a zero eigenvalue) is left out.
    """
    from scipy.linalg import eigh

    k_sym = 0.5 * (stiffness + stiffness.T)
    lam = eigh(k_sym, mass, eigvals_only=True)
    scale = np.max(np.abs(lam))
    if drop_rigid:
        lam = lam[np.abs(lam) > 1e-9 * scale]
    return np.sqrt(np.abs(lam)) / (2 * np.pi)

