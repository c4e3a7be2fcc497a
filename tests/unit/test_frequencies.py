"""The registry of named frequencies (exudyn_gearbox/frequencies.py): the paper set's values
are today's bit for bit, a train's are each part's, and analyze, the sweep features and the
fault signatures read them from a run's metadata (or, in a file of an earlier version, from
the older keys)."""

from __future__ import annotations

import pytest

from exudyn_gearbox import analysis
from exudyn_gearbox.errors import ParameterError
from exudyn_gearbox.frequencies import (
    BEARING_LINES,
    METADATA_KEY,
    named_frequencies,
    registry_of_metadata,
)
from exudyn_gearbox.model.system import build_system
from exudyn_gearbox.parameters import load_run
from exudyn_gearbox.physics.bearing import characteristic_frequencies
from exudyn_gearbox.sweep import features as F


@pytest.fixture(scope="module")
def two_stage():
    setup = load_run("two_stage")
    return setup, build_system(setup.params)


@pytest.mark.parametrize("name", ["default", "printed", "flexible"])
def test_paper_set_registry_is_todays_metadata_bit_for_bit(name):
    system = build_system(load_run(name).params)
    reg = named_frequencies(system)
    # exact equality: the registry must give the very floats the metadata keys always held
    assert (reg["f_r1"], reg["f_r2"], reg["f_m"]) == (system.input_speed, system.output_speed,
                                                     system.mesh_frequency)
    for j, freqs in enumerate(system.bearing_frequencies()):
        for line in BEARING_LINES:
            assert reg[f"{line}_{j + 1}"] == freqs[line] == reg[f"{line.upper()}({j + 1})"]
    assert (reg["f_r(input)"], reg["f_r(output)"], reg["f_m(mesh)"]) == (reg["f_r1"], reg["f_r2"], reg["f_m"])
    # from the parameters (their one-stage train) the same, bit for bit
    assert named_frequencies(load_run(name).params).as_dict() == reg.as_dict()


def test_default_train_has_the_default_sets_registry():
    assert (named_frequencies(build_system(load_run("default_train").params)).as_dict()
            == named_frequencies(build_system(load_run("default").params)).as_dict())


def test_two_stage_registry(two_stage):
    setup, system = two_stage
    reg = named_frequencies(system)
    assert reg["f_m(stage1)"] == 690.0
    assert reg["f_m(stage2)"] == pytest.approx(690.0 * 23 / 81, rel=1e-15)  # 195.93 Hz
    speeds = {"input": 30.0, "middle": 30.0 * 23 / 81, "output": 30.0 * (23 / 81) ** 2}  # 8.519, 2.419 Hz
    for shaft, f in speeds.items():
        assert reg[f"f_r({shaft})"] == pytest.approx(f, rel=1e-15)
    assert (reg["f_r1"], reg["f_r2"]) == (reg["f_r(input)"], reg["f_r(output)"])
    assert "f_m" not in reg and "bpfo_1" not in reg  # several meshes: part names only
    for b in setup.params.bearings:  # each bearing at its own shaft's speed
        expected = characteristic_frequencies(b.params, speeds[b.shaft])
        for line in BEARING_LINES:
            assert reg[f"{line.upper()}({b.label})"] == pytest.approx(getattr(expected, line), rel=1e-14)
    assert named_frequencies(setup.params).as_dict() == reg.as_dict()
    with pytest.raises(ParameterError, match=r"unknown frequency 'f_m\(stage3\)'; the names .* f_m\(stage2\)"):
        reg["f_m(stage3)"]


def test_metadata_round_trip_and_the_older_keys():
    system = build_system(load_run("default").params)
    reg = named_frequencies(system)
    assert registry_of_metadata({METADATA_KEY: reg.as_dict()}).entries == reg.entries
    old = {"input_speed_hz": system.input_speed, "output_speed_hz": system.output_speed,
           "mesh_frequency_hz": system.mesh_frequency, "bearing_frequencies_hz": system.bearing_frequencies()}
    from_old = registry_of_metadata(old)
    assert from_old.as_dict() == {e.name: e.hz for e in reg.entries if e.paper}
    assert registry_of_metadata({}).as_dict() == {}
    with pytest.raises(ParameterError, match="no frequency name"):
        registry_of_metadata({METADATA_KEY: {"f_x": 1.0}})
    with pytest.raises(ParameterError, match="finite frequencies"):
        registry_of_metadata({METADATA_KEY: {"f_m": "690"}})


def test_analysis_names_of_a_train_from_its_registry(two_stage):
    _, system = two_stage
    meta = {METADATA_KEY: named_frequencies(system).as_dict(), "dt_s": 1e-5, "solver": "rk4"}
    fr = analysis.characteristic_frequencies(meta)
    assert list(fr["carriers"]) == ["f_m(stage1)", "f_m(stage2)"]
    c = fr["candidates"]
    assert list(c)[:3] == ["f_r(input)", "f_r(middle)", "f_r(output)"]
    # merged names hold the value rounded to 1e-9 Hz (the key bearings are merged by)
    assert c["BPFO(3,4)"] == pytest.approx(meta[METADATA_KEY]["BPFO(3)"], abs=1e-9) and "2 BSF(5,6)" in c
    assert c["step-grid beat(stage1)"] == pytest.approx(10.0)  # f_m dt = 69/10000 -> f_m / 69
    f_m2, f_mid = fr["carriers"]["f_m(stage2)"], c["f_r(middle)"]
    tol = 0.1  # Hz: far below the spacing of any two names near these lines
    assert analysis.name_frequency(f_m2 - f_mid, fr["carriers"], c, tol) == "f_m(stage2) - f_r(middle)"
    assert analysis.name_frequency(2 * f_m2, fr["carriers"], c, tol) == "2 f_m(stage2)"


