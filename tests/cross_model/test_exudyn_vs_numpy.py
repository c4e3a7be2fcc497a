"""Exudyn backend against the numpy reference: matrices, eigenfrequencies, time response.

One :func:`~exudyn_gearbox.compare.run_comparison` on the default set over 0.2 s (about 12 s)
feeds most tests; the tolerances are those of :data:`exudyn_gearbox.compare.TOLERANCES`, each
justified where it is used below.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from exudyn_gearbox.compare import (
    TIME_CHANNELS,
    TOLERANCES,
    compare_time_response,
    differentiation_accuracy,
    run_comparison,
)
from exudyn_gearbox.model.system import build_system


@pytest.fixture(scope="module")
def comparison(default_run):
    return run_comparison(default_run, t_end=0.2, dt=1e-5)


def test_comparison_has_the_documented_keys(comparison):
    for key in ("matrix_max_rel_diff", "matrix_linear_max_rel_diff",
                "matrix_nonlinear_tangent_max_rel_diff", "eigenfrequency_max_rel_diff",
                "time_response_max_rel_diff", "implicit_vs_rk4", "tolerances", "pass"):
        assert key in comparison
    assert set(comparison["time_response_max_rel_diff"]) == set(TIME_CHANNELS)
    assert comparison["tolerances"] == TOLERANCES
    assert comparison["warnings"] == []
    assert comparison["pass"] is True, comparison["checks"]


def test_linear_parts_agree_to_round_off(comparison):
    # Mass points, rigid bodies and coordinate spring-dampers have analytic Jacobians in
    # Exudyn: the same numbers as the numpy matrices up to round-off (measured: exactly 0).
    for part, value in comparison["matrix_linear_max_rel_diff"].items():
        assert value < TOLERANCES["matrix_linear_max_rel_diff"], part


def test_nonlinear_tangents_within_differentiation_accuracy(comparison):
    # Exudyn: central differences (its forward difference with +eps and -eps, averaged), step
    # 2e-10 m; numpy: central differences, step 1e-10 m. Measured 5.4e-11 (K) and 3.2e-8 (D) of
    # the matrix norms: the central truncation on the Hertz contacts and round-off of the
    # velocity derivative (Exudyn's forward differences alone: 2.3e-7, 4.5e-7). 1e-6 is the
    # requirement.
    tangent = comparison["matrix_nonlinear_tangent_max_rel_diff"]
    assert tangent["stiffness"] < TOLERANCES["matrix_max_rel_diff"]
    assert tangent["damping"] < TOLERANCES["matrix_max_rel_diff"]
    assert comparison["matrix_max_rel_diff"] < TOLERANCES["matrix_max_rel_diff"]
    assert comparison["matrix_rel_diff"]["mass"] == 0.0


def test_eigenfrequencies(comparison):
    # From matrices agreeing to 5.4e-11 (K, max-norm) the frequencies agree to 9.4e-11 in the
    # worst mode (4.4e-7 with Exudyn's forward differences, K 2.3e-7: the K error sits in the
    # bearing-3 contact entries, and that mode is dominated by them), each mode as its
    # first-order shift from the K difference predicts; the rigid-body rotation is the one
    # zero mode.
    assert comparison["eigenfrequency_max_rel_diff"] < TOLERANCES["eigenfrequency_max_rel_diff"]
    assert comparison["checks"]["eigenfrequency_first_order"]
    f = comparison["eigenfrequencies_hz"]["numpy"]
    assert len(f) == 27 and f[0] > 100.0
    rigid = comparison["rigid_mode_hz"]
    assert abs(rigid["exudyn"]) < 1e-3 * rigid["lowest_elastic_hz"]


def test_time_response_same_integrator(comparison):
    # RK44 vs RK4, same step, zero initial state, same force kernel: only round-off differs
    # (measured below 1e-12); 1e-6 is the requirement. The mesh-stiffness jumps must stay off
    # the stage grid for this to hold (docs/exudyn_backend.md): at dt = 1e-5 s and f_m = 690 Hz with
    # the Delta a feedback the closest jump is 3e-9 s away, far above accumulated-time
    # round-off (~1e-13 s).
    for ch, value in comparison["time_response_max_rel_diff"].items():
        assert value < TOLERANCES["time_response_max_rel_diff"], ch
    clearance = comparison["time_response"]["jump_clearance"]
    assert clearance["jumps"] > 250 and clearance["unresolved"] == 0
    assert clearance["min_distance_s"] > TOLERANCES["jump_clearance_min_s"]


def test_implicit_generalized_alpha_against_rk4(comparison):
    # Different integrators: each metric's tolerance is 3 x (GA error + RK4 error), both
    # estimated by step halving (GA as 2nd order, RK4 as 1st order because of the jumps).
    # The GA estimate predicts the observed GA-RK4 difference within some 10 %, so a factor
    # 3 is a safe margin without being loose (the differences are ~0.1 % of the values).
    result = comparison["implicit_vs_rk4"]
    assert result["pass"]
    for name, m in result["metrics"].items():
        assert m["diff"] <= m["tolerance"], name
        assert 0.2 < m["diff"] / (m["error_estimate_ga"] + m["error_estimate_rk4"]) < 3.0, name
        assert m["rel_diff"] < 0.01, name


def test_differentiation_step_trade_off(default_system):
    # Exudyn's own forward differences: their step (exudyn_linear.FORWARD_EPSILON) is at the
    # balance of truncation (K, grows with eps) and round-off (D, grows as eps shrinks): both
    # errors stay below 1e-6 there, and not at 10x either side.
    rows = {r["epsilon"]: r for r in differentiation_accuracy(default_system, (2e-10, 2e-11, 2e-12))}
    assert rows[2e-11]["stiffness"] < 1e-6 and rows[2e-11]["damping"] < 1e-6
    assert rows[2e-10]["stiffness"] > 1e-6
    assert rows[2e-12]["damping"] > 1e-6


def test_decoupled_time_response(default_params):
    # The Sawalhi-type baseline (no Delta a feedback). Its jumps sit exactly at the nominal
    # phases; the phase-0 jumps k / 690 s meet the stage grid at t = 0.1 s and 0.2 s, so the
    # run stops before 0.1 s, where every jump is clear of the grid.
    params = replace(default_params, options=replace(default_params.options, coupling="none"))
    data = compare_time_response(build_system(params), t_end=0.09, dt=1e-5)
    for ch, value in data["time_response_max_rel_diff"].items():
        assert value < TOLERANCES["time_response_max_rel_diff"], ch
    assert data["time_response"]["jump_clearance"]["min_distance_s"] > TOLERANCES["jump_clearance_min_s"]


def test_jump_on_stage_grid_is_flagged(default_params):
    from exudyn_gearbox.compare import jump_clearance
    from exudyn_gearbox.results import SimulationResult

    params = replace(default_params, options=replace(default_params.options, coupling="none"))
    system = build_system(params)
    time = np.arange(20001) * 1e-5
    zeros = {name: np.zeros_like(time) for name in system.dof_names}
    clearance = jump_clearance(system, SimulationResult(time, zeros), 1e-5)
    assert clearance["min_distance_s"] < TOLERANCES["jump_clearance_min_s"]  # t = 0.1 s


@pytest.mark.slow
def test_paper_case_two_seconds(default_params):
    # The full paper case (2 s) on both backends with the same integrator and step.
    data = compare_time_response(build_system(default_params), t_end=2.0, dt=1e-5)
    for ch, value in data["time_response_max_rel_diff"].items():
        assert value < TOLERANCES["time_response_max_rel_diff"], ch


def _spall(location):
    keys = {"location": location, "angle_deg": 90.0, "width": 1e-3, "depth": 5e-6,
            "profile": "rectangular"}
    if location == "ball":
        keys.update(angle_deg=0.0, ball=0)
    return {f"bearings.1.defect.{k}": v for k, v in keys.items()}


# one switched-on feature each (issues 12 and 13), and whether the teeth separate
FEATURES = {
    "contact_loss": ({"gear.contact_loss": True}, True),
    "backlash": ({"gear.backlash": 1.33e-4}, True),
    "runout": ({"gear.errors.runout_pinion": 23e-6, "gear.errors.runout_gear": 28e-6}, False),
    "pitch_deviations": ({"gear.errors.pitch_deviations_pinion":
                          [8.6e-6 * math.sin(2.0 * math.pi * i / 23) for i in range(23)]}, False),
    "iso1328_grade": ({"gear.errors.iso1328_grade": 6}, False),
    "outer_spall": (_spall("outer"), False),
    "inner_spall": (_spall("inner"), False),
    "ball_spall": (_spall("ball"), False),
}


@pytest.mark.parametrize("feature", list(FEATURES))
def test_time_response_agrees_with_each_feature_switched_on(default_params, feature):
    """Exudyn RK44 against numpy RK4 over 20 ms with one feature on. Without separation only
    round-off separates them (tolerance 1e-6, measured below 1e-11 over 0.2 s); with separating
    teeth 100 x the divergence of two numpy runs whose e_o differs by one ulp (computed by
    compare_time_response itself: the impacts amplify round-off, and the two backends'
    round-off differs)."""
    from exudyn_gearbox.parameters import override_parameters

    settings, separates = FEATURES[feature]
    params = override_parameters(default_params, settings)
    data = compare_time_response(build_system(params), t_end=0.02, dt=1e-5)
    worst = max(data["time_response_max_rel_diff"].values())
    assert worst < data["time_response_tolerance"], data["time_response_max_rel_diff"]
    if separates:
        assert data["time_response"]["roundoff_divergence_one_ulp_e_o"] is not None
    else:
        assert data["time_response_tolerance"] == TOLERANCES["time_response_max_rel_diff"]


@pytest.mark.slow
@pytest.mark.parametrize("settings, separates", [
    ({"gear.errors.iso1328_grade": 6}, False),
    ({"gear.backlash": 1.33e-4, "gear.errors.iso1328_grade": 6}, True),
    *(FEATURES[f] for f in ("contact_loss", "runout", "pitch_deviations", "outer_spall",
                            "inner_spall", "ball_spall")),
])
def test_comparison_passes_with_gear_errors_and_separation(default_run, settings, separates):
    """Issues 12 and 13: with gear errors or a spall every check passes as for the default set
    (measured for the spalls, runout, pitch: time responses within 6e-14 of a_r1 and 4e-12 of
    theta_pin over 0.2 s, generalized-alpha within its error bound); with separating teeth the
    same-integrator tolerance is 100 x the one-ulp divergence of e_o (measured 4.2e-4 of a_r1
    over 0.2 s with backlash + class 6, Exudyn-numpy 1.1e-4; contact loss 3.8e-6 and 4.6e-6),
    and the implicit check is skipped with its reason (generalized-alpha stops at the first
    hard impact)."""
    from exudyn_gearbox.parameters import override_run

    out = run_comparison(override_run(default_run, settings), t_end=0.2, dt=1e-5)
    assert out["pass"] is True, out["checks"]
    if separates:
        assert out["time_response_tolerance"] > TOLERANCES["time_response_max_rel_diff"]
        assert out["implicit_vs_rk4"]["pass"] is None and "implicit" in out["warnings"][0]
    else:
        assert out["implicit_vs_rk4"]["pass"] is True
        assert max(out["time_response_max_rel_diff"].values()) < TOLERANCES["time_response_max_rel_diff"]
