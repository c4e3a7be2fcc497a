"""The sweep engine on a local Dask cluster: stopped half-way and resumed, the dataset equals
single ``simulate`` runs bit for bit; failed cases recorded; the output folder's rules. Slow:
a SIGKILL of the running command, and a real multi-process cluster started with Dask's own
``dask scheduler`` and ``dask worker`` commands on this machine (two worker processes).

A small version of the issue's 4 speeds x 3 clearances x 2 loads sweep: 2 x 2 x 1 cases of
0.05 s (each worker start and case costs seconds on the shared 2-core machine). "Bit for
bit" is exact equality: workers run the same ``simulate`` on the same parameters, and the
client computes the features with the same function, so there is no tolerance to derive.
"""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from dataclasses import replace

import numpy as np
import pytest

from exudyn_gearbox.outputs import OutputSpec
from exudyn_gearbox.parameters.document import parameters_document
from exudyn_gearbox.parameters.output_table import OutputSettings
from exudyn_gearbox.simulation import simulate
from exudyn_gearbox.sweep import SweepResult, compute_features, load_spec

ROOT = Path(__file__).resolve().parents[2]
SPEC = """
base = "default"
combine = "product"
[set]
"solver.t_end" = 0.05
[axes]
"operating.input_speed" = [30.0, 40.0]
"bearings.1.radial_clearance" = {start = 5e-6, stop = 20e-6, num = 2}
"operating.load_torque" = [20.0]
[outputs]
channels = ["a_r1", "delta_a", "mesh_force"]
sample_rate = 20000.0
transient = 0.01
features = ["rms", "peak", "crest_factor", "kurtosis", "teeth_apart", "line:f_m", "line:2*f_m-f_r1", "line:bpfo_1"]
"""


def _cli_process(*args):
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    return subprocess.Popen([sys.executable, "-m", "exudyn_gearbox.cli", *map(str, args)], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True)


def _journal_lines(out: Path) -> int:
    path = out / "journal.jsonl"
    return path.read_text().count("\n") if path.exists() else 0


def _kill_after_first_case(spec_path, out):
    """Start the command, SIGKILL its process group (workers included) once a case is in the
    journal; returns the case ids recorded before the kill and the return code."""
    proc = _cli_process("sweep", spec_path, "--out", out, "--workers", "1")
    deadline = time.monotonic() + 300
    while _journal_lines(out) < 1 and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.1)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    before = {e["case_id"] for e in map(json.loads, (out / "journal.jsonl").read_text().splitlines())}
    return before, proc.returncode


@pytest.fixture(scope="module")
def killed_and_resumed(tmp_path_factory, run_cli):
    """The sweep stopped part-way (in the default tier: ``run_sweep(max_cases=1)``, which
    leaves the folder as a kill between cases does; the real SIGKILL is the slow test below),
    then resumed by the command with --resume."""
    from exudyn_gearbox.sweep import run_sweep

    folder = tmp_path_factory.mktemp("sweep")
    spec_path = folder / "spec.toml"
    spec_path.write_text(SPEC)
    out = folder / "out"
    spec = load_spec(spec_path)
    partial = run_sweep(spec, out, workers=1, max_cases=1)
    before = {c["case_id"] for c in partial.manifest["cases"] if c["status"] == "complete"}
    resumed = run_cli("sweep", spec_path, "--out", out, "--resume", "--workers", "1", "--json")
    return {"spec": spec, "out": out, "before": before, "resumed": resumed, "spec_path": spec_path}


@pytest.mark.slow  # over 4 s: run with -m slow (keeps the default run near 2 min)
def test_killed_sweep_resumes_to_complete(killed_and_resumed):
    r = killed_and_resumed
    assert r["before"] == {0}  # stopped part-way
    assert r["resumed"].returncode == 0, r["resumed"].stderr
    summary = json.loads(r["resumed"].stdout)
    assert summary["counts"] == {"complete": 4, "failed": 0, "pending": 0}
    result = SweepResult.open(r["out"])
    assert result.complete and [c["status"] for c in result.manifest["cases"]] == ["complete"] * 4
    assert result.manifest["spec_hash"] == r["spec"].spec_hash
    # cases complete before the kill were not run again
    lines = [json.loads(x) for x in (r["out"] / "journal.jsonl").read_text().splitlines()]
    again = [e["case_id"] for e in lines[len(r["before"]):]]
    assert not set(again) & r["before"] and sorted(set(again) | r["before"]) == list(range(4))
    assert "complete" in r["resumed"].stderr and "ETA" in r["resumed"].stderr  # progress on stderr


