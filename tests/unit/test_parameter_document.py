"""The parameter document (issue 21, item 2): every result file records its complete input in
the form of a parameter file, and ``simulate --params RUN.npz`` runs it again bit for bit.

The flexible case of the issue (``--params flexible --set gear.contact_loss=true --set
bearings.1.radial_clearance=2e-5 --t-end 0.02``) compiles the beam-shaft kernels; the CLI test
here runs the default set for 0.01 s with the same overrides, and the round trip of the
parameters is tested on the flexible set itself.
"""

from __future__ import annotations

import json
import math
import random
from dataclasses import replace

import numpy as np
import pytest

from exudyn_gearbox.errors import ParameterError
from exudyn_gearbox.parameters import load_parameters, load_run, parameters_from_dict, run_from_dict
from exudyn_gearbox.parameters.document import exact_degrees, parameters_document, physics_document
from exudyn_gearbox.parameters.loading import run_from_document
from exudyn_gearbox.results import SimulationResult, source_commit
from exudyn_gearbox.simulation import with_overrides

SPALLS = {"bearings.1.defect.location": "outer", "bearings.1.defect.angle_deg": 90.0,
          "bearings.1.defect.width": 1e-3, "bearings.1.defect.depth": 5e-6, "bearings.1.defect.profile": "half_sine",
          "bearings.3.defect.location": "ball", "bearings.3.defect.angle_deg": 33.3, "bearings.3.defect.ball": 2,
          "bearings.3.defect.width": 5e-4, "bearings.3.defect.depth": 2e-6, "bearings.3.defect.profile": "ball_path"}
CRACK = {"gear.crack.member": "pinion", "gear.crack.tooth": 3, "gear.crack.depth": 1.5e-3,
         "gear.crack.angle_deg": 45.0}
GEAR_ERRORS = {"gear.backlash": 1.33e-4, "gear.errors.iso1328_grade": 6, "gear.errors.seed": 4,
               "gear.errors.runout_pinion": 2e-5, "gear.errors.runout_phase_pinion_deg": 30.1,
               "gear.errors.pitch_deviations_gear": [1e-6, -1e-6] + [0.0] * 79}
CAGE_SLIP = {"bearings.2.cage_slip": 0.015, "bearings.2.cage_slip_variation": 0.3,
             "bearings.2.cage_slip_seed": 7, "bearings.4.cage_phase_deg": 11.0}
OPTIONS = {"gear.contact_loss": True, "gear.tooth_model": "base", "solver.coupling": "none",
           "shafts.misalignment": "y", "bearings.2.resonator_direction": "x", "solver.method": "rk4-aligned",
           "solver.numpy.store_every": 1, "outputs.channels": ["a_r1", "delta_a"], "outputs.sample_rate": 2e4,
           "operating.input_torque": 8.5, "gear.pressure_angle_deg": 22.5, "gear.te_phase_deg": 17.0}
LINEAR = {"bearings.1.model": "linear", "bearings.1.linear_stiffness": 1e8, "bearings.1.linear_damping": 50.0,
          "gear.mesh_model": "constant", "gear.constant_mesh_stiffness": 3e8}
BEAM = {"shafts.input.segments.0.inner_diameter": 0.005, "shafts.input.drive_position": 0.01,
        "shafts.elements_per_segment": 2}

VARIANTS = [("default", {}), ("printed", {}), ("flexible", {}), ("default", SPALLS), ("default", CRACK),
            ("default", GEAR_ERRORS), ("default", CAGE_SLIP), ("default", OPTIONS), ("default", LINEAR),
            ("flexible", BEAM), ("flexible", {**SPALLS, **CRACK, **GEAR_ERRORS, **CAGE_SLIP})]


def _variant(name: str, overrides: dict):
    return with_overrides(load_run(name), overrides)


@pytest.mark.parametrize("name, overrides", VARIANTS,
                         ids=[f"{n}-{i}" for i, (n, _) in enumerate(VARIANTS)])
