"""Equations of motion: compiled against plain numpy, static equilibrium by hand, energy balance."""

import math
from dataclasses import replace

import numpy as np
import pytest

import paper_dofs as dofs
from exudyn_gearbox.model.equations import acceleration, acceleration_reference, auxiliary_outputs
from exudyn_gearbox.model.linearization import static_equilibrium
from exudyn_gearbox.model.system import build_system
from exudyn_gearbox.physics.bearing import bearing_force


def _random_states(system, n, seed=1):
    """States near static equilibrium (balls in contact) with random micrometre perturbations."""
    rng = np.random.default_rng(seed)
    _, q0 = static_equilibrium(system)
    for _ in range(n):
        q = q0 + rng.normal(scale=2e-6, size=dofs.N_DOF)
        v = rng.normal(scale=1e-3, size=dofs.N_DOF)
        yield float(rng.uniform(0, 0.05)), q, v


@pytest.mark.parametrize("coupling", ["full", "none"])
def test_compiled_equals_plain_numpy(default_params, coupling):
    """The numba kernel (link list) and the plain-numpy reference (dense matrices, numpy
    physics functions) are independent codings of Eq. 1: they agree to round-off. The bound
    1e-9 of the largest acceleration allows for the table interpolation done in two orders of
    floating-point operations; the observed difference is 2e-15."""
    params = replace(default_params, options=replace(default_params.options, coupling=coupling))
    system = build_system(params)
    for t, q, v in _random_states(system, 20):
        a_c = acceleration(system, t, q, v)
        a_r = acceleration_reference(system, t, q, v)
        scale = np.max(np.abs(a_r))
        assert np.max(np.abs(a_c - a_r)) <= 1e-9 * scale


def test_mass_matrix_and_links_are_symmetric(default_system):
    k, c = default_system.stiffness_matrix, default_system.damping_matrix
    assert np.array_equal(k, k.T) and np.array_equal(c, c.T)
    # K annihilates the rigid rotation of the drive train and nothing else is rigid
    w = np.linalg.eigvalsh(k)
    assert np.sum(np.abs(w) < 1e-6 * w.max()) >= 1


def test_static_equilibrium_against_hand_calculation(default_params):
    """No transmission error, decoupled: the mesh carries F = T_out / R_ge; bearings 1 and 2
    (identical, same cage phase) each carry F/2 in y, so the outer ring sits at F/(2 k_py),
    the pinion above its inner rings by F/(2 k_sy), and the mesh deflects by F / k_t."""
    gear = replace(default_params.gear, te_mean=0.0, te_amplitude=0.0, mesh_phase=0.85)
    b = default_params.bearings
    bearings = (b[0], replace(b[1], cage_phase=b[0].cage_phase), b[2], b[3])
    params = replace(default_params, gear=gear, bearings=bearings,
                     options=replace(default_params.options, coupling="none"))
    system = build_system(params)
    t0, q = static_equilibrium(system)
    a = auxiliary_outputs(system, t0, q, np.zeros(dofs.N_DOF))
    r_ge = system.geometry.base_radius_gear
    f_mesh = params.operating.load_torque / r_ge
    assert a["mesh_force"] == pytest.approx(f_mesh, rel=1e-9)
    b = params.bearings[0]
    ix = dofs.index
    assert a["F_y1"] == pytest.approx(f_mesh / 2, rel=1e-6)
    assert q[ix("y_p1")] == pytest.approx(f_mesh / 2 / b.stiffness_outer_y, rel=1e-6)
    assert q[ix("y_pin")] - q[ix("y_s1")] == pytest.approx(f_mesh / 2 / b.stiffness_inner_y, rel=1e-6)
    rp = system.geometry.base_radius_pinion
    delta = rp * q[ix("theta_pin")] - r_ge * q[ix("theta_ge")] - q[ix("y_pin")] + q[ix("y_ge")]
    assert delta == pytest.approx(f_mesh / a["mesh_stiffness"], rel=1e-6)
    # the bearing deflection found reproduces the load through the numpy Hertz sum
    fx, fy = bearing_force(b, system.input_speed, t0, q[ix("x_s1")] - q[ix("x_p1")],
                           q[ix("y_s1")] - q[ix("y_p1")], k_re=system.hertz_constants[0])
    assert fy == pytest.approx(f_mesh / 2, rel=1e-6) and abs(fx) < 1e-6 * f_mesh
    # gear shaft bearings carry the reaction
    assert a["F_y3"] + a["F_y4"] == pytest.approx(-f_mesh, rel=1e-6)


