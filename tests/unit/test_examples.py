"""Examples are run by tests, with short end times."""

import runpy
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def _run(script, *args):
    old = sys.argv
    sys.argv = [str(script), *args]
    try:
        return runpy.run_path(str(script), run_name="__main__")
    finally:
        sys.argv = old


def test_paper_case_spectrum_example(tmp_path):
    _run(EXAMPLES / "paper_case_spectrum.py", "--t-end", "0.1", "--out", str(tmp_path))
    png = tmp_path / "paper_case_spectrum.png"
    assert png.exists() and png.stat().st_size > 20_000


def test_speed_sweep_example():
    """Runs on a process pool; the mesh frequency of each row is 23 times its input speed."""
    import importlib

    sys.path.insert(0, str(EXAMPLES))  # the workers find run_one by its module name
    try:
        module = importlib.import_module("speed_sweep")
        rows = module.main(["--speeds", "30", "45", "--t-end", "0.1", "--jobs", "2"])
    finally:
        sys.path.remove(str(EXAMPLES))
    assert [r["speed_hz"] for r in rows] == [30.0, 45.0]
    assert [r["f_m_hz"] for r in rows] == [690.0, 1035.0]
    assert all(r["a_r1_at_f_m"] > 0 and r["delta_a_rms"] > 0 for r in rows)


@pytest.mark.slow  # compiles the module of the example's own kinds (10 s cold); the default tier keeps the refusals
def test_custom_component_example():
    """A linear absorber and a cubic force term added as components: they appear in the DOF
    map, the force terms and the channels; the generated kernel equals the term's plain-numpy
    reference to round-off."""
    import importlib

    import numpy as np

    sys.path.insert(0, str(EXAMPLES))  # the generated kernel imports the term from its module
    try:
        module = importlib.import_module("custom_component")
        summary = module.main(["--t-end", "0.01"])
        from exudyn_gearbox.model.equations import acceleration, acceleration_reference
        from exudyn_gearbox.model.system import build_system
        from exudyn_gearbox.parameters import load_parameters

        system = build_system(load_parameters("default"), components=module.topology)
    finally:
        sys.path.remove(str(EXAMPLES))
    assert summary["n_dof"] == 29 and summary["terms"][-1] == "cubic_support"
    assert summary["unit_a_abs"] == "m/s^2" and summary["rms_a_abs"] > 0 and summary["max_F_cubic"] > 0
    rng = np.random.default_rng(5)
    q = rng.normal(scale=2e-6, size=system.n_dof)
    v = rng.normal(scale=1e-3, size=system.n_dof)
    a_c, a_r = acceleration(system, 0.003, q, v), acceleration_reference(system, 0.003, q, v)
    assert np.max(np.abs(a_c - a_r)) <= 1e-9 * np.max(np.abs(a_r))


@pytest.mark.slow
def test_planetary_stage_example(tmp_path, capsys):
    """The planetary example prints the torque balance and Parker's rule and draws its figure
    (a 0.25 s run: about 4 s)."""
    with pytest.raises(SystemExit) as done:  # the script ends with raise SystemExit(main())
        _run(EXAMPLES / "planetary_stage.py", "--t-end", "0.25", "--out", str(tmp_path))
    assert done.value.code == 0
    out = capsys.readouterr().out
    assert "torque balance T_sun / (N r_b,sun) = 283.8 N" in out and "l = 3: torque" in out
    png = tmp_path / "planetary_stage.png"
    assert png.exists() and png.stat().st_size > 50_000
