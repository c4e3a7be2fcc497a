"""The entry points on gear trains (issue 24 item 3): ``info --mesh-stiffness`` and ``info
--backend exudyn`` of a train, a user's own components added to a train's topology (both
backends), the report's generic cases with a train as the report's set."""

from __future__ import annotations

import csv
import json
import sys
from pathlib import Path

import numpy as np
import pytest

from exudyn_gearbox.cli import main
from exudyn_gearbox.model.system import build_system
from exudyn_gearbox.parameters import load_run

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _csv(path):
    lines = path.read_text().splitlines()
    return lines[0], lines[1].split(","), list(csv.reader(lines[2:]))


def test_info_mesh_stiffness_of_trains(tmp_path, capsys):
    """``two_stage``: one CSV with a ``mesh`` column, each mesh's period sampled over its
    driver's rotation 2 pi / z_driver; both stages are the default set's pair, so each curve is
    the default set's, value for value; ``default_train`` (one mesh) writes today's file."""
    paths = {name: tmp_path / f"{name}.csv" for name in ("default", "default_train", "two_stage")}
    for name, path in paths.items():
        assert main(["info", "--params", name, "--json", "--mesh-stiffness", str(path), "--mesh-samples", "500"]) == 0
        assert json.loads(capsys.readouterr().out)["mesh_stiffness_csv"] == str(path)
    _, header, paper = _csv(paths["default"])
    first, one_header, one_mesh = _csv(paths["default_train"])
    assert one_header == header and one_mesh == paper and "parameter set default_train" in first
    _, train_header, rows = _csv(paths["two_stage"])
    assert train_header == ["mesh", "mesh_phase [-]", "driver_angle [rad]", *header[2:]]
    assert [r[0] for r in rows] == ["stage1"] * 500 + ["stage2"] * 500
    for k in (0, 500):
        assert [r[1:] for r in rows[k:k + 500]] == paper  # z_driver = 23 on both stages, as z1


def test_info_backend_exudyn_of_a_train(capsys):
    """The Exudyn build's items of ``two_stage``: one rigid body per shaft, inner and outer ring
    of each of the 6 bearings as mass points, 6 resonators, the drive and load rotors, one fused
    force object."""
    pytest.importorskip("exudyn")
    assert main(["info", "--params", "two_stage", "--backend", "exudyn", "--json"]) == 0
    objects = json.loads(capsys.readouterr().out)["exudyn"]["objects"]
    assert (objects["RigidBody2D"], objects["MassPoint2D"], objects["Mass1D"]) == (3, 12, 6)
    assert (objects["RotationalMass1D"], objects["GenericODE2"]) == (2, 1)
    assert main(["info", "--params", "two_stage", "--backend", "exudyn"]) == 0
    assert "exudyn items: " in capsys.readouterr().out


@pytest.mark.slow  # compiles the module of the example's own kinds (10 s cold); the default tier keeps the refusals
def test_users_components_on_a_train_on_both_backends():
    """The example's absorber (a new DOF, node, link, channel on bearing 1's outer ring) and cubic
    support (a new kernel, on the input shaft's body) added to ``two_stage``'s topology
    (``build_system(train, components=...)`` and ``simulate(setup, components=...)``, the
    train's ``train_components`` plus the user's);
    numpy, Exudyn fused and separate with the same RK4 agree to round-off (1e-10 of each
    channel's largest value, as for the paper's gearbox: test_custom_topology.py)."""
    pytest.importorskip("exudyn")
    from exudyn_gearbox.backends import exudyn_backend, numpy_backend
    from exudyn_gearbox.model.train_components import train_components
    from exudyn_gearbox.simulation import simulate, with_overrides

    sys.path.insert(0, str(EXAMPLES))
    try:
        import custom_component

        def topology(train, derived):
            return train_components(train, derived) + [custom_component.absorber(0.05, 0.05 * (2 * np.pi * 2000) ** 2,
                                                                                 3.0, on="y_p1"),
                                                       custom_component.cubic_support(1e18, dof="y_input")]

        setup = with_overrides(load_run("two_stage"), t_end=0.003)
        system = build_system(setup.params, components=topology)
        plain = build_system(setup.params)
        ref = numpy_backend.simulate(system, setup.solver)
        fused = exudyn_backend.simulate(system, setup.solver)
        separate = exudyn_backend.simulate(system, setup.solver, connectors="separate")
        through_simulate = simulate(setup, components=topology)  # the package's entry point
    finally:
        sys.path.remove(str(EXAMPLES))
    assert system.n_dof == plain.n_dof + 1 and "cubic_support" in [t.name for t in system.terms]
    assert np.max(np.abs(ref["F_cubic"])) > 0.0 and np.max(np.abs(ref["a_abs"])) > 0.0
    assert all(np.array_equal(through_simulate[k], ref[k]) for k in ("a_abs", "F_cubic", "a_r1"))
    for ch in ("a_abs", "F_cubic", "a_r1", "y_input", "mesh_force_stage2"):
        scale = np.max(np.abs(ref[ch]))
        assert np.max(np.abs(fused[ch] - ref[ch])) <= 1e-10 * scale, ch
        assert np.max(np.abs(separate[ch] - ref[ch])) <= 1e-10 * scale, ch
