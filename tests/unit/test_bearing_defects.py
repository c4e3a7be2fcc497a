"""Localized bearing defects and cage slip: geometry by hand, the compiled kernels against their
references, refused inputs, and a spall of size zero equal to the healthy bearing to the bit."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from exudyn_gearbox.backends import numpy_backend
from exudyn_gearbox.errors import ParameterError
from exudyn_gearbox.model.equations import acceleration, acceleration_reference
from exudyn_gearbox.model.system import build_system
from exudyn_gearbox.parameters import load_parameters, load_run, override_parameters
from exudyn_gearbox.parameters.core import BearingDefect
from exudyn_gearbox.physics import bearing_defects as bd
from exudyn_gearbox.simulation import with_overrides

BASE = load_parameters("default")
B1 = BASE.bearings[0]  # 6304: Z = 7, d = 9.525 mm, D = 36 mm


def with_bearing(params, index=0, **changes):
    bearings = list(params.bearings)
    bearings[index] = dataclasses.replace(bearings[index], **changes)
    return dataclasses.replace(params, bearings=tuple(bearings))


def spall(location="outer", **kw):
    values = {"location": location, "angle": 0.0, "width": 1.0e-3, "depth": 20e-6,
              "profile": "rectangular", "ball": 0}
    values.update(kw)
    return BearingDefect(**values)


def test_contact_radii_and_ball_path_depth_by_hand():
    assert bd.contact_radius(B1, "outer") == pytest.approx((36e-3 + 9.525e-3) / 2, rel=1e-15)
    assert bd.contact_radius(B1, "inner") == pytest.approx((36e-3 - 9.525e-3) / 2, rel=1e-15)
    assert bd.contact_radius(B1, "ball") == pytest.approx(9.525e-3 / 2, rel=1e-15)
    # ball radius 4.7625 mm over a 1 mm pit: sagitta r - sqrt(r^2 - w^2/4) = 4.7625 - 4.73618 mm = 26.32 um
    r, w = 4.7625e-3, 1e-3
    sagitta = r - math.sqrt(r * r - w * w / 4)
    assert sagitta == pytest.approx(26.32e-6, rel=1e-3)
    assert bd.effective_depth(B1, 50e-6, w, "ball_path") == pytest.approx(sagitta, rel=1e-14)
    assert bd.effective_depth(B1, 10e-6, w, "ball_path") == 10e-6
    assert bd.effective_depth(B1, 50e-6, w, "rectangular") == 50e-6


def test_drop_profiles_against_reference():
    rng = np.random.default_rng(3)
    angles = rng.uniform(-20.0, 20.0, 4000)
    angles[:5] = [0.0, 0.05, -0.05, 2 * np.pi, 0.0499]
    # the two wrap the angle differently (floor against np.angle): |du| <= 8 eps |angle|, which
    # moves the half sine by depth pi / (2 half_width) |du| <= 2.2e-17 m
    atol = 20e-6 * math.pi / (2 * 0.05) * 8 * np.finfo(float).eps * 20.0
    for profile, code in bd.PROFILE_CODE.items():
        ref = bd.defect_drop_reference(angles, 0.05, 20e-6, profile)
        got = np.array([bd.defect_drop(a, 0.05, 20e-6, code) for a in angles])
        np.testing.assert_allclose(got, ref, rtol=1e-12, atol=atol)
    assert bd.defect_drop(0.0, 0.05, 20e-6, 1) == 20e-6            # half sine: full depth at the centre
    assert bd.defect_drop(0.025, 0.05, 20e-6, 1) == pytest.approx(20e-6 * math.cos(math.pi / 4))
    assert bd.defect_drop(0.05, 0.05, 20e-6, 0) == 0.0             # the edge is outside
    assert bd.defect_drop(2 * np.pi + 0.01, 0.05, 20e-6, 0) == 20e-6  # any multiple of 2 pi


def test_counter_based_generator_and_slipping_cage():
    for seed in (0, 1, 12345, 2**52 + 17):
        for k in (0, 1, 7, 1000, 10**6):
            assert bd._uniform_kernel(seed, k) == bd.splitmix64_uniform(seed, k)
    u = np.array([bd.splitmix64_uniform(5, k) for k in range(20000)])
    assert 0.0 <= u.min() and u.max() < 1.0
    assert abs(u.mean() - 0.5) < 4 * (1 / math.sqrt(12 * u.size))     # 4 sigma of a uniform mean
    w_c, slip, var, seed = 75.0, 0.015, 0.5, 9
    starts = bd.slip_table(seed, slip, var, w_c, 40)
    periods = np.diff(starts)
    assert np.all(periods > 2 * np.pi / (w_c * (1 - slip * (1 - var))) - 1e-15)
    assert np.all(periods < 2 * np.pi / (w_c * (1 - slip * (1 + var))) + 1e-15)
    for t in np.concatenate([np.linspace(0.0, 3.3, 301), [starts[5], starts[39], starts[40], 5.0]]):
        ref = bd.cage_angle_reference(t, 0.3, w_c, seed, slip, var)
        got = bd.cage_angle_kernel(t, 0.3, w_c, seed, slip, var, starts, starts.size)
        assert got == pytest.approx(ref, rel=1e-13, abs=1e-12), t  # t = 5 s lies beyond the table
    assert bd.cage_angle_kernel(1.0, 0.3, w_c, seed, 0.0, var, starts, starts.size) == w_c * 1.0 + 0.3


def test_slip_table_length_changes_no_number():
    """The cage-slip table is sized by the run length a system is built for
    (:func:`~exudyn_gearbox.model.defect_forces.slip_horizon`, no solver setting): its entries
    for a seed do not depend on its length, and the kernel continues a short table beyond its
    end with the numbers of a longer one, bit for bit, so the horizon sets a run's cost only."""
    from exudyn_gearbox.model.defect_forces import SLIP_HORIZON_FLOOR_S, slip_horizon, slip_revolutions

    w_c, slip, var, seed = 75.0, 0.015, 0.5, 9
    short, long = bd.slip_table(seed, slip, var, w_c, 40), bd.slip_table(seed, slip, var, w_c, 400)
    assert np.array_equal(short, long[:short.size])  # first entries equal, to the bit
    for t in np.concatenate([np.linspace(3.0, 30.0, 271), long[38:60]]):  # short ends at about 3.4 s
        assert (bd.cage_angle_kernel(t, 0.3, w_c, seed, slip, var, short, short.size)
                == bd.cage_angle_kernel(t, 0.3, w_c, seed, slip, var, long, long.size)), t
    assert slip_horizon(0.0) == slip_horizon(2.0) == SLIP_HORIZON_FLOOR_S == 10.0 and slip_horizon(8.0) == 16.0
    assert slip_revolutions(w_c, 0.0) == math.ceil(w_c * 10.0 / (2 * math.pi)) + 16
    # a system of a slipping cage built for 2 s runs and one for 20 s runs: only the table's length differs
    params = with_bearing(BASE, cage_slip=0.015, cage_slip_variation=0.5)
    terms = [build_system(params, duration=d).terms[0] for d in (2.0, 20.0)]  # bearing 1's term
    assert all(t.kernel.endswith("defective_bearing_contact_term") for t in terms)
    short, long = (t.layout.view(t.data, "starts") for t in terms)
    assert short.size < long.size and np.array_equal(short, long[:short.size])
    head = terms[0].layout.offset("n_starts")
    assert np.array_equal(terms[0].data[:head], terms[1].data[:head])  # the rest of the term's data


