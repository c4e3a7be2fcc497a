"""The carrier-frame planetary stage with time-varying meshes against a fixed-frame reference
(issue 26, docs/planetary.md, "Fixed-frame reference (validation)").

``validation/planetary_fixed_frame.py`` writes the stage in the fixed frame with large rotations
and exact involute geometry (lines of action on the actual lines of centres, the operating
pressure angle from the actual centre distance, the pins on the carrier at its actual angle),
no Coriolis, centripetal or circulatory term and no drive trim; the package's model is
linearised about the nominal motion in the carrier frame. Both run from the same state (the
package's zero state at t = 0) with RK4 at the package's dt over :data:`T_END`, the reference's
meshes on the package's tables, with the package's phase f_m t + phase0 (the formulation alone
is compared; the teeth's actual phase is the script's other case).
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

VALIDATION = Path(__file__).resolve().parents[2] / "validation"

T_END = 0.02
"""[s] 13 mesh periods, 51 deg of the carrier, the start's transient (forces 0 to 870 N) included."""
FORCE_TOLERANCE = 1e-3
"""99th percentile of a mesh force's difference over its range [-]. The linearisation's error in
a force is of the order of the neglected geometric terms, F / (k r_b) = 284 / (4e8 x 0.033) =
2e-5, and of the operating pressure angle's change, Delta a / (R_c tan alpha) = 2e-4 of the
radial component; measured 1.0e-4 (the worst mesh; 1.8e-4 over 0.05 s). The largest single
difference is not asserted: where the two models' pair changes fall in different steps one
sample differs by the stiffness jump (0.12 of the range in a 0.05 s run)."""
MOTION_TOLERANCE = 3e-3
"""Largest difference of a planet's x, y, rotation, the sun's and the carrier's rotation, the
sun's x, y over their ranges [-]. Besides the instantaneous error of the forces' (1e-4), the
neglected geometric stiffness (of relative order 1e-5) shifts the lightly damped modes (the
planet bearings have no damper) by about that much, so their phases drift apart as
1e-5 x 2 pi f t (6e-3 rad at 5 kHz over 0.02 s; less, as the transient decays): measured
9.7e-4 over 0.02 s (a planet's x, y; 1.6e-3 over 0.05 s; with planet-bearing dampers of
500 N s/m 4.7e-4 over 0.05 s)."""
MOTION_GROUPS = ("planet x, y", "planet rotations", "sun rotation", "carrier rotation", "sun x, y")


@pytest.fixture(scope="module")
def ref():
    """The validation script as a module, imported when a test runs (it imports numba and
    activates the package's kernels: not at collection, where the default tier would pay it)."""
    if str(VALIDATION) not in sys.path:
        sys.path.insert(0, str(VALIDATION))
    import planetary_fixed_frame

    return planetary_fixed_frame


@pytest.fixture(scope="module")
def case(ref):
    return ref.compare_case(ref.spring_train(), T_END)


def _worst(ref, diffs: dict) -> tuple[float, float]:
    """(worst force p99, worst motion max) over the compared channels, relative to their ranges."""
    s = ref.summary(diffs)
    return s["mesh forces"]["p99_rel"], max(s[g]["max_rel"] for g in MOTION_GROUPS)


@pytest.mark.slow  # 9 s for the three: the reference's compilation (6 s, not cached), runs of 0.02 s
def test_the_carrier_frame_stage_follows_the_fixed_frame_reference(ref, case):
    diffs = case["differences"]
    # the runs move: the forces rise from 0 to about 870 N, the planets by micrometres
    assert min(v["range"] for k, v in diffs.items() if k.startswith("mesh_force")) > 500.0
    assert min(v["range"] for k, v in diffs.items() if k.startswith(("x_stage", "y_stage"))) > 1e-6
    force, motion = _worst(ref, diffs)
    assert force < FORCE_TOLERANCE, force
    assert motion < MOTION_TOLERANCE, motion


@pytest.mark.slow
def test_the_check_fails_on_a_reversed_coriolis_sign(ref):
    from exudyn_gearbox.model.system import build_system

    train = ref.spring_train()
    with ref.reversed_coriolis():
        mutated = build_system(train)
    force, motion = _worst(ref, ref.compare_case(train, T_END, system=mutated)["differences"])
    assert motion > 5 * MOTION_TOLERANCE, motion  # measured 0.16 (0.4 over 0.05 s)
    assert force > FORCE_TOLERANCE, force  # measured 5.0e-3


@pytest.mark.slow
def test_the_check_sees_a_planets_mesh_phase(ref, case):
    """Planet 2's sun-mesh phase moved by 0.02 cycles in the reference (the package unchanged)."""
    system = case["system"]
    par = ref.reference_parameters(system)[0].copy()
    par[ref.P_PLANETS + 3 * 1 + 1] += 0.02
    shifted = ref.run_reference(system, T_END, case["dt"], par=par)
    force, _ = _worst(ref, ref.differences(shifted, case["package"], ref.compared_channels(system)))
    assert force > 10 * FORCE_TOLERANCE, force  # measured 0.24 (0.10 for a shift of 0.005 cycles)
