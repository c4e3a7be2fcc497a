"""Nominal shaft kinematics (exudyn_gearbox/model/kinematics.py) and the tacho and speed channels
of every run: angle_input, angle_output [rad], speed_input, speed_output [Hz]."""

import math

import numpy as np
import pytest

from exudyn_gearbox.model.components import Channel
from exudyn_gearbox.model.kinematics import NOMINAL_CHANNELS, shaft_kinematics, with_nominal_channels
from exudyn_gearbox.results import SimulationResult

RATIO = 23 / 81  # z1 / z2 of the default set


def test_constant_speed_is_2_pi_f_t():
    t = np.arange(2001) * 1e-5
    kin = shaft_kinematics(t, (0.0,), (30.0,), RATIO)
    assert np.array_equal(kin.angle_input, 2.0 * math.pi * (30.0 * t))  # bit for bit
    assert np.array_equal(kin.speed_input, np.full(t.size, 30.0))
    assert np.allclose(kin.angle_output, 2.0 * math.pi * 30.0 * RATIO * t, rtol=1e-15, atol=0.0)
    assert np.allclose(kin.speed_output, 30.0 * RATIO, rtol=1e-15, atol=0.0)


def test_piecewise_linear_profile_integrated_exactly():
    """Run-up 10 -> 50 Hz in 2 s, coast to 20 Hz by 3 s, held after: the angle is 2 pi times the
    integral of the speed (trapezoids of the knots are exact for a piecewise-linear speed)."""
    times, speeds = (0.0, 2.0, 3.0), (10.0, 50.0, 20.0)
    t = np.linspace(0.0, 4.0, 4001)
    kin = shaft_kinematics(t, times, speeds, RATIO)
    assert np.allclose(kin.speed_input, np.interp(t, times, speeds), rtol=1e-14, atol=0.0)
    revs = np.concatenate(([0.0], np.cumsum(0.5 * (kin.speed_input[1:] + kin.speed_input[:-1]) * np.diff(t))))
    # the trapezoid rule over the fine grid is exact too, as every knot lies on the grid
    assert np.allclose(kin.angle_input, 2.0 * math.pi * revs, rtol=1e-12, atol=1e-12)
    assert kin.angle_input[-1] == pytest.approx(2 * math.pi * (60.0 + 35.0 + 20.0))
    assert np.allclose(kin.angle_output, RATIO * kin.angle_input, rtol=1e-15, atol=0.0)
    # between knots the angle is the quadratic of the linear speed
    assert shaft_kinematics([1.0], times, speeds, 1.0).angle_input[0] == pytest.approx(2 * math.pi * 20.0)


@pytest.mark.parametrize("times, speeds, message", [
    ((0.0, 1.0), (10.0,), "equal-length"),
    ((0.5, 1.0), (10.0, 20.0), "times must increase from 0"),
    ((0.0, 1.0, 1.0), (10.0, 20.0, 30.0), "times must increase from 0"),
])
def test_bad_profiles_refused(times, speeds, message):
    with pytest.raises(ValueError, match=message):
        shaft_kinematics([0.0, 0.1], times, speeds, RATIO)


def test_registry_holds_the_nominal_channels_once(default_system):
    names = [ch.name for ch in default_system.channels]
    for ch in NOMINAL_CHANNELS:
        assert names.count(ch.name) == 1 and default_system.channel_index[ch.name].source == "nominal"
    clash = (Channel("angle_input", "rad", "a user's own", "q", "x"),)
    with pytest.raises(ValueError, match=r"channel names declared twice: \['angle_input'\]"):
        with_nominal_channels(clash)


@pytest.mark.parametrize("backend", ["numpy", "exudyn"])
def test_channels_in_a_run_and_its_file(run_cli, tmp_path, backend):
    path = tmp_path / f"{backend}.npz"
    proc = run_cli("simulate", "--backend", backend, "--t-end", "0.002", "--quiet", "--channels",
                   "angle_input,a_r1,angle_output,speed_input,speed_output", "--out", path)
    assert proc.returncode == 0, proc.stderr
    r = SimulationResult.load(path)
    assert list(r.channels) == ["angle_input", "a_r1", "angle_output", "speed_input", "speed_output"]
    assert r.units["angle_input"] == "rad" and r.units["speed_output"] == "Hz"
    assert "nominal angle of the input" in r.metadata["channels"]["angle_input"]["description"]
    f_r1 = r.metadata["input_speed_hz"]
    # computed from the time axis: 2 pi f t to round-off, whatever the backend's states
    assert np.allclose(r["angle_input"], 2 * math.pi * f_r1 * r.time, rtol=1e-14, atol=1e-15)
    assert np.allclose(r["angle_output"], 2 * math.pi * r.metadata["output_speed_hz"] * r.time, rtol=1e-14,
                       atol=1e-15)
    assert np.all(r["speed_input"] == f_r1)
    assert np.allclose(r["speed_output"], f_r1 * RATIO, rtol=1e-15)
