"""`analyze` names the sidebands of a planetary stage's mesh frequency at the planet-pass
frequency, its multiples and the carrier speed (issue 26, "Frequencies and channels"), on
synthetic signals: no planetary run is simulated yet. The metadata is the registry of Lin &
Parker's stage at sun 10 Hz (f_m 234.78 Hz, f_pp = 3 f_c = 6.5217 Hz, f_c 2.1739 Hz)."""

from __future__ import annotations

import numpy as np
import pytest

from exudyn_gearbox import analysis
from exudyn_gearbox.analysis.command import diagnosis_lines
from exudyn_gearbox.analysis.diagnose import diagnose, public
from exudyn_gearbox.cli import main
from exudyn_gearbox.frequencies import METADATA_KEY, named_frequencies, registry_of_metadata
from exudyn_gearbox.parameters import load_run
from exudyn_gearbox.results import SimulationResult

FS = 2000.0  # [Hz]: 2 f_m + 0.45 f_m = 575 Hz (the second carrier's band) below fs / 2
DURATION = 8.0  # [s]: 0.5 s transient, 7.5 s analysed -> 0.1333 Hz bins; f_planet and f_pp 3.8 bins apart


@pytest.fixture(scope="module")
def registry():
    return named_frequencies(load_run("lin_parker_1999").params)


@pytest.fixture(scope="module")
def meta(registry):
    return {METADATA_KEY: registry.as_dict()}


def _result(meta, modulation, seed=5):
    """cos(2 pi f_m t) (1 + sum m_k cos(2 pi f_k t)) + noise of 1e-4 (a line of amplitude m_k / 2
    at f_m +- f_k), as a result holding the channel ``a_x``."""
    t = np.arange(int(DURATION * FS)) / FS
    f_m = meta[METADATA_KEY]["f_m(stage)"]
    envelope = 1.0 + sum(m * np.cos(2 * np.pi * f * t) for f, m in modulation)
    x = np.cos(2 * np.pi * f_m * t) * envelope + 1e-4 * np.random.default_rng(seed).standard_normal(t.size)
    return SimulationResult(t, {"a_x": x}, meta)


def _causes(diag):
    return {ln["cause"]: ln for ln in diag["lines"]}


def test_a_planetary_registry_is_shown_part_named(registry, meta):
    """The stage's lines have part names only, so analyze names the whole gearbox by part: the
    carrier f_m(stage) (not the paper f_m), the members' speeds and the stage's lines; the held
    ring (0 Hz) names nothing."""
    fr = analysis.characteristic_frequencies(meta)
    assert fr["carriers"] == {"f_m(stage)": registry["f_m(stage)"]}
    assert list(fr["candidates"]) == ["f_r(sun)", "f_r(carrier)", "f_p(stage)", "f_pp(stage)", "f_sun(stage)",
                                      "f_planet(stage)", "f_ring(stage)"]
    assert fr["candidates"]["f_pp(stage)"] == registry["f_pp(stage)"]
    assert [e.name for e in registry_of_metadata(meta).display() if e.kind == "mesh"] == ["f_m(stage)"]


def test_planet_pass_sidebands_are_named(meta, registry):
    """(1 + 0.5 cos 2 pi f_pp t + 0.2 cos 2 pi 2 f_pp t): lines 0.25 at f_m +- f_pp, 0.1 at
    f_m +- 2 f_pp, one family of spacing f_pp. f_pp equals the ring-fault rate f_ring (both
    N f_c) and 3 f_c: those are the alternatives. Amplitudes to 2e-3 (Hann interpolation between
    bins, tests/unit/test_analysis.py); spacing to 1e-2 bin (the weighted fit of lines each
    interpolated to 2e-3 bin)."""
    f_m, f_pp = registry["f_m(stage)"], registry["f_pp(stage)"]
    d = public(diagnose(_result(meta, [(f_pp, 0.5), (2 * f_pp, 0.2)]), "a_x"))
    lines = _causes(d)
    assert lines["f_m(stage)"]["amplitude"] == pytest.approx(1.0, rel=2e-3)
    for cause, f, amp in (("f_m(stage) - f_pp(stage)", f_m - f_pp, 0.25),
                          ("f_m(stage) + f_pp(stage)", f_m + f_pp, 0.25),
                          ("f_m(stage) - 2 f_pp(stage)", f_m - 2 * f_pp, 0.1),
                          ("f_m(stage) + 2 f_pp(stage)", f_m + 2 * f_pp, 0.1)):
        assert lines[cause]["frequency_hz"] == pytest.approx(f, abs=0.5 * d["frequency_resolution_hz"])
        assert lines[cause]["amplitude"] == pytest.approx(amp, rel=2e-3)
    assert lines["f_m(stage) + f_pp(stage)"]["alternatives"] == ["f_m(stage) + f_ring(stage)",
                                                                  "f_m(stage) + 3 f_r(carrier)"]
    assert lines["f_m(stage) + 2 f_pp(stage)"]["alternatives"] == ["f_m(stage) + 2 f_ring(stage)"]
    around = {sb["carrier"]: sb for sb in d["sidebands"]}
    assert list(around) == ["f_m(stage)", "2 f_m(stage)"]
    fam, = around["f_m(stage)"]["families"]
    assert fam["cause"] == "f_pp(stage)" and fam["also_within_tolerance"] == ["f_ring(stage)"]
    assert fam["spacing_hz"] == pytest.approx(f_pp, abs=1e-2 * d["frequency_resolution_hz"])
    assert sorted(ln["n"] for ln in fam["lines"]) == [-2, -1, 1, 2] and fam["both_sides"]
    assert around["2 f_m(stage)"]["families"] == []
    text = "\n".join(diagnosis_lines(dict(d, file="synthetic", plot=None)))
    assert "sidebands around f_m(stage) (234.78 Hz" in text
    assert "= f_pp(stage): 4 lines on both sides" in text


