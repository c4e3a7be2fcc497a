"""A saved result is checked once, when it is loaded (``SimulationResult.load``), before
``analyze`` or anything else uses it: malformed files of the bad-input audit (issue 21) give one
``error:`` line naming the file and what is wrong, exit 2, nothing on stdout, never a traceback,
never numpy's advice to unpickle, never a limit blamed on an option the user did not give.

The files are a small hand-built result (no simulation) rewritten with plain numpy.
"""

import json

import numpy as np
import pytest

from exudyn_gearbox.cli import main
from exudyn_gearbox.errors import GearboxError
from exudyn_gearbox.outputs import nearest_names
from exudyn_gearbox.results import SimulationResult

FS = 4000.0  # [Hz]
N = 4000  # 1 s
META = {"mesh_frequency_hz": 690.0, "input_speed_hz": 30.0, "channels": {"a_r1": {"unit": "m/s^2"}}}


@pytest.fixture(scope="module")
def arrays():
    t = np.arange(N) / FS
    return {"time": t, "metadata": np.array(json.dumps(META)), "a_r1": np.sin(2 * np.pi * 690.0 * t),
            "y_r1": np.cos(2 * np.pi * 30.0 * t)}


def _nonuniform(t):
    t = t.copy()
    t[N // 2 :] += 0.1 / FS  # one step 10 % longer
    return t


def _nan_channel(a):
    return np.full(N, np.nan)


# name -> (change of the arrays, text the one error line must hold)
MALFORMED = {
    "metadata_list": ({"metadata": lambda a: np.array("[1, 2]")}, "metadata is a JSON array, not a JSON object"),
    "metadata_not_json": ({"metadata": lambda a: np.array("{nope")}, "metadata is not JSON"),
    "metadata_number_text": ({"metadata": lambda a: np.array(json.dumps(dict(META, mesh_frequency_hz="690")))},
                             "'mesh_frequency_hz' = '690': must be a finite number"),
    "constant_time": ({"time": lambda a: np.zeros(N)}, "'time' is not strictly increasing"),
    "descending_time": ({"time": lambda a: a["time"][::-1].copy()}, "'time' is not strictly increasing"),
    "nan_time": ({"time": lambda a: np.full(N, np.nan)}, "'time' holds 4000 NaN or infinite"),
    "negative_time": ({"time": lambda a: a["time"] - 1.0}, "'time' starts at -1 s"),
    "nonuniform_time": ({"time": lambda a: _nonuniform(a["time"])}, "time step is not uniform"),
    "short_channel": ({"a_r1": lambda a: a["a_r1"][:100]}, "channel 'a_r1' is an array of float64 of shape (100,)"),
    "two_d_channel": ({"a_r1": lambda a: np.stack([a["a_r1"]] * 2)}, "shape (2, 4000)"),
    "nan_channel": ({"a_r1": _nan_channel}, "NaN or infinite values in channel a_r1 (4000 of 4000 samples)"),
    "text_channel": ({"y_r1": lambda a: np.array(["x"] * N)}, "channel 'y_r1' is an array of <U1"),
    "object_channel": ({"y_r1": lambda a: np.array([None] * N, dtype=object)}, "object arrays are never loaded"),
    "no_time": ({"time": None}, "it has no 'time' array"),
}


def _write(path, arrays, change):
    out = dict(arrays)
    for key, fn in change.items():
        if fn is None:
            del out[key]
        else:
            out[key] = fn(arrays)
    np.savez(path, **out)  # allow_pickle: numpy writes the object array
    return path


def _one_line_error(capsys, argv):
    assert main(argv) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    lines = captured.err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), captured.err
    return lines[0]


@pytest.mark.parametrize("name", MALFORMED)
def test_malformed_file_refused_by_the_loader(arrays, tmp_path, name):
    change, needle = MALFORMED[name]
    path = _write(tmp_path / f"{name}.npz", arrays, change)
    with pytest.raises(GearboxError) as info:
        SimulationResult.load(path)
    assert needle in str(info.value) and str(path) in str(info.value)


@pytest.mark.parametrize("json_flag", [[], ["--json"]])
@pytest.mark.parametrize("name", ["metadata_list", "constant_time", "descending_time", "nan_time", "short_channel",
                                  "two_d_channel", "nan_channel"])
def test_analyze_on_a_malformed_file_is_one_line(arrays, tmp_path, capsys, name, json_flag):
    change, needle = MALFORMED[name]
    path = _write(tmp_path / f"{name}.npz", arrays, change)
    line = _one_line_error(capsys, ["analyze", str(path), *json_flag])
    assert needle in line
    assert "transient" not in line  # not blamed on an option the user did not give
    assert sorted(p.name for p in tmp_path.iterdir()) == [f"{name}.npz"]


def test_a_csv_renamed_npz_is_not_a_saved_result(tmp_path, capsys):
    path = tmp_path / "table.npz"
    path.write_text("time,a_r1\n0,1\n1e-5,2\n")
    line = _one_line_error(capsys, ["analyze", str(path)])
    assert "is not a saved result" in line and "not an .npz (zip) archive" in line
    assert "pickle" not in line and "unsafe" not in line


def test_a_good_file_still_loads_and_analyses(arrays, tmp_path, capsys):
    path = _write(tmp_path / "good.npz", arrays, {})
    back = SimulationResult.load(path)
    assert back.sample_rate == pytest.approx(FS) and back.unit("a_r1") == "m/s^2"
    assert main(["analyze", str(path), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["lines"][0]["frequency_hz"] == pytest.approx(690.0, abs=1.0)


def test_a_csv_that_is_not_numbers_is_refused(tmp_path):
    path = tmp_path / "bad.csv"
    path.write_text('# {}\ntime,a_r1\ns,m\n0,1\nx,2\n')
    with pytest.raises(GearboxError, match="is not a CSV written by simulate --out"):
        SimulationResult.load(path)


@pytest.mark.parametrize("typed, first", [("A_R1", "a_r1"), ("Y_R1", "y_r1"), ("a_r", "a_r1")])
def test_channel_suggestions_match_case_insensitively_first(typed, first):
    names = ["y_s1", "y_r1", "y_p1", "a_r1", "x_r1"]
    assert nearest_names(typed, names)[0] == first


def test_analyze_suggests_the_channel_of_another_case(arrays, tmp_path, capsys):
    path = _write(tmp_path / "good.npz", arrays, {})
    line = _one_line_error(capsys, ["analyze", str(path), "--channel", "A_R1"])
    assert "nearest: a_r1" in line and "case-sensitive" in line