def test_features_and_waveforms_equal_single_runs(killed_and_resumed):
    r = killed_and_resumed
    spec, result = r["spec"], SweepResult.open(r["out"])
    table = result.features
    journal = result.journal()
    ds = result.waveforms
    assert list(ds["operating.input_speed"].values) == [30.0] * 2 + [40.0] * 2
    assert ds["a_r1"].attrs["units"] == "m/s^2" and ds["delta_a"].attrs["units"] == "m"
    every = round(1.0 / (spec.dt * spec.sample_rate))
    assert every == 5
    for case in spec.cases:
        single = simulate(case.setup, outputs=OutputSpec(spec.channels, spec.sample_rate))
        expected = compute_features(single, spec.features, spec.channels, spec.transient)
        row = table[table["case_id"] == case.case_id].iloc[0]
        assert journal[case.case_id]["features"] == expected  # bit for bit
        for column, value in expected.items():
            assert row[column] == value, column  # the CSV reads back exactly
        for path, value in case.values.items():
            assert row[path] == value
        stored = result.result(case.case_id)
        assert np.array_equal(stored.time, single.time)
        full = simulate(case.setup, outputs=OutputSpec(spec.channels, None))  # every step
        for ch in spec.channels:
            assert np.array_equal(stored[ch], full[ch][::every]), ch
            assert np.array_equal(ds[ch].sel(case=case.case_id).values, full[ch][::every])
        # the complete parameter document of the case (with the sweep's outputs), as JSON; and
        # the manifest's way to the same parameters
        kept = replace(case.setup, outputs=OutputSettings(channels=spec.channels, sample_rate=spec.sample_rate))
        assert stored.metadata["parameters"] == json.loads(json.dumps(parameters_document(kept)))
        assert result.parameters(case.case_id) == case.setup
        assert stored.unit("a_r1") == "m/s^2"


def test_output_folder_rules(killed_and_resumed, run_cli, tmp_path):
    r = killed_and_resumed
    refused = run_cli("sweep", r["spec_path"], "--out", r["out"])
    assert refused.returncode == 2 and "add --resume" in refused.stderr
    changed = tmp_path / "changed.toml"
    changed.write_text(SPEC.replace("[30.0, 40.0]", "[30.0, 45.0]"))
    refused = run_cli("sweep", changed, "--out", r["out"], "--resume")
    assert refused.returncode == 2 and "the spec differs" in refused.stderr
    bad = tmp_path / "bad.toml"
    bad.write_text(SPEC.replace("{start = 5e-6, stop = 20e-6, num = 2}", "[1e-5, -1e-6]"))
    refused = run_cli("sweep", bad, "--out", tmp_path / "new")
    assert refused.returncode == 2 and refused.stderr.startswith("error: case 1 (")
    assert "\n" not in refused.stderr.strip() and not (tmp_path / "new").exists()


@pytest.mark.slow
def test_sigkilled_sweep_resumes_to_the_same_dataset(killed_and_resumed, tmp_path, run_cli):
    """The command killed with SIGKILL while it runs (process group: client and workers), then
    resumed: complete, with features equal bit for bit to those of the sweep above."""
    out = tmp_path / "out"
    before, code = _kill_after_first_case(killed_and_resumed["spec_path"], out)
    assert code == -signal.SIGKILL and 1 <= len(before) < 4
    resumed = run_cli("sweep", killed_and_resumed["spec_path"], "--out", out, "--resume", "--workers", "1")
    assert resumed.returncode == 0, resumed.stderr
    result = SweepResult.open(out)
    assert result.complete
    reference = SweepResult.open(killed_and_resumed["out"]).journal()
    assert {k: e["features"] for k, e in result.journal().items()} == {k: e["features"] for k, e in reference.items()}


def _failing_spec():
    from exudyn_gearbox.sweep import spec_from_dict

    return spec_from_dict({
        "combine": "zip", "set": {"solver.t_end": 0.02},
        "axes": {"bearings.1.damping_inner_y": [1.8e3, 1.8e5], "operating.input_speed": [30.0, 30.0]},
        "outputs": {"channels": ["a_r1"], "sample_rate": 20000.0, "transient": 0.005,
                    "features": ["rms", "mean_test"]}})


def _check_failed_case_dataset(result):
    cases = result.manifest["cases"]
    assert [c["status"] for c in cases] == ["complete", "failed"]
    assert "1.8e+05" in cases[1]["error"] or "step" in cases[1]["error"], cases[1]["error"]
    assert cases[0]["wall_time_s"] > 0 and cases[0]["parameter_hash"] != cases[1]["parameter_hash"]
    table = result.features
    assert list(table["status"]) == ["complete", "failed"]
    assert np.isfinite(table["a_r1:mean_test"][0]) and np.isnan(table["a_r1:mean_test"][1])
    assert np.all(np.isnan(result.waveforms["a_r1"].sel(case=1).values))  # nothing stored


