"""The sweep specification: axis grammar, combination, random axes, validation before any run."""

import numpy as np
import pytest

from exudyn_gearbox.errors import ParameterError
from exudyn_gearbox.sweep.spec import load_spec, spec_from_dict


def _spec(axes, combine="product", outputs=None, **top):
    raw = {"base": "default", "combine": combine, "set": {"solver.t_end": 0.05}, "axes": axes,
           "outputs": outputs or {"channels": ["a_r1"], "sample_rate": 20000.0, "transient": 0.01,
                                  "features": ["rms"]}}
    raw.update(top)
    return spec_from_dict(raw)


def test_linspace_and_step_ranges():
    spec = _spec({"operating.input_speed": {"start": 30.0, "stop": 60.0, "num": 4}})
    assert spec.axes["operating.input_speed"] == (30.0, 40.0, 50.0, 60.0)
    # (stop - start) / step = 3 to within 1e-9: stop included, exactly
    spec = _spec({"operating.input_speed": {"start": 30.0, "stop": 30.9, "step": 0.3}})
    assert spec.axes["operating.input_speed"] == (30.0, 30.3, 30.6, 30.9)
    # 3.33...: not an integer, stop excluded
    spec = _spec({"operating.input_speed": {"start": 30.0, "stop": 31.0, "step": 0.3}})
    assert len(spec.axes["operating.input_speed"]) == 4
    assert spec.axes["operating.input_speed"][-1] == pytest.approx(30.9, abs=1e-12)


def test_product_order_last_axis_fastest_and_zip():
    axes = {"operating.input_speed": [30.0, 40.0], "bearings.1.radial_clearance": [5e-6, 1e-5, 2e-5]}
    spec = _spec(axes)
    assert len(spec.cases) == 6
    assert [c.values for c in spec.cases[:3]] == [
        {"operating.input_speed": 30.0, "bearings.1.radial_clearance": v} for v in (5e-6, 1e-5, 2e-5)]
    assert spec.cases[4].params.bearings[0].radial_clearance == 1e-5
    assert spec.cases[4].params.operating.input_speed == 40.0
    assert spec.cases[4].setup.solver.t_end == 0.05  # [set] applies to every case
    with pytest.raises(ParameterError, match="equal length"):
        _spec(axes, combine="zip")
    spec = _spec({"operating.input_speed": [30.0, 40.0], "operating.load_torque": [20.0, 30.0]}, combine="zip")
    assert [tuple(c.values.values()) for c in spec.cases] == [(30.0, 20.0), (40.0, 30.0)]


def test_random_axes_seeded_and_combined_with_the_product():
    axes = {"operating.input_speed": [30.0, 40.0],
            "operating.load_torque": {"distribution": "uniform", "low": 20.0, "high": 40.0, "n": 3}}
    spec = _spec(axes, seed=7)
    draws = np.random.default_rng(7).uniform(20.0, 40.0, 3)
    assert spec.axes["operating.load_torque"] == tuple(draws)
    assert len(spec.cases) == 6  # 2 speeds x the same 3 random samples
    assert [c.values["operating.load_torque"] for c in spec.cases] == list(draws) * 2
    assert _spec(axes, seed=7).spec_hash == spec.spec_hash
    assert _spec(axes, seed=8).spec_hash != spec.spec_hash
    with pytest.raises(ParameterError, match="seed"):
        _spec(axes)
    normal = _spec({"operating.load_torque": {"distribution": "normal", "mean": 30.0, "std": 2.0, "n": 4}}, seed=1)
    assert normal.axes["operating.load_torque"] == tuple(np.random.default_rng(1).normal(30.0, 2.0, 4))


@pytest.mark.parametrize("path", ["solver.t_end", "solver.dt", "outputs.sample_rate"])
def test_time_axis_paths_cannot_be_axes(path):
    with pytest.raises(ParameterError, match="cannot be an axis"):
        _spec({path: [0.1, 0.2]})


def test_an_invalid_case_stops_the_sweep_naming_case_and_parameter():
    with pytest.raises(ParameterError) as err:
        _spec({"operating.input_speed": [30.0, 40.0], "bearings.1.radial_clearance": [1e-5, -1e-6]})
    text = str(err.value)
    assert text.startswith("case 1 (operating.input_speed=30.0, bearings.1.radial_clearance=-1e-06)")
    assert "bearings.1.radial_clearance" in text.split(":", 1)[1] and "\n" not in text
    with pytest.raises(ParameterError, match=r"case 0 .*did you mean 'operating.input_speed'"):
        _spec({"operating.input_sped": [30.0]})
    with pytest.raises(ParameterError, match="case 1 .*undercut"):  # the gear-pair checks per case
        _spec({"gear.teeth_pinion": [23, 14]})


