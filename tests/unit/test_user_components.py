"""``simulate --components MODULE:FUNCTION``: the command-line counterpart of
``simulate(setup, components=...)`` (issue 24, item 3; ``exudyn_gearbox/user_components.py``)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from exudyn_gearbox.cli import main
from exudyn_gearbox.results import SimulationResult

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@pytest.mark.parametrize("spec, needle", [
    ("custom_component", "expected MODULE:FUNCTION"),
    ("no_such_module_here:topology", "cannot import module 'no_such_module_here'"),
    ("custom_component:no_such_function", "has no 'no_such_function'"),
    ("custom_component:MODULE_NOTE", None),
])
def test_bad_specs_are_refused_in_one_line(spec, needle, capsys, monkeypatch):
    monkeypatch.chdir(EXAMPLES)  # the module is looked for in the current folder
    if needle is None:  # a name that is there but no function
        import custom_component

        monkeypatch.setattr(custom_component, "MODULE_NOTE", "a string", raising=False)
        needle = "is a str, not a function"
    assert main(["simulate", "--components", spec, "--t-end", "0.001", "--quiet"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"error: --components {spec!r}: ") and needle in err[0], err


@pytest.mark.slow  # compiles the module of the example's own kinds (10 s cold); the default tier keeps the refusals
def test_the_examples_topology_runs_from_the_command_line(tmp_path, monkeypatch, capsys):
    """The example's absorber and cubic spring, named on the command line: the run has their
    channels, the file records the topology, and a re-run of the file without it says so."""
    monkeypatch.chdir(EXAMPLES)
    out = tmp_path / "run.npz"
    assert main(["simulate", "--components", "custom_component:topology", "--t-end", "0.003", "--quiet",
                 "--out", str(out)]) == 0
    result = SimulationResult.load(out)
    assert result.metadata["components"] == "custom_component:topology"
    assert np.max(np.abs(result["F_cubic"])) > 0.0 and "a_abs" in result.channels
    capsys.readouterr()
    assert main(["simulate", "--params", str(out), "--t-end", "0.001", "--quiet"]) == 0
    assert "that result was made with --components custom_component:topology" in capsys.readouterr().err