def test_line_grammar_on_a_train(two_stage):
    _, system = two_stage
    reg = named_frequencies(system)
    meta = {METADATA_KEY: reg.as_dict()}
    assert F.parse_line("f_m(stage2)").value(meta) == reg["f_m(stage2)"]
    assert F.parse_line("2*f_m(stage1)-f_r(input)").value(meta) == 2 * 690.0 - 30.0
    assert F.parse_line("f_m(stage2)-f_r(middle)+2*f_r(output)").value(meta) == (
        reg["f_m(stage2)"] - reg["f_r(middle)"] + 2 * reg["f_r(output)"])
    assert F.parse_line("bpfo(5)").value(meta) == F.parse_line("BPFO(5)").value(meta) == reg["BPFO(5)"]
    with pytest.raises(ParameterError, match=r"unknown frequency 'f_m'; the names of this gearbox are f_r\(input\)"):
        F.parse_line("f_m").value(meta)
    with pytest.raises(ParameterError, match=r"'line:f_m\(stage3\)': unknown frequency 'f_m\(stage3\)'; the names"):
        F.check_features(["line:f_m(stage3)"], ["a_r1"], 100, 6, reg.names)
    F.check_features(["line:f_m(stage2)", "line:2*f_m(stage1)-f_r(input)"], ["a_r1"], 100, 6, reg.names)
    with pytest.raises(ParameterError, match=r"expected line:\[k\*\]name"):
        F.parse_line("f_m(stage2")


def test_old_result_without_the_registry_analyses_as_with_it(tmp_path):
    """A default-set run, saved with and without metadata["named_frequencies_hz"] (a file of an
    earlier version): analyze gives the same diagnosis."""
    from exudyn_gearbox.analysis.command import analyze_file
    from exudyn_gearbox.outputs import OutputSpec
    from exudyn_gearbox.simulation import simulate, with_overrides

    result = simulate(with_overrides(load_run("default"), t_end=0.2), outputs=OutputSpec(("a_r1",)))
    assert METADATA_KEY in result.metadata
    new = analyze_file(result.save(tmp_path / "new.npz"), "a_r1")
    del result.metadata[METADATA_KEY]
    old = analyze_file(result.save(tmp_path / "old.npz"), "a_r1")
    assert {k: v for k, v in old.items() if k != "file"} == {k: v for k, v in new.items() if k != "file"}
    assert list(new["characteristic_frequencies_hz"])[:4] == ["f_m", "f_r1", "f_r2", "FTF 1,2"]


def test_analyze_names_both_mesh_lines_of_a_two_stage_run(tmp_path):
    """0.2 s of two_stage: the mesh force of stage 2 carries both meshes' lines (stage 1's
    through the shared middle shaft), named by mesh."""
    from exudyn_gearbox.analysis.command import analyze_file, diagnosis_lines
    from exudyn_gearbox.outputs import OutputSpec
    from exudyn_gearbox.simulation import simulate, with_overrides

    result = simulate(with_overrides(load_run("two_stage"), t_end=0.2),
                      outputs=OutputSpec(("a_r1", "mesh_force_stage2")))
    path = result.save(tmp_path / "two_stage.npz")
    data = analyze_file(path, "mesh_force_stage2")
    causes = {ln["cause"] for ln in data["lines"]}
    assert {"f_m(stage1)", "2 f_m(stage1)", "f_m(stage2)", "2 f_m(stage2)"} <= causes
    assert [sb["carrier"] for sb in data["sidebands"]] == ["f_m(stage1)", "2 f_m(stage1)", "f_m(stage2)",
                                                          "2 f_m(stage2)"]
    text = "\n".join(diagnosis_lines(data))
    assert "named frequencies: f_m(stage1) 690 Hz, f_m(stage2) 195.93 Hz, f_r(input) 30 Hz" in text
    assert F.compute_features(result, ["line:f_m(stage2)"], ["mesh_force_stage2"], 0.05)[
        "mesh_force_stage2:line:f_m(stage2)"] == pytest.approx(
        next(ln["amplitude"] for ln in data["lines"] if ln["cause"] == "f_m(stage2)"), rel=1e-9)


def test_a_sweep_spec_on_a_train_checks_line_names_against_its_registry():
    from exudyn_gearbox.sweep.spec import spec_from_dict

    def spec(feature):
        return spec_from_dict({"base": "two_stage", "set": {"solver.t_end": 0.05},
                               "axes": {"meshes.stage2.te_amplitude": [1e-5, 2e-5]},
                               "outputs": {"channels": ["a_r1"], "sample_rate": 20000.0, "transient": 0.01,
                                           "features": [feature]}})

    assert len(spec("line:2*f_m(stage1)-f_r(input)").cases) == 2
    with pytest.raises(ParameterError, match=r"unknown frequency 'f_m'; the names of this gearbox are .*f_m\(stage2\)"):
        spec("line:f_m")


def test_orders_of_a_train_reference_by_shaft(two_stage):
    from exudyn_gearbox.analysis.orders import named_orders

    _, system = two_stage
    meta = {METADATA_KEY: named_frequencies(system).as_dict()}
    middle = named_orders(meta, "angle_middle")
    assert middle["carriers"]["f_m(stage2)"] == pytest.approx(23.0, rel=1e-14)  # the middle shaft's pinion g3
    assert middle["carriers"]["f_m(stage1)"] == pytest.approx(81.0, rel=1e-14)  # its gear g2
    assert named_orders(meta, "angle_input")["carriers"]["f_m(stage1)"] == pytest.approx(23.0, rel=1e-14)
    assert named_orders(meta, "angle_nowhere") == {"carriers": {}, "candidates": {}}
