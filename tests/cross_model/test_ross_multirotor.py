"""The two-shaft system against ROSS 2.3.0's MultiRotor (Timoshenko shafts, linear bearings,
disks, constant mesh stiffness): every natural frequency below 3 kHz within 2 %.

The case and its ROSS frequencies are stored in
``exudyn_gearbox/report/data/ross_multirotor_flexible.json`` by
``validation/ross_multirotor_reference.py`` (run in a separate environment with ROSS; its
docstring defines the case and lists what the two codes model differently). Measured: the
pure bending modes agree to 5e-6 (the same element in both codes), the one coupled to the
torsion through the mesh to 1.0e-4, the three torsion-dominated modes to 8e-5, 0.15 % and
0.6 % (exudyn_gearbox lumps the shafts' polar inertia on their ends, ROSS has consistent
torsion elements). The 2 % bound is the issue's requirement.
"""

from __future__ import annotations

import json
from importlib import resources

import numpy as np
import pytest

from exudyn_gearbox import modal
from exudyn_gearbox.model.system import build_system
from exudyn_gearbox.parameters import load_parameters, override_parameters


@pytest.fixture(scope="module")
def reference():
    text = resources.files("exudyn_gearbox.report").joinpath("data/ross_multirotor_flexible.json").read_text()
    return json.loads(text)


def test_modes_below_3khz_match_ross(reference):
    params = override_parameters(load_parameters(reference["base_set"]), reference["overrides"])
    ours = [m.frequency_hz for m in modal.modes(build_system(params)).modes if m.frequency_hz < reference["f_max_hz"]]
    ross = reference["frequency_hz"]
    assert len(ours) == len(ross) == 10
    rel = np.abs(np.array(ours) / np.array(ross) - 1)
    assert rel.max() < 0.02
    # the bending modes (all but the torsion-dominated 1st, 5th and 6th) agree far closer
    assert np.delete(rel, [0, 4, 5]).max() < 2e-4
