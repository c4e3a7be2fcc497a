"""Parameter sets and validation: each bad input gives one clear error naming the parameter."""

import ast
import math
import subprocess
import sys
from dataclasses import MISSING, fields, replace
from pathlib import Path

import pytest

import exudyn_gearbox.parameters
from exudyn_gearbox.errors import ParameterError
from exudyn_gearbox.parameters import (
    SHIPPED_SETS,
    BearingParams,
    GearboxParameters,
    GearParams,
    OperatingPoint,
    RunSetup,
    ShaftParams,
    SolverSettings,
    load_parameters,
    load_run,
    overridden_paths,
)
from exudyn_gearbox.parameters.core import nominal_contact_ratio
from exudyn_gearbox.parameters.loading import _shipped_raw


def test_default_set_values_from_table_1_and_2(default_params):
    p = default_params
    assert p.gear.module == 2.5e-3 and p.gear.teeth_pinion == 23 and p.gear.teeth_gear == 81
    assert math.isclose(p.gear.pressure_angle, math.radians(20))
    assert p.shafts.length == 0.205 and p.shafts.torsional_stiffness_input == 4.4e5
    assert p.operating.load_torque == 30.0 and p.operating.input_speed == 30.0
    assert [b.designation for b in p.bearings] == ["6304", "6304", "6308", "6308"]
    # corrections of the default set
    assert p.bearings[0].damping_inner_x == 1.8e3
    assert p.shafts.torsional_damping_input == 5.0
    assert p.options.resonator_directions == ("y", "y", "y", "y")
    assert "bearings.1.radial_clearance" in p.sources


def test_printed_set_keeps_printed_values():
    p = load_parameters("printed")
    assert all(b.damping_inner_x == 1.8e5 and b.damping_resonator == 1.8e5 for b in p.bearings)
    assert p.shafts.torsional_damping_input == 5e5
    assert p.options.resonator_directions[3] == "x"
    assert load_run("printed").solver.method == "radau"


def test_the_physics_hold_no_run_settings():
    """GearboxParameters is the physics: the [solver] settings and the [outputs] table of a file
    are the other parts of its RunSetup (issue 23, item 4)."""
    names = {f.name for f in fields(GearboxParameters)}
    assert not names & {"solver", "outputs"}
    setup = load_run("default")
    assert isinstance(setup.params, GearboxParameters) and isinstance(setup.solver, SolverSettings)
    assert (setup.solver.method, setup.solver.dt, setup.solver.t_end) == ("rk4", 1e-5, 2.0)
    assert setup.outputs.channels is None and setup.name == "default" and setup.overrides == {}
    assert load_parameters("default") == setup.params
    with pytest.raises(TypeError, match="RunSetup.solver must be a SolverSettings"):
        RunSetup(setup.params, setup.params)


def test_user_file_overrides_only_some_values(tmp_path):
    f = tmp_path / "mine.toml"
    f.write_text('[operating]\ninput_speed = 40\n[bearings.1]\nradial_clearance = 20e-6\n')
    p = load_parameters(f)
    assert p.operating.input_speed == 40.0
    assert p.bearings[0].radial_clearance == 20e-6
    assert p.bearings[1].radial_clearance == 12.5e-6
    assert p.name == "mine"


def test_user_file_can_base_on_printed(tmp_path):
    f = tmp_path / "p.toml"
    f.write_text('base = "printed"\n[gear]\nte_mean = 0.0\n')
    p = load_parameters(f)
    assert p.bearings[0].damping_inner_x == 1.8e5 and p.gear.te_mean == 0.0


