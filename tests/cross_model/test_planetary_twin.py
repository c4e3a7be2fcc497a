"""The planetary stage with time-varying meshes and Hertz bearings on both backends (issue 26):
the same components, Exudyn's nodes, links and element blocks with the shared compiled force
kernel, against numpy's RK4."""

from __future__ import annotations

import numpy as np
import pytest

from exudyn_gearbox.parameters.loading import load_run
from exudyn_gearbox.simulation import simulate, with_overrides

CHANNELS = ("a_r1", "a_r3", "sensor_stage", "mesh_force_stage_sun2", "mesh_force_stage_ring3", "F_x_stage_p1",
            "theta_carrier", "x_stage_p2")
TOLERANCE = 1e-9
"""Relative to each channel's largest value: both backends take the same RK4 steps with the same
kernel; what differs is Exudyn's evaluation order of the linear forces, round-off (1e-13 measured)."""


@pytest.mark.slow
def test_planetary_run_on_both_backends():
    setup = with_overrides(load_run("planetary"), {"solver.t_end": 0.004})
    a = simulate(setup, "numpy")
    b = simulate(setup, "exudyn")
    assert np.array_equal(a.time, b.time)
    for name in CHANNELS:
        x, y = a.channels[name], b.channels[name]
        scale = np.max(np.abs(x))
        assert scale > 0 and np.max(np.abs(x - y)) <= TOLERANCE * scale, name


@pytest.mark.slow  # 2.5-4 s; the default tier keeps the planetary runs (test_planetary_runs) and modes on both backends
def test_compare_passes_on_the_planetary_set():
    """Done-means: ``compare`` on the planetary set (matrices, eigenfrequencies, time responses)."""
    from exudyn_gearbox.compare import run_comparison

    setup = load_run("planetary")
    data = run_comparison(setup, t_end=0.004, dt=setup.solver.dt)
    assert data["pass"], data