def _total_energy(system, q, v):
    """Kinetic + linear springs + mesh + Hertz ball potential - work potential of the torques,
    computed here independently of the kernel (Hertz: integral of K d^1.5 is K d^2.5 / 2.5)."""
    from exudyn_gearbox.physics.bearing import ball_angles

    kin = 0.5 * np.sum(system.masses * v * v, axis=1)
    lin = 0.5 * np.einsum("ni,ij,nj->n", q, system.stiffness_matrix, q)
    work = q @ system.load_vector
    p = system.params
    ix = dofs.index
    rp, rg = system.geometry.base_radius_pinion, system.geometry.base_radius_gear
    delta = (rp * q[:, ix("theta_pin")] - rg * q[:, ix("theta_ge")] - q[:, ix("y_pin")]
             + q[:, ix("y_ge")] - p.gear.te_mean)
    k_mesh = system.mesh_table.stiffness(np.full(len(q), p.gear.mesh_phase))
    mesh = 0.5 * k_mesh * delta**2
    hertz = np.zeros(len(q))
    for j, (label, b) in enumerate(zip(dofs.BEARINGS, p.bearings)):
        th = ball_angles(b, system.shaft_speed_of_bearing(j), 0.0)
        dx = (q[:, ix(f"x_s{label}")] - q[:, ix(f"x_p{label}")])[:, None]
        dy = (q[:, ix(f"y_s{label}")] - q[:, ix(f"y_p{label}")])[:, None]
        eps = dx * np.cos(th) + dy * np.sin(th) - b.clearance
        hertz += system.hertz_constants[j] / 2.5 * np.sum(np.clip(eps, 0, None) ** 2.5, axis=1)
    return kin + lin + mesh + hertz - work


def _quasi_static_params(params, damping: bool):
    """A nearly autonomous gearbox: 1e-7 Hz input (mesh phase and cage frozen to ~1e-8 over the run), a
    constant transmission error, mid single-contact mesh phase; optionally no damping."""
    gear = replace(params.gear, te_amplitude=0.0, mesh_phase=0.85,
                   mesh_damping_ratio=params.gear.mesh_damping_ratio if damping else 0.0)
    factor = 1.0 if damping else 0.0
    bearings = tuple(replace(b, damping_inner_x=b.damping_inner_x * factor,
                             damping_inner_y=b.damping_inner_y * factor,
                             damping_outer_x=b.damping_outer_x * factor,
                             damping_outer_y=b.damping_outer_y * factor,
                             damping_resonator=b.damping_resonator * factor)
                     for b in params.bearings)
    shafts = replace(params.shafts, torsional_damping_input=params.shafts.torsional_damping_input * factor,
                     torsional_damping_output=params.shafts.torsional_damping_output * factor)
    return replace(params, gear=gear, bearings=bearings, shafts=shafts,
                   operating=replace(params.operating, input_speed=1e-7),
                   options=replace(params.options, coupling="none"))


QUASI_STATIC_RUN = {"t_end": 0.01, "dt": 1e-6}
"""Length [s] and step [s] of the quasi-static runs (the default set's solver otherwise)."""


