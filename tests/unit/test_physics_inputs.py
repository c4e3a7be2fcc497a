"""Physically impossible or doubtful inputs (the bad-input audit of 2026-12-23, issue 21 item 5):
each is refused with one line naming the parameter and the limit, or warned about, at its cause.

Expected limits come from the formulas the checks state (base pitch pi m cos(alpha), tip
clearance (h_f* - h_a*) m, the backlash change 2 sin(alpha) Delta a, ISO 6336-2's contact
stress), evaluated here by hand from the default set's Table 1 values, not from the code.
"""

import math
import time

import numpy as np
import pytest

from exudyn_gearbox.errors import GearboxError, ParameterError, StiffSystemError
from exudyn_gearbox.parameters import load_run, override_parameters
from exudyn_gearbox.simulation import with_overrides

CRACK = {"gear.crack.member": "pinion", "gear.crack.tooth": 0}
BR = {"gear.backlash": 1.33e-4, "gear.errors.runout_pinion": 3e-4}


def _build(params, overrides):
    from exudyn_gearbox.model.system import build_system

    return build_system(override_parameters(params, overrides))


# --- angles: the key and the unit the user typed -------------------------------------------
@pytest.mark.parametrize("path, value, needle", [
    ("bearings.1.contact_angle_deg", 400, "bearings.1.contact_angle_deg = 400: must be in [0, 45) deg"),
    ("gear.pressure_angle_deg", 50, "gear.pressure_angle_deg = 50: must be in (0, 45) deg"),
    ("gear.te_phase_deg", 1e300, "gear.te_phase_deg = 1e+300: must be in [-360, 360] deg"),
    ("bearings.2.cage_phase_deg", -400.0, "bearings.2.cage_phase_deg = -400: must be in [-360, 360] deg"),
    ("gear.errors.runout_phase_gear_deg", 1e20, "gear.errors.runout_phase_gear_deg = 1e+20"),
])
def test_angle_errors_name_the_deg_key_in_degrees(default_params, path, value, needle):
    with pytest.raises(ParameterError) as err:
        override_parameters(default_params, {path: value})
    assert needle in str(err.value)
    assert " rad" not in str(err.value)


def test_a_phase_of_whole_turns_is_accepted(default_params):
    p = override_parameters(default_params, {"gear.te_phase_deg": -360.0, "bearings.1.cage_phase_deg": 360.0})
    assert p.gear.te_phase == pytest.approx(-2 * math.pi)


def test_a_crack_angle_typed_in_radians_is_warned_about(default_params):
    warned = _build(default_params, {**CRACK, "gear.crack.depth": 1e-3, "gear.crack.angle_deg": 0.785})
    [line] = [w for w in warned.warnings if "gear.crack.angle_deg" in w]
    assert "= 0.785" in line and "= 44.977" in line  # 0.785 rad = 44.977 deg
    healthy = _build(default_params, {**CRACK, "gear.crack.depth": 1e-3, "gear.crack.angle_deg": 45.0})
    assert not [w for w in healthy.warnings if "angle_deg" in w]


# --- gear: backlash, crack, runout, load ------------------------------------------------------
def test_backlash_is_bounded_by_a_tenth_of_the_base_pitch(default_params):
    g = default_params.gear
    limit = 0.1 * math.pi * g.module * math.cos(g.pressure_angle)  # 0.738 mm for m = 2.5 mm
    with pytest.raises(ParameterError, match=r"gear.backlash = 1.0 m: must be <= 0.000738"):
        override_parameters(default_params, {"gear.backlash": 1.0})
    override_parameters(default_params, {"gear.backlash": 0.99 * limit})
    with pytest.raises(ParameterError):
        override_parameters(default_params, {"gear.backlash": 1.01 * limit})


def test_a_crack_through_the_rim_is_refused(default_params):
    from exudyn_gearbox.physics.gear_geometry import GearPairGeometry

    # at 0.785 deg, 100 mm stays inside the centre-line limit h_0 / sin(nu) (about 164 mm),
    # but runs q cos(nu) = 100 mm inwards through a pinion of tip radius 31 mm
    g = default_params.gear
    rim = GearPairGeometry.from_params(g).base_radius_pinion - g.bore_radius_pinion
    with pytest.raises(ParameterError, match=r"gear.crack.depth = 0.1 m at angle_deg = 0.785: .* rim"):
        _build(default_params, {**CRACK, "gear.crack.depth": 0.1, "gear.crack.angle_deg": 0.785})
    with pytest.raises(ParameterError, match="rim"):
        _build(default_params, {**CRACK, "gear.crack.depth": 1.001 * rim, "gear.crack.angle_deg": 0.785})


