"""The numpy backend: integrators, convergence order, instability, stiff sets, results, CLI."""

import json
from dataclasses import replace

import numpy as np
import pytest

from exudyn_gearbox.backends import numpy_backend
from exudyn_gearbox.errors import GearboxError, SimulationUnstable, StiffSystemError
from exudyn_gearbox.model.system import build_system
from exudyn_gearbox.parameters import load_run
from exudyn_gearbox.results import SimulationResult
from exudyn_gearbox.simulation import with_overrides


def _run(setup, **kw):
    """A run of the run setup ``setup`` on the numpy backend (its physics built, its solver settings)."""
    return numpy_backend.simulate(build_system(setup.params), setup.solver, **kw)


def test_compiled_loop_equals_plain_numpy_rk4(default_run):
    """Same RK4, same step, two codings of the right-hand side: round-off agreement (1e-9 of
    the signal's range; the observed difference is at most 2e-14)."""
    p = with_overrides(default_run, t_end=3e-4, dt=1e-5)
    fast = _run(p)
    slow = _run(p, engine="python")
    for name in ("a_r1", "y_pin", "theta_pin", "x_s3", "mesh_force"):
        scale = np.max(np.abs(slow[name]))
        assert np.max(np.abs(fast[name] - slow[name])) <= 1e-9 * scale, name


def test_zero_feedback_gain_equals_decoupled(default_run):
    p_none = with_overrides(default_run, t_end=0.01, coupling="none")
    p_zero = replace(p_none, params=replace(p_none.params, options=replace(p_none.params.options, coupling="full",
                                                                           feedback_gain=0.0)))
    a, b = _run(p_none), _run(p_zero)
    assert np.array_equal(a["a_r1"], b["a_r1"])
    assert np.array_equal(a["mesh_stiffness"], b["mesh_stiffness"])
    # the geometric Delta a is recorded in both modes
    assert np.max(np.abs(a["delta_a"])) > 0


def test_coupling_changes_the_response(default_run):
    full = _run(with_overrides(default_run, t_end=0.02))
    none = _run(with_overrides(default_run, t_end=0.02, coupling="none"))
    assert not np.array_equal(full["mesh_stiffness"], none["mesh_stiffness"])


def _convergence_errors(setup, method, dts, ref):
    errors = []
    for dt in dts:
        r = _run(with_overrides(setup, dt=dt, method=method),
                 store_every=int(round(dts[-1] / dt)) if False else 1)
        # compare at the coarsest grid's times
        stride = int(round(dts[0] / dt))
        ref_stride = int(round(dts[0] / ref["dt"]))
        x = r["y_pin"][::stride]
        y = ref["y_pin"][::ref_stride]
        n = min(len(x), len(y))
        errors.append(np.max(np.abs(x[:n] - y[:n])))
    return np.array(errors)


def test_rk4_convergence_order_plain_and_mesh_aligned(default_run):
    """Decoupled model over 10 ms (14 mesh-stiffness jumps). Against a mesh-aligned reference
    at dt/16: mesh-aligned RK4 converges at close to fourth order, plain RK4 straddling the
    jumps at about first order. Bounds: aligned order > 3, plain order < 2 (measured values
    are printed by the validation report)."""
    base = with_overrides(default_run, t_end=0.01, coupling="none")
    dts = [8e-6, 4e-6, 2e-6]
    ref_dt = 2.5e-7
    r = _run(with_overrides(base, dt=ref_dt, method="rk4-aligned"))
    ref = {"dt": ref_dt, "y_pin": r["y_pin"]}
    e_plain = _convergence_errors(base, "rk4", dts, ref)
    e_aligned = _convergence_errors(base, "rk4-aligned", dts, ref)
    order_plain = np.log2(e_plain[:-1] / e_plain[1:]).mean()
    order_aligned = np.log2(e_aligned[:-1] / e_aligned[1:]).mean()
    assert order_aligned > 3.0, (e_aligned, order_aligned)
    assert order_plain < 2.0, (e_plain, order_plain)
    assert e_aligned[-1] < e_plain[-1]


def test_instability_stops_with_message(default_run):
    p = with_overrides(default_run, t_end=0.05, dt=1e-4)
    with pytest.raises(SimulationUnstable) as info:
        _run(p, check_stability=False)
    msg = str(info.value)
    assert "unstable" in msg and "at t =" in msg and "--dt" in msg


def test_stiff_step_refused_before_running(default_run):
    p = with_overrides(default_run, t_end=0.05, dt=1e-4)
    with pytest.raises(StiffSystemError, match="too stiff for RK4"):
        _run(p)


