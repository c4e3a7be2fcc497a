"""simulate --channels / --sample-rate, info --channels, and the backend registry on the CLI."""

from __future__ import annotations

import json

import numpy as np
import pytest


def test_channels_and_sample_rate_written(run_cli, tmp_path):
    out = tmp_path / "r.npz"
    proc = run_cli("simulate", "--t-end", "0.01", "--quiet", "--json", "--channels", "a_r1,delta_a",
                   "--sample-rate", "20000", "--out", out)
    assert proc.returncode == 0, proc.stderr
    summary = json.loads(proc.stdout)
    with np.load(out) as data:
        assert set(data.files) == {"time", "metadata", "a_r1", "delta_a"}
        assert np.allclose(np.diff(data["time"]), 5e-5, rtol=0, atol=1e-15)
        meta = json.loads(str(data["metadata"]))
    assert meta["channels"]["delta_a"]["unit"] == "m"
    # the summary comes from every step: its resolution is that of the 1e-5 s run, not 5e-5 s
    assert summary["units"]["a_r1"] == "m/s^2" and summary["steps"] == 1000


@pytest.mark.parametrize("args, message", [
    (("--channels", "a_r11"), "nearest: a_r1"),
    (("--sample-rate", "30000"), "integer multiple"),
    (("--sample-rate", "200000"), "must not exceed"),
])
def test_bad_outputs_refused_before_running(run_cli, tmp_path, args, message):
    out = tmp_path / "r.npz"
    proc = run_cli("simulate", "--t-end", "0.01", "--quiet", *args, "--out", out)
    assert proc.returncode == 2 and message in proc.stderr and len(proc.stderr.strip().splitlines()) == 1
    assert not out.exists()


def test_info_lists_the_channel_registry(run_cli):
    proc = run_cli("info", "--channels", "--json")
    assert proc.returncode == 0
    channels = {c["name"]: c["unit"] for c in json.loads(proc.stdout)["channels"]}
    # 28 displacements + 28 velocities + 4 resonator accelerations + 8 bearing forces + 7 mesh
    # outputs (delta_a, misalignment, mesh_stiffness, mesh_force, mesh_phase, mesh_deflection,
    # mesh_contact) + 4 nominal shaft angles and speeds (angle_input, angle_output, speed_input,
    # speed_output)
    assert channels["v_theta_pin"] == "rad/s" and channels["a_r4"] == "m/s^2" and len(channels) == 79
    assert channels["angle_input"] == "rad" and channels["speed_output"] == "Hz"
    assert channels["mesh_deflection"] == "m" and channels["mesh_contact"] == "-"


def test_method_choices_come_from_the_registry(run_cli):
    from exudyn_gearbox.backends import ALL_METHODS, REGISTRY

    assert set(ALL_METHODS) == {m for info in REGISTRY.values() for m in info.methods}
    proc = run_cli("simulate", "--backend", "numpy", "--method", "generalized-alpha", "--t-end", "0.001",
                   "--quiet")
    assert proc.returncode == 2 and "--backend exudyn" in proc.stderr


def test_backend_option_tables(run_cli, tmp_path):
    """[solver.exudyn] / [solver.numpy] reach their backend; a key it does not have, or a
    table of no backend, is a one-line error naming the valid ones."""
    import inspect

    from exudyn_gearbox.backends import REGISTRY, get_backend

    for name, info in REGISTRY.items():  # the registry's options are the backends' keywords
        assert set(info.options) <= set(inspect.signature(get_backend(name).simulate).parameters), name
    good = tmp_path / "good.toml"
    good.write_text('[solver.exudyn]\nconnectors = "separate"\nspectral_radius = 0.8\n')
    proc = run_cli("simulate", "--params", good, "--backend", "exudyn", "--t-end", "0.002", "--quiet",
                   "--json", "--out", tmp_path / "r.npz")
    assert proc.returncode == 0, proc.stderr
    with np.load(tmp_path / "r.npz") as data:
        assert json.loads(str(data["metadata"]))["connectors"] == "separate"
    for text, message in (('[solver.exudyn]\nconectors = "separate"\n', "did you mean 'connectors'"),
                          ('[solver.numpi]\nengine = "numba"\n', "no backend 'numpi'")):
        bad = tmp_path / "bad.toml"
        bad.write_text(text)
        proc = run_cli("simulate", "--params", bad, "--backend", "exudyn", "--t-end", "0.002", "--quiet")
        assert proc.returncode == 2 and message in proc.stderr, proc.stderr


def test_summary_is_the_same_whatever_is_kept(run_cli, tmp_path):
    """Without --out, simulate keeps only the channels its summary reads (less memory); the
    summary is identical to that of a run that keeps every channel."""
    lean = json.loads(run_cli("simulate", "--t-end", "0.01", "--quiet", "--json").stdout)
    full = json.loads(run_cli("simulate", "--t-end", "0.01", "--quiet", "--json", "--out",
                              tmp_path / "all.npz").stdout)
    for key in ("rms", "mean", "peaks", "units", "frequency_resolution_hz"):
        assert lean[key] == full[key], key
