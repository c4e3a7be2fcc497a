"""The Exudyn backend on its own: item mapping, conventions, solver options, errors.

Cross-checks against the numpy reference at the three levels (matrices, eigenfrequencies, time
response) are in ``test_exudyn_vs_numpy.py``.
"""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np
import pytest

from exudyn_gearbox.backends import exudyn_backend, get_backend
from exudyn_gearbox.backends.exudyn_backend import build_gearbox
from exudyn_gearbox.errors import ParameterError, SimulationUnstable, StiffSystemError
import paper_dofs as dofs
from exudyn_gearbox.model.equations import acceleration
from exudyn_gearbox.model.linearization import static_equilibrium
from exudyn_gearbox.parameters import load_run


def _settings(**changes):
    """Solver settings of the default set with ``changes`` (the dataclass has no defaults)."""
    return replace(load_run("default").solver, **changes)


@pytest.fixture(scope="module")
def gearbox(default_system):
    return build_gearbox(default_system)


def test_item_counts(gearbox, default_system):
    counts = gearbox.item_counts()
    n_links = len(default_system.links)
    assert counts["nodes"] == {"RigidBody2D": 2, "Point2D": 8, "1D": 6, "PointGround": 1}
    assert counts["objects"] == {"RigidBody2D": 2, "MassPoint2D": 8, "Mass1D": 4,
                                 "RotationalMass1D": 2, "GenericODE2": 1,
                                 "ConnectorCoordinateSpringDamper": n_links}
    assert n_links == 22
    assert counts["markers"] == {"NodeCoordinate": dofs.N_DOF + 1}
    assert counts["loads"] == {"Coordinate": len(default_system.loads)}
    assert counts["sensors"] == {"Body": 3}


def test_mapping_covers_every_dof_once(gearbox):
    assert set(gearbox.coordinate) == set(dofs.DOF_NAMES)
    assert len(set(gearbox.coordinate.values())) == dofs.N_DOF
    idx = gearbox.ode2_index_of_dof()
    assert sorted(idx.tolist()) == list(range(dofs.N_DOF))
    # gear bodies: (x, y, phi) of a NodeRigidBody2D
    for body in ("pin", "ge"):
        n = gearbox.node[f"x_{body}"]
        assert gearbox.coordinate[f"x_{body}"] == (n, 0)
        assert gearbox.coordinate[f"y_{body}"] == (n, 1)
        assert gearbox.coordinate[f"theta_{body}"] == (n, 2)
    for name in dofs.DOF_NAMES:
        assert name in gearbox.markers
    assert set(gearbox.loads) == {"theta_f1", "theta_f2"}
    for link in gearbox.system.links:
        assert link.name in gearbox.objects


def test_mass_matrix_and_item_parameters(gearbox, default_system):
    mbs = gearbox.mbs
    pinion = mbs.GetObject(gearbox.objects["pinion"])
    assert pinion["mass"] == default_system.masses[dofs.index("x_pin")]
    assert pinion["inertia"] == default_system.masses[dofs.index("theta_pin")]
    link = default_system.links[0]
    spring = mbs.GetObject(gearbox.objects[link.name])
    assert spring["stiffness"] == link.stiffness and spring["damping"] == link.damping
    m, _, _ = gearbox.linearize()
    np.testing.assert_array_equal(m, default_system.mass_matrix)


def test_user_force_sign_and_accelerations(gearbox, default_system):
    # Exudyn adds the GenericODE2 user force on the right-hand side (M q'' + ... = f_user):
    # then its accelerations equal the numpy equations of motion at any state, nonlinear
    # forces included (balls in contact, mesh force, damping). Round-off only: 1e-12.
    t0, q0 = static_equilibrium(default_system)
    rng = np.random.default_rng(7)
    for t in (t0, 0.0123):
        q = q0 + 1e-7 * rng.standard_normal(dofs.N_DOF)
        v = 1e-3 * rng.standard_normal(dofs.N_DOF)
        a_ex = gearbox.accelerations(q, v, t)
        a_np = acceleration(default_system, t, q, v)
        assert np.max(np.abs(a_ex - a_np)) <= 1e-12 * np.max(np.abs(a_np))


def test_rigid_body_2d_has_no_velocity_coupling(default_system):
    # The lumped model has no centrifugal / gyroscopic terms; neither has ObjectRigidBody2D
    # with its reference point at the centre of mass: spinning the gears fast gives no
    # translational acceleration (linear structure only, zero displacements).
    gb = build_gearbox(default_system, nonlinear=False)
    v = np.zeros(dofs.N_DOF)
    v[dofs.index("theta_pin")] = 1000.0
    v[dofs.index("theta_ge")] = -300.0
    a = gb.accelerations(np.zeros(dofs.N_DOF), v)
    for name in ("x_pin", "y_pin", "x_ge", "y_ge"):
        assert a[dofs.index(name)] == 0.0


