"""Issue 24, item 1 (the parameter layer): gear-train files, their refusals, their kinematics,
today's format as a one-stage train, and overrides by part name."""

from __future__ import annotations

import copy
import dataclasses
import math
import tomllib
import typing
from fractions import Fraction
from importlib import resources

import pytest

from exudyn_gearbox.errors import ParameterError
from exudyn_gearbox.parameters import load_run
from exudyn_gearbox.parameters.core import GearParams
from exudyn_gearbox.parameters.options import SWITCH_KEYS
from exudyn_gearbox.parameters.train import MEMBER_KEYS, MESH_KEYS, PAIR_KEYS, TrainGear, TrainMesh, TrainShaft
from exudyn_gearbox.parameters.train_kinematics import (
    LOOP_TOLERANCE,
    gear_base_radius,
    input_torque,
    line_of_action_direction,
    mean_mesh_forces,
    mesh_kinematics,
    shaft_positions,
    shaft_speeds,
    shaft_torques,
    torque_path,
)
from exudyn_gearbox.parameters.train_loading import is_train_document, train_from_toml
from exudyn_gearbox.parameters.train_overrides import override_train, train_document, train_paths
from exudyn_gearbox.parameters.train_translation import train_from_parameters

# The example of issue 24, as written there; test_issue_example_parses fills its three "# ..."
# placeholders and adds the tables it says are "likewise".
ISSUE_EXAMPLE = '''\
name = "two_stage"
gears = [                      # top-level keys come before the first [table]
  {name = "g1", shaft = "input", teeth = 23, bore_radius = 10e-3, mass = 0.96, inertia = 4.365e-4},
  {name = "g2", shaft = "middle", teeth = 81, bore_radius = 20e-3, mass = 2.88, inertia = 8.362e-4},
  {name = "g3", shaft = "middle", teeth = 23, bore_radius = 10e-3, mass = 0.96, inertia = 4.365e-4},
  {name = "g4", shaft = "output", teeth = 81, bore_radius = 20e-3, mass = 2.88, inertia = 8.362e-4},
]
[operating]
input_shaft = "input"          # driven by the motor at operating.input_speed (or its profile)
load_shaft = "output"          # carries operating.load_torque
input_speed = 30.0
load_torque = 30.0
[defaults.gear]                # keys every gear takes unless it sets them
module = 2.5e-3
pressure_angle_deg = 20.0
face_width = 26e-3
# ... young_modulus, poisson_ratio, addendum_coefficient, dedendum_coefficient
[defaults.bearing]             # the same for bearings ([defaults.mesh], [defaults.shaft] likewise)
# ... every key of today's [bearings.N]
[[shafts]]
name = "input"
model = "rigid"                # or "beam", with today's beam keys per shaft
drive_inertia = 0.0021         # motor side: today's inertia_input, torsional_stiffness_input, ...
drive_torsional_stiffness = 4.4e5
drive_torsional_damping = 5.0
[[shafts]]
name = "middle"
[[shafts]]
name = "output"
load_inertia = 0.0105
load_torsional_stiffness = 4.4e5
load_torsional_damping = 5.0
[[meshes]]
name = "stage1"
driver = "g1"
driven = "g2"
centre_angle_deg = 0.0         # direction of the line from the driver's shaft to the driven's
te_mean = 3e-5
te_amplitude = 2e-5
mesh_damping_ratio = 0.07
mesh_geometry = "consistent"
[[meshes]]
name = "stage2"
driver = "g3"
driven = "g4"
centre_angle_deg = 90.0
te_mean = 3e-5
te_amplitude = 2e-5
mesh_damping_ratio = 0.07
mesh_geometry = "consistent"
[[bearings]]                   # labelled 1, 2, ... in file order; channels a_r1, F_x1, ...
shaft = "input"
designation = "6304"           # + position along a beam shaft
# ... five more: two bearings on each shaft
'''


def _shipped(name: str) -> dict:
    text = resources.files("exudyn_gearbox.parameters").joinpath(f"sets/{name}.toml").read_text()
    return tomllib.loads(text)