def test_document_is_the_exact_inverse_of_the_loader(name, overrides):
    setup = _variant(name, overrides)
    doc = json.loads(json.dumps(parameters_document(setup)))  # what a result file stores
    back = run_from_document(doc, "doc")
    assert back == setup  # every field of every table (dataclass equality), model options, outputs
    assert back.solver == setup.solver and back.outputs == setup.outputs
    params = setup.params
    for section in ("gear", "shafts", "operating", "options", "bearings"):
        assert getattr(back.params, section) == getattr(params, section), section
    assert (back.params.name, back.params.base, back.params.paper_case) == (params.name, params.base, params.paper_case)
    assert parameters_document(back) == doc  # and the document of that is the same document
    physics = json.loads(json.dumps(physics_document(params)))  # the physics alone, and back
    assert parameters_from_dict(physics, "doc", base=params.base) == params
    expected = {k: v for k, v in doc.items() if k != "outputs"}
    assert physics == {**expected, "solver": {k: doc["solver"][k] for k in ("coupling", "feedback_gain")}}


def test_document_is_a_parameter_file():
    """TOML keys as the loader takes them: degrees under _deg keys, bearing tables by label,
    shaft segments as tables, every model option in its table, the solver settings."""
    setup = with_overrides(load_run("flexible"), {"gear.contact_loss": True, **SPALLS})
    doc = parameters_document(setup)
    assert doc["gear"]["pressure_angle_deg"] == 20.0 and "pressure_angle" not in doc["gear"]
    assert doc["bearings"]["2"]["cage_phase_deg"] == load_parameters("flexible").toml["bearings"]["2"]["cage_phase_deg"]
    assert doc["bearings"]["1"]["defect"]["angle_deg"] == 90.0
    assert list(doc["bearings"]) == ["1", "2", "3", "4"]
    assert doc["shafts"]["input"]["segments"][0] == {"length": 0.1025, "outer_diameter": 0.02, "inner_diameter": 0.0}
    options = (doc["shafts"]["model"], doc["gear"]["mesh_geometry"], doc["gear"]["contact_loss"])
    assert options == ("beam", "consistent", True)
    assert {"coupling", "feedback_gain", "method", "dt", "t_end", "rtol", "atol"} <= set(doc["solver"])
    assert all(doc["bearings"][j]["model"] == "hertz" and "resonator_direction" in doc["bearings"][j]
               for j in doc["bearings"])
    assert doc["outputs"] == {}
    text = json.dumps(doc)
    assert "ShaftSegment(" not in text and "_label" not in text


def test_exact_degrees_converts_back_and_is_short():
    assert exact_degrees(math.radians(20.0)) == 20.0 and repr(exact_degrees(math.radians(33.3))) == "33.3"
    rng = random.Random(3)
    for _ in range(2000):
        angle = math.radians(rng.uniform(-720.0, 720.0))
        assert math.radians(exact_degrees(angle)) == angle


def test_overrides_are_recorded_and_drop_paper_case():
    setup = with_overrides(load_run("default"), {"gear.contact_loss": True}, speed_hz=40, t_end=0.5)
    again = with_overrides(setup, {"bearings.1.radial_clearance": 2e-5})
    assert again.overrides == {"gear.contact_loss": True, "operating.input_speed": 40.0, "solver.t_end": 0.5,
                               "bearings.1.radial_clearance": 2e-5}
    assert again.params.overrides == {"gear.contact_loss": True, "operating.input_speed": 40.0,
                                      "bearings.1.radial_clearance": 2e-5}  # the physics' own
    assert load_parameters("default").paper_case and not setup.params.paper_case
    # an override of the solver settings only keeps the physics, not the paper_case flag (the document's)
    solver_only = with_overrides(load_run("default"), t_end=0.5)
    assert solver_only.params == load_parameters("default") and not solver_only.params.paper_case
    assert parameters_document(solver_only)["paper_case"] is False


def test_outputs_table_in_a_parameter_file(tmp_path):
    path = tmp_path / "kept.toml"
    path.write_text('[outputs]\nchannels = ["a_r1"]\nsample_rate = 20000.0\n')
    setup = load_run(path)
    assert setup.outputs.channels == ("a_r1",) and setup.outputs.sample_rate == 2e4
    for text, message in [('channels = "a_r1"', "outputs.channels"), ("sample_rate = -1.0", "outputs.sample_rate"),
                          ("channel = []", "did you mean 'channels'")]:
        path.write_text(f"[outputs]\n{text}\n")
        with pytest.raises(ParameterError, match=message):
            load_parameters(path)  # the whole file is checked, its [outputs] table too