def test_views_and_plain_state_access_agree(gearbox):
    # The fast RK44 path reads the stage state through views of Exudyn's ODE2 vectors; it
    # must give the same numbers as the list arguments Exudyn passes.
    s = _settings(method="rk4", dt=1e-5, t_end=0.01)
    fast = gearbox.simulate(s, state_access="views")
    plain = gearbox.simulate(s, state_access="plain")
    for name in ("a_r1", "y_pin", "theta_pin", "delta_a", "x_s3"):
        np.testing.assert_array_equal(fast[name], plain[name])
    # the end-of-step evaluation is answered from the cache: 4 kernel evaluations per step
    assert fast.metadata["user_function_cache_hits"] == fast.metadata["steps"] - 1


def test_result_layout_and_metadata(gearbox):
    r = gearbox.simulate(_settings(method="rk4", dt=1e-5, t_end=0.005))
    assert r.time.shape == (501,)
    np.testing.assert_allclose(r.time, np.arange(501) * 1e-5, rtol=0, atol=1e-15)
    for name in dofs.DOF_NAMES + ("a_r1", "a_r4", "delta_a", "mesh_force", "v_y_r1"):
        assert r[name].shape == r.time.shape
        assert np.all(np.isfinite(r[name]))
    m = r.metadata
    assert m["backend"] == "exudyn" and m["exudyn_solver"] == "RK44" and m["solver"] == "rk4"
    assert m["steps"] == 500 and m["user_function_calls"] == 5 * 500
    assert m["parameter_set"] == "default" and m["versions"]["exudyn"]


def test_backend_registry_and_module_simulate(default_system):
    backend = get_backend("exudyn")
    assert backend is exudyn_backend
    r = backend.simulate(default_system, _settings(method="rk4", dt=1e-5, t_end=0.002))
    assert r.metadata["backend"] == "exudyn"


def test_build_into_existing_mbs(default_system):
    import exudyn as exu
    from exudyn.itemInterface import NodePoint2D, ObjectMassPoint2D

    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    n = mbs.AddNode(NodePoint2D(referenceCoordinates=[0.0, 0.0]))
    mbs.AddObject(ObjectMassPoint2D(nodeNumber=n, mass=1.0))
    gb = build_gearbox(default_system, mbs=mbs)
    assert gb.mbs is mbs and gb.system_container is None
    idx = gb.ode2_index_of_dof()
    assert idx.min() == 2  # the user's node holds ODE2 coordinates 0 and 1
    s = _settings(method="rk4", dt=1e-5, t_end=0.003)
    ref = build_gearbox(default_system).simulate(s)
    r = gb.simulate(s)
    np.testing.assert_allclose(r["a_r1"], ref["a_r1"], rtol=0, atol=1e-9 * np.max(np.abs(ref["a_r1"])))
    # a second gearbox in the same system needs its own item names
    second = build_gearbox(default_system, mbs=mbs, prefix="gb2_")
    assert int(mbs.GetObjectNumber("gb2_pinion")) == int(second.objects["pinion"])
    r2 = second.simulate(s)
    np.testing.assert_allclose(r2["a_r1"], ref["a_r1"], rtol=0, atol=1e-9 * np.max(np.abs(ref["a_r1"])))


def test_generalized_alpha_runs_and_radau_is_refused(gearbox):
    """A scipy method is not swapped for generalized-alpha behind the user's back: refused,
    naming the Exudyn methods and the backend that has it."""
    r = gearbox.simulate(_settings(method="generalized-alpha", dt=1e-5, t_end=0.002))
    assert r.metadata["exudyn_solver"] == "GeneralizedAlpha"
    assert r.metadata["spectral_radius"] == exudyn_backend.DEFAULT_SPECTRAL_RADIUS
    assert r.time.shape == (201,) and np.all(np.isfinite(r["a_r1"]))
    with pytest.raises(ParameterError) as err:
        gearbox.simulate(_settings(method="radau", dt=1e-5, t_end=0.002))
    text = str(err.value)
    assert "--method generalized-alpha" in text and "--backend numpy" in text


def test_progress_is_reported(gearbox):
    seen = []
    gearbox.simulate(_settings(method="rk4", dt=1e-5, t_end=0.01), progress=seen.append)
    assert len(seen) >= 10
    assert all(0.0 <= f <= 1.0 for f in seen) and seen == sorted(seen) and seen[-1] == 1.0


def test_rk4_aligned_is_rejected(gearbox, default_system):
    s = _settings(method="rk4-aligned", dt=1e-5, t_end=0.001)
    for call in (lambda: gearbox.simulate(s), lambda: exudyn_backend.simulate(default_system, s)):
        with pytest.raises(ParameterError) as err:
            call()
        text = str(err.value)
        assert "rk4-aligned" in text and "not supported" in text
        assert "'rk4'" in text and "'generalized-alpha'" in text and "numpy backend" in text