@pytest.fixture(scope="module")
def two_stage():
    return train_from_toml(_shipped("two_stage"), "two_stage")


def _raw(**changes) -> dict:
    """The two-stage file as a dict, with top-level entries replaced."""
    raw = copy.deepcopy(_shipped("two_stage"))
    raw.update(changes)
    return raw


def _refused(raw: dict, match: str) -> str:
    with pytest.raises(ParameterError, match=match) as info:
        train_from_toml(raw, "test.toml")
    message = str(info.value)
    assert "\n" not in message
    return message


def _chain(shafts, gears, meshes, *, load=None) -> dict:
    """A train file over the two-stage file's defaults: ``gears`` as (name, shaft, teeth),
    ``meshes`` as (name, driver, driven, centre angle [deg]), two bearings per shaft."""
    raw = _raw()
    raw["gears"] = [{"name": n, "shaft": s, "teeth": z, "bore_radius": 10e-3, "mass": 1.0, "inertia": 5e-4}
                    for n, s, z in gears]
    raw["shafts"] = [{"name": s} for s in shafts]
    raw["shafts"][0].update(drive_inertia=0.0021, drive_torsional_stiffness=4.4e5, drive_torsional_damping=5.0)
    load = load or shafts[-1]
    raw["shafts"][shafts.index(load)].update(load_inertia=0.0105, load_torsional_stiffness=4.4e5,
                                             load_torsional_damping=5.0)
    raw["meshes"] = [{"name": n, "driver": d, "driven": g, "centre_angle_deg": a, "te_mean": 3e-5,
                      "te_amplitude": 2e-5, "mesh_damping_ratio": 0.07} for n, d, g, a in meshes]
    raw["bearings"] = [{"shaft": s} for s in shafts for _ in range(2)]
    raw["operating"] = {**raw["operating"], "input_shaft": shafts[0], "load_shaft": load}
    return raw


# ---------------------------------------------------------------------- the two-stage set
def test_issue_example_parses_with_its_placeholders_filled(two_stage):
    defaults = _shipped("two_stage")["defaults"]

    def lines(table: dict) -> str:
        return "\n".join(f"{k} = {v!r}".replace("True", "true").replace("False", "false").replace("'", '"')
                         for k, v in table.items())

    text = ISSUE_EXAMPLE.replace(
        "# ... young_modulus, poisson_ratio, addendum_coefficient, dedendum_coefficient\n",
        "young_modulus = 206e9\npoisson_ratio = 0.3\naddendum_coefficient = 1.0\ndedendum_coefficient = 1.25\n")
    text = text.replace("# ... every key of today's [bearings.N]\n",
                        lines(defaults["bearing"]) + "\n[defaults.mesh]\n" + lines(defaults["mesh"])
                        + "\n[defaults.shaft]\n" + lines(defaults["shaft"]) + "\n")
    more = "".join(f'[[bearings]]\nshaft = "{s}"\n{c}' for s, c in (
        ("input", "cage_phase_deg = 25.714288549691833\n"), ("middle", ""),
        ("middle", "cage_phase_deg = 25.714288549691833\n"), ("output", ""),
        ("output", "cage_phase_deg = 25.714288549691833\n")))
    solver = '[solver]\nmethod = "rk4"\ndt = 1e-5\nt_end = 2.0\ncoupling = "full"\nfeedback_gain = 1.0\n' \
             'rtol = 1e-6\natol = 1e-12\n'
    text = text.replace("# ... five more: two bearings on each shaft\n", more + solver)
    assert text.count("# ...") == 0
    train = train_from_toml(tomllib.loads(text), "example")
    assert train == two_stage  # the shipped set is the example completed (name and description aside)