@pytest.mark.parametrize(
    "content, expected",
    [
        ("[gear\nmodule = 1", "line 1"),
        ("[gear]\nmodul = 2e-3\n", "did you mean 'module'"),
        ("[gear]\nteeth_pinion = 22.5\n", "gear.teeth_pinion"),
        ("[gear]\nmodule = 'big'\n", "gear.module"),
        ("[gear]\nmass_pinion = 0\n", "gear.mass_pinion"),
        ("[gear]\nteeth_gear = -3\n", "gear.teeth_gear"),
        ("[gear]\npressure_angle_deg = 50\n", "(0, 45) deg"),
        ("[gear]\npressure_angle_deg = 0\n", "(0, 45) deg"),
        ("[bearings.2]\nradial_clearance = -1e-6\n", "bearings.2.radial_clearance"),
        ("[bearings.3]\nstiffness_outer_y = -5\n", "bearings.3.stiffness_outer_y"),
        ("[bearings.1]\nmass_inner = 0.0\n", "bearings.1.mass_inner"),
        ("[bearings.5]\nballs = 3\n", "bearings are 1, 2, 3, 4"),
        ("[gear]\naddendum_coefficient = 0.3\n", "contact ratio"),
        ("[solver]\nmethod = 'euler'\n", "solver.method"),
        ("[operating]\ninput_speed = 0\n", "operating.input_speed"),
        ("[shafts]\nlength = -0.2\n", "shafts.length"),
        ("frobnicate = 1\n", "unknown top-level key"),
        # angles only in degrees, under their _deg key
        ("[bearings.2]\ncage_phase = 0.1\n",
         "bearings.2.cage_phase: angles are given in degrees, under bearings.2.cage_phase_deg"),
        ("[gear]\nte_phase = 0.1\n", "gear.te_phase: angles are given in degrees, under gear.te_phase_deg"),
        ("[gear]\npressure_angle = 0.35\n", "under gear.pressure_angle_deg"),
        ("[bearings.1.source]\ncage_phase = 'x'\n", "did you mean 'cage_phase_deg'"),
        ("[bearings.4]\ndesignation = 6308\n", "bearings.4.designation = 6308: must be a string"),
    ],
)
def test_bad_input_names_the_parameter(tmp_path, content, expected):
    f = tmp_path / "bad.toml"
    f.write_text(content)
    with pytest.raises(ParameterError) as info:
        load_parameters(f)
    assert expected in str(info.value)
    assert "\n" not in str(info.value)


def test_missing_file_and_unknown_set():
    with pytest.raises(ParameterError, match="not found"):
        load_parameters("no/such/file.toml")
    with pytest.raises(ParameterError, match="shipped set"):
        load_parameters("nonsense")


def test_directory_is_not_called_missing(tmp_path):
    folder = tmp_path / "dir.toml"
    folder.mkdir()
    for spec in (folder, tmp_path):
        with pytest.raises(ParameterError, match="is a directory, not a TOML file"):
            load_parameters(spec)
    proc = subprocess.run([sys.executable, "-m", "exudyn_gearbox.cli", "info", "--params", str(folder)],
                          capture_output=True, text=True)
    assert proc.returncode == 2
    assert proc.stderr.strip() == f"error: parameter file {str(folder)!r} is a directory, not a TOML file"


def test_phases_are_degrees_in_the_files_radians_inside(default_params):
    """cage_phase and te_phase are given as *_deg; the values are the former radians exactly."""
    for name in SHIPPED_SETS:
        p = load_parameters(name)
        assert [b.cage_phase for b in p.bearings] == [0.0, 0.448799, 0.0, 0.392699]
        assert p.gear.te_phase == 0.0
        raw = _shipped_raw(name)
        assert raw["bearings"]["2"]["cage_phase_deg"] == pytest.approx(180.0 / 7.0, rel=1e-6)
        assert raw["bearings"]["4"]["cage_phase_deg"] == pytest.approx(22.5, rel=1e-6)
        assert "te_phase_deg" in raw["gear"] and "te_phase" not in raw["gear"]
        # mesh_phase is a fraction of the mesh cycle, no angle: it keeps its plain key
        assert "mesh_phase" in raw["gear"] and 0.0 <= p.gear.mesh_phase < 1.0
    assert "bearings.2.cage_phase_deg" in default_params.sources


def test_cage_phase_deg_is_converted(tmp_path):
    f = tmp_path / "phase.toml"
    f.write_text("[bearings.3]\ncage_phase_deg = 90\n[gear]\nte_phase_deg = -45\n")
    p = load_parameters(f)
    assert p.bearings[2].cage_phase == math.pi / 2 and p.gear.te_phase == -math.pi / 4
    assert overridden_paths(p) == ("gear.te_phase_deg", "bearings.3.cage_phase_deg")


_SECTION_CLASSES = (GearParams, BearingParams, ShaftParams, OperatingPoint, SolverSettings)


@pytest.mark.parametrize("cls", _SECTION_CLASSES, ids=lambda c: c.__name__)
def test_dataclasses_have_no_physical_defaults(cls):
    """Defaults live in the shipped TOML sets only: only bookkeeping and None have defaults."""
    for f in fields(cls):
        has_default = f.default is not MISSING or f.default_factory is not MISSING
        if f.name.startswith("_"):
            assert has_default
        else:
            assert not has_default or f.default is None, f.name
    with pytest.raises(TypeError):
        cls()


