"""The component model: DOF map and channels derived from components, another topology built
from the same components with its static equilibrium checked by hand, a general mass matrix,
packed layouts, and the generated kernel's on-disk cache."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from dataclasses import replace

import numpy as np
import pytest

from exudyn_gearbox.errors import ParameterError
from exudyn_gearbox.model.components import Component, ElementBlock, LinearLink, assemble
from exudyn_gearbox.model.equations import acceleration, acceleration_reference, auxiliary_outputs
from exudyn_gearbox.model.gearbox import bearing_component, gear_body, rigid_shaft, rotor_inertia
from exudyn_gearbox.layout import PackedLayout
from exudyn_gearbox.model.linearization import static_equilibrium
from exudyn_gearbox.model.system import build_system
from exudyn_gearbox.outputs import OutputSpec, store_every
from exudyn_gearbox.physics.bearing import cage_angular_speed


def test_paper_topology_is_derived(default_system):
    """The paper's 28 DOFs in Eq. 1 order, and the channel registry with units."""
    names = default_system.dof_names
    assert len(names) == 28
    assert names[:7] == ("theta_f1", "x_s1", "y_s1", "x_p1", "y_p1", "y_r1", "theta_pin")
    assert names[-1] == "theta_f2"
    units = {ch.name: ch.unit for ch in default_system.channels}
    assert units["v_theta_pin"] == "rad/s" and units["v_y_pin"] == "m/s"
    assert units["a_r1"] == "m/s^2" and units["mesh_phase"] == "-" and units["F_y3"] == "N"
    assert units["mesh_stiffness"] == "N/m" and units["misalignment"] == "rad"
    # 8 bearing forces, 7 mesh outputs, then the 4 nominal shaft angles and speeds (model/kinematics.py)
    assert len(default_system.channels) == 2 * 28 + 4 + 15 + 4
    assert [ch.name for ch in default_system.channels[-4:]] == ["angle_input", "angle_output", "speed_input",
                                                                "speed_output"]
    assert units["angle_input"] == "rad" and units["speed_output"] == "Hz"


def test_assembly_refuses_dangling_references():
    pinion = gear_body("pin", "pinion", 1.0, 1e-3)
    dangling = Component("spring", links=(LinearLink("k", "y_pin", "y_nowhere", 1.0, 0.0),))
    with pytest.raises(ValueError, match="y_nowhere"):
        assemble([pinion, dangling])
    with pytest.raises(ValueError, match="twice"):
        assemble([pinion, gear_body("pin", "other", 1.0, 1e-3)])


def _hertz_radial_force(k_re, clearance, balls, cage, dy):
    """F_y of a ball set with balls at cage + 2 pi i / Z, pushed by dy along y (dx = 0)."""
    phi = cage + 2 * math.pi * np.arange(balls) / balls
    eps = dy * np.sin(phi) - clearance
    return float(np.sum(k_re * np.clip(eps, 0, None) ** 1.5 * np.sin(phi)))


def _bisect(f, lo, hi):
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if f(lo) * f(mid) <= 0:
            hi = mid
        else:
            lo = mid
    return 0.5 * (lo + hi)


@pytest.mark.slow  # over 4 s: run with -m slow (keeps the default run near 2 min)
def test_other_topology_static_equilibrium_by_hand(default_params):
    """One pinion on bearing 1 only, the missing bearing replaced by linear springs to ground,
    a torsional spring holding the pinion, a torque on the drive and a force on y_pin; no mesh.

    By hand: theta_pin = T / k_g, theta_f1 = theta_pin + T / k_f; along y the force F splits
    into F1 through the spring (F1 = k y_pin) and F2 through the bearing chain
    (y_pin = F2/k_sy + delta + F2/k_py with F2 = Hertz force at delta), each solved by bisection.
    """
    b = replace(default_params.bearings[0], cage_phase=math.pi / 2)  # a ball on +y: symmetric
    torque, force, k_sup, k_g = 8.0, 300.0, 2e7, 5e4
    k_re = 9.5e9
    g = default_params.gear
    s = default_params.shafts
    components = [
        rotor_inertia("f1", s.inertia_input, torque, "drive"),
        bearing_component("1", b, k_re, cage_angular_speed(b, 30.0), 30.0),
        gear_body("pin", "pinion", g.mass_pinion, g.inertia_pinion),
        rigid_shaft("input_shaft", "f1", "pin", [("1", b)], s.torsional_stiffness_input,
                    s.torsional_damping_input),
        Component("support", links=(LinearLink("k_x", "x_pin", None, k_sup, 10.0),
                                    LinearLink("k_y", "y_pin", None, k_sup, 10.0),
                                    LinearLink("k_g", "theta_pin", None, k_g, 1.0)),
                  loads=(("y_pin", force),)),
    ]
    system = build_system(default_params, components=components)
    assert system.n_dof == 1 + 5 + 3 and [t.name for t in system.terms] == ["bearing_1"]
    t0, q = static_equilibrium(system, t=0.0)
    ix = system.dofs.index

    def y_pin_of(f2):
        delta = _bisect(lambda d: _hertz_radial_force(k_re, b.clearance, b.balls, b.cage_phase, d) - f2,
                        0.0, 1e-3)
        return f2 / b.stiffness_inner_y + delta + f2 / b.stiffness_outer_y

    f2 = _bisect(lambda f2: (force - f2) - k_sup * y_pin_of(f2), 0.0, force)
    assert q[ix("y_pin")] == pytest.approx((force - f2) / k_sup, rel=1e-7)
    assert q[ix("y_p1")] == pytest.approx(f2 / b.stiffness_outer_y, rel=1e-7)
    assert q[ix("y_r1")] == pytest.approx(q[ix("y_p1")], rel=1e-9)
    assert auxiliary_outputs(system, t0, q, np.zeros_like(q))["F_y1"] == pytest.approx(f2, rel=1e-7)
    assert q[ix("theta_pin")] == pytest.approx(torque / k_g, rel=1e-9)
    assert q[ix("theta_f1")] == pytest.approx(torque / k_g + torque / s.torsional_stiffness_input,
                                              rel=1e-9)
    assert abs(q[ix("x_pin")]) < 1e-12


