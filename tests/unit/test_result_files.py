"""Saved results: channel units from the registry, exact round trips through .npz and .csv,
the xarray view, channel selection."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from exudyn_gearbox.outputs import OutputSpec
from exudyn_gearbox.results import SimulationResult


@pytest.fixture(scope="module")
def short_result(default_system, default_solver):
    from exudyn_gearbox.backends import numpy_backend

    settings = replace(default_solver, t_end=0.002)
    return numpy_backend.simulate(default_system, settings,
                                  outputs=OutputSpec(("a_r1", "theta_pin", "v_theta_pin", "mesh_phase",
                                                      "mesh_stiffness", "F_y3")))


@pytest.mark.parametrize("suffix", [".npz", ".csv"])
def test_round_trip_is_exact_and_keeps_units(short_result, tmp_path, suffix):
    path = short_result.save(tmp_path / f"run{suffix}")
    back = SimulationResult.load(path)
    assert np.array_equal(back.time, short_result.time)
    assert set(back.channels) == set(short_result.channels)
    for name in short_result.channels:
        assert np.array_equal(back[name], short_result[name]), name  # 17 digits: exact float64
    assert back.units == {"a_r1": "m/s^2", "theta_pin": "rad", "v_theta_pin": "rad/s", "mesh_phase": "-",
                          "mesh_stiffness": "N/m", "F_y3": "N"}


def test_csv_has_a_units_line(short_result, tmp_path):
    path = short_result.save(tmp_path / "run.csv")
    lines = path.read_text().splitlines()
    names, units = lines[1].split(","), lines[2].split(",")
    assert names[0] == "time" and units[0] == "s"
    assert dict(zip(names, units))["v_theta_pin"] == "rad/s"


def test_select_and_existing_file(short_result, tmp_path):
    sub = short_result.select(["a_r1"])
    assert list(sub.channels) == ["a_r1"] and list(sub.metadata["channels"]) == ["a_r1"]
    with pytest.raises(KeyError, match="a_r9"):
        short_result.select(["a_r9"])
    path = sub.save(tmp_path / "a.npz")
    from exudyn_gearbox.errors import GearboxError

    with pytest.raises(GearboxError, match="exists"):
        sub.save(path)


def test_to_xarray(short_result):
    xr = pytest.importorskip("xarray")
    ds = short_result.to_xarray()
    assert isinstance(ds, xr.Dataset)
    assert ds["v_theta_pin"].attrs["units"] == "rad/s"
    assert "velocity" in ds["v_theta_pin"].attrs["long_name"]
    assert np.array_equal(ds["a_r1"].values, short_result["a_r1"])
    assert ds.attrs["backend"] == "numpy" and ds["time"].attrs["units"] == "s"