def test_a_runout_the_table_did_not_cover_now_runs_to_a_finite_equilibrium(default_params):
    from exudyn_gearbox.model.equations import auxiliary_outputs
    from exudyn_gearbox.model.linearization import linearized_matrices, static_equilibrium
    from exudyn_gearbox.model.stability import require_explicit_stable

    system = _build(default_params, BR)  # e = 0.15 mm, beyond the 0.1 mm the table had covered
    assert system.mesh_table.delta_a_max == pytest.approx(1e-4 + 1.5e-4)
    t0, q0 = static_equilibrium(system)
    m, k, c = linearized_matrices(system, q0, np.zeros_like(q0), t0)
    assert np.all(np.isfinite(k)) and np.all(np.isfinite(c))
    require_explicit_stable(system, 1e-5)  # simulate's check: numpy's LinAlgError before
    q = np.zeros(system.n_dof)
    for t in np.linspace(0.0, 1.0 / system.params.operating.input_speed, 200):  # one pinion turn
        assert math.isfinite(auxiliary_outputs(system, t, q, q)["mesh_stiffness"])


def test_a_set_without_runout_keeps_its_table(default_system):
    assert default_system.mesh_table.delta_a_max == 1e-4


def test_runouts_the_teeth_cannot_take_are_refused(default_params):
    # tip clearance (1.25 - 1) m = 0.625 mm: a pinion runout of 2 mm (e = 1 mm) reaches it
    with pytest.raises(ParameterError, match=r"runout_pinion 2 mm .* tip clearance .* 0.625 mm"):
        _build(default_params, {"gear.errors.runout_pinion": 2e-3})
    # e = 0.25 mm changes the backlash by 2 sin(20 deg) 0.25 mm = 0.171 mm > 0.133 mm
    with pytest.raises(ParameterError, match=r"closes the backlash .* 0.171 mm"):
        _build(default_params, {"gear.backlash": 1.33e-4, "gear.errors.runout_pinion": 5e-4})


def _contact_stress(gear, torque_gear):
    """sigma_H0 = Z_H Z_E Z_eps sqrt(F_t (u + 1) / (d1 b u)) by hand (ISO 6336-2)."""
    from exudyn_gearbox.parameters.core import nominal_contact_ratio

    a = gear.pressure_angle
    f_t = 2 * torque_gear / (gear.module * gear.teeth_gear)
    u = gear.teeth_gear / gear.teeth_pinion
    z = (math.sqrt(2 / (math.cos(a) ** 2 * math.tan(a)))
         * math.sqrt(gear.young_modulus / (2 * math.pi * (1 - gear.poisson_ratio ** 2)))
         * math.sqrt((4 - nominal_contact_ratio(gear)) / 3))
    return z * math.sqrt(f_t * (u + 1) / (gear.module * gear.teeth_pinion * gear.face_width * u))


def test_a_load_that_crushes_the_flanks_is_refused_before_the_build(default_params):
    from exudyn_gearbox.physics.validity import CONTACT_STRESS_LIMIT, nominal_contact_stress

    g = default_params.gear
    assert nominal_contact_stress(g, 2 * 30.0 / (g.module * g.teeth_gear)) == pytest.approx(
        _contact_stress(g, 30.0), rel=1e-12)
    largest = 30.0 * (CONTACT_STRESS_LIMIT / _contact_stress(g, 30.0)) ** 2
    for load in (1e12, 1e6, 1.01 * largest):
        with pytest.raises(ParameterError, match=r"operating.load_torque = .* crushes the flanks"):
            _build(default_params, {"operating.load_torque": load})
    warned = _build(default_params, {"operating.load_torque": 0.99 * largest})
    assert any("fatigue limit" in w for w in warned.warnings)


def test_info_refuses_the_load_simulate_cannot_run(run_cli):
    done = run_cli("info", "--set", "operating.load_torque=1e12")
    assert done.returncode == 2 and done.stderr.count("\n") == 1
    assert "operating.load_torque = 1e+12 N m" in done.stderr


# --- the static equilibrium and the stability check name a state out of range --------------
THIN_TUBES = {"shafts.input.segments.0.inner_diameter": 0.0193, "shafts.input.segments.1.inner_diameter": 0.0193,
              "operating.load_torque": 300.0}


def test_nan_forces_at_the_equilibrium_are_named_not_passed_on(run_cli):
    from exudyn_gearbox.model.linearization import NonFiniteForces, solve_static_equilibrium
    from exudyn_gearbox.model.stability import require_explicit_stable
    from exudyn_gearbox.parameters import load_parameters

    system = _build(load_parameters("flexible"), THIN_TUBES)
    with pytest.raises(NonFiniteForces, match=r"mesh stiffness is undefined: .* beyond the \+-0.1 mm"):
        solve_static_equilibrium(system)
    with pytest.raises(GearboxError, match="operating.load_torque = 300 N m"):
        require_explicit_stable(system, 1e-5)  # was numpy's LinAlgError from eigvals
    args = [f"{k}={v}" for k, v in THIN_TUBES.items()]
    done = run_cli("modes", "--params", "flexible", *sum((["--set", a] for a in args), []))
    assert done.returncode == 2 and "mesh-stiffness table" in done.stderr and "Traceback" not in done.stderr