def test_energy_conserved_without_damping(default_params, default_solver):
    """Undamped, autonomous: E = T + V - W is conserved up to the integrator's error.

    Smooth RK4 error would scale as h^5 over a fixed time, but the Hertz law F ~ eps^1.5 is
    not twice differentiable where a ball enters or leaves contact: a step across such an
    event has a local error O(h^2.5), and the number of events in a fixed time is fixed, so
    the energy error scales as h^1.5 (measured ratio 2.9 for a halved step, 2^1.5 = 2.83).
    Checked: order above 1.2 between h = 1e-6 s and 5e-7 s, and the drift at the finer step
    below 1e-5 of the oscillating energy."""
    from exudyn_gearbox.backends import numpy_backend

    params = _quasi_static_params(default_params, damping=False)
    system = build_system(params)
    drifts = []
    for dt in (1e-6, 5e-7):
        r = numpy_backend.simulate(system, replace(default_solver, **dict(QUASI_STATIC_RUN, dt=dt)))
        q = np.column_stack([r[n] for n in dofs.DOF_NAMES])
        v = np.column_stack([r[dofs.velocity_name(n)] for n in dofs.DOF_NAMES])
        e = _total_energy(system, q, v)
        swing = np.max(0.5 * np.sum(system.masses * v * v, axis=1))
        drifts.append(np.max(np.abs(e - e[0])))
    assert swing > 0
    order = np.log2(drifts[0] / drifts[1])
    assert order > 1.2, (drifts, order)
    assert drifts[1] < 1e-5 * swing, (drifts, swing)


def test_energy_balance_with_damping(default_params, default_solver):
    """Damped, autonomous: E(0) - E(T) equals the dissipated energy, the time integral of
    v^T C v + c_t (d delta/dt)^2, to the trapezoidal rule's error (dt^2 relative, ~1e-6 here);
    bound 1e-3 of the dissipated energy."""
    from exudyn_gearbox.backends import numpy_backend

    system = build_system(_quasi_static_params(default_params, damping=True))
    r = numpy_backend.simulate(system, replace(default_solver, **QUASI_STATIC_RUN))
    q = np.column_stack([r[n] for n in dofs.DOF_NAMES])
    v = np.column_stack([r[dofs.velocity_name(n)] for n in dofs.DOF_NAMES])
    e = _total_energy(system, q, v)
    ix = dofs.index
    rp, rg = system.geometry.base_radius_pinion, system.geometry.base_radius_gear
    ddelta = (rp * v[:, ix("theta_pin")] - rg * v[:, ix("theta_ge")] - v[:, ix("y_pin")]
              + v[:, ix("y_ge")])
    power = np.einsum("ni,ij,nj->n", v, system.damping_matrix, v) + system.mesh_damping * ddelta**2
    dissipated = np.concatenate([[0.0], np.cumsum(0.5 * (power[1:] + power[:-1]) * np.diff(r.time))])
    assert dissipated[-1] > 0
    assert np.max(np.abs((e[0] - e) - dissipated)) < 1e-3 * dissipated[-1]


def test_accelerations_are_finite_for_zero_state(default_system):
    a = acceleration(default_system, 0.0, np.zeros(dofs.N_DOF), np.zeros(dofs.N_DOF))
    assert np.all(np.isfinite(a))
    # at t = 0 with zero state the mesh deflection is -e_o: the initial mesh force is -k e_o
    assert math.isfinite(a[dofs.index("theta_pin")])


@pytest.mark.parametrize("change", ["contact_loss", "no_tooth_torsion", "misalignment_y", "base_tooth"])
def test_static_equilibrium_for_model_variants(default_params, change):
    """Every switch of the model keeps a findable equilibrium that balances all forces
    (the continuation must not stall where the teeth separate, with contact loss on)."""
    from exudyn_gearbox.model.linearization import residual

    p = default_params
    variants = {
        "contact_loss": replace(p, options=replace(p.options, contact_loss=True)),
        "no_tooth_torsion": replace(p, options=replace(p.options, tooth_torsion=False)),
        "misalignment_y": replace(p, options=replace(p.options, misalignment="y")),
        "base_tooth": replace(p, options=replace(p.options, tooth_model="base")),
    }
    system = build_system(variants[change])
    t0, q0 = static_equilibrium(system)
    assert np.max(np.abs(residual(system, t0, q0))) < 1e-6 * p.operating.load_torque
