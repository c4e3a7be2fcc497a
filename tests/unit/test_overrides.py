"""Overrides by dotted path (with_overrides, override_run, override_parameters, --set) and the
report of overridden values."""

import json
import math
from dataclasses import replace

import pytest

from exudyn_gearbox import cli
from exudyn_gearbox.errors import ParameterError
from exudyn_gearbox.parameters import (
    RunSetup,
    load_parameters,
    load_run,
    overridden_paths,
    override_parameters,
    parameters_from_dict,
    parse_assignment,
    run_from_dict,
    to_toml_dict,
)
from exudyn_gearbox.parameters.overrides import _flat, set_path
from exudyn_gearbox.simulation import OVERRIDE_ALIASES, with_overrides


# --- with_overrides ----------------------------------------------------------------------
def test_overrides_by_path(default_run, default_params):
    run = with_overrides(default_run, {"bearings.1.radial_clearance": 2e-5,
                                       "operating.input_speed": 40.0, "solver.t_end": 0.5})
    p = run.params
    assert p.bearings[0].radial_clearance == 2e-5
    assert p.bearings[1].radial_clearance == default_params.bearings[1].radial_clearance
    assert p.operating.input_speed == 40.0 and run.solver.t_end == 0.5
    assert p.name == "default" and p.sources == default_params.sources
    assert overridden_paths(run) == ("operating.input_speed", "solver.t_end", "bearings.1.radial_clearance")
    assert overridden_paths(p) == ("operating.input_speed", "bearings.1.radial_clearance")  # the physics'
    assert run.overrides == {"bearings.1.radial_clearance": 2e-5, "operating.input_speed": 40.0,
                             "solver.t_end": 0.5}
    assert p.overrides == {"bearings.1.radial_clearance": 2e-5, "operating.input_speed": 40.0}
    # the rest is untouched
    assert replace(p, operating=default_params.operating, bearings=default_params.bearings) == default_params
    assert replace(run.solver, t_end=default_run.solver.t_end) == default_run.solver
    assert run.outputs == default_run.outputs


def test_solver_overrides_keep_the_physics(default_run):
    """A path of the solver settings or the outputs changes no physics value: the physics object
    is kept (so its system is not rebuilt: simulation.system_for) once the set has lost its
    paper_case flag, which any override drops, as the parameter document records; a path of the
    physics makes new physics."""
    run = with_overrides(default_run, {"solver.rtol": 1e-7, "solver.numpy.store_every": 2,
                                       "outputs.channels": ["a_r1"]}, t_end=0.5, method="radau")
    assert run.params == default_run.params and not run.params.paper_case and default_run.params.paper_case
    assert with_overrides(run, dt=2e-5, method="bdf").params is run.params
    assert (run.solver.t_end, run.solver.method, run.solver.rtol) == (0.5, "radau", 1e-7)
    assert run.solver.backend_options == {"numpy": {"store_every": 2}} and run.outputs.channels == ("a_r1",)
    assert overridden_paths(run) == ("solver.method", "solver.t_end", "solver.rtol", "solver.numpy.store_every",
                                     "outputs.channels.0")
    coupled = with_overrides(default_run, coupling="none")  # solver.coupling is a model option: physics
    assert coupled.params is not default_run.params and coupled.params.options.coupling == "none"
    assert coupled.solver == default_run.solver and not coupled.params.paper_case


@pytest.mark.parametrize("path", ["solver.t_end", "solver.method", "solver.numpy.store_every", "outputs.channels"])
def test_override_parameters_refuses_run_settings(default_params, path):
    with pytest.raises(ParameterError) as info:
        override_parameters(default_params, {path: 1})
    message = str(info.value)
    assert f"override {path!r}" in message and "not the physics" in message and "override_run" in message
    assert override_parameters(default_params, {"solver.coupling": "none"}).options.coupling == "none"
    with pytest.raises(ParameterError, match="did you mean 'solver.t_end'"):  # a typo is named as such
        override_parameters(default_params, {"solver.tend": 1})


def test_with_overrides_takes_a_run_setup(default_params):
    with pytest.raises(TypeError, match="RunSetup"):
        with_overrides(default_params, speed_hz=40.0)