def test_two_stage_speeds_positions_and_mesh_frequencies(two_stage):
    z1, z2 = 23, 81
    speeds = shaft_speeds(two_stage)
    assert speeds == {"input": 30.0, "middle": -(30.0 * z1 / z2), "output": -(-(30.0 * z1 / z2) * z1 / z2)}
    a = 2.5e-3 * (z1 + z2) / 2
    pos = shaft_positions(two_stage)
    assert pos["input"] == (0.0, 0.0)
    assert pos["middle"] == pytest.approx((a, 0.0), abs=1e-15)  # 1e-15 m: rounding of cos/sin
    assert pos["output"] == pytest.approx((a, a), abs=1e-15)
    kin = mesh_kinematics(two_stage)
    assert kin["stage1"].mesh_frequency == 690.0
    assert kin["stage2"].mesh_frequency == pytest.approx(z1 * 30.0 * z1 / z2, rel=1e-15)
    assert (kin["stage1"].driver_sense, kin["stage2"].driver_sense) == (1, -1)
    assert torque_path(two_stage) == ("stage1", "stage2")


def test_two_stage_mean_mesh_forces_are_the_torque_balance(two_stage):
    rb = {g.name: gear_base_radius(g) for g in two_stage.gears}
    assert rb["g1"] == pytest.approx(0.5 * 2.5e-3 * 23 * math.cos(math.radians(20.0)), rel=1e-15)
    t_load = 30.0
    forces = mean_mesh_forces(two_stage)
    # the done-means formulas of issue 24; rel 1e-14: a few roundings of the products
    assert forces["stage2"] == pytest.approx(t_load / rb["g4"], rel=1e-14)
    assert forces["stage1"] == pytest.approx(t_load * rb["g3"] / (rb["g4"] * rb["g2"]), rel=1e-14)
    torques = shaft_torques(two_stage)
    assert torques["output"] == t_load
    assert torques["middle"] == pytest.approx(forces["stage2"] * rb["g3"], rel=1e-14)
    assert input_torque(two_stage) == torques["input"] == pytest.approx(forces["stage1"] * rb["g1"], rel=1e-14)
    # power balance of the lossless train: T_in f_in = T_load |f_load|
    assert input_torque(two_stage) * 30.0 == pytest.approx(t_load * shaft_speeds(two_stage)["output"], rel=1e-14)


def test_line_of_action_at_0_and_90_degrees():
    alpha = math.radians(20.0)
    c, s = math.cos(alpha), math.sin(alpha)
    cases = [  # (centre angle [deg], driver sense, alpha') -> n
        (0.0, 1, 0.0, (0.0, 1.0)), (0.0, -1, 0.0, (0.0, -1.0)), (90.0, 1, 0.0, (-1.0, 0.0)),
        (90.0, -1, 0.0, (1.0, 0.0)), (0.0, 1, alpha, (s, c)), (0.0, -1, alpha, (s, -c)),
        (90.0, 1, alpha, (-c, s)), (90.0, -1, alpha, (c, s))]
    for angle, sense, pressure, expected in cases:
        n = line_of_action_direction(math.radians(angle), sense, pressure)
        assert n == pytest.approx(expected, abs=1e-15), (angle, sense, pressure)  # rounding of cos(pi/2)
        assert math.hypot(*n) == pytest.approx(1.0, rel=1e-15)


def test_two_stage_lines_of_action_follow_the_drivers_sense(two_stage):
    kin = mesh_kinematics(two_stage)
    alpha = math.radians(20.0)
    # stage 1: driver counterclockwise, centres along +x: the driven gear is pushed up and away
    assert kin["stage1"].line_of_action == pytest.approx((math.sin(alpha), math.cos(alpha)), abs=1e-15)
    # stage 2: the middle shaft turns clockwise, centres along +y: pushed towards +x and away
    assert kin["stage2"].line_of_action == pytest.approx((math.cos(alpha), math.sin(alpha)), abs=1e-15)


def test_three_stages_and_stages_at_0_and_90_degrees():
    raw = _chain(["a", "b", "c", "d"], [("a1", "a", 23), ("b1", "b", 81), ("b2", "b", 23), ("c1", "c", 81),
                                         ("c2", "c", 23), ("d1", "d", 81)],
                 [("s1", "a1", "b1", 0.0), ("s2", "b2", "c1", 90.0), ("s3", "c2", "d1", 180.0)])
    train = train_from_toml(raw, "three")
    r = Fraction(23, 81)
    speeds = shaft_speeds(train)
    assert speeds["d"] == pytest.approx(-30.0 * float(r) ** 3, rel=1e-15)
    assert shaft_positions(train)["d"] == pytest.approx((0.0, 0.13), abs=1e-15)
    assert torque_path(train) == ("s1", "s2", "s3")
    assert mean_mesh_forces(train)["s3"] == pytest.approx(30.0 / gear_base_radius(train.gear("d1")), rel=1e-15)