@pytest.mark.parametrize("name", SHIPPED_SETS)
def test_shipped_sets_state_every_value(name):
    """Every field without a default is written out in each shipped set (with degrees for angles),
    or in the shipped set it is based on (``flexible``: ``base = "default"``)."""
    from exudyn_gearbox.parameters.loading import _shipped_raw

    raw = _shipped_raw(name)
    tables = {"gear": raw["gear"], "shafts": raw["shafts"], "operating": raw["operating"],
              "solver": raw["solver"], **{f"bearings.{k}": raw["bearings"][k] for k in "1234"}}
    for table, values in tables.items():
        cls = {"gear": GearParams, "shafts": ShaftParams, "operating": OperatingPoint,
               "solver": SolverSettings}.get(table, BearingParams)
        for f in fields(cls):
            if f.name.startswith("_") or f.default is None:
                continue
            key = f"{f.name}_deg" if f.metadata.get("angle") else f.name
            assert key in values, f"{name}: {table}.{key}"


def test_parameters_import_no_physics():
    """parameters/ imports nothing from physics, model or backends (statically and at run time)."""
    folder = Path(exudyn_gearbox.parameters.__file__).parent
    for source in folder.glob("*.py"):
        for node in ast.walk(ast.parse(source.read_text())):
            names = ([a.name for a in node.names] if isinstance(node, ast.Import)
                     else [node.module or ""] if isinstance(node, ast.ImportFrom) else [])
            for module in names:
                assert not module.startswith(("exudyn_gearbox.physics", "exudyn_gearbox.model",
                                              "exudyn_gearbox.backends")), f"{source.name}: {module}"
    code = ("import sys; from exudyn_gearbox.parameters import load_parameters, overridden_paths, override_parameters; "
            "p = load_parameters('printed'); overridden_paths(p); override_parameters(p, {'gear.te_mean': 0.0}); "
            "bad = [m for m in sys.modules if m.split('.')[:2] in (['exudyn_gearbox', 'physics'], "
            "['exudyn_gearbox', 'model'], ['exudyn_gearbox', 'backends'])]; assert not bad, bad")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr


@pytest.mark.parametrize("changes", [{}, {"teeth_pinion": 12}, {"teeth_gear": 300}, {"module": 7e-3},
                                     {"pressure_angle": math.radians(14.5)}, {"addendum_coefficient": 0.6},
                                     {"pressure_angle": math.radians(25), "teeth_pinion": 17}])
def test_nominal_contact_ratio_is_the_geometry_value(default_params, changes):
    from exudyn_gearbox.physics.gear_geometry import GearPairGeometry

    gear = replace(default_params.gear, **changes)
    assert nominal_contact_ratio(gear) == pytest.approx(GearPairGeometry.from_params(gear).contact_ratio(),
                                                        rel=1e-14)


def test_dataclass_validation_on_replace(default_params):
    with pytest.raises(ParameterError, match="gear.face_width"):
        replace(default_params.gear, face_width=-1.0)
    with pytest.raises(ParameterError, match="balls"):
        replace(default_params.bearings[0], balls=40)
    with pytest.raises(ParameterError, match="bore_radius_pinion"):
        replace(default_params.gear, bore_radius_pinion=0.05)


def test_cli_bad_params_prints_one_line_no_traceback(tmp_path, run_cli):
    f = tmp_path / "bad.toml"
    f.write_text("[gear]\nmass_gear = -2\n")
    proc = run_cli("info", "--params", str(f))
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    assert proc.stderr.strip().startswith("error: gear.mass_gear")
    assert len(proc.stderr.strip().splitlines()) == 1


def test_paper_case_flag(tmp_path):
    """paper_case: true in the shipped default and printed sets, not inherited by flexible (built
    over default) nor by a user's file, which may set it; lost by an override."""
    from exudyn_gearbox.simulation import with_overrides

    assert load_parameters("default").paper_case and load_parameters("printed").paper_case
    assert not load_parameters("flexible").paper_case
    user = tmp_path / "u.toml"
    user.write_text("[operating]\ninput_speed = 40.0\n", encoding="utf-8")
    assert not load_parameters(user).paper_case
    user.write_text("paper_case = true\n", encoding="utf-8")
    assert load_parameters(user).paper_case
    assert not with_overrides(load_run("default"), speed_hz=40.0).params.paper_case
    user.write_text('paper_case = "yes"\n', encoding="utf-8")
    with pytest.raises(ParameterError, match="paper_case"):
        load_parameters(user)
