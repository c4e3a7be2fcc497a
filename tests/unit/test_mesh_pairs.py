"""The per-pair mesh: tooth separation, backlash, gear errors (issue 12).

Checks: ISO 1328-1 tolerances against hand calculations, the grade's pitch pattern, one-line
errors for bad values, the compiled mesh term against the plain-Python reference with every
feature on, the pre-change model reproduced to the bit, separation and back-flank contact by
hand, and the f_m +- f_r1 sidebands that a pinion runout makes.
"""

import math
from dataclasses import replace

import numpy as np
import pytest

import paper_dofs as dofs
from exudyn_gearbox.errors import ParameterError
from exudyn_gearbox.model.equations import auxiliary_outputs, mesh_quantities_reference, nonlinear_force_vector
from exudyn_gearbox.model.linearization import static_equilibrium
from exudyn_gearbox.model.system import build_system
from exudyn_gearbox.parameters import overridden_paths, override_parameters
from exudyn_gearbox.physics.gear_errors import cumulative_pitch, iso1328_tolerances, resolve_gear_errors

BACKLASH = 1.33e-4  # ISO/TR 10064-2 minimum for a = 130 mm, m_n = 2.5 mm (docs/model.md)


@pytest.mark.parametrize("z, grade, f_pt_um, f_p_um, f_r_um", [
    # hand: d = 2.5 z mm; f_pT = (0.001 d + 0.4 m + 5) 2^((A-5)/2), F_pT = (0.002 d + 0.55 sqrt(d)
    # + 0.7 m + 12) 2^((A-5)/2), F_rT = 0.9 F_pT, rounded to 0.1 um below 10 um, 1 um above
    (23, 5, 6.1, 18.0, 16.0),    # 6.0575; 18.036; 16.23
    (23, 6, 8.6, 26.0, 23.0),    # 8.5665; 25.506; 22.96
    (23, 7, 12.0, 36.0, 32.0),   # 12.115; 36.071; 32.46
    (23, 8, 17.0, 51.0, 46.0),   # 17.133; 51.012; 45.91
    (81, 6, 8.8, 31.0, 28.0),    # 8.7804; 31.089; 27.98
    (81, 7, 12.0, 44.0, 40.0),   # 12.417; 43.966; 39.57
    (81, 8, 18.0, 62.0, 56.0),   # 17.561; 62.178; 55.96
])
def test_iso1328_tolerances_against_hand_values(z, grade, f_pt_um, f_p_um, f_r_um):
    tol = iso1328_tolerances(2.5e-3 * z, 2.5e-3, grade)
    assert tol["single_pitch"] == pytest.approx(f_pt_um * 1e-6, abs=1e-12)
    assert tol["cumulative_pitch"] == pytest.approx(f_p_um * 1e-6, abs=1e-12)
    assert tol["runout"] == pytest.approx(f_r_um * 1e-6, abs=1e-12)


def test_grade_sets_errors_within_the_class_and_explicit_keys_win(default_params):
    p = override_parameters(default_params, {"gear.errors.iso1328_grade": 7, "gear.errors.seed": 3})
    err = resolve_gear_errors(p.gear)
    for f_pt, z in ((err.pitch_pinion, 23), (err.pitch_gear, 81)):
        tol = iso1328_tolerances(2.5e-3 * z, 2.5e-3, 7)
        assert f_pt.size == z and abs(f_pt.sum()) < 1e-18
        assert np.max(np.abs(f_pt)) <= tol["single_pitch"] * (1 + 1e-12)
        fp = cumulative_pitch(f_pt)
        assert fp.max() - fp.min() <= tol["cumulative_pitch"] * (1 + 1e-12)
    assert err.eccentricity_pinion == pytest.approx(0.5 * 32e-6)
    assert err.eccentricity_gear == pytest.approx(0.5 * 40e-6)
    again = resolve_gear_errors(p.gear)
    assert np.array_equal(again.pitch_pinion, err.pitch_pinion) and again.phase_gear == err.phase_gear
    q = override_parameters(p, {"gear.errors.runout_pinion": 10e-6,
                                "gear.errors.runout_phase_gear_deg": 90.0})
    mine = resolve_gear_errors(q.gear)
    assert mine.eccentricity_pinion == 5e-6 and mine.phase_gear == pytest.approx(math.pi / 2)
    assert mine.eccentricity_gear == err.eccentricity_gear
    assert np.array_equal(mine.pitch_pinion, err.pitch_pinion)


@pytest.mark.parametrize("path, value, message", [
    ("gear.errors.pitch_deviations_pinion", [1e-6, -1e-6], "2 values, must be one per tooth (23"),
    ("gear.errors.pitch_deviations_gear", [1e-6] + [0.0] * 80, "must sum to zero"),
    ("gear.errors.runout_pinion", -1e-6, "runout_pinion = -1e-06: must be a finite number >= 0"),
    ("gear.errors.iso1328_grade", 12, "must be an integer in 1 ... 11"),
    ("gear.backlash", 0.0, "gear.backlash = 0.0: must be a finite number > 0"),
])
def test_bad_values_give_one_line_errors(default_params, path, value, message):
    with pytest.raises(ParameterError) as info:
        override_parameters(default_params, {path: value})
    assert message in str(info.value) and "\n" not in str(info.value)