# --- result files ---------------------------------------------------------------------------
RUN = ("simulate", "--quiet", "--t-end", "0.01")
OVERRIDES = ("--set", "gear.contact_loss=true", "--set", "bearings.1.radial_clearance=2e-5")


@pytest.fixture(scope="module")
def first_run(tmp_path_factory):
    from exudyn_gearbox.cli import main

    path = tmp_path_factory.mktemp("rerun") / "a.npz"
    assert main([*RUN, *OVERRIDES, "--speed-hz", "35", "--out", str(path)]) == 0
    return path


def _same_run(a: SimulationResult, b: SimulationResult) -> None:
    assert list(a.channels) == list(b.channels) and np.array_equal(a.time, b.time)
    for name in a.channels:
        assert np.array_equal(a[name], b[name]), name
    assert a.metadata["parameters"] == b.metadata["parameters"]


def test_a_result_file_runs_again_bit_for_bit(first_run, run_cli, tmp_path):
    again = tmp_path / "b.npz"
    proc = run_cli("simulate", "--quiet", "--params", first_run, "--out", again)
    assert proc.returncode == 0, proc.stderr
    a, b = SimulationResult.load(first_run), SimulationResult.load(again)
    _same_run(a, b)
    meta = a.metadata
    assert meta["parameters_format"] == 1 and meta["parameters"]["gear"]["contact_loss"] is True
    assert meta["overrides"] == {"gear.contact_loss": True, "bearings.1.radial_clearance": 2e-5,
                                 "operating.input_speed": 35.0, "solver.t_end": 0.01}
    assert b.metadata["overrides"] == {}
    assert meta["versions"]["exudyn_gearbox"] and meta["git_commit"] == source_commit()
    assert source_commit() is None or (len(source_commit()) == 40 and int(source_commit(), 16) >= 0)
    # --set still applies on top of the file's parameters
    faster = tmp_path / "c.npz"
    assert run_cli("simulate", "--quiet", "--params", first_run, "--speed-hz", "40", "--out", faster).returncode == 0
    doc = SimulationResult.load(faster).metadata["parameters"]
    assert doc["operating"]["input_speed"] == 40.0
    assert {**doc, "operating": None} == {**meta["parameters"], "operating": None}


def test_channels_and_rate_are_recorded_and_repeated(run_cli, tmp_path):
    first, again, other = tmp_path / "a.csv", tmp_path / "b.csv", tmp_path / "c.npz"
    args = ("--channels", "a_r1,delta_a", "--sample-rate", "20000")
    assert run_cli(*RUN, *args, "--out", first).returncode == 0
    assert run_cli("simulate", "--quiet", "--params", first, "--out", again).returncode == 0
    a, b = SimulationResult.load(first), SimulationResult.load(again)
    assert a.metadata["parameters"]["outputs"] == {"channels": ["a_r1", "delta_a"], "sample_rate": 20000.0}
    _same_run(a, b)
    # a flag replaces its entry of the file's [outputs] table
    assert run_cli("simulate", "--quiet", "--params", first, "--sample-rate", "50000", "--out", other).returncode == 0
    c = SimulationResult.load(other)
    assert list(c.channels) == ["a_r1", "delta_a"] and c.sample_rate == pytest.approx(5e4)


def test_info_reads_a_result_file(first_run, run_cli):
    proc = run_cli("info", "--json", "--params", first_run)
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    assert set(data["overridden"]) == {"gear.contact_loss", "bearings.1.radial_clearance",
                                       "operating.input_speed", "solver.t_end"}


def test_a_result_of_another_backend_is_named(first_run, run_cli, tmp_path):
    meta = SimulationResult.load(first_run).metadata
    other = tmp_path / "exudyn_run.npz"
    np.savez(other, time=np.arange(3.0), metadata=np.array(json.dumps(dict(meta, backend="exudyn"))))
    proc = run_cli(*RUN, "--params", other)
    assert proc.returncode == 0 and "warning: --params" in proc.stderr and "--backend exudyn" in proc.stderr


