"""Independent function calls on a local process pool: the report's executor.

:func:`run_sweep` (Dask) writes a dataset; the validation report needs a few dozen
heterogeneous jobs (plain runs reduced in the worker by :func:`~exudyn_gearbox.sweep.engine.
run_case`'s ``reduce`` hook, eigenvalue studies, the two-backend comparison) whose results
stay in memory. :func:`run_tasks` runs them on a ``spawn`` process pool (no Dask cluster to
start: about 3 s less on 2 cores), costliest first, one failed job recorded as
``{"error": ...}`` without stopping the others.
"""

from __future__ import annotations

import multiprocessing
import traceback
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

from exudyn_gearbox.errors import ParameterError


def guarded(fn, *args):
    """``fn(*args)``; an exception becomes ``{"error": ..., "traceback": ...}``."""
    try:
        return fn(*args)
    except Exception as exc:  # noqa: BLE001 - one failed job must not stop the others
        return {"error": f"{type(exc).__name__}: {exc}", "traceback": traceback.format_exc(limit=6)}


def run_tasks(tasks, workers: int = 1, progress=None) -> dict:
    """Run ``tasks`` (objects with ``key``, ``fn``, ``args``, ``cost`` [s]); key -> result.

    Tasks with the same key run once. ``workers`` 1 runs them in this process;
    ``progress(fraction)`` is called after each job with the finished share of the summed
    cost, in [0, 1].
    """
    if not (isinstance(workers, int) and workers >= 1):
        raise ParameterError(f"workers = {workers!r}: must be an integer >= 1")
    unique = {}
    for task in tasks:
        unique.setdefault(task.key, task)
    todo = sorted(unique.values(), key=lambda t: -t.cost)
    total = sum(t.cost for t in todo) or 1.0
    done = 0.0
    results = {}
    if workers == 1 or len(todo) <= 1:
        for task in todo:
            results[task.key] = guarded(task.fn, *task.args)
            done += task.cost
            if progress:
                progress(done / total)
        return results
    ctx = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=workers, mp_context=ctx) as pool:
        futures = {pool.submit(guarded, t.fn, *t.args): t for t in todo}
        pending = set(futures)
        try:
            while pending:
                finished, pending = wait(pending, return_when=FIRST_COMPLETED)
                for fut in finished:
                    task = futures[fut]
                    results[task.key] = fut.result()
                    done += task.cost
                    if progress:
                        progress(done / total)
        except BaseException:
            for fut in pending:
                fut.cancel()
            raise
    return results