def test_cli_refuses_a_negative_runout_with_exit_2(run_cli):
    r = run_cli("simulate", "--set", "gear.errors.runout_gear=-1e-6", "--t-end", "0.01")
    assert r.returncode == 2 and "gear.errors.runout_gear" in r.stderr
    assert "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) == 1


def _mesh_states(system, n, seed=2, spread=1.5 * BACKLASH):
    """States about static equilibrium with the mesh deflection spread over +-``spread``
    (through theta_pin), so that pairs close, open and meet their back flanks."""
    rng = np.random.default_rng(seed)
    _, q0 = static_equilibrium(system)
    rp = system.geometry.base_radius_pinion
    for _ in range(n):
        q = q0 + rng.normal(scale=1e-6, size=dofs.N_DOF)
        q[dofs.index("theta_pin")] += rng.uniform(-spread, 0.2 * spread) / rp
        yield float(rng.uniform(0, 0.05)), q, rng.normal(scale=1e-3, size=dofs.N_DOF)


@pytest.mark.parametrize("settings", [
    {"gear.errors.iso1328_grade": 6, "gear.backlash": BACKLASH},
    {"gear.errors.iso1328_grade": 8, "gear.contact_loss": True},
    {"gear.errors.iso1328_grade": 7},
])
def test_compiled_mesh_term_equals_plain_reference(default_params, settings):
    """Kernel and reference are independent codings of the per-pair force, tooth numbering,
    errors, gap and clipping; they share only the table's pair stiffnesses. Bound 1e-9 of the
    largest |F| seen: they sum the pairs in another order (observed: a few 1e-16)."""
    system = build_system(override_parameters(default_params, settings))
    seen = {0.0: 0, 1.0: 0, -1.0: 0}
    got, ref = [], []
    for t, q, v in _mesh_states(system, 40):
        a = auxiliary_outputs(system, t, q, v)
        r = mesh_quantities_reference(system, t, q, v)
        assert a["mesh_contact"] == r["mesh_contact"]
        assert a["mesh_stiffness"] == pytest.approx(r["mesh_stiffness"], rel=1e-12)
        assert a["mesh_deflection"] == pytest.approx(r["mesh_deflection"], rel=1e-12, abs=1e-18)
        seen[a["mesh_contact"]] = seen.get(a["mesh_contact"], 0) + 1
        got.append(a["mesh_force"])
        ref.append(r["mesh_force"])
    scale = max(abs(x) for x in ref)
    assert np.max(np.abs(np.array(got) - np.array(ref))) <= 1e-9 * scale
    assert seen[1.0] > 0 and seen[0.0] > 0
    if "gear.backlash" in settings:
        assert seen[-1.0] > 0


def test_separation_and_back_flank_contact_by_hand(default_params):
    """No e_t, decoupled: apart, F = 0 for -j_bn < delta <= 0; on the back flank F = k_t
    (delta + j_bn) (the gap does not move: no feedback of Delta a when decoupled)."""
    p = override_parameters(default_params, {"gear.backlash": BACKLASH, "gear.te_amplitude": 0.0,
                                             "solver.coupling": "none"})
    system = build_system(p)
    t, q0 = static_equilibrium(system)
    rp = system.geometry.base_radius_pinion
    v = np.zeros(dofs.N_DOF)
    delta0 = auxiliary_outputs(system, t, q0, v)["mesh_deflection"]
    for target, contact in ((-1e-6, 0.0), (-0.5 * BACKLASH, 0.0), (-BACKLASH - 2e-6, -1.0), (1e-6, 1.0)):
        q = q0.copy()
        q[dofs.index("theta_pin")] += (target - delta0) / rp
        a = auxiliary_outputs(system, t, q, v)
        assert a["mesh_contact"] == contact
        expected = {0.0: 0.0, -1.0: a["mesh_stiffness"] * (a["mesh_deflection"] + BACKLASH),
                    1.0: a["mesh_stiffness"] * a["mesh_deflection"]}[contact]
        assert a["mesh_force"] == pytest.approx(expected, rel=1e-12, abs=1e-9)


