"""The flexible-shafts report case's time-run checks and quasi-static prediction (issue 11)."""

import numpy as np
import pytest

from exudyn_gearbox.report import shafts_case, shafts_time


def _runs(measured: float, predicted: float, rms_rigid: float = 0.6, rms_beam: float = 2.0) -> dict:
    base = {"rms_delta_a_um": rms_rigid, "coupled_minus_decoupled_mean_k_rel": 0.0, "predicted_rel_change": 0.0}
    return {"rigid, paper geometry": dict(base),
            "beam, paper geometry": dict(base, rms_delta_a_um=rms_beam),
            "beam, consistent": dict(base, coupled_minus_decoupled_mean_k_rel=measured,
                                     predicted_rel_change=predicted)}


@pytest.mark.parametrize("measured, predicted, expected", [
    (-7.2e-3, -6.9e-3, True),      # the flexible set's measured pair: 4 % apart
    (-9.0e-3, -6.9e-3, False),     # 30 % apart
    (+6.9e-3, -6.9e-3, False),     # wrong sign
    (2e-5, 1e-5, False),           # prediction below the floor: not compared, not passed
])
def test_quasi_static_check_can_fail(measured, predicted, expected):
    checks = shafts_case.time_run_checks(_runs(measured, predicted))
    assert list(checks.values())[0] is expected


def test_rms_check_needs_the_beam_to_move_more():
    assert list(shafts_case.time_run_checks(_runs(-7e-3, -7e-3, 0.6, 2.0)).values())[1] is True
    assert list(shafts_case.time_run_checks(_runs(-7e-3, -7e-3, 2.0, 0.6)).values())[1] is False


def test_quasi_static_prediction_is_the_table_mean_difference():
    """Paper geometry, rigid shafts: the static Delta a is below 0.1 um (no separating force,
    docs/shafts.md section 4), so the predicted change is below the stiffness slope times it.
    The slope of the period-mean stiffness, d k_bar / d Delta a, taken from the table by a
    central difference at +-10 um, bounds it: |change| <= |slope| |Delta a| / k_bar + O(Delta a^2)."""
    from exudyn_gearbox.model.system import build_system

    pred = shafts_time.quasi_static_stiffness_change("default", "paper")
    assert abs(pred["static_delta_a_um"]) < 0.1
    table = build_system(shafts_time.variant_parameters("default", "paper", "full", 1.0, 1e-5)).mesh_table
    phase = (np.arange(shafts_time.PHASE_SAMPLES) + 0.5) / shafts_time.PHASE_SAMPLES
    k0 = np.mean(table.stiffness(phase, 0.0))
    slope = (np.mean(table.stiffness(phase, 1e-5)) - np.mean(table.stiffness(phase, -1e-5))) / 2e-5
    bound = abs(slope) * abs(pred["static_delta_a_um"] * 1e-6) / k0
    # theta (below 1 urad) changes k by cos^2(theta) - 1 ~ 1e-12: negligible against the bound
    assert abs(pred["predicted_rel_change"]) <= 1.5 * bound + 1e-9
