"""Typed results of the modal analysis (issue 23 item 5): :class:`~exudyn_gearbox.modal.ModalResult`,
:class:`~exudyn_gearbox.modal.CampbellResult` and their records; their ``to_json()`` is the
JSON schema of ``exudyn-gearbox modes --json`` unchanged, byte for byte."""

from __future__ import annotations

import dataclasses
import json
import math
import pickle

import numpy as np
import pytest

from exudyn_gearbox import modal
from exudyn_gearbox.model.linearization import state_matrix


def _modes_dict_old_way(system) -> dict:
    """The dict ``modal.modes`` returned before the typed results (the reference of the schema)."""
    m, k, c, _ = modal.linear_model(system)
    lam, vec = np.linalg.eig(state_matrix(m, k, c))
    groups = modal._groups(system)
    out, overdamped = [], []
    for value, v in zip(lam, vec.T):
        size = abs(value)
        if size < 2 * math.pi * modal.RIGID_FREQUENCY_HZ:
            continue
        shape = v[:system.n_dof]
        if abs(value.imag) <= 1e-9 * size:
            text, _ = modal.describe(system, m, shape.real, groups)
            overdamped.append({"rate_1_per_s": float(-value.real), "description": text})
            continue
        if value.imag < 0:
            continue
        text, shares = modal.describe(system, m, shape, groups)
        out.append({"frequency_hz": float(size / (2 * math.pi)),
                    "damped_frequency_hz": float(value.imag / (2 * math.pi)),
                    "damping_ratio": float(-value.real / size), "description": text,
                    "shares": {key: round(val, 4) for key, val in shares.items() if val >= 0.01}})
    out.sort(key=lambda mode: mode["frequency_hz"])
    overdamped.sort(key=lambda mode: mode["rate_1_per_s"])
    return {"modes": out, "overdamped": overdamped}


def _campbell_dict_old_way(params, speeds_hz) -> dict:
    """The dict ``modal.campbell`` returned before the typed results."""
    from exudyn_gearbox.model.system import build_system

    rows = []
    for f in speeds_hz:
        system = build_system(params.with_speed(float(f)))
        row = {"input_speed_hz": float(f), "mesh_frequency_hz": system.mesh_frequency,
               "output_speed_hz": system.output_speed}
        row.update(_modes_dict_old_way(system))
        rows.append(row)
    return {"speeds": rows}


def _cli_json(data: dict) -> str:
    """``data`` as ``exudyn-gearbox ... --json`` prints it."""
    return json.dumps(data, indent=2, allow_nan=False) + "\n"


@pytest.fixture(scope="module")
def result(default_system):
    return modal.modes(default_system)


def test_modes_is_typed_and_its_json_is_the_old_dict(result, default_system):
    assert isinstance(result, modal.ModalResult)
    assert all(isinstance(m, modal.Mode) for m in result.modes) and result.modes
    assert all(isinstance(m, modal.OverdampedMode) for m in result.overdamped)
    old = _modes_dict_old_way(default_system)
    assert result.to_json() == old
    # the same keys in the same order: the printed JSON is the same byte for byte
    assert json.dumps(result.to_json()) == json.dumps(old)
    first = result.modes[0]
    assert first.frequency_hz == old["modes"][0]["frequency_hz"]
    assert first.damping_ratio == old["modes"][0]["damping_ratio"]
    assert first.description == old["modes"][0]["description"]


def test_cli_modes_json_unchanged(run_cli, default_system):
    proc = run_cli("modes", "--json")
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout == _cli_json(_modes_dict_old_way(default_system))


def test_campbell_is_typed_and_cli_json_unchanged(run_cli, default_params):
    speeds = (10.0, 30.0)
    data = modal.campbell(default_params, speeds)
    assert isinstance(data, modal.CampbellResult)
    assert [row.input_speed_hz for row in data.speeds] == list(speeds)
    assert all(isinstance(row, modal.SpeedModes) and isinstance(row, modal.ModalResult) for row in data.speeds)
    assert data.speeds[1].mesh_frequency_hz == pytest.approx(3 * data.speeds[0].mesh_frequency_hz, rel=1e-12)
    old = _campbell_dict_old_way(default_params, speeds)
    assert json.dumps(data.to_json()) == json.dumps(old)
    proc = run_cli("modes", "--speed-hz", "10", "30", "--json")
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout == _cli_json(old)


def test_records_are_frozen_and_to_json_is_a_copy(result):
    mode = result.modes[0]
    with pytest.raises(dataclasses.FrozenInstanceError):
        mode.frequency_hz = 1.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        result.modes = ()
    assert isinstance(result.modes, tuple) and isinstance(result.overdamped, tuple)
    data = mode.to_json()
    data["shares"]["torsion"] = -1.0
    data["frequency_hz"] = -1.0
    assert mode.to_json() != data and mode.shares.get("torsion") != -1.0
    # hashable (the shares dict is left out of the hash) and picklable (the report's process pool)
    assert hash(mode) == hash(dataclasses.replace(mode, shares={}))
    assert pickle.loads(pickle.dumps(result)) == result


def test_speed_modes_needs_its_speeds():
    with pytest.raises(TypeError):
        modal.SpeedModes(modes=(), overdamped=())
    row = modal.SpeedModes(modes=(modal.Mode(100.0, 99.0, 0.1, "torsion 100 %", {"torsion": 1.0}),),
                           overdamped=(modal.OverdampedMode(5.0, "torsion 100 %"),),
                           input_speed_hz=10.0, mesh_frequency_hz=230.0, output_speed_hz=2.5)
    assert list(row.to_json()) == ["input_speed_hz", "mesh_frequency_hz", "output_speed_hz", "modes", "overdamped"]
    assert row.to_json()["modes"] == [{"frequency_hz": 100.0, "damped_frequency_hz": 99.0, "damping_ratio": 0.1,
                                       "description": "torsion 100 %", "shares": {"torsion": 1.0}}]
    assert row.to_json()["overdamped"] == [{"rate_1_per_s": 5.0, "description": "torsion 100 %"}]


def test_plot_campbell_takes_the_typed_result(tmp_path):
    mode = modal.Mode(300.0, 299.0, 0.05, "torsion 100 %", {"torsion": 1.0})
    rows = tuple(modal.SpeedModes(modes=(mode,), overdamped=(), input_speed_hz=f, mesh_frequency_hz=23.0 * f,
                                  output_speed_hz=f * 23 / 81) for f in (10.0, 20.0))
    path = tmp_path / "campbell.png"
    modal.plot_campbell(modal.CampbellResult(speeds=rows), path)
    assert path.stat().st_size > 10000