def test_a_consistent_loop_is_accepted_and_its_torques_are_refused():
    gears = [("a1", "a", 23), ("a2", "a", 23), ("b1", "b", 81), ("b2", "b", 23), ("c1", "c", 81),
             ("c2", "c", 23), ("d1", "d", 81), ("d2", "d", 81)]
    meshes = [("ab", "a1", "b1", 0.0), ("bd", "b2", "d1", 90.0), ("ac", "a2", "c1", 90.0), ("cd", "c2", "d2", 0.0)]
    train = train_from_toml(_chain(["a", "b", "c", "d"], gears, meshes), "loop")
    assert shaft_positions(train)["d"] == pytest.approx((0.13, 0.13), abs=1e-15)
    with pytest.raises(ParameterError, match="meshes.cd: closes a loop.*statically indeterminate"):
        mean_mesh_forces(train)
    # a loop off by 2 LOOP_TOLERANCE: refused; 0.5 LOOP_TOLERANCE: accepted
    a = 0.13
    for factor, ok in ((2.0, False), (0.5, True)):
        bad = copy.deepcopy(meshes)
        bad[3] = ("cd", "c2", "d2", math.degrees(factor * LOOP_TOLERANCE / a))
        raw = _chain(["a", "b", "c", "d"], gears, bad)
        if ok:
            train_from_toml(raw, "loop")
        else:
            _refused(raw, r"meshes.cd: puts shaft 'd' at .* mm from where meshes.bd puts it")


# ---------------------------------------------------------------------- refusals
def test_refuses_a_gear_on_an_unknown_shaft():
    raw = _raw()
    raw["gears"][1]["shaft"] = "midle"
    _refused(raw, r"^gears.g2.shaft = 'midle': no such shaft \(did you mean 'middle'\?\)")


def test_refuses_a_mesh_between_two_gears_of_one_shaft():
    raw = _raw()
    raw["meshes"][1]["driven"] = "g2"
    _refused(raw, "^meshes.stage2: gears 'g3' and 'g2' are both on shaft 'middle'")


def test_refuses_a_mesh_naming_an_unknown_gear():
    raw = _raw()
    raw["meshes"][0]["driven"] = "g7"
    _refused(raw, "^meshes.stage1.driven = 'g7': no such gear")


def test_refuses_a_mesh_that_puts_a_shaft_at_two_places():
    gears = [("a1", "a", 23), ("a2", "a", 23), ("b1", "b", 81), ("b2", "b", 23), ("c1", "c", 81),
             ("c2", "c", 23), ("d1", "d", 81), ("d2", "d", 81)]
    meshes = [("ab", "a1", "b1", 0.0), ("bd", "b2", "d1", 90.0), ("ac", "a2", "c1", 90.0), ("cd", "c2", "d2", 10.0)]
    _refused(_chain(["a", "b", "c", "d"], gears, meshes), "^meshes.cd: puts shaft 'd' at")


def test_refuses_a_loop_that_gives_a_shaft_two_speeds():
    # three shafts on an equilateral triangle, all gears alike: the places agree, the senses not
    # (breadth first from the input: ab and ac place b and c, bc closes the loop)
    gears = [("a1", "a", 30), ("a2", "a", 30), ("b1", "b", 30), ("b2", "b", 30), ("c1", "c", 30), ("c2", "c", 30)]
    meshes = [("ab", "a1", "b1", 0.0), ("bc", "b2", "c1", 120.0), ("ac", "a2", "c2", 60.0)]
    _refused(_chain(["a", "b", "c"], gears, meshes), r"^meshes.bc: turns shaft 'c' at 1 times.*meshes.ac at -1:")


