"""The report's executor (sweep.pool.run_tasks) and the reduce hook of sweep.engine.run_case."""

from dataclasses import dataclass
from functools import partial

import numpy as np
import pytest

from exudyn_gearbox.errors import ParameterError
from exudyn_gearbox.sweep.pool import run_tasks


@dataclass(frozen=True)
class T:
    key: tuple
    fn: object
    args: tuple
    cost: float = 1.0


def _boom(x):
    raise ValueError(f"bad {x}")


def test_run_tasks_runs_each_key_once_and_records_errors():
    seen = []
    tasks = [T(("a",), pow, (2, 10), 3.0), T(("a",), pow, (3, 3)), T(("b",), _boom, (1,))]
    out = run_tasks(tasks, workers=1, progress=seen.append)
    assert out[("a",)] == 1024  # the first task of a key wins
    assert out[("b",)]["error"] == "ValueError: bad 1"
    assert seen == sorted(seen) and seen[-1] == pytest.approx(1.0)
    with pytest.raises(ParameterError, match="workers"):
        run_tasks(tasks, workers=0)


def test_run_tasks_on_two_processes():
    out = run_tasks([T(("p", n), pow, (n, 2)) for n in range(4)], workers=2)
    assert out == {("p", n): n * n for n in range(4)}


def _rms_of(channel, result):
    return float(np.sqrt(np.mean(result[channel] ** 2)))


def test_run_case_reduce_hook():
    """The reduced value equals the reduction of the returned arrays; no arrays come back;
    an exception in the reduction is the case's error."""
    from exudyn_gearbox.parameters import load_run
    from exudyn_gearbox.simulation import with_overrides
    from exudyn_gearbox.sweep.engine import run_case

    p = with_overrides(load_run("default"), t_end=2e-4)
    full = run_case(p, ("a_r1",), None)
    reduced = run_case(p, ("a_r1",), None, reduce=partial(_rms_of, "a_r1"))
    assert "channels" not in reduced and "time" not in reduced
    # same run, same arithmetic: equal to the last bit
    assert reduced["reduced"] == float(np.sqrt(np.mean(full["channels"]["a_r1"] ** 2)))
    failed = run_case(p, ("a_r1",), None, reduce=partial(_rms_of, "no_such_channel"))
    assert "error" in failed and "reduced" not in failed