@pytest.mark.slow  # over 4 s: run with -m slow (keeps the default run near 2 min)
def test_printed_set_refuses_rk4_and_runs_with_radau():
    printed = load_run("printed")
    with pytest.raises(StiffSystemError) as info:
        _run(with_overrides(printed, method="rk4", t_end=0.01))
    assert "radau" in str(info.value) and "1.8e+05" in str(info.value)
    r = _run(with_overrides(printed, t_end=0.003))
    assert r.metadata["solver"] == "radau"
    assert np.all(np.isfinite(r["a_r1"])) and np.max(np.abs(r["y_pin"])) > 0


def test_default_set_is_rk4_stable_at_paper_step(default_system):
    from exudyn_gearbox.model.stability import stability_check

    check = stability_check(default_system, 1e-5)
    assert check["stable"] and check["max_stable_dt"] > 1e-5


def test_result_channels_and_metadata(default_run):
    r = _run(with_overrides(default_run, t_end=0.002))
    for name in ("x_s1", "y_r4", "theta_f2", "v_y_pin", "a_r1", "delta_a", "misalignment",
                 "mesh_stiffness", "mesh_force", "F_x1", "F_y4"):
        assert len(r[name]) == len(r.time) == 201
    assert r.metadata["backend"] == "numpy" and r.metadata["dt_s"] == 1e-5
    assert r.metadata["parameters"]["gear"]["teeth_pinion"] == 23
    assert r.metadata["versions"]["numpy"]
    with pytest.raises(KeyError, match="available"):
        r["nope"]


def test_save_load_atomic_and_no_overwrite(default_run, tmp_path):
    r = _run(with_overrides(default_run, t_end=0.001))
    f = tmp_path / "run.npz"
    r.save(f)
    with np.load(f) as data:  # plain numpy
        assert json.loads(str(data["metadata"]))["backend"] == "numpy"
        assert np.array_equal(data["a_r1"], r["a_r1"])
    back = SimulationResult.load(f)
    assert np.array_equal(back["y_pin"], r["y_pin"])
    with pytest.raises(GearboxError, match="exists"):
        r.save(f)
    r.save(f, force=True)
    c = tmp_path / "run.csv"
    r.decimate(20000).save(c)
    lines = c.read_text().splitlines()
    assert lines[0].startswith("# {") and lines[1].startswith("time,") and lines[2].startswith("s,")
    assert len(lines) == 3 + len(r.decimate(20000).time)  # metadata, names, units, rows
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".tmp")]


def test_cli_simulate_json_and_output(tmp_path, run_cli):
    out = tmp_path / "r.npz"
    proc = run_cli("simulate", "--t-end", "0.05", "--json", "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    for key in ("backend", "t_end_s", "dt_s", "steps", "wall_time_s", "rms", "peaks", "output"):
        assert key in data
    assert set(data["rms"]) >= {"a_r1", "delta_a", "misalignment"}
    assert len(data["peaks"]) == 10 and {"freq_hz", "amplitude"} <= set(data["peaks"][0])
    assert data["steps"] == 5000 and data["output"] == str(out) and out.exists()
    # units beside rms / mean (SI, by channel), the amplitude unit of each peak
    assert data["units"] == {"a_r1": "m/s^2", "delta_a": "m", "misalignment": "rad",
                             "mesh_stiffness": "N/m", "mesh_force": "N"}
    assert set(data["units"]) >= set(data["rms"]) | set(data["mean"])
    assert {p["unit"] for p in data["peaks"]} == {"m/s^2"}
    # bins of 1 / (N dt): N = 3751 samples from the default transient 0.25 x 0.05 s to 0.05 s
    assert data["frequency_resolution_hz"] == pytest.approx(1 / (3751 * 1e-5), rel=1e-9)
    assert "note: this run takes" not in proc.stderr  # 0.05 s of RK4 is not a long run
    again = run_cli("simulate", "--t-end", "0.01", "--out", str(out))
    assert again.returncode == 2 and "--force" in again.stderr and "Traceback" not in again.stderr


def test_cli_stiff_and_bad_values_one_line(run_cli):
    proc = run_cli("simulate", "--params", "printed", "--method", "rk4", "--t-end", "0.01")
    assert proc.returncode == 2 and proc.stderr.startswith("error:") and "Traceback" not in proc.stderr
    proc = run_cli("simulate", "--t-end", "-1")
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
