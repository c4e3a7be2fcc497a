"""The expected signatures of localized bearing faults, stated in
:data:`exudyn_gearbox.report.fault_signatures.EXPECTED` before the runs, found on simulated signals."""

from __future__ import annotations

import pytest

from exudyn_gearbox.report.fault_signatures import EXPECTED, line_frequency, run_fault_cases
from exudyn_gearbox.parameters import load_run


def test_line_grammar():
    f = {"ftf": 11.0, "bpfo": 77.0, "bpfi": 133.0, "bsf": 52.5}
    meta = {"input_speed_hz": 30.0, "output_speed_hz": 8.5, "mesh_frequency_hz": 690.0,
            "bearing_frequencies_hz": [{}, f]}
    assert line_frequency("2*bsf+ftf", 2, meta) == 116.0
    assert line_frequency("bpfi-fr", 2, meta) == 103.0
    assert line_frequency("bpfi-fr", 2, meta, "f_r2") == 124.5
    assert line_frequency("3*bpfo", 2, meta) == 231.0


@pytest.fixture(scope="module")
def fault_runs():
    # 0.7 s (0.5 s analysed): 2 Hz resolution, the FTF sidebands 11 Hz from 2 BSF resolved
    return run_fault_cases(load_run("default"), t_end=0.7)


@pytest.mark.parametrize("location", tuple(EXPECTED))
def test_expected_signature_found(fault_runs, location):
    ev = fault_runs[location]
    for line in ev["lines"]:
        assert line["detected"], (location, line)
        assert line["rise_over_healthy"] > 100.0, (location, line)   # the spall made it
    assert ev["impulses"]["relative_error"] < 0.02, ev["impulses"]
    assert ev["pass"]


def test_stiffness_dips_by_hand():
    """A k_t deficit of 10 % in a window of 0.3 mesh periods every 23 mesh periods (f_m = 690
    Hz, 1e5 samples/s): dips 1/30 s apart to the sample, deficit 0.1."""
    import numpy as np

    from exudyn_gearbox.report.fault_signatures import stiffness_dips

    fs, f_m = 1e5, 690.0
    t = np.arange(int(0.2 * fs)) / fs
    healthy = np.full(t.size, 4e8)
    cycle = np.floor(t * f_m)
    in_dip = (cycle % 23 == 5) & ((t * f_m - cycle) < 0.3)
    cracked = np.where(in_dip, 0.9 * healthy, healthy)
    dips = stiffness_dips(cracked, healthy, fs, f_m)
    assert dips["deficit"] == pytest.approx(0.1, rel=1e-12)
    assert dips["median_spacing_s"] == pytest.approx(23 / f_m, abs=1.0 / fs)


def test_crack_signature_found():
    """Pinion tooth 0, half the deepest crack at 45 deg, the default set's e_m; 1.0 s with the
    first 0.2 s dropped (at 0.6 s the start-up transient still raises the healthy run's lines
    at f_m +- 2 f_r1 above a tenth of the cracked run's)."""
    from exudyn_gearbox.report.fault_signatures import CRACK_EXPECTED, run_crack_case

    ev = run_crack_case(load_run("default"), t_end=1.0)
    assert [ln["name"] for ln in ev["lines"]] == [n.replace("f_r", "f_r1") for n in CRACK_EXPECTED["lines"]]
    for line in ev["lines"] + ev["stiffness_lines"]:
        assert line["detected"], line
    assert ev["dips"]["relative_error"] < 0.02 and ev["impulses"]["relative_error"] < 0.02
    assert 0.05 < ev["dips"]["deficit"] < 0.2   # measured 0.098: the pair's share of k_t, reduced by the crack
    assert ev["pass"]
