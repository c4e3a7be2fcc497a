"""``compare`` on a gear train, and the central differences of Exudyn's linearisation
(exudyn_gearbox/backends/exudyn_linear.py, exudyn_gearbox/compare.py).

Exudyn's own forward differences (step 2e-11 m) leave K 1.7e-7 of its norm on ``two_stage``,
which its lower modes amplify some 20 times to 3.7e-6 in frequency (against the tolerance
1e-6); the central scheme (the mean of the forward difference with +eps and -eps) cancels the
first-order truncation: K 1.5e-10, frequencies 2.8e-9. Either way each mode's difference is
what its first-order shift from the K difference predicts (``eigenfrequency_first_order``).
"""

from __future__ import annotations

import json

import exudyn as exu
import numpy as np
import pytest

from exudyn_gearbox.backends import exudyn_linear
from exudyn_gearbox.backends.exudyn_backend import build_gearbox
from exudyn_gearbox.compare import TOLERANCES, compare_eigenfrequencies, compare_matrices, run_comparison
from exudyn_gearbox.model.linearization import static_equilibrium
from exudyn_gearbox.model.system import build_system
from exudyn_gearbox.parameters import load_run


@pytest.fixture(scope="module")
def two_stage_system():
    return build_system(load_run("two_stage").params)


def _matrices_and_frequencies(system, **kwargs):
    mats = compare_matrices(system, **kwargs)
    return mats, compare_eigenfrequencies(mats.pop("_matrices"))


def test_central_differences_cancel_the_first_order_error(two_stage_system):
    central, f_central = _matrices_and_frequencies(two_stage_system)
    forward, f_forward = _matrices_and_frequencies(two_stage_system, scheme="forward")
    assert central["linearization"]["scheme"] == "central" and central["linearization"]["epsilon"] == 2e-10
    # forward: the failure the central scheme fixes (measured K 1.7e-7, frequencies 3.7e-6)
    assert f_forward["eigenfrequency_max_rel_diff"] > TOLERANCES["eigenfrequency_max_rel_diff"]
    # central: measured K 1.5e-10, D 1.3e-7 (round-off), frequencies 2.8e-9
    assert central["matrix_rel_diff"]["stiffness"] < 1e-3 * forward["matrix_rel_diff"]["stiffness"]
    assert central["matrix_max_rel_diff"] < TOLERANCES["matrix_max_rel_diff"]
    assert f_central["eigenfrequency_max_rel_diff"] < 1e-2 * TOLERANCES["eigenfrequency_max_rel_diff"]
    # both schemes' frequency differences are what the K difference explains to first order
    # (measured: the difference over its allowance 0.1, i.e. equal to the first-order shift)
    for freq in (f_central, f_forward):
        assert freq["eigenfrequency_first_order"]["pass"]
        assert 0.05 < freq["eigenfrequency_first_order"]["max_diff_over_allowed"] <= 0.1 + 1e-3


def test_linear_parts_stay_exact_and_the_range_check_is_restored(two_stage_system):
    gearbox = build_gearbox(two_stage_system, nonlinear=False)
    zero = np.zeros(two_stage_system.n_dof)
    m_c, k_c, d_c = exudyn_linear.linearize(gearbox, zero, zero, 0.0)
    m_f, k_f, d_f = exudyn_linear.linearize(gearbox, zero, zero, 0.0, scheme="forward")
    # the mean of two equal analytic Jacobians is the Jacobian, bit for bit
    assert np.array_equal(m_c, m_f) and np.array_equal(k_c, k_f) and np.array_equal(d_c, d_f)
    assert exu.special.exceptions.parameterRangeChecks is True
    with pytest.raises(ValueError, match="scheme = 'backward'"):
        exudyn_linear.linearize(gearbox, zero, zero, 0.0, scheme="backward")
    with pytest.raises(ValueError, match="epsilon = -1e-10 m"):
        exudyn_linear.linearize(gearbox, zero, zero, 0.0, epsilon=-1e-10)


def test_modes_backend_uses_the_central_tangents(two_stage_system):
    """The modal analysis on Exudyn reads :meth:`ExudynGearbox.linearize`: central by default."""
    t0, q0 = static_equilibrium(two_stage_system)
    v0 = np.zeros(two_stage_system.n_dof)
    gearbox = build_gearbox(two_stage_system)
    _, k_method, _ = gearbox.linearize(q0, v0, t0)
    _, k_central, _ = exudyn_linear.linearize(gearbox, q0, v0, t0, scheme="central")
    assert np.array_equal(k_method, k_central)


def test_cli_compare_two_stage_passes(run_cli):
    """Short run (0.02 s): matrices, eigenfrequencies, same-integrator and implicit responses."""
    proc = run_cli("compare", "--params", "two_stage", "--t-end", "0.02", "--json", "--quiet")
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)  # strict JSON: no inf (no tooth-contact set, no jump clearance)
    assert data["pass"] is True, data["checks"]
    assert data["checks"]["eigenfrequency"] and data["checks"]["eigenfrequency_first_order"]
    assert data["time_response"]["jump_clearance"]["min_distance_s"] is None
    assert max(data["time_response_max_rel_diff"].values()) < 1e-10  # measured 7e-14 over 0.2 s


@pytest.mark.slow
def test_compare_two_stage_over_the_default_length():
    """``compare --params two_stage`` as the issue asks (0.2 s; about 11 s)."""
    data = run_comparison(load_run("two_stage"), t_end=0.2, dt=1e-5)
    assert data["pass"] is True, data["checks"]
    assert data["eigenfrequency_max_rel_diff"] < 1e-8  # measured 2.8e-9