def test_a_run_from_rest_that_would_overshoot_the_divergence_bound_is_refused(default_params):
    from exudyn_gearbox.model.linearization import NonFiniteForces
    from exudyn_gearbox.model.stability import require_explicit_stable, require_start_in_range

    system = _build(default_params, {"operating.load_torque": 3e3})  # static y_pin 0.59 mm
    for check in (lambda: require_explicit_stable(system, 1e-5), lambda: require_start_in_range(system)):
        with pytest.raises(NonFiniteForces, match=r"displaces y_pin by 0.0005\d* m, .* 0.001 m"):
            check()
    require_start_in_range(_build(default_params, {"operating.load_torque": 2e3}))


def test_a_thin_tube_is_refused_with_the_largest_bore():
    from exudyn_gearbox.parameters import load_parameters

    with pytest.raises(ParameterError, match=r"segments.0.inner_diameter = 0.0199 m: .* 400; .* <= 0.0193333 m"):
        override_parameters(load_parameters("flexible"), {"shafts.input.segments.0.inner_diameter": 0.0199})


# --- sizes ------------------------------------------------------------------------------------
def test_the_element_count_is_bounded_and_named():
    from exudyn_gearbox.parameters import load_parameters

    start = time.perf_counter()
    with pytest.raises(ParameterError, match=r"elements_per_segment = 200: gives 800 Timoshenko elements"):
        _build(load_parameters("flexible"), {"shafts.elements_per_segment": 200})
    assert time.perf_counter() - start < 5.0


def test_mass_blocks_are_found_in_linear_time():
    from exudyn_gearbox.model.linear_structure import coupled_blocks

    blocks = [np.ones((3, 3)), np.ones((1, 1)), np.eye(2) + np.diag([1.0], 1)]  # the last: a chain
    matrix = np.zeros((6, 6))
    matrix[:3, :3], matrix[3:4, 3:4], matrix[4:, 4:] = blocks
    block = coupled_blocks(matrix)
    assert list(block) == [0, 0, 0, 3, 4, 4]
    n = 4000  # one long chain: the repeated matrix product it replaced took about n^4 operations
    chain = np.eye(n) + np.eye(n, k=1)
    start = time.perf_counter()
    assert np.all(coupled_blocks(chain) == 0)
    assert time.perf_counter() - start < 5.0


def test_mesh_samples_are_bounded(default_system):
    from exudyn_gearbox.info import MAX_MESH_SAMPLES, mesh_stiffness_curve

    with pytest.raises(ParameterError, match=r"--mesh-samples\): must be in \[2, 1e\+06\]"):
        mesh_stiffness_curve(default_system.mesh_table, 23, 100_000_000)
    assert len(mesh_stiffness_curve(default_system.mesh_table, 23, 1000)["k"]) == 1000
    assert MAX_MESH_SAMPLES == 1_000_000


# --- what simulate writes and says --------------------------------------------------------
def test_t_end_must_be_a_whole_number_of_steps(default_run):
    with pytest.raises(ParameterError, match=r"solver.t_end = 0.01 s .*1428.57142857 steps.* "
                                             r"0.009996 or 0.010003 s"):
        with_overrides(default_run, t_end=0.01, dt=7e-6)
    assert with_overrides(default_run, t_end=0.007, dt=7e-6).solver.t_end == 0.007
    with_overrides(default_run, t_end=0.05, dt=1.25e-6)  # 39999.99999... in floating point


def test_a_sample_rate_that_keeps_almost_nothing_is_refused(run_cli, tmp_path):
    from exudyn_gearbox.outputs import MIN_SAMPLES, check_sample_count

    out = tmp_path / "run.npz"
    done = run_cli("simulate", "--t-end", "0.01", "--quiet", "--out", str(out), "--sample-rate", "0.5")
    assert done.returncode == 2 and "keeps 1 sample of the 0.01 s run" in done.stderr
    assert not out.exists()
    check_sample_count((MIN_SAMPLES - 1) / 0.01, 0.01)  # exactly the minimum
    with pytest.raises(ParameterError):
        check_sample_count(0.99 * (MIN_SAMPLES - 1) / 0.01, 0.01)


def test_simulate_refuses_store_every_that_its_summary_would_use(run_cli):
    done = run_cli("simulate", "--t-end", "0.01", "--quiet", "--set", "solver.numpy.store_every=7")
    assert done.returncode == 2 and done.stderr.count("\n") == 1
    assert "solver.numpy.store_every = 7" in done.stderr and "--sample-rate 14285.7142857" in done.stderr


# --- advice that fits the command -----------------------------------------------------------
def test_compare_advises_what_compare_has():
    from exudyn_gearbox.compare import run_comparison

    printed = load_run("printed")  # solver.method = "radau"
    for setup, ignored in ((printed, True), (with_overrides(printed, method="rk4"), False)):
        with pytest.raises(StiffSystemError) as err:
            run_comparison(setup, t_end=0.01, dt=1e-5)
        text = str(err.value)
        assert "compare runs the same RK4 on both backends" in text and "--dt below" in text
        assert "--method" not in text
        assert ("solver.method = 'radau' is not used" in text) == ignored
