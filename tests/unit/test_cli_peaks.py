"""The printed peak lines of ``simulate`` (bad-input audit, issue 21): a run too short to tell
f_m from 0 Hz and 2 f_m says so instead of listing peaks such as "0 Hz +- 2.2e+03 Hz (order
100, 10 f_m)", and no value larger than its uncertainty is printed as 0."""

import pytest

from exudyn_gearbox.summary import mesh_unresolved_line, peak_line
from exudyn_gearbox.signal import round_to_uncertainty

F_M = 690.0  # [Hz], default set at 30 Hz


@pytest.mark.parametrize("value, uncertainty, text", [(26.67, 13.33, "30"), (4348.0, 2174.0, "4000"),
                                                      (6.3, 3.15, "6"), (2073.333, 3.333, "2070"), (5.0, 13.0, "0")])
def test_round_to_uncertainty_keeps_the_leading_digit(value, uncertainty, text):
    assert round_to_uncertainty(value, uncertainty) == text


def test_first_bin_peak_is_not_printed_as_zero():
    """A 0.05 s run: 26.7 Hz bins; its first bin is 26.7 +- 13.3 Hz, not "0 Hz"."""
    line = peak_line({"freq_hz": 26.67, "amplitude": 1.0, "unit": "m/s^2"}, 26.67, 30.0, F_M)
    assert line.split()[0] == "30"


def test_mesh_frequency_resolved_or_not():
    # f_m / 2.5 = 276 Hz: bins of 26.7 Hz resolve f_m, bins of 4.35 kHz (--t-end 0.0003) do not
    assert mesh_unresolved_line(26.67, F_M) is None
    assert mesh_unresolved_line(300.0, None) is None
    text = mesh_unresolved_line(4348.0, F_M)
    assert "too short to resolve f_m = 690 Hz" in text and ">= 0.00362 s" in text  # 2.5 / 690 Hz


def test_a_too_short_run_prints_no_peak_lines(run_cli):
    proc = run_cli("simulate", "--t-end", "0.0003", "--quiet")
    assert proc.returncode == 0, proc.stderr
    assert "too short to resolve f_m" in proc.stdout
    assert " Hz +- " not in proc.stdout and "largest spectral peaks" not in proc.stdout


def test_a_peak_of_a_gear_train_names_the_mesh_it_is_a_harmonic_of():
    """Two meshes (the two_stage set: 690 Hz and 195.93 Hz): 2070 Hz is 3 f_m(stage1) and
    587.8 Hz is 3 f_m(stage2); one mesh keeps today's "f_m" (bins of 0.67 Hz)."""
    meshes = {"f_m(stage1)": 690.0, "f_m(stage2)": 195.9259}
    unit = {"amplitude": 1.0, "unit": "m/s^2"}
    assert "3.000 f_m(stage1)" in peak_line({"freq_hz": 2070.0, **unit}, 0.667, 30.0, meshes)
    assert "3.00 f_m(stage2)" in peak_line({"freq_hz": 587.78, **unit}, 0.667, 30.0, meshes)
    assert peak_line({"freq_hz": 2070.0, **unit}, 0.667, 30.0, {"f_m": 690.0}) == \
        peak_line({"freq_hz": 2070.0, **unit}, 0.667, 30.0, 690.0)