def test_unstable_step_raises_with_time_dof_and_suggestion(default_system):
    # dt = 5e-4 is far beyond RK4's limit (largest |lambda| ~ 6e4 1/s: dt < 4.4e-5 s)
    from exudyn_gearbox.model.stability import largest_step_estimate

    s = _settings(method="rk4", dt=5e-4, t_end=0.05)
    with pytest.raises(StiffSystemError, match="too stiff for RK4"):  # refused up front
        exudyn_backend.simulate(default_system, s)
    start = time.perf_counter()
    with pytest.raises(SimulationUnstable) as err:  # and caught while running
        exudyn_backend.simulate(default_system, s, check_stability=False)
    text = str(err.value)
    assert "at t = " in text and "dt = 0.0005" in text and "try --dt" in text
    assert any(name in text.split() for name in dofs.DOF_NAMES)
    suggested = float(text.split("try --dt ")[1].split(")")[0])
    assert 0 < suggested < largest_step_estimate(default_system)
    assert time.perf_counter() - start < 30
    # and the suggested step runs
    r = exudyn_backend.simulate(default_system, _settings(method="rk4", dt=suggested,
                                                               t_end=0.05))
    assert np.all(np.isfinite(r["a_r1"]))


def test_solver_settings_carry_no_model_switch(default_params):
    """The coupling is a model option of the system, so solver settings cannot contradict it
    (this replaces the old check that refused settings whose coupling differed)."""
    with pytest.raises(TypeError, match="coupling"):
        _settings(method="rk4", dt=1e-5, t_end=0.001, coupling="none")
    assert default_params.options.coupling == "full"


def test_user_function_errors_are_not_hidden(default_system):
    # a bug in a user's own Python user function must surface as such, not as "unstable"
    from exudyn.itemInterface import LoadCoordinate

    gb = build_gearbox(default_system)

    def broken(mbs, t, load):
        raise ZeroDivisionError("user bug")

    gb.mbs.AddLoad(LoadCoordinate(markerNumber=gb.markers["x_p1"], loadUserFunction=broken))
    gb.mbs.Assemble()
    with pytest.raises(Exception) as err:
        gb.simulate(_settings(method="rk4", dt=1e-5, t_end=0.001))
    assert not isinstance(err.value, SimulationUnstable)
    assert "user bug" in str(err.value)


def test_printed_set_runs_implicitly_and_stops_explicitly():
    # The printed damping (c = 1.8e5 N s/m, c_f = 5e5 N m s/rad) is far too stiff for RK4 at
    # 1e-5 s but not for the implicit generalized-alpha method.
    from exudyn_gearbox.model.system import build_system
    system = build_system(load_run("printed").params)
    r = exudyn_backend.simulate(system, _settings(method="generalized-alpha", dt=1e-5,
                                                       t_end=0.005))
    assert np.all(np.isfinite(r["a_r1"])) and np.max(np.abs(r["y_pin"])) < 1e-3
    with pytest.raises(StiffSystemError, match="generalized-alpha"):
        exudyn_backend.simulate(system, _settings(method="rk4", dt=1e-5, t_end=0.005))
    with pytest.raises(SimulationUnstable, match="try --dt"):
        exudyn_backend.simulate(system, _settings(method="rk4", dt=1e-5, t_end=0.005),
                                check_stability=False)


def test_separate_connectors_equal_fused_and_can_be_replaced(default_system):
    """One Exudyn object per force term gives the fused build's result to round-off (the same
    kernels, summed per object); a script can replace one of them (here bearing 1's, by a
    plain-Python user function on the numpy physics function) and gets the same motion."""
    from exudyn_gearbox.physics.bearing import bearing_force

    settings = _settings(t_end=0.003)
    fused = build_gearbox(default_system).simulate(settings)
    separate = build_gearbox(default_system, connectors="separate")
    names = [t.name for t in default_system.terms]
    assert all(name in separate.objects for name in names) and "state" in separate.objects
    assert "nonlinear_forces" not in separate.objects
    result = separate.simulate(settings)
    for ch in ("a_r1", "y_pin", "theta_pin", "delta_a", "mesh_force", "F_y3"):
        scale = np.max(np.abs(fused[ch]))
        assert np.max(np.abs(result[ch] - fused[ch])) <= 1e-12 * scale, ch

    replaced = build_gearbox(default_system, connectors="separate")
    info = default_system.assembly.component("bearing_1").info

    def python_bearing(mbs, t, item_number, q, q_t):
        # object coordinates: ring s1 (x, y), ring p1 (x, y)
        fx, fy = bearing_force(info["bearing"], info["shaft_speed_hz"], t, q[0] - q[2], q[1] - q[3],
                               k_re=info["hertz_constant"])
        return [-fx, -fy, fx, fy]

    replaced.mbs.SetObjectParameter(replaced.objects["bearing_1"], "forceUserFunction", python_bearing)
    replaced._force_objects = [f for f in replaced._force_objects if f.name != "bearing_1"]
    r = replaced.simulate(settings, state_access="plain")
    for ch in ("a_r1", "y_pin", "delta_a"):
        scale = np.max(np.abs(fused[ch]))
        assert np.max(np.abs(r[ch] - fused[ch])) <= 1e-9 * scale, ch