def test_refuses_a_bearing_on_no_shaft_or_an_unknown_shaft():
    raw = _raw()
    del raw["bearings"][2]["shaft"]
    _refused(raw, r"^bearings.3: on no shaft")
    raw = _raw()
    raw["bearings"][2]["shaft"] = "nowhere"
    _refused(raw, r"^bearings.3.shaft = 'nowhere': no such shaft")


def test_refuses_a_shaft_with_no_bearing():
    raw = _raw()
    raw["bearings"] = [b for b in raw["bearings"] if b["shaft"] != "middle"]
    _refused(raw, "^shafts.middle: no bearing carries it")


def test_refuses_a_train_with_no_path_from_input_to_load():
    raw = _raw()
    raw["meshes"][1].update(driver="g4", driven="g3")  # stage 2 written from the load side
    _refused(raw, r"^operating.load_shaft = 'output': no path from input to load")


def test_refuses_duplicate_names():
    raw = _raw()
    raw["gears"][3]["name"] = "g3"
    _refused(raw, "^gears.g3: two gears are named 'g3'")
    raw = _raw()
    raw["meshes"][1]["name"] = "stage1"
    _refused(raw, "^meshes.stage1: two meshes are named 'stage1'")


def test_refuses_unknown_keys_with_the_nearest_one():
    raw = _raw()
    raw["gears"][1]["mas"] = 2.0
    _refused(raw, r"^gears.g2: unknown key 'mas' \(did you mean 'mass'\?\)")
    raw = _raw()
    raw["meshes"][0]["te_amplitud"] = 2.0
    _refused(raw, r"^meshes.stage1: unknown key 'te_amplitud' \(did you mean 'te_amplitude'\?\)")
    raw = _raw()
    raw["defaults"]["gear"]["modul"] = 2.5e-3
    _refused(raw, r"^defaults.gear: unknown key 'modul' \(did you mean 'module'\?\)")
    _refused(_raw(gear={}), r"unknown top-level key 'gear' \(did you mean 'gears'\?\)")
    _refused(_raw(base="default"), "unknown top-level key 'base' \\(a train file is complete")
    raw = _raw()
    raw["defaults"]["shaft"]["drive_inertia"] = 1.0
    _refused(raw, r"^defaults.shaft: unknown key 'drive_inertia' \(set it on the input shaft\)")


def test_refuses_values_out_of_range_naming_the_part():
    raw = _raw()
    raw["gears"][1]["mass"] = -2.0
    _refused(raw, r"^gears.g2.mass = -2.0: must be a finite number > 0")
    raw = _raw()
    raw["gears"][2]["bore_radius"] = 0.05
    _refused(raw, r"^gears.g3.bore_radius = 0.05 m: must be smaller than the root radius")
    raw = _raw()
    raw["meshes"][1]["te_mean"] = -1.0
    _refused(raw, r"^meshes.stage2.te_mean = -1.0: must be a finite number >= 0")
    raw = _raw()
    raw["defaults"]["gear"]["pressure_angle_deg"] = 50.0
    _refused(raw, r"^gears.g1.pressure_angle_deg = 50: must be in \(0, 45\) deg")
    raw = _raw()
    raw["bearings"][2]["radial_clearance"] = -1e-6
    _refused(raw, r"^bearings.3.radial_clearance = -1e-06: must be a finite number >= 0")
    raw = _raw()
    raw["meshes"][0]["tooth_model"] = "tip"
    _refused(raw, r"^meshes.stage1.tooth_model = 'tip': must be 'root' or 'base'")
    raw = _raw()
    raw["shafts"][1]["model"] = "flexible"
    _refused(raw, r"^shafts.middle.model = 'flexible': must be 'rigid' or 'beam'")
    raw = _raw()
    raw["operating"]["input_speed"] = 900.0
    _refused(raw, r"^operating.input_speed = 900.0 Hz: must be in \(0, 500\] Hz")
    raw = _raw()
    raw["meshes"][0]["errors"] = {"pitch_deviations_pinion": [1e-6, -1e-6]}
    _refused(raw, r"^meshes.stage1.errors.pitch_deviations_pinion: 2 values, must be one per tooth "
                  r"\(23, gears.g1.teeth\)")