def test_a_family_at_twice_the_planet_pass(meta, registry):
    """Lines at f_m +- 2 f_pp only: the spacing 2 f_pp is no named line itself, its harmonic match
    is ``2 x f_pp(stage)`` (the ring's equal ``2 x f_ring(stage)`` loses the tie, later in the
    registry)."""
    f_pp = registry["f_pp(stage)"]
    d = public(diagnose(_result(meta, [(2 * f_pp, 0.4)]), "a_x"))
    fam, = d["sidebands"][0]["families"]
    assert fam["cause"] == "2 x f_pp(stage)"
    assert fam["cause_hz"] == pytest.approx(2 * f_pp, rel=1e-14)
    assert "f_m(stage) + 2 f_pp(stage)" in _causes(d)


def test_carrier_speed_sidebands_are_named(meta, registry):
    """(1 + 0.4 cos 2 pi f_c t + 0.2 cos 2 pi 2 f_c t): a family of spacing f_c = f_r(carrier),
    lines f_m +- f_r(carrier), f_m +- 2 f_r(carrier) (Inalpolat & Kahraman 2009)."""
    f_c = registry["f_r(carrier)"]
    d = public(diagnose(_result(meta, [(f_c, 0.4), (2 * f_c, 0.2)]), "a_x"))
    fam, = d["sidebands"][0]["families"]
    assert fam["cause"] == "f_r(carrier)" and sorted(ln["n"] for ln in fam["lines"]) == [-2, -1, 1, 2]
    lines = _causes(d)
    for cause in ("f_m(stage) - f_r(carrier)", "f_m(stage) + f_r(carrier)", "f_m(stage) - 2 f_r(carrier)",
                  "f_m(stage) + 2 f_r(carrier)"):
        assert cause in lines


def test_a_spacing_that_is_no_named_line_stays_unnamed(meta):
    """8.3 Hz is 0.6 Hz (4.6 bins) from the nearest named line or harmonic (2 f_p = 7.69 Hz), far
    beyond the tolerances (half a bin for lines, max(0.5 bin, 0.2 %) for spacings)."""
    d = public(diagnose(_result(meta, [(8.3, 0.5)]), "a_x"))
    fam, = d["sidebands"][0]["families"]
    assert fam["cause"] is None and fam["named_lines"] == [] and fam["also_within_tolerance"] == []
    assert fam["spacing_hz"] == pytest.approx(8.3, abs=1e-2 * d["frequency_resolution_hz"])
    side = [ln for ln in d["lines"] if abs(abs(ln["frequency_hz"] - d["characteristic_frequencies_hz"]["f_m(stage)"])
                                           - 8.3) < 0.5 * d["frequency_resolution_hz"]]
    assert len(side) == 2 and all(ln["cause"] is None and ln["alternatives"] == [] for ln in side)


def test_the_names_survive_the_file_and_the_cli(meta, registry, tmp_path, capsys):
    path = _result(meta, [(registry["f_pp(stage)"], 0.5)]).save(tmp_path / "planetary.npz")
    assert main(["analyze", str(path), "--channel", "a_x"]) == 0
    out = capsys.readouterr().out
    assert "f_m(stage) + f_pp(stage) (or f_m(stage) + f_ring(stage), f_m(stage) + 3 f_r(carrier))" in out
    assert "= f_pp(stage): 2 lines on both sides" in out
