"""A topology extended by a user's components runs on both backends with the same result: the
example's absorber (a new DOF, node, link and channel) and cubic force term (a new kernel in
the generated module), Exudyn fused and separate against numpy, same RK4, to round-off."""

from __future__ import annotations

import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@pytest.mark.slow  # compiles the module of the example's own kinds (10 s cold); the default tier keeps the refusals
def test_extended_topology_on_both_backends(default_params, default_solver):
    from exudyn_gearbox.backends import exudyn_backend, numpy_backend
    from exudyn_gearbox.model.system import build_system

    sys.path.insert(0, str(EXAMPLES))
    try:
        import custom_component

        system = build_system(default_params, components=custom_component.topology)
        settings = replace(default_solver, t_end=0.003)
        ref = numpy_backend.simulate(system, settings)
        fused = exudyn_backend.simulate(system, settings)
        separate = exudyn_backend.simulate(system, settings, connectors="separate")
    finally:
        sys.path.remove(str(EXAMPLES))
    for ch in ("a_abs", "F_cubic", "a_r1", "y_pin"):
        scale = np.max(np.abs(ref[ch]))
        # same classical RK4 in both (measured 1e-14 relative over 300 steps); 1e-10 leaves room
        # for another libm, far below any modelling difference
        assert np.max(np.abs(fused[ch] - ref[ch])) <= 1e-10 * scale, ch
        assert np.max(np.abs(separate[ch] - fused[ch])) <= 1e-10 * scale, ch
