"""A speed profile as a sweep axis (exudyn_gearbox/sweep/spec.py, docs/sweeps.md): the axis's
values are the profile's lists, its times in [set] go with each case, and the store holds
each case's own run. Two run-ups of 0.1 s, run in this process (no cluster)."""

import json

import numpy as np
import pytest

from exudyn_gearbox.errors import ParameterError
from exudyn_gearbox.sweep import load_spec

SPEC = """
base = "default"
[set]
"solver.t_end" = 0.1
"operating.speed_profile.times" = [0.0, 0.1]
[axes]
"operating.speed_profile.speeds" = [[10.0, 30.0], [10.0, 50.0]]
[outputs]
channels = ["a_r1", "speed_input"]
sample_rate = 20000.0
transient = 0.02
features = ["rms"]
"""


def _spec(tmp_path, text=SPEC):
    path = tmp_path / "spec.toml"
    path.write_text(text)
    return load_spec(path)


@pytest.fixture(scope="module")
def profile_sweep(tmp_path_factory, sweep_in_process):
    tmp = tmp_path_factory.mktemp("profile_sweep")
    spec = _spec(tmp)
    return spec, sweep_in_process(spec, tmp / "out")


def test_cases_carry_the_profile(profile_sweep):
    spec, _ = profile_sweep
    assert spec.swept_paths == ("operating.speed_profile.speeds",)
    for case, speeds in zip(spec.cases, ([10.0, 30.0], [10.0, 50.0])):
        profile = case.params.operating.speed_profile
        assert list(profile.speeds) == speeds and list(profile.times) == [0.0, 0.1]
        # the [set] times go with the case (valid only with its speeds): its manifest entry
        # holds both, so that the case's parameters can be rebuilt
        assert case.values == {"operating.speed_profile.times": [0.0, 0.1], "operating.speed_profile.speeds": speeds}


def test_store_holds_each_profiles_run(profile_sweep):
    _, result = profile_sweep
    assert list(result.features["status"]) == ["complete", "complete"]
    speed = result.waveforms["speed_input"].values
    t = result.waveforms["time"].values
    # each case follows its own profile: the input speed 10 + (v1 - 10) t / 0.1 [Hz], the
    # nominal speed of the run (no tolerance beyond round-off: it is the profile itself)
    for row, top in zip(speed, (30.0, 50.0)):
        assert row == pytest.approx(10.0 + (top - 10.0) * t / 0.1, rel=1e-9, abs=1e-9)
    rms = list(result.features["a_r1:rms"])
    assert rms[0] != rms[1] and np.all(np.isfinite(rms))
    coord = [json.loads(str(v)) for v in result.waveforms["operating.speed_profile.speeds"].values]
    assert coord == [[10.0, 30.0], [10.0, 50.0]]  # a list value is stored as its JSON text
    assert list(result.parameters(1).params.operating.speed_profile.speeds) == [10.0, 50.0]


def test_profile_axis_refusals(tmp_path):
    no_times = SPEC.replace('"operating.speed_profile.times" = [0.0, 0.1]\n', "")
    with pytest.raises(ParameterError, match="operating.speed_profile.times"):
        _spec(tmp_path, no_times)
    unequal = SPEC.replace("[[10.0, 30.0], [10.0, 50.0]]", "[[10.0, 30.0], [10.0, 20.0, 50.0]]")
    with pytest.raises(ParameterError, match=r"case 1 \(.*operating.speed_profile"):
        _spec(tmp_path, unequal)