@pytest.mark.slow  # over 4 s: run with -m slow (keeps the default run near 2 min)
def test_every_path_can_be_set(default_run):
    """Each value of the set is reachable by its path; setting it to itself changes nothing."""
    flat = _flat(default_run)
    assert len(flat) > 100 and "bearings.4.cage_phase_deg" in flat and "solver.t_end" in flat
    as_toml = {path: (math.degrees(v) if path.endswith("_deg") else v) for path, v in flat.items()}
    same = with_overrides(default_run, {p: v for p, v in as_toml.items() if v is not None})
    assert same == default_run and overridden_paths(same) == ()
    for path, value in as_toml.items():
        if isinstance(value, bool) or value is None:
            continue
        if isinstance(value, (int, float)) and not path.endswith("_deg"):
            new = 0.5 if path == "gear.mesh_phase" else (value * 2 if value != 0 else type(value)(1))
            try:
                p = with_overrides(default_run, {path: new})
            except ParameterError as exc:  # out of range is fine, unknown is not
                assert "override" not in str(exc), str(exc)
                continue
            assert overridden_paths(p) == (path,), path


def test_angles_in_degrees_only(default_run):
    p = with_overrides(default_run, {"gear.pressure_angle_deg": 25, "bearings.2.cage_phase_deg": 90,
                                     "gear.te_phase_deg": 180}).params
    assert p.gear.pressure_angle == math.radians(25)
    assert p.bearings[1].cage_phase == math.radians(90) and p.gear.te_phase == math.pi
    for field, key in (("gear.pressure_angle", "gear.pressure_angle_deg"),
                       ("gear.te_phase", "gear.te_phase_deg"),
                       ("bearings.3.cage_phase", "bearings.3.cage_phase_deg"),
                       ("bearings.1.contact_angle", "bearings.1.contact_angle_deg")):
        with pytest.raises(ParameterError) as info:
            with_overrides(default_run, {field: 0.1})
        assert f"use '{key}'" in str(info.value) and "degrees" in str(info.value)


@pytest.mark.parametrize("path, expected", [
    ("bearings.1.radial_clearence", "did you mean 'bearings.1.radial_clearance'"),
    ("operating.input_sped", "did you mean 'operating.input_speed'"),
    ("opertaing.input_speed", "did you mean 'operating.input_speed'"),
    ("bearing.2.balls", "did you mean 'bearings.2.balls'"),
    ("solver.tend", "did you mean 'solver.t_end'"),
    ("gear.modul", "did you mean 'gear.module'"),
    ("bearings.5.balls", "bearings are 1, 2, 3, 4"),
    ("gear", "names a table"),
    ("gear.module.x", "gear.module is a value"),
])
def test_bad_path_names_it_and_the_nearest(default_run, path, expected):
    with pytest.raises(ParameterError) as info:
        with_overrides(default_run, {path: 1})
    message = str(info.value)
    assert f"override {path!r}" in message and expected in message and "\n" not in message


@pytest.mark.parametrize("path, value, expected", [
    ("operating.input_speed", -1.0, "operating.input_speed = -1.0: must be a finite number > 0"),
    ("operating.input_speed", "fast", "operating.input_speed = 'fast': must be a number"),
    ("bearings.2.balls", 7.5, "bearings.2.balls = 7.5: must be an integer"),
    ("bearings.3.radial_clearance", -1e-6, "bearings.3.radial_clearance"),
    ("gear.tooth_torsion", 1, "gear.tooth_torsion = 1: must be true or false"),
    ("solver.method", "euler", "solver.method = 'euler'"),
    ("gear.addendum_coefficient", 0.3, "contact ratio"),
])
def test_bad_value_validated_as_the_loader(default_run, path, value, expected):
    with pytest.raises(ParameterError) as info:
        with_overrides(default_run, {path: value})
    assert expected in str(info.value) and "\n" not in str(info.value)


def test_keyword_aliases_are_their_paths(default_run):
    values = {"speed_hz": 40.0, "load_nm": 10.0, "t_end": 0.5, "dt": 2e-5, "coupling": "none",
              "method": "radau"}
    by_keyword = with_overrides(default_run, **values)
    by_path = with_overrides(default_run, {OVERRIDE_ALIASES[k]: v for k, v in values.items()})
    assert by_keyword == by_path
    assert by_keyword.params.operating.input_speed == 40.0 and by_keyword.solver.method == "radau"
    with pytest.raises(ParameterError) as info:
        with_overrides(default_run, {"operating.input_speed": 50.0}, speed_hz=40.0)
    assert "speed_hz" in str(info.value) and "operating.input_speed" in str(info.value)


def test_overrides_keep_exact_values_and_base():
    printed = load_run("printed")
    p = with_overrides(printed, {"gear.te_mean": 0.0}).params
    assert p.base == "printed" and overridden_paths(p) == ("gear.te_mean",)
    assert p.bearings[1].cage_phase == 0.448799 and p.gear.pressure_angle == math.radians(20.0)
    assert with_overrides(printed, {}) is printed
    assert override_parameters(printed.params, {}) is printed.params