def test_refuses_what_the_parts_cannot_be():
    raw = _raw()
    raw["gears"].append({"name": "g5", "shaft": "output", "teeth": 30, "bore_radius": 10e-3, "mass": 1.0,
                         "inertia": 5e-4})
    _refused(raw, "^gears.g5: in no mesh")
    raw = _raw()
    raw["gears"][3]["internal"] = True
    _refused(raw, "^meshes.stage2: gear 'g4' is internal: internal meshes are not built yet")
    raw = _raw()
    raw["gears"][3]["face_width"] = 30e-3
    _refused(raw, r"^meshes.stage2: gears 'g3' and 'g4' differ in face_width")
    raw = _raw()
    raw["shafts"][1]["drive_inertia"] = 1e-3
    _refused(raw, r"^shafts.middle.drive_inertia: only the input shaft \('input'")
    raw = _raw()
    del raw["shafts"][2]["load_inertia"]
    _refused(raw, r"^shafts.output: the load shaft \(operating.load_shaft\) needs shafts.output.load_inertia")
    _refused(_raw(operating={**_raw()["operating"], "load_shaft": "input"}),
             "^operating.load_shaft = 'input': is the input")
    raw = _raw()
    raw["meshes"][0]["mesh_model"] = "constant"
    _refused(raw, "^meshes.stage1.mesh_model = 'constant' needs meshes.stage1.constant_mesh_stiffness")
    raw = _raw()
    raw["bearings"][0]["model"] = "linear"
    _refused(raw, "^bearings.1.model = 'linear' needs bearings.1.linear_stiffness")
    raw = _raw()
    raw["gears"][0]["name"] = "g.1"
    _refused(raw, "must be a name of letters, digits")


def test_beam_shafts_need_their_stations():
    raw = _raw()
    raw["shafts"][1].update(model="beam", young_modulus=206e9, poisson_ratio=0.3, density=7850.0,
                            segments=[{"length": 0.1, "outer_diameter": 0.04}, {"length": 0.1, "outer_diameter": 0.04}])
    _refused(raw, r"^gears.g2.position: needed on the beam shaft 'middle'")
    for g, z in (("g2", 0.07), ("g3", 0.13)):
        raw["gears"][int(g[1]) - 1].update(position=z, diametral_inertia=3e-4)
    _refused(raw, r"^bearings.3.position: needed on the beam shaft")
    raw["bearings"][2]["position"], raw["bearings"][3]["position"] = 0.0, 0.2
    train = train_from_toml(raw, "beam")
    assert train.shaft("middle").beam_length == pytest.approx(0.2, rel=1e-15)
    raw["bearings"][3]["position"] = 0.13 + 0.5e-6
    _refused(raw, r"^bearings.4.position = .* less than 1 um from gears.g3")
    del raw["shafts"][1]["density"]
    _refused(raw, r"^shafts.middle.model = 'beam' needs shafts.middle.density")


# ---------------------------------------------------------------------- today's format
def test_default_train_file_is_the_default_set_field_by_field():
    from_file = train_from_toml(_shipped("default_train"), "default_train")
    translated = train_from_parameters(load_run("default"))
    assert from_file.name == "default_train" and translated.name == "default"
    for f in dataclasses.fields(from_file):
        if f.name in ("name", "sources", "toml", "description", "_pairs"):
            continue
        assert getattr(from_file, f.name) == getattr(translated, f.name), f.name
    assert dataclasses.replace(from_file, name="default") == translated
    assert from_file.paper_case and translated.paper_case


