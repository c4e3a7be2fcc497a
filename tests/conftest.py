"""Shared fixtures: the default parameter set (its run setup, physics and solver settings) and
its system, built once per session; the CLI run in this process."""

import contextlib
import io
import subprocess

import matplotlib
import pytest

matplotlib.use("Agg")


@pytest.fixture(scope="session")
def default_run():
    """The default set as a run setup: its physics, solver settings and outputs."""
    from exudyn_gearbox.parameters import load_run

    return load_run("default")


@pytest.fixture(scope="session")
def default_params(default_run):
    """The physics of the default set."""
    return default_run.params


@pytest.fixture(scope="session")
def default_solver(default_run):
    """The solver settings of the default set (RK4, 1e-5 s, 2 s)."""
    return default_run.solver


@pytest.fixture(scope="session")
def default_system(default_params):
    from exudyn_gearbox.model.system import build_system

    return build_system(default_params)


@pytest.fixture(scope="session")
def run_cli():
    """``run_cli(*args)`` runs ``exudyn-gearbox args`` in this process and returns a
    :class:`subprocess.CompletedProcess` (returncode, stdout, stderr) as a subprocess would.

    In-process calls skip the interpreter start-up and the reloading of compiled code, seconds
    per call; the entry point itself runs as a subprocess in ``tests/unit/test_cli_ux.py``.
    """
    from exudyn_gearbox.cli import main

    def run(*args):
        out, err = io.StringIO(), io.StringIO()
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                code = main([str(a) for a in args])
            except SystemExit as exc:  # argparse: --help, --version, usage errors
                code = exc.code if isinstance(exc.code, int) else 1
        return subprocess.CompletedProcess(list(args), code, out.getvalue(), err.getvalue())

    return run


@pytest.fixture(scope="session")
def sweep_in_process():
    """A function ``(spec, folder) -> SweepResult``: every case of a loaded sweep spec run in this
    process (the engine's ``run_case`` and ``_record``, no cluster), written to ``folder``."""
    def run(spec, folder):
        from exudyn_gearbox.sweep import SweepResult
        from exudyn_gearbox.sweep.dataset import DatasetWriter
        from exudyn_gearbox.sweep.engine import _record, run_case

        writer = DatasetWriter(folder, spec)
        for case in spec.cases:
            _record(spec, writer, case, run_case(case.setup, spec.channels, spec.sample_rate))
        writer.close()
        return SweepResult.open(folder)

    return run