def test_general_mass_matrix(default_params, default_system):
    """An element block with an off-diagonal mass (two coupled resonators): the compiled
    kernel (constant inverse mass) equals the plain-numpy reference (a linear solve) to
    round-off, and the block's M, K, C land in the system matrices."""
    m = np.array([[0.2, 0.05], [0.05, 0.1]])
    k = np.array([[3e6, -1e6], [-1e6, 1e6]])
    c = np.array([[30.0, -10.0], [-10.0, 10.0]])
    block = ElementBlock("absorber", ("y_r1", "y_r2"), mass=m, stiffness=k, damping=c)

    def topology(params, derived):
        from exudyn_gearbox.model.gearbox import paper_components

        return paper_components(params, derived) + [Component("absorber", blocks=(block,))]

    system = build_system(default_params, components=topology)
    assert not system.mass_is_diagonal
    i, j = system.dofs.index("y_r1"), system.dofs.index("y_r2")
    assert system.mass_matrix[i, j] == 0.05
    assert system.stiffness_matrix[i, j] - default_system.stiffness_matrix[i, j] == -1e6
    rng = np.random.default_rng(3)
    for _ in range(3):
        q = rng.normal(scale=1e-6, size=system.n_dof)
        v = rng.normal(scale=1e-3, size=system.n_dof)
        a_c = acceleration(system, 0.001, q, v)
        a_r = acceleration_reference(system, 0.001, q, v)
        assert np.max(np.abs(a_c - a_r)) <= 1e-9 * np.max(np.abs(a_r))


def test_packed_layout():
    layout = PackedLayout((("a", 1), ("b", 2), ("c", 0), ("d", 1)))
    data = layout.pack(a=1.0, b=(2.0, 3.0), c=(), d=4.0)
    assert layout.size == 4 and layout.offset("d") == 3
    assert layout.view(data, "b").tolist() == [2.0, 3.0]
    with pytest.raises(ValueError, match="needs 2"):
        layout.pack(a=1.0, b=1.0, c=(), d=4.0)
    with pytest.raises(KeyError, match="blocks: a, b, c, d"):
        layout.offset("e")


def test_output_sample_rate_must_divide_the_step_rate():
    assert store_every(None, 1e-5) == 1
    assert store_every(20000.0, 1e-5) == 5
    for bad, text in ((30000.0, "integer multiple"), (2e5, "must not exceed"), (-1.0, "> 0")):
        with pytest.raises(ParameterError, match=text):
            store_every(bad, 1e-5)


def test_outputs_chosen_by_the_user(default_system, default_solver):
    from exudyn_gearbox.backends import numpy_backend

    settings = replace(default_solver, t_end=0.002)
    full = numpy_backend.simulate(default_system, settings)
    kept = numpy_backend.simulate(default_system, settings,
                                  outputs=OutputSpec(("a_r1", "delta_a", "v_theta_pin"), 20000.0))
    assert set(kept.channels) == {"a_r1", "delta_a", "v_theta_pin"}
    assert kept.time.tolist() == full.time[::5].tolist()
    for name in kept.channels:
        assert np.array_equal(kept[name], full[name][::5])
    assert kept.metadata["channels"]["v_theta_pin"]["unit"] == "rad/s"
    with pytest.raises(ParameterError, match="nearest: a_r1"):
        numpy_backend.simulate(default_system, settings, outputs=OutputSpec(("a_r11",)))


@pytest.mark.slow  # over 4 s: run with -m slow (keeps the default run near 2 min)
def test_second_process_compiles_nothing(tmp_path):
    """The generated kernel module and numba's cache of it are found by a new process: the
    second process loads the step loop from numba's cache (a hit, no miss). Its
    ``compile_time_s`` then is the cache load plus numba's own start-up (about 0.5 s here),
    so the count of compilations, not a time, is what is checked."""
    code = ("import json, sys; from exudyn_gearbox.simulation import simulate, with_overrides;"
            "from exudyn_gearbox.parameters import load_run;"
            "r = simulate(with_overrides(load_run('default'), t_end=0.001));"
            "k = [m for n, m in sys.modules.items() if n.startswith('exudyn_gearbox_kernel_')][0];"
            "s = k.rk4_chunk.stats;"
            "print(json.dumps([sum(s.cache_hits.values()), sum(s.cache_misses.values())]))")
    env = dict(os.environ)
    counts = []
    for _ in range(2):
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                             check=True)
        counts.append(json.loads(out.stdout.strip().splitlines()[-1]))
    assert counts[1] == [1, 0], counts


def test_bearing_count_is_the_topology_s_business(default_params):
    """A parameter set may hold any number of bearing tables; the paper's topology needs 4 and
    says so, another topology takes what it uses."""
    from exudyn_gearbox.parameters import parameters_from_dict, to_toml_dict

    raw = to_toml_dict(default_params)
    del raw["bearings"]["4"]
    three = parameters_from_dict(raw, "three bearings")
    assert len(three.bearings) == 3 and three.options.resonator_directions == ("y", "y", "y")
    with pytest.raises(ParameterError, match="has 4 bearings"):
        build_system(three)
    raw["bearings"]["5"] = raw["bearings"]["1"]
    with pytest.raises(ParameterError, match="consecutively"):
        parameters_from_dict(raw, "gap")