@pytest.mark.parametrize("name", ["default", "printed", "flexible"])
def test_todays_sets_are_one_stage_trains_with_the_same_values(name):
    setup = load_run(name)
    params = setup.params
    train = train_from_parameters(setup)
    assert [s.name for s in train.shafts] == ["input", "output"]
    assert [(g.name, g.shaft) for g in train.gears] == [("pinion", "input"), ("gear", "output")]
    assert [(b.label, b.shaft) for b in train.bearings] == [("1", "input"), ("2", "input"), ("3", "output"),
                                                            ("4", "output")]
    assert train.pair("mesh") == params.gear  # the pair is today's GearParams, field by field
    assert tuple(b.params for b in train.bearings) == params.bearings
    o = params.options
    mesh = train.mesh("mesh")
    assert (mesh.tooth_model, mesh.tooth_torsion, mesh.contact_loss, mesh.mesh_geometry, mesh.mesh_model) == (
        o.tooth_model, o.tooth_torsion, o.contact_loss, o.mesh_geometry, o.mesh_model)
    assert tuple(b.resonator_direction for b in train.bearings) == o.resonator_directions
    assert (train.coupling, train.feedback_gain) == (o.coupling, o.feedback_gain)
    s = params.shafts
    for shaft, side, suffix in ((train.shaft("input"), "drive", "input"), (train.shaft("output"), "load", "output")):
        assert (shaft.model, shaft.misalignment, shaft.length) == (o.shaft_model, o.misalignment, s.length)
        assert [getattr(shaft, f"{side}_{k}") for k in ("inertia", "torsional_stiffness", "torsional_damping")] == [
            getattr(s, f"{k}_{suffix}") for k in ("inertia", "torsional_stiffness", "torsional_damping")]
        geometry = getattr(s, suffix)
        if geometry is not None:
            assert shaft.segments == geometry.segments
            assert tuple(b.position for b in train.bearings_on(shaft.name)) == geometry.bearing_positions
            assert train.gears_on(shaft.name)[0].position == geometry.gear_position
    assert train.operating.point == params.operating
    assert train.solver == {k: v for k, v in dataclasses.asdict(setup.solver).items()
                            if v is not None and not k.startswith("_") and k != "backend_options"}
    assert train.sources["gears.pinion.mass"] == params.sources["gear.mass_pinion"]
    assert train.paper_case == params.paper_case


def test_one_stage_kinematics_are_todays_to_the_bit(default_params):
    from exudyn_gearbox.model.system import input_torque as todays_input_torque
    from exudyn_gearbox.physics.gear_geometry import GearPairGeometry

    for params in (default_params, load_run("flexible").params):
        train = train_from_parameters(params)
        geometry = GearPairGeometry.from_params(params.gear)
        kin = mesh_kinematics(train)["mesh"]
        assert kin.centre_distance == geometry.center_distance
        assert (kin.base_radius_driver, kin.base_radius_driven) == (geometry.base_radius_pinion,
                                                                    geometry.base_radius_gear)
        assert kin.mesh_frequency == geometry.mesh_frequency(params.operating.input_speed)
        assert -shaft_speeds(train)["output"] == geometry.output_speed(params.operating.input_speed)
        assert input_torque(train) == todays_input_torque(params, geometry)
        # today's line of action is y with the force on the gear along -y (docs/model.md)
        assert kin.line_of_action == pytest.approx((0.0, -1.0), abs=1e-15)
        x, y = shaft_positions(train)["output"]
        assert math.hypot(x, y) == pytest.approx(geometry.center_distance, rel=1e-15)


def test_train_documents_read_back_equal(two_stage):
    for train in (two_stage, train_from_parameters(load_run("flexible")), train_from_parameters(load_run("printed"))):
        doc = train_document(train)
        assert is_train_document(doc)
        assert train_from_toml(doc, train.name) == train


def test_train_files_are_told_from_todays_files():
    assert is_train_document(_shipped("two_stage")) and is_train_document(_shipped("default_train"))
    assert not any(is_train_document(_shipped(n)) for n in ("default", "printed", "flexible"))


