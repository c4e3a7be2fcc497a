"""ISO 6336-1 method B stiffness against a hand calculation for the paper's gear pair."""

from __future__ import annotations

import math
from dataclasses import replace

import pytest

from exudyn_gearbox.parameters import load_parameters
from exudyn_gearbox.physics.iso6336 import iso6336_stiffness
from exudyn_gearbox.physics.mesh_table_build import build_mesh_stiffness_table

# the figures below are for the printed (base-circle) tooth
GEAR = load_parameters("default").gear


def test_hand_calculation():
    # q' = 0.04723 + 0.15551/23 + 0.25791/81 = 0.04723 + 0.0067613 + 0.0031841 = 0.0571754
    # c'_th = 17.4900; C_B = [1 + 0.5 (1.2 - 1.25)] [1 - 0] = 0.975
    # c' = 17.4900 * 0.8 * 1 * 0.975 = 13.6422 N/(mm um); c' b = 13.6422 * 26 = 354.70 N/um
    # eps = 1.70948; c_gamma = 13.6422 (0.75 * 1.70948 + 0.25) = 20.9014; * 26 = 543.44 N/um
    r = iso6336_stiffness(GEAR)
    assert r["q_prime"] == pytest.approx(0.0571754, rel=1e-6)
    assert r["c_th_prime"] == pytest.approx(17.4900, rel=1e-5)
    assert r["c_b"] == pytest.approx(0.975, rel=1e-12)
    assert r["c_prime"] == pytest.approx(13.6422, rel=1e-5)
    assert r["contact_ratio"] == pytest.approx(1.70948, rel=1e-5)
    assert r["single_stiffness_n_per_m"] == pytest.approx(354.70e6, rel=1e-4)
    assert r["mesh_stiffness_n_per_m"] == pytest.approx(543.44e6, rel=1e-4)
    assert r["load_factor"] == 1.0
    # ISO 6336-1:2019 method B by hand (docs/mesh_stiffness.md, section 8): c' b about 3.6e8 N/m,
    # c_gamma b about 5.4e8 N/m
    assert r["single_stiffness_n_per_m"] == pytest.approx(3.6e8, rel=0.03)
    assert r["mesh_stiffness_n_per_m"] == pytest.approx(5.4e8, rel=0.03)


def test_low_load_reduction():
    # T_out = 30 N m on r_2 = 101.25 mm: F_t = 296.3 N, F_t / b = 11.40 N/mm
    ft_per_b = 30.0 / 0.10125 / 26.0
    r = iso6336_stiffness(GEAR, specific_load_n_per_mm=ft_per_b)
    assert r["load_factor"] == pytest.approx((ft_per_b / 100.0) ** 0.25, rel=1e-12)
    assert r["load_factor"] == pytest.approx(0.581, abs=1e-3)
    assert iso6336_stiffness(GEAR, 150.0)["load_factor"] == 1.0
    with pytest.raises(ValueError):
        iso6336_stiffness(GEAR, -1.0)


def test_basic_rack_factor_and_width_scaling():
    r = iso6336_stiffness(replace(GEAR, dedendum_coefficient=1.2,
                                  pressure_angle=math.radians(20.0)))
    assert r["c_b"] == pytest.approx(1.0)
    wide = iso6336_stiffness(replace(GEAR, face_width=52e-3))
    assert wide["mesh_stiffness_n_per_m"] == pytest.approx(
        2.0 * iso6336_stiffness(GEAR)["mesh_stiffness_n_per_m"], rel=1e-12)


def test_same_order_as_potential_energy():
    """ISO and the potential-energy model agree in order of magnitude (ISO is stiffer:
    its C_M and C_B are fitted to measurements of solid gears; the PE model has the
    compliant Sainsot foundation and the base-circle cantilever)."""
    iso = iso6336_stiffness(GEAR)
    pe = build_mesh_stiffness_table(GEAR, tooth_model="base", tooth_torsion=True).nominal_summary()
    assert 0.5 < pe["mean_n_per_m"] / iso["mesh_stiffness_n_per_m"] < 1.0
    assert 0.5 < pe["min_n_per_m"] / iso["single_stiffness_n_per_m"] < 1.0