@pytest.mark.parametrize("outputs, message", [
    ({"channels": ["a_r9"]}, "channel 'a_r9' does not exist"),
    ({"channels": ["a_r1"], "sample_rate": 30000.0}, "integer multiple"),
    ({"channels": ["a_r1"], "features": ["rms", "skewness"]}, "'skewness' is not registered"),
    ({"channels": ["a_r1"], "features": ["line:f_m*2"]}, r"expected line:\[k\*\]name"),
    ({"channels": ["a_r1"], "features": ["line:bpfo_9"]}, "bearing 9 does not exist"),
    ({"channels": ["a_r1"], "features": ["line:f_x"]}, "unknown frequency 'f_x'"),
    ({"channels": ["a_r1"], "features": ["teeth_apart"]}, "reads channel mesh_force"),
    ({"channels": ["a_r1"], "transient": 0.05}, "shorter than solver.t_end"),
    ({"channels": ["a_r1"], "sample_rate": 1000.0, "transient": 0.04, "features": ["line:f_m"]}, "at least 16"),
    ({"channel": ["a_r1"]}, "unknown key 'channel'"),
])
def test_outputs_are_checked_up_front(outputs, message):
    with pytest.raises(ParameterError, match=message):
        _spec({"operating.input_speed": [30.0]}, outputs=outputs)


def test_spec_file_base_path_relative_to_the_spec(tmp_path):
    (tmp_path / "mine.toml").write_text("[operating]\nload_torque = 25.0\n")
    (tmp_path / "s.toml").write_text(
        'base = "mine.toml"\n[set]\n"solver.t_end" = 0.05\n[axes]\n"operating.input_speed" = [30, 40]\n'
        '[outputs]\nchannels = ["a_r1"]\n')
    spec = load_spec(tmp_path / "s.toml")
    assert [c.params.operating.load_torque for c in spec.cases] == [25.0, 25.0]
    assert spec.transient == pytest.approx(0.0125)  # default: 25 % of t_end
    (tmp_path / "mine.toml").write_text("[operating]\nload_torque = 26.0\n")
    assert load_spec(tmp_path / "s.toml").spec_hash != spec.spec_hash  # the base's values are hashed
    (tmp_path / "bad.toml").write_text("axes = [\n")
    with pytest.raises(ParameterError, match="TOML syntax error"):
        load_spec(tmp_path / "bad.toml")


@pytest.mark.parametrize("axes, physics", [
    ({"solver.method": ["rk4", "rk4-aligned"], "solver.rtol": [1e-6, 1e-7]}, False),
    ({"operating.input_speed": [30.0, 40.0]}, True),
])
def test_a_sweep_over_solver_keys_builds_its_physics_once(monkeypatch, axes, physics):
    """Cases that differ in solver settings only share their physics object and, in a worker,
    one system (:func:`~exudyn_gearbox.simulation.system_for`): the spec's validation builds the
    base system and the cases' runs reuse it. A sweep over the physics builds each case's."""
    import exudyn_gearbox.simulation as simulation
    from exudyn_gearbox.sweep.engine import run_case

    builds = []
    real = simulation.build_system

    def counting(params, *args, **kwargs):
        builds.append(params)
        return real(params, *args, **kwargs)

    monkeypatch.setattr(simulation, "build_system", counting)
    monkeypatch.setattr(simulation, "_LAST_SYSTEM", [])
    spec = _spec(axes, set={"solver.t_end": 0.002}, outputs={"channels": ["a_r1"], "transient": 0.0005})
    assert len(builds) == 1  # the spec's check of its outputs against the model
    for case in spec.cases:
        run = run_case(case.setup, spec.channels, spec.sample_rate)
        assert "error" not in run, run.get("error")
        assert run["metadata"]["parameters"]["solver"]["method"] == case.setup.solver.method
    assert len(builds) == (1 + len(spec.cases) if physics else 1), len(builds)
    setups = [case.setup for case in spec.cases]  # kept alive: their ids are distinct objects' ids
    assert (len({id(setup.params) for setup in setups}) == 1) != physics