# ---------------------------------------------------------------------- overrides by name
def test_overrides_reach_the_parts_by_name(two_stage):
    new = override_train(two_stage, {"meshes.stage2.te_amplitude": 1e-5, "bearings.3.radial_clearance": 2e-5,
                                     "gears.g2.mass": 3.0, "defaults.gear.face_width": 30e-3,
                                     "meshes.stage1.errors.iso1328_grade": 6, "operating.input_speed": 40,
                                     "meshes.stage1.centre_angle_deg": 45.0, "solver.dt": 5e-6})
    assert new.mesh("stage2").te_amplitude == 1e-5 and two_stage.mesh("stage2").te_amplitude == 2e-5
    assert new.bearing("3").params.radial_clearance == 2e-5
    assert new.gear("g2").mass == 3.0
    assert all(g.face_width == 30e-3 for g in new.gears)
    assert new.mesh("stage1").errors.iso1328_grade == 6
    assert new.operating.input_speed == 40.0
    assert new.mesh("stage1").centre_angle == math.radians(45.0)
    assert new.solver["dt"] == 5e-6
    assert list(new.overrides) == ["meshes.stage2.te_amplitude", "bearings.3.radial_clearance", "gears.g2.mass",
                                   "defaults.gear.face_width", "meshes.stage1.errors.iso1328_grade",
                                   "operating.input_speed", "meshes.stage1.centre_angle_deg", "solver.dt"]
    assert override_train(two_stage, {}) is two_stage
    paper = train_from_parameters(load_run("default"))
    assert paper.paper_case and not override_train(paper, {"meshes.mesh.te_mean": 0.0}).paper_case


def test_override_of_a_shaft_model_is_checked_as_a_file(two_stage):
    with pytest.raises(ParameterError, match="^shafts.middle.model = 'beam' needs shafts.middle.young_modulus"):
        override_train(two_stage, {"shafts.middle.model": "beam"})


@pytest.mark.parametrize("path, match", [
    ("meshes.stage2.te_amplitud", r"no key 'te_amplitud' in meshes.stage2 \(did you mean 'meshes.stage2.te_amplitude'"),
    ("meshes.stage3.te_amplitude", r"no mesh 'stage3' \(meshes: stage1, stage2\)"),
    ("shafts.midle.model", r"no shaft 'midle' .*\(did you mean 'shafts.middle.model'"),
    ("bearings.7.radial_clearance", r"no bearing '7' \(bearings: 1, 2, 3, 4, 5, 6\)"),
    ("gears.g2.pressure_angle", r"angles are given in degrees: use 'gears.g2.pressure_angle_deg'"),
    ("meshes.stage1.errors", r"names a table, not a value \(e.g. 'meshes.stage1.errors.runout_pinion'\)"),
    ("gears.g2.mass.x", r"gears.g2.mass is a value, not a table"),
    ("defaults.gear.name", r"no key 'name' in defaults.gear"),
    ("gearz.g2.mass", r"no table 'gearz' \(did you mean 'gears.g2.mass'"),
])
def test_override_paths_that_name_nothing_are_refused_with_the_nearest(two_stage, path, match):
    with pytest.raises(ParameterError, match=match):
        override_train(two_stage, {path: 1.0})


def test_every_listed_path_can_be_set(two_stage):
    paths = train_paths(two_stage)
    assert "meshes.stage2.te_amplitude" in paths and "shafts.middle.segments.0.length" in paths
    for path in paths:  # every path passes the path check (values may then be refused)
        try:
            override_train(two_stage, {path: 1.0})
        except ParameterError as exc:
            assert "no key" not in str(exc) and "no table" not in str(exc) and "names a table" not in str(exc), path


# ---------------------------------------------------------------------- the schema follows today's
def test_train_keys_are_todays_gear_keys():
    hints = typing.get_type_hints(GearParams)
    pair_fields = {f.name for f in dataclasses.fields(GearParams) if not f.name.startswith("_")}
    from_train = set(PAIR_KEYS) | set(MESH_KEYS) | {f"{k}_{m}" for k in MEMBER_KEYS for m in ("pinion", "gear")}
    assert from_train == pair_fields
    gear_fields = {f.name for f in dataclasses.fields(TrainGear)}
    mesh_fields = {f.name for f in dataclasses.fields(TrainMesh)}
    assert set(PAIR_KEYS) | set(MEMBER_KEYS) <= gear_fields
    assert set(MESH_KEYS) | set(SWITCH_KEYS["gear"]) <= mesh_fields
    mesh_hints = typing.get_type_hints(TrainMesh)
    assert all(mesh_hints[k] == hints[k] for k in MESH_KEYS)
    assert {"model", "misalignment", "length", "elements_per_segment", "gyroscopic"} <= {
        f.name for f in dataclasses.fields(TrainShaft)}
