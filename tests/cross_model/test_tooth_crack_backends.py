"""A cracked tooth on both backends (issue 13): Exudyn runs the same mesh kernel in its user
function, so with the same integrator and step the time responses agree as for the healthy
model (``TOLERANCES["time_response_max_rel_diff"]``)."""

from __future__ import annotations

import math

import pytest

from exudyn_gearbox.compare import TOLERANCES, compare_time_response
from exudyn_gearbox.model.system import build_system
from exudyn_gearbox.physics.tooth_crack import max_crack_depth
from exudyn_gearbox.parameters import override_parameters

pytest.importorskip("exudyn")


def test_cracked_pinion_same_integrator(default_params):
    """0.03 s covers the cracked pair's contact (mesh cycles 0 ... 1 of tooth 0) and 20 more
    mesh cycles."""
    q = 0.7 * max_crack_depth(default_params.gear, "pinion", math.radians(45), default_params.options.tooth_model)
    params = override_parameters(default_params, {"gear.crack.member": "pinion", "gear.crack.tooth": 0,
                                                  "gear.crack.depth": q, "gear.crack.angle_deg": 45.0})
    data = compare_time_response(build_system(params), t_end=0.03, dt=1e-5)
    for ch, value in data["time_response_max_rel_diff"].items():
        assert value < TOLERANCES["time_response_max_rel_diff"], ch