@pytest.mark.parametrize("defect, balls, message", [
    (spall(depth=5e-3), 7, "depth = 0.005 m: must not exceed the ball radius"),
    (spall(width=10e-3), 7, "width = 0.01 m: must be smaller than the ball diameter"),
    # ten balls: pi (D - d) / Z = 8.32 mm between balls on the inner race, below d
    (spall("inner", width=8.5e-3), 10, "width = 0.0085 m: must be smaller than the ball spacing"),
    (spall("ball", ball=7), 7, r"ball = 7: must be a ball index in 0..6"),
])
def test_impossible_spalls_are_refused(defect, balls, message):
    with pytest.raises(ParameterError, match=r"bearings\.1\.defect\." + message):
        build_system(with_bearing(BASE, defect=defect, balls=balls))


@pytest.mark.parametrize("changes, message", [
    ({"location": "cage"}, "location = 'cage': must be one of"),
    ({"profile": "square"}, "profile = 'square': must be one of"),
    ({"depth": -1e-6}, "depth = -1e-06: must be a finite number >= 0"),
    ({"ball": -1}, "ball"),
])
def test_defect_table_values_checked(changes, message):
    with pytest.raises(ParameterError, match=message):
        spall(**changes)


def test_cage_slip_values_checked():
    for changes, message in (({"cage_slip": 0.2}, "cage_slip = 0.2: must be in"),
                             ({"cage_slip_variation": 1.5}, "cage_slip_variation = 1.5"),
                             ({"cage_slip_seed": -3}, "cage_slip_seed = -3")):
        with pytest.raises(ParameterError, match=message):
            dataclasses.replace(B1, **changes)


def _states(system, rng, n=6):
    """States with the balls of bearing 1 pressed into contact (displacement 30-60 um)."""
    ix = system.dofs.index
    for _ in range(n):
        q = rng.normal(0.0, 1e-6, system.n_dof)
        r, a = rng.uniform(30e-6, 60e-6), rng.uniform(0, 2 * np.pi)
        q[ix("x_s1")] += r * math.cos(a)
        q[ix("y_s1")] += r * math.sin(a)
        yield q, rng.normal(0.0, 1e-3, system.n_dof)


