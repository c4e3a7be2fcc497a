"""A planet-count sweep (issue 26's done-means): the shipped ``planetary`` set with an axis
``planetary.stage.planets = [3, 4, 5]`` through the sweep machinery (exudyn_gearbox/sweep,
docs/sweeps.md). The same teeth (28 / 32 / 92) assemble for all three ((28 + 92) / N an
integer). Each case's mean mesh forces are the torque balance T_sun / (N r_b,sun), and the line
grammar names the stage's frequencies (``f_pp(stage)``, each case its own). In-process cases
(the engine's ``run_case`` and ``_record``, no cluster) and the ``sweep`` command on a local
cluster are in the slow tier (7 s and 11 s); the refusal of stage names on a gearbox without a
stage in the default tier. The default tier's planetary runs are tests/unit/test_planetary_runs.py."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from exudyn_gearbox.errors import ParameterError
from exudyn_gearbox.sweep import SweepResult, load_spec

T_END = 0.03
TRANSIENT = 0.01
RATE = 100_000.0
SPEC = f"""
base = "planetary"
[set]
"solver.t_end" = {T_END}
[axes]
"planetary.stage.planets" = [3, 4, 5]
[outputs]
channels = ["mesh_force_stage_sun1", "mesh_force_stage_ring1", "sensor_stage"]
sample_rate = {RATE}
transient = {TRANSIENT}
features = ["rms", "line:f_m(stage)", "line:f_m(stage)+f_pp(stage)"]
"""


def _torque_balance(planets: int) -> float:
    """T_sun / (N r_b,sun) [N] of the shipped set from its own numbers (120 N m on the carrier,
    ring held: T_sun = T_c z_s / (z_s + z_r); m = 2.5 mm, 20 deg, z_s = 28)."""
    t_sun = 120.0 * 28 / (28 + 92)
    r_b = 2.5e-3 * 28 * math.cos(math.radians(20.0)) / 2
    return t_sun / (planets * r_b)


@pytest.fixture(scope="module")
def planet_sweep(tmp_path_factory, sweep_in_process):
    tmp = tmp_path_factory.mktemp("planet_sweep")
    path = tmp / "spec.toml"
    path.write_text(SPEC)
    spec = load_spec(path)
    return spec, sweep_in_process(spec, tmp / "out")


@pytest.mark.slow
def test_cases_are_the_planet_counts(planet_sweep):
    spec, result = planet_sweep
    assert spec.swept_paths == ("planetary.stage.planets",)
    assert [case.params.planetary[0].planets for case in spec.cases] == [3, 4, 5]
    assert list(result.features["status"]) == ["complete"] * 3


@pytest.mark.slow
def test_mean_mesh_forces_follow_the_torque_balance(planet_sweep):
    """1 %: the issue's bound. The mean over 12 mesh periods (f_m = 644 Hz, 18.6 ms) of a
    periodic force is its static value; the runs start from the static equilibrium, and the
    first 10 ms are left out."""
    _, result = planet_sweep
    waves = result.waveforms
    time = waves["time"].values
    window = (time >= TRANSIENT - 1e-9) & (time < TRANSIENT + 12 / 644.0)
    for case_id, planets in enumerate((3, 4, 5)):
        for name in ("mesh_force_stage_sun1", "mesh_force_stage_ring1"):
            mean = float(np.mean(waves[name].values[case_id][window]))
            assert mean == pytest.approx(_torque_balance(planets), rel=0.01), (planets, name)


@pytest.mark.slow
def test_line_features_use_each_cases_planet_pass(planet_sweep):
    """f_pp(stage) = N f_c: each case's registry, so the feature reads a different frequency
    per case (21, 28, 35 Hz) while f_m(stage) = 644 Hz stays."""
    _, result = planet_sweep
    for case_id, planets in enumerate((3, 4, 5)):
        registry = json.loads(result.waveforms["metadata"].values[case_id])["named_frequencies_hz"]
        assert registry["f_pp(stage)"] == pytest.approx(7.0 * planets)
        assert registry["f_m(stage)"] == pytest.approx(644.0)
    row = result.features
    assert np.all(np.isfinite(row["sensor_stage:line:f_m(stage)+f_pp(stage)"]))


def test_stage_names_refused_on_a_gearbox_without_a_stage(tmp_path):
    path = tmp_path / "spec.toml"
    path.write_text(SPEC.replace('base = "planetary"', 'base = "two_stage"')
                    .replace('"planetary.stage.planets" = [3, 4, 5]', '"operating.input_speed" = [30.0]')
                    .replace('"mesh_force_stage_sun1", "mesh_force_stage_ring1", "sensor_stage"', '"a_r1"'))
    with pytest.raises(ParameterError, match=r"unknown frequency 'f_m\(stage\)'; the names of this gearbox are"):
        load_spec(path)


@pytest.mark.slow  # a local Dask cluster and three runs: about 11 s
def test_sweep_command_runs_the_planet_counts(tmp_path):
    path = tmp_path / "spec.toml"
    path.write_text(SPEC)
    done = subprocess.run([sys.executable, "-m", "exudyn_gearbox.cli", "sweep", str(path), "--out",
                           str(tmp_path / "out"), "--workers", "1", "--json"], capture_output=True, text=True,
                          timeout=600)
    assert done.returncode == 0, done.stderr
    summary = json.loads(done.stdout)
    assert summary["counts"] == {"complete": 3, "failed": 0, "pending": 0}
    features = SweepResult.open(tmp_path / "out").features
    assert list(features["planetary.stage.planets"]) == [3, 4, 5]


@pytest.mark.slow  # builds the 3- and 5-planet models: a few seconds
def test_a_channel_some_planet_counts_lack_is_refused_before_the_cases(tmp_path):
    """Every case stores the same channels: with a 5-planet base and planets = [3, 5], planet 5's
    mesh force is refused when the spec is loaded, naming the axis value that lacks it (it
    failed in the 3-planet case at run time before)."""
    from importlib.resources import files

    text = (files("exudyn_gearbox.parameters") / "sets" / "planetary.toml").read_text()
    assert "\nplanets = 3\n" in text
    (tmp_path / "p5.toml").write_text(text.replace("\nplanets = 3\n", "\nplanets = 5\n"))
    spec = tmp_path / "spec.toml"
    spec.write_text('base = "p5.toml"\n[set]\n"solver.t_end" = 0.02\n[axes]\n"planetary.stage.planets" = [3, 5]\n'
                    '[outputs]\nchannels = ["mesh_force_stage_sun5"]\nsample_rate = 100000.0\ntransient = 0.01\n'
                    'features = ["rms"]\n')
    with pytest.raises(ParameterError, match=r"planetary.stage.planets = 3: channel 'mesh_force_stage_sun5' does "
                                             "not exist"):
        load_spec(spec)