def test_to_toml_dict_round_trip(default_run, default_params, tmp_path):
    assert run_from_dict(to_toml_dict(default_run), "x") == default_run
    assert parameters_from_dict(to_toml_dict(default_params), "x") == default_params  # the physics alone
    assert parameters_from_dict(to_toml_dict(default_run), "x") == default_params
    assert "outputs" not in to_toml_dict(default_params)
    assert to_toml_dict(default_params)["solver"] == {"coupling": "full", "feedback_gain": 1.0}
    f = tmp_path / "odd.toml"
    f.write_text("[gear]\npressure_angle_deg = 20.1\n[bearings.2]\ncage_phase_deg = 33.3\n")
    odd = load_run(f)
    again = with_overrides(odd, {"operating.input_speed": 31}).params
    assert again.gear.pressure_angle == odd.params.gear.pressure_angle == math.radians(20.1)
    assert again.bearings[1].cage_phase == math.radians(33.3)
    # a set changed with dataclasses.replace is regenerated from its values, not the stale file
    changed = replace(odd.params, gear=replace(odd.params.gear, te_mean=1e-5))
    assert override_parameters(changed, {"operating.input_speed": 31}).gear.te_mean == 1e-5
    assert with_overrides(RunSetup(changed, odd.solver), {"gear.te_phase_deg": 1.0}).params.gear.te_mean == 1e-5


def test_set_path_creates_optional_tables_and_indexes_lists():
    raw = {"shafts": {"length": 0.2, "segments": [{"outer_diameter": 0.02}]}}
    set_path(raw, "shafts.segments.0.outer_diameter", 0.03)
    set_path(raw, "shafts.segments.1.outer_diameter", 0.04)  # one past the end appends
    set_path(raw, "defects.spall.width", 1e-3)  # an absent optional table is created
    set_path(raw, "shafts.length", 0.3)
    assert raw == {"shafts": {"length": 0.3, "segments": [{"outer_diameter": 0.03}, {"outer_diameter": 0.04}]},
                   "defects": {"spall": {"width": 1e-3}}}
    with pytest.raises(ParameterError, match="index 5 out of range, the list has 2 elements"):
        set_path(raw, "shafts.segments.5.outer_diameter", 0.1)
    with pytest.raises(ParameterError, match="must be a 0-based list index"):
        set_path(raw, "shafts.segments.first.outer_diameter", 0.1)
    with pytest.raises(ParameterError, match="shafts.length is a value"):
        set_path(raw, "shafts.length.x", 0.1)


def test_created_table_must_be_complete(default_run):
    raw = to_toml_dict(default_run)
    del raw["bearings"]["2"]["balls"], raw["bearings"]["2"]["mass_inner"]
    with pytest.raises(ParameterError, match=r"\[bearings.2\] is missing required keys "
                                             r"bearings.2.balls, bearings.2.mass_inner"):
        parameters_from_dict(raw, "x")
    raw = to_toml_dict(default_run)
    del raw["solver"]["dt"]
    parameters_from_dict(raw, "x")  # the physics need no solver settings
    with pytest.raises(ParameterError, match=r"\[solver\] is missing required key solver.dt"):
        run_from_dict(raw, "x")


@pytest.mark.parametrize("text, path, value", [
    ("bearings.1.radial_clearance=2e-5", "bearings.1.radial_clearance", 2e-5),
    ("operating.input_speed=40", "operating.input_speed", 40),
    ("solver.method=rk4", "solver.method", "rk4"),
    ("solver.method='radau'", "solver.method", "radau"),
    ("solver.method = \"bdf\"", "solver.method", "bdf"),
    ("gear.contact_loss=true", "gear.contact_loss", True),
    ("bearings.4.designation=6308", "bearings.4.designation", 6308),
    ("shafts.misalignment=y", "shafts.misalignment", "y"),
    ("a.b=1 2", "a.b", "1 2"),
])
def test_parse_assignment(text, path, value):
    assert parse_assignment(text) == (path, value)


def test_parse_assignment_needs_an_equals_sign():
    with pytest.raises(ParameterError, match="expected PATH=VALUE"):
        parse_assignment("operating.input_speed")
    with pytest.raises(ParameterError, match="expected PATH=VALUE"):
        parse_assignment("=3")


# --- the overridden report ---------------------------------------------------------------
def test_shipped_sets_override_nothing():
    assert overridden_paths(load_run("default")) == () and overridden_paths(load_parameters("default")) == ()
    assert overridden_paths(load_run("printed")) == ()


