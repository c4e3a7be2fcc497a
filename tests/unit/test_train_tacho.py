"""The tacho and speed channels of a gear train (issue 24; exudyn_gearbox/model/kinematics.py).

A train of several meshes has one angle and one speed channel per shaft, ``angle_<shaft>``
[rad] and ``speed_<shaft>`` [Hz], signed (> 0 counterclockwise: the middle shaft of
``two_stage`` turns clockwise); a one-stage train keeps today's four channels and values, bit
for bit; order tracking against ``angle_middle`` puts the stage-2 mesh at order z3 = 23.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from exudyn_gearbox.model.kinematics import NOMINAL_CHANNELS, nominal_rows
from exudyn_gearbox.model.system import build_system
from exudyn_gearbox.parameters import load_run
from exudyn_gearbox.simulation import simulate, with_overrides

Z = {"g1": 23, "g2": 81, "g3": 23, "g4": 81}  # teeth of sets/two_stage.toml


@pytest.fixture(scope="module")
def two_stage_system():
    return build_system(load_run("two_stage").params)


def test_a_train_has_one_signed_angle_and_speed_per_shaft(two_stage_system):
    nominal = [ch for ch in two_stage_system.channels if ch.source == "nominal"]
    assert [ch.name for ch in nominal] == ["angle_input", "angle_middle", "angle_output",
                                           "speed_input", "speed_middle", "speed_output"]
    assert {ch.unit for ch in nominal[:3]} == {"rad"} and {ch.unit for ch in nominal[3:]} == {"Hz"}
    t = np.arange(1001) * 1e-4
    rows = dict(zip((ch.name for ch in nominal), nominal_rows(two_stage_system, nominal, t)))
    f = 30.0  # operating.input_speed
    middle = -f * Z["g1"] / Z["g2"]  # stage 1 reverses the sense: clockwise
    output = f * (Z["g1"] / Z["g2"]) * (Z["g3"] / Z["g4"])  # stage 2 reverses it again
    assert np.array_equal(rows["speed_input"], np.full(t.size, f))
    assert np.array_equal(rows["angle_input"], 2.0 * math.pi * (f * t))  # the profile's own, bit for bit
    # ratio (an exact fraction rounded once) times f against the float expressions: a few roundings
    assert np.allclose(rows["speed_middle"], middle, rtol=1e-15, atol=0.0)
    assert np.allclose(rows["speed_output"], output, rtol=1e-15, atol=0.0)
    assert np.allclose(rows["angle_middle"], 2.0 * math.pi * middle * t, rtol=1e-15, atol=1e-15)
    assert np.all(np.diff(rows["angle_middle"]) < 0.0)  # clockwise: the angle decreases, unwrapped
    assert rows["angle_output"][-1] == pytest.approx(2.0 * math.pi * output * t[-1], rel=1e-15)


def test_a_one_stage_train_keeps_todays_four_channels_bit_for_bit(default_system):
    train = build_system(load_run("default_train").params)
    names = [ch.name for ch in train.channels if ch.source == "nominal"]
    assert names == [ch.name for ch in NOMINAL_CHANNELS]
    assert [train.channel_index[n] for n in names] == list(NOMINAL_CHANNELS)  # units, descriptions
    t = np.arange(2001) * 1e-5
    assert np.array_equal(nominal_rows(train, NOMINAL_CHANNELS, t), nominal_rows(default_system, NOMINAL_CHANNELS, t))


def test_orders_of_a_two_stage_run_against_the_middle_shaft(run_cli, tmp_path):
    """The stage-2 mesh turns z3 = 23 times per revolution of the middle shaft, stage 1's
    z2 = 81 times: both lines stand there, far above their floor. 0.8 s from 0.2 s on is 5.1
    revolutions of the middle shaft (8.5 Hz), order resolution 0.2."""
    setup = with_overrides(load_run("two_stage"), {}, t_end=0.8)
    path = tmp_path / "two_stage.npz"
    simulate(setup).save(path)
    proc = run_cli("analyze", path, "--orders", "--reference", "angle_middle", "--channel", "a_r5",
                   "--transient", "0.2", "--max-order", "100", "--json")
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    assert data["reference"] == "angle_middle"
    lo, hi = data["reference_speed_hz"]  # the decreasing angle is turned round: |f_middle|
    assert lo == pytest.approx(30.0 * 23 / 81, rel=1e-9) and hi == pytest.approx(30.0 * 23 / 81, rel=1e-9)
    for order in (Z["g3"], Z["g2"]):
        near = [ln for ln in data["orders"] if abs(ln["order"] - order) <= data["order_resolution"]]
        assert near, (order, [ln["order"] for ln in data["orders"]])
        line = max(near, key=lambda ln: ln["amplitude"])
        assert abs(line["order"] - order) < 0.01  # measured 1.8e-5 (81) and 5.5e-5 (23)
        assert line["amplitude"] > 100.0 * line["floor"], line  # measured 764 and 543 times