def test_failed_case_is_recorded(tmp_path):
    """The printed bearing damping (1.8e5 N s/m) cannot run at dt = 1e-5 s: run_case returns
    the stability check's message instead of raising, and the client records the case as
    failed while the other completes; a user feature registered in this (client) process is
    computed. (The same through a cluster: the slow test below.)"""
    from exudyn_gearbox.sweep import register_feature
    from exudyn_gearbox.sweep.dataset import DatasetWriter
    from exudyn_gearbox.sweep.engine import _record, run_case
    from exudyn_gearbox.sweep.features import FEATURES

    register_feature("mean_test", lambda x, ctx: float(np.mean(x)))
    try:
        spec = _failing_spec()
        writer = DatasetWriter(tmp_path / "out", spec)
        for case in spec.cases:
            _record(spec, writer, case, run_case(case.setup, spec.channels, spec.sample_rate))
        writer.close()
    finally:
        del FEATURES["mean_test"]
    _check_failed_case_dataset(SweepResult.open(tmp_path / "out"))


@pytest.mark.slow
def test_failed_case_on_a_local_cluster(tmp_path):
    from exudyn_gearbox.sweep import register_feature, run_sweep
    from exudyn_gearbox.sweep.features import FEATURES

    register_feature("mean_test", lambda x, ctx: float(np.mean(x)))
    try:
        seen = []
        result = run_sweep(_failing_spec(), tmp_path / "out", workers=1, progress=lambda *a: seen.append(a))
    finally:
        del FEATURES["mean_test"]
    _check_failed_case_dataset(result)
    assert result.manifest["cases"][0]["worker"].startswith("tcp://")
    assert seen[-1][0] == {"complete": 1, "failed": 1, "pending": 0}


DASK = Path(sys.executable).parent / "dask"


@pytest.fixture
def dask_cluster(tmp_path):
    """``dask scheduler`` and ``dask worker --nworkers 2``; yields the scheduler address."""
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    info = tmp_path / "scheduler.json"
    procs = [subprocess.Popen([str(DASK), "scheduler", "--scheduler-file", str(info), "--port", "0",
                               "--no-dashboard"], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        deadline = time.monotonic() + 60
        while not info.exists() and time.monotonic() < deadline:
            time.sleep(0.2)
        time.sleep(0.5)  # the file is written before it is complete on some versions
        address = json.loads(info.read_text())["address"]
        procs.append(subprocess.Popen([str(DASK), "worker", address, "--nworkers", "2", "--nthreads", "1",
                                       "--no-dashboard"], env=env, stdout=subprocess.DEVNULL,
                                      stderr=subprocess.DEVNULL))
        from distributed import Client

        with Client(address, timeout=60) as client:
            client.wait_for_workers(2, timeout=120)
        yield address
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in procs:
            try:
                p.wait(timeout=30)
            except subprocess.TimeoutExpired:
                p.kill()


@pytest.mark.slow
def test_sweep_on_dask_scheduler_and_workers(dask_cluster, killed_and_resumed, run_cli, tmp_path):
    out = tmp_path / "out"
    done = run_cli("sweep", killed_and_resumed["spec_path"], "--out", out, "--scheduler", dask_cluster, "--json")
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["counts"] == {"complete": 4, "failed": 0, "pending": 0}
    result = SweepResult.open(out)
    workers = {c["worker"] for c in result.manifest["cases"]}
    assert len(workers) == 2, workers  # both worker processes ran cases
    reference = SweepResult.open(killed_and_resumed["out"])
    assert {k: e["features"] for k, e in result.journal().items()} == \
        {k: e["features"] for k, e in reference.journal().items()}
    ds, ref = result.waveforms, reference.waveforms
    assert all(bool((ds[ch] == ref[ch]).all()) for ch in ("a_r1", "delta_a", "mesh_force"))


def test_feature_map_example_reads_the_dataset_without_the_package(killed_and_resumed, tmp_path):
    """examples/sweep_feature_map.py: xarray and pandas only; one panel per value of the third
    axis (one load here) and the waveform of a case."""
    import runpy

    script = ROOT / "examples" / "sweep_feature_map.py"
    assert "exudyn_gearbox" not in "".join(
        line for line in script.read_text().splitlines() if line.startswith(("import", "from")))
    module = runpy.run_path(str(script))
    png = tmp_path / "map.png"
    summary = module["main"]([str(killed_and_resumed["out"]), "--feature", "a_r1:line:f_m", "--out", str(png)])
    assert summary == {"figure": png, "panels": 1, "cases": 4}
    assert png.stat().st_size > 20_000