def _metadata_file(path, text):
    np.savez(path, time=np.arange(3.0), metadata=np.array(text))
    return path


@pytest.mark.parametrize("make, message", [
    (lambda p: (p.write_text("time,a_r1\n0,1\n"), p)[1], "not an .npz (zip) archive"),  # a CSV renamed .npz
    (lambda p: (np.savez(p, time=np.arange(3.0)), p)[1], "no 'metadata' array"),
    (lambda p: _metadata_file(p, "[1, 2]"), "the metadata is a JSON array"),
    (lambda p: _metadata_file(p, "{not json"), "the metadata is not JSON"),
    (lambda p: _metadata_file(p, '{"parameters": {"name": "x", "bearings": []}}'), "records no complete parameter set"),
    (lambda p: _metadata_file(p, '{"parameters_format": 1, "parameters": [1]}'), "must be a table"),
    (lambda p: _metadata_file(p, json.dumps({"parameters_format": 1, "parameters": dict(
        parameters_document(load_run("default")), base="mine")})), "base = 'mine'"),
])
def test_a_file_that_is_no_result_file_is_one_error_line(make, message, run_cli, tmp_path):
    bad = make(tmp_path / "bad.npz")
    out = tmp_path / "never.npz"
    proc = run_cli(*RUN, "--params", bad, "--out", out)
    assert proc.returncode == 2 and proc.stdout == ""
    assert proc.stderr.count("\n") == 1 and proc.stderr.startswith("error: --params") and message in proc.stderr
    assert "Traceback" not in proc.stderr and not out.exists()


def test_a_bad_value_in_a_result_file_is_named(first_run, run_cli, tmp_path):
    meta = SimulationResult.load(first_run).metadata
    meta["parameters"]["gear"]["modul"] = 1.0
    bad = _metadata_file(tmp_path / "edited.npz", json.dumps(meta))
    proc = run_cli("info", "--params", bad)
    assert proc.returncode == 2 and "gear: unknown key 'modul' (did you mean 'module'?)" in proc.stderr


# --- sweeps ---------------------------------------------------------------------------------
def _spec(axes: str):
    import tomllib

    from exudyn_gearbox.sweep.spec import spec_from_dict

    raw = tomllib.loads(f'base = "default"\n[set]\n"solver.t_end" = 0.01\n[axes]\n{axes}\n'
                        '[outputs]\nchannels = ["a_r1"]\n')
    return spec_from_dict(raw, text="")


def test_parameter_hash_covers_model_options():
    from exudyn_gearbox.sweep.spec import parameter_hash

    spec = _spec('"gear.contact_loss" = [true, false, true]')
    hashes = [parameter_hash(case.setup) for case in spec.cases]
    assert hashes[0] == hashes[2] != hashes[1]
    default = load_run("default")
    slower = replace(default, outputs=replace(default.outputs, sample_rate=1e4))
    assert parameter_hash(slower) != parameter_hash(default)


def test_manifest_records_each_case_s_parameters(tmp_path):
    pytest.importorskip("zarr")
    from exudyn_gearbox.sweep import SweepResult
    from exudyn_gearbox.sweep.dataset import DatasetWriter

    spec = _spec('"gear.contact_loss" = [true, false]\n"bearings.1.radial_clearance" = [1e-5, 2e-5]')
    writer = DatasetWriter(tmp_path / "sweep", spec)
    writer.close()
    manifest = json.loads((tmp_path / "sweep" / "manifest.json").read_text())
    assert manifest["parameters"] == json.loads(json.dumps(parameters_document(spec.cases[0].base)))
    assert [c["set"] for c in manifest["cases"]] == [c.values for c in spec.cases]
    opened = SweepResult.open(tmp_path / "sweep")
    for case in spec.cases:
        assert opened.parameters(case.case_id) == case.setup
    assert run_from_dict(manifest["parameters"], "m") == spec.cases[0].base