@pytest.mark.parametrize("defect, slip", [
    (spall("outer", width=2e-3, profile="half_sine"), 0.0),
    (spall("inner", width=1.5e-3, depth=30e-6), 0.012),
    (spall("ball", width=1e-3, depth=40e-6, profile="ball_path", ball=3), 0.015),
])
def test_kernel_against_reference(defect, slip):
    """Compiled term (through the whole right-hand side) against the ball-by-ball numpy
    reference, at times that put balls over the spall (a dense time grid)."""
    params = with_bearing(BASE, defect=defect, cage_slip=slip)
    system = build_system(params)
    assert system.terms[0].kernel.endswith("defective_bearing_contact_term")
    rng = np.random.default_rng(11)
    for t in np.linspace(0.0, 0.2, 41):
        for q, v in _states(system, rng, 2):
            a = acceleration(system, t, q, v)
            ref = acceleration_reference(system, t, q, v)
            np.testing.assert_allclose(a, ref, rtol=1e-9, atol=1e-9 * np.max(np.abs(ref)))


def test_spall_changes_the_force_where_a_ball_is_over_it():
    """A deep outer-race spall under the loaded ball removes that ball's load."""
    healthy = build_system(BASE)
    params = with_bearing(BASE, defect=spall("outer", angle=0.0, width=3e-3, depth=100e-6))
    faulty = build_system(params)
    q = np.zeros(healthy.n_dof)
    q[healthy.dofs.index("x_s1")] = 40e-6   # pushed towards +x: the ball at azimuth 0 carries most
    v = np.zeros_like(q)
    t = 0.0                                  # bearing 1's cage phase is 0: ball 0 sits at azimuth 0
    f_h = acceleration(healthy, t, q, v)[healthy.dofs.index("x_p1")]
    f_f = acceleration(faulty, t, q, v)[faulty.dofs.index("x_p1")]
    assert 0.0 < f_f < 0.5 * f_h


@pytest.mark.parametrize("method", ["rk4", "rk4-aligned"])
def test_spall_of_size_zero_equals_healthy_bit_for_bit(method):
    # rk4-aligned: a zero-size spall's zone never changes (defect_zone_mask is 1), so the
    # steps are split as for the healthy model and the frozen zone gives the healthy forces
    setup = with_overrides(load_run("default"), t_end=0.01, method=method)
    healthy = numpy_backend.simulate(build_system(setup.params), setup.solver)
    for defect in (spall("outer", depth=0.0), spall("ball", width=0.0, ball=2)):
        faulty_system = build_system(with_bearing(setup.params, defect=defect))
        assert faulty_system.terms[0].kernel.endswith("defective_bearing_contact_term")
        faulty = numpy_backend.simulate(faulty_system, setup.solver)
        for name in healthy.channels:
            assert np.array_equal(healthy[name], faulty[name]), (defect.location, name)


def test_defect_table_from_toml_and_bad_values_through_the_cli(tmp_path):
    import subprocess
    import sys

    good = tmp_path / "spall.toml"
    good.write_text('[bearings.3.defect]\nlocation = "inner"\nangle_deg = 30.0\nwidth = 1.5e-3\n'
                    'depth = 4e-6\nprofile = "ball_path"\n')
    params = load_parameters(good)
    d = params.bearings[2].defect
    assert (d.location, d.width, d.depth, d.profile) == ("inner", 1.5e-3, 4e-6, "ball_path")
    assert d.angle == pytest.approx(math.radians(30.0), rel=1e-15)
    assert override_parameters(params, {"bearings.3.defect.depth": 2e-6}).bearings[2].defect.depth == 2e-6
    bad = tmp_path / "deep.toml"
    bad.write_text('[bearings.1.defect]\nlocation = "outer"\nangle_deg = 0.0\nwidth = 1e-3\n'
                   'depth = 0.01\nprofile = "rectangular"\n')
    out = subprocess.run([sys.executable, "-m", "exudyn_gearbox.cli", "info", "--params", str(bad)],
                         capture_output=True, text=True)
    assert out.returncode == 2
    assert out.stderr.strip().splitlines() == [
        "error: bearings.1.defect.depth = 0.01 m: must not exceed the ball radius 0.0047625 m"], out.stderr
    radians = tmp_path / "rad.toml"
    radians.write_text('[bearings.1.defect]\nlocation = "outer"\nangle = 1.0\nwidth = 1e-3\n'
                       'depth = 1e-6\nprofile = "rectangular"\n')
    with pytest.raises(ParameterError, match="angle_deg"):
        load_parameters(radians)