def test_pre_change_model_is_the_equal_error_special_case(default_params):
    """(1) Zero pitch errors on the per-pair path give the no-error forces to the bit; (2)
    equal errors e on every pair equal a transmission error raised by e, to round-off
    (k (delta - e) against k delta - k e: 1e-12 of the force)."""
    base = build_system(default_params)
    pitched = build_system(override_parameters(
        default_params, {"gear.errors.pitch_deviations_pinion": [1e-6, -1e-6] + [0.0] * 21}))
    layout = pitched.force_layout
    zero = pitched.force_data
    start, size = layout.offset("mesh.pitch_pinion"), 23 + 81
    zero[start:start + size] = 0.0
    e = 3e-6
    equal = zero.copy()
    equal[start:start + 23] = e  # every pair: e on the pinion tooth, 0 on the gear tooth
    raised = build_system(replace(default_params, gear=replace(default_params.gear,
                                                               te_mean=default_params.gear.te_mean + e)))
    for t, q, v in _mesh_states(base, 10, spread=5e-6):
        f0 = nonlinear_force_vector(base, t, q, v)
        assert np.array_equal(nonlinear_force_vector(pitched, t, q, v, data=zero), f0)
        f_equal = nonlinear_force_vector(pitched, t, q, v, data=equal)
        f_raised = nonlinear_force_vector(raised, t, q, v)
        assert np.max(np.abs(f_equal - f_raised)) <= 1e-12 * np.max(np.abs(f_raised))


def test_runout_makes_mesh_sidebands_at_the_pinion_speed(default_params):
    """A 20 um pinion runout (e = 10 um) modulates the mesh force once per pinion revolution:
    the lines f_m +- f_r1 (660, 720 Hz at 30 Hz) rise far above those of the error-free run
    (where they are leakage and numerical content only). 0.4 s: 2.5 Hz bins, f_r1 = 12 bins."""
    def lines(settings):
        from exudyn_gearbox.parameters import load_run
        from exudyn_gearbox.simulation import simulate, with_overrides

        p = with_overrides(load_run("default"), settings, t_end=0.4)
        spec = simulate(p).spectrum("mesh_force", t_start=0.1)
        return [spec.amplitude[np.argmin(np.abs(spec.frequency - f))] for f in (660.0, 720.0)]

    clean = lines({})
    runout = lines({"gear.errors.runout_pinion": 20e-6})
    assert min(runout) > 10 * max(clean)


def test_summary_reports_teeth_apart_fraction_and_warns_of_tensile_forces(run_cli):
    """Default set (the paper's mesh): tensile forces after the transient (and, as the damper
    pulls too, not only when the teeth are apart), a warning in the JSON
    and on stderr; with separation: no tensile force, no warning, the fraction apart > 0."""
    import json

    r = run_cli("simulate", "--t-end", "0.04", "--quiet", "--json")
    s = json.loads(r.stdout)
    assert r.returncode == 0 and s["tensile_fraction"] > 0.2 and s["teeth_apart_fraction"] > 0.2
    assert s["min_mesh_force_n"] < 0 and len(s["warnings"]) == 1 and "tensile" in s["warnings"][0]
    r = run_cli("simulate", "--t-end", "0.04", "--quiet", "--json", "--set", "gear.contact_loss=true")
    s = json.loads(r.stdout)
    assert s["tensile_fraction"] == 0.0 and s["warnings"] == [] and s["teeth_apart_fraction"] > 0
    assert s["min_mesh_force_n"] >= 0.0
    r = run_cli("simulate", "--t-end", "0.04", "--quiet")
    assert "teeth apart" in r.stdout and "warning: mesh: tensile tooth force" in r.stderr


def test_errors_table_in_a_parameter_file(tmp_path):
    """A user's [gear.errors] table is read (angles in degrees), listed in ``overridden``, and
    survives an override (the TOML round trip of the nested table)."""
    from exudyn_gearbox.parameters import load_parameters

    f = tmp_path / "errors.toml"
    f.write_text("[gear]\nbacklash = 1.33e-4\n[gear.errors]\niso1328_grade = 6\nseed = 4\n"
                 "runout_gear = 30e-6\nrunout_phase_gear_deg = 45.0\n"
                 "[gear.errors.source]\nrunout_gear = \"measured\"\n")
    p = load_parameters(f)
    assert p.gear.backlash == 1.33e-4 and p.gear.errors.iso1328_grade == 6
    assert p.gear.errors.runout_phase_gear == pytest.approx(math.pi / 4)
    assert p.sources["gear.errors.runout_gear"] == "measured"
    assert set(overridden_paths(p)) == {"gear.backlash", "gear.errors.runout_gear", "gear.errors.runout_phase_gear_deg",
                                 "gear.errors.iso1328_grade", "gear.errors.seed"}
    q = override_parameters(p, {"operating.input_speed": 40.0})
    assert q.gear.errors == p.gear.errors and q.gear.backlash == p.gear.backlash


def test_info_reports_the_resolved_errors(run_cli):
    import json

    r = run_cli("info", "--json", "--set", "gear.errors.iso1328_grade=7", "--set", "gear.backlash=1.33e-4")
    tc = json.loads(r.stdout)["tooth_contact"]
    assert tc["teeth_separate"] is True and tc["backlash_m"] == 1.33e-4
    assert tc["runout_pinion_m"] == pytest.approx(32e-6) and tc["runout_gear_m"] == pytest.approx(40e-6)
    assert 0 < tc["max_abs_single_pitch_deviation_pinion_m"] <= 12e-6 * (1 + 1e-12)
    assert tc["sources"]["runout_pinion"] == "iso1328 class 7, seed 0"