def test_file_overrides_are_listed(tmp_path):
    empty = tmp_path / "empty.toml"
    empty.write_text("")
    assert overridden_paths(load_run(empty)) == ()
    assert replace(load_parameters(empty), name="default") == load_parameters("default")
    f = tmp_path / "three.toml"
    f.write_text("[gear]\nte_mean = 1e-5\npressure_angle_deg = 22\nmesh_damping_ratio = 0.07\n"
                 "[operating]\ninput_speed = 40\n[solver]\nt_end = 1.0\n[bearings.3]\nradial_clearance = 20e-6\n")
    # mesh_damping_ratio = 0.07 is the default's value: not an override
    assert overridden_paths(load_run(f)) == ("gear.pressure_angle_deg", "gear.te_mean", "operating.input_speed",
                                             "solver.t_end", "bearings.3.radial_clearance")
    assert overridden_paths(load_parameters(f)) == ("gear.pressure_angle_deg", "gear.te_mean",
                                                    "operating.input_speed", "bearings.3.radial_clearance")
    printed_based = tmp_path / "p.toml"
    printed_based.write_text('base = "printed"\n')
    assert overridden_paths(load_run(printed_based)) == ()


def _run_cli(capsys, *argv):
    code = cli.main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_info_reports_overridden_values(capsys, tmp_path):
    empty = tmp_path / "empty.toml"
    empty.write_text("")
    code, out, _ = _run_cli(capsys, "info", "--params", str(empty))
    assert code == 0 and "0 values overridden" in out.splitlines()[0]
    code, out, _ = _run_cli(capsys, "info", "--params", str(empty), "--json")
    assert json.loads(out)["overridden"] == []
    code, out, _ = _run_cli(capsys, "info", "--set", "operating.input_speed=40",
                            "--set", "bearings.1.radial_clearance=2e-5", "--set", "gear.tooth_model=base")
    assert code == 0
    assert ("3 values overridden: gear.tooth_model, operating.input_speed, bearings.1.radial_clearance"
            in out.splitlines()[0])
    code, out, _ = _run_cli(capsys, "info", "--json", "--set", "operating.input_speed=40",
                            "--set", "bearings.1.radial_clearance=2e-5")
    data = json.loads(out)
    assert data["overridden"] == ["operating.input_speed", "bearings.1.radial_clearance"]
    assert data["operating"]["input_speed_hz"] == 40.0
    assert data["bearings"][0]["radial_clearance_m"] == 2e-5
    code, out, _ = _run_cli(capsys, "info", "--speed-hz", "45", "--json")
    assert json.loads(out)["overridden"] == ["operating.input_speed"]


def test_simulate_reports_overridden_values(capsys):
    code, out, _ = _run_cli(capsys, "simulate", "--quiet", "--json", "--set", "solver.t_end=0.002",
                            "--set", "bearings.2.cage_phase_deg=10")
    assert code == 0
    data = json.loads(out)
    assert data["overridden"] == ["solver.t_end", "bearings.2.cage_phase_deg"]
    assert data["t_end_s"] == pytest.approx(0.002)
    code, out, _ = _run_cli(capsys, "simulate", "--quiet", "--t-end", "0.002")
    assert code == 0 and "parameters: 1 value overridden: solver.t_end" in out


@pytest.mark.parametrize("argv, expected", [
    (["info", "--speed-hz", "40", "--set", "operating.input_speed=50"],
     "--speed-hz and --set operating.input_speed=... both given"),
    (["simulate", "--t-end", "0.1", "--set", "solver.t_end=0.2"], "--t-end and --set solver.t_end=... both given"),
    (["simulate", "--method", "rk4", "--set", "solver.method=radau"], "--method and --set solver.method"),
    (["compare", "--dt", "1e-5", "--set", "solver.dt=2e-5"], "--dt and --set solver.dt"),
    (["info", "--set", "bearings.1.radial_clearence=2e-5"], "did you mean 'bearings.1.radial_clearance'"),
    (["info", "--set", "gear.te_phase=0.1"], "use 'gear.te_phase_deg'"),
    (["info", "--set", "operating.input_speed=fast"], "operating.input_speed = 'fast': must be a number"),
    (["info", "--set", "operating.input_speed"], "expected PATH=VALUE"),
    (["info", "--set", "gear.module=3e-3", "--set", "gear.module=2e-3"], "--set gear.module: given twice"),
])
def test_cli_set_errors(capsys, argv, expected):
    code, out, err = _run_cli(capsys, *argv)
    assert code == 2 and out == ""
    assert err.startswith("error: ") and expected in err and len(err.strip().splitlines()) == 1


def test_cli_set_help():
    parser = cli.build_parser()
    for command in ("info", "simulate", "compare"):
        sub = parser._subparsers._group_actions[0].choices[command]
        action = next(a for a in sub._actions if "--set" in a.option_strings)
        assert action.help and "PATH" in action.metavar
