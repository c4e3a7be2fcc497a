"""The sweep engine on dask.distributed: workers simulate, the client computes features and writes.

:func:`run_sweep` takes a validated :class:`~exudyn_gearbox.sweep.spec.SweepSpec` and an output
folder, and

1. opens the folder (:class:`~exudyn_gearbox.sweep.dataset.DatasetWriter`): a new one, or with
   ``resume`` one of the same spec hash, whose complete cases are skipped;
2. warms the numba cache: one short run (a few steps) of the first pending case in the client
   process compiles the kernels of the sweep's topology into the package's on-disk cache
   (:mod:`exudyn_gearbox._compiled`), which local workers then load instead of each compiling
   (tens of seconds each). With ``scheduler`` (a cluster that may not share this machine's
   disk) the cache folder is also shipped to every worker, present and joining, by a worker
   plugin that unpacks the files a worker lacks; numba uses them where the package is
   installed at the same path and the CPU is the same, and compiles otherwise;
3. starts a ``LocalCluster`` of ``workers`` processes (one thread each), or connects to
   ``scheduler``; submits the pending cases (at most two per worker in flight) as
   :func:`run_case` tasks, which return the stored arrays and the run's metadata, or the
   error message of a failed case;
4. for each finished case, in the client: the features (:mod:`~exudyn_gearbox.sweep.features`,
   so user-registered features work on any cluster), the waveforms into the Zarr store, then
   the journal line; ``manifest.json`` and ``features.csv`` are rewritten every few seconds
   and at the end. A kill loses only the cases in flight.
"""

from __future__ import annotations

import io
import logging
import os
import socket
import tarfile
import time
from pathlib import Path

from exudyn_gearbox.errors import GearboxError, ParameterError
from exudyn_gearbox.sweep.dataset import DatasetWriter, SweepResult
from exudyn_gearbox.sweep.features import compute_features

FLUSH_INTERVAL_S = 2.0
IN_FLIGHT_PER_WORKER = 2
WARM_STEPS = 10


def run_case(params, channels, sample_rate, backend: str = "numpy", reduce=None) -> dict:
    """Simulate one case on a worker; return its arrays, or its error (never raises).

    Returns ``{"time", "channels": {name: array}, "metadata", "wall_time_s", "worker",
    "parameter_hash"}``, or the same with ``"error"`` (one line) and no arrays. With
    ``reduce`` (a picklable ``reduce(result) -> object``, e.g. a module-level function) the
    run is reduced in the worker and ``"reduced"`` holds its value instead of the arrays and
    metadata (a 2 s run at 1e-5 s holds about 120 MB of channels); an exception in ``reduce``
    is an ``"error"`` like a failed run. ``channels`` None keeps every channel.
    """
    from exudyn_gearbox.outputs import OutputSpec
    from exudyn_gearbox.simulation import simulate
    from exudyn_gearbox.sweep.spec import parameter_hash

    start = time.perf_counter()
    out = {"worker": _worker_name(), "parameter_hash": parameter_hash(params)}
    try:
        result = simulate(params, backend=backend,
                          outputs=OutputSpec(None if channels is None else tuple(channels), sample_rate))
        if reduce is not None:
            return out | {"reduced": reduce(result), "wall_time_s": time.perf_counter() - start}
    except GearboxError as exc:
        return out | {"error": str(exc), "wall_time_s": time.perf_counter() - start}
    except Exception as exc:  # noqa: BLE001 - a case's failure is recorded, the sweep goes on
        return out | {"error": f"{type(exc).__name__}: {exc}", "wall_time_s": time.perf_counter() - start}
    return out | {"time": result.time, "channels": result.channels, "metadata": result.metadata,
                  "wall_time_s": time.perf_counter() - start}


def _worker_name() -> str:
    try:
        from distributed import get_worker

        return get_worker().address
    except (ImportError, ValueError):
        return f"{socket.gethostname()}:{os.getpid()}"


def warm_cache(spec, case=None) -> float:
    """Compile the sweep's kernels into the on-disk cache with a run of a few steps [s taken]."""
    from exudyn_gearbox.outputs import OutputSpec
    from exudyn_gearbox.simulation import simulate, with_overrides

    case = case or spec.cases[0]
    start = time.perf_counter()
    params = case.params
    short = with_overrides(params, t_end=WARM_STEPS * params.solver.dt)
    try:
        simulate(short, backend=spec.backend, outputs=OutputSpec(spec.channels, None))
    except GearboxError:
        pass  # the case itself will fail and be recorded; the kernels are compiled either way
    return time.perf_counter() - start


def pack_cache() -> bytes:
    """The package's numba cache folder (this source version's) as a gzipped tar."""
    from exudyn_gearbox._compiled import cache_root

    buf = io.BytesIO()
    with tarfile.open(fileobj=buf, mode="w:gz") as tar:
        root = cache_root()
        if root.is_dir():
            tar.add(str(root), arcname=".")
    return buf.getvalue()


def install_cache(blob: bytes) -> int:
    """Unpack :func:`pack_cache`'s tar into this machine's cache folder; files present are
    kept. Returns the number of files written."""
    from exudyn_gearbox._compiled import cache_root

    root = cache_root()
    root.mkdir(parents=True, exist_ok=True)
    written = 0
    with tarfile.open(fileobj=io.BytesIO(blob), mode="r:gz") as tar:
        for member in tar.getmembers():
            if member.isfile() and not (root / member.name).exists():
                tar.extract(member, path=str(root), filter="data")
                written += 1
    return written


def _cache_plugin(blob: bytes):
    from distributed.diagnostics.plugin import WorkerPlugin

    class ShipCache(WorkerPlugin):
        """Unpacks the client's numba cache on each worker (present and joining)."""

        name = "exudyn-gearbox-numba-cache"

        def __init__(self, data: bytes):
            self.data = data

        def setup(self, worker):
            install_cache(self.data)

    return ShipCache(blob)


def _client(workers: int | None, scheduler: str | None):
    from distributed import Client, LocalCluster

    for name in ("distributed", "tornado", "bokeh"):
        logging.getLogger(name).setLevel(logging.ERROR)
    if scheduler:
        try:
            return Client(scheduler, timeout=30), None
        except (OSError, TimeoutError) as exc:
            raise GearboxError(f"--scheduler {scheduler!r}: cannot connect: {exc}") from None
    n = workers or os.cpu_count() or 1
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None,
                           silence_logs=logging.ERROR)
    return Client(cluster), cluster


def run_sweep(spec, out, *, workers: int | None = None, scheduler: str | None = None,
              resume: bool = False, progress=None, max_cases: int | None = None) -> SweepResult:
    """Run the pending cases of ``spec`` into the folder ``out``; returns its :class:`SweepResult`.

    Parameters
    ----------
    spec : SweepSpec
        From :func:`~exudyn_gearbox.sweep.spec.load_spec`.
    out : path
        Output folder: must not exist, unless ``resume``.
    workers : int, optional
        Local worker processes (default: the machine's cores); ignored with ``scheduler``.
    scheduler : str, optional
        Address of a running Dask scheduler (``tcp://host:8786``).
    resume : bool
        Continue a sweep of the same spec in ``out`` (complete cases are skipped).
    progress : callable, optional
        ``progress(counts, elapsed_s, eta_s)`` after each finished case; counts of
        ``complete``, ``failed``, ``pending``.
    max_cases : int, optional
        Stop after this many cases have finished in this call (the rest stay pending).
    """
    if workers is not None and not (isinstance(workers, int) and workers >= 1):
        raise ParameterError(f"workers = {workers!r}: must be an integer >= 1")
    writer = DatasetWriter(out, spec, resume=resume)
    try:
        todo = writer.pending()
        if max_cases is not None:
            todo = todo[:max_cases]
        if todo:
            import dask.array  # noqa: F401 - imported before the cluster runs: the client's first
            import xarray  # noqa: F401 - store creation would otherwise stall it for seconds
            import zarr  # noqa: F401

            warm_cache(spec, todo[0])
            client, cluster = _client(workers, scheduler)
            try:
                if scheduler:
                    client.register_plugin(_cache_plugin(pack_cache()))
                n_workers = max(1, len(client.scheduler_info()["workers"]))
                _run(client, spec, writer, todo, progress, IN_FLIGHT_PER_WORKER * n_workers)
            finally:
                client.close()
                if cluster is not None:
                    cluster.close()
    finally:
        writer.close()
    return SweepResult.open(Path(out))


def _run(client, spec, writer: DatasetWriter, todo: list, progress, in_flight: int) -> None:
    from distributed import as_completed

    queue = list(reversed(todo))
    by_key: dict[str, object] = {}

    def submit():
        case = queue.pop()
        fut = client.submit(run_case, case.params, spec.channels, spec.sample_rate, spec.backend, pure=False)
        by_key[fut.key] = case
        return fut

    start = last_flush = time.perf_counter()
    finished = 0
    pool = as_completed([submit() for _ in range(min(in_flight, len(queue)))])
    for fut in pool:
        case = by_key.pop(fut.key)
        try:
            run = fut.result()
        except Exception as exc:  # noqa: BLE001 - a worker died or the task could not run
            run = {"error": f"{type(exc).__name__}: {exc}"}
        fut.release()
        if queue:
            pool.add(submit())
        _record(spec, writer, case, run)
        finished += 1
        now = time.perf_counter()
        if now - last_flush > FLUSH_INTERVAL_S:
            writer.flush()
            last_flush = now
        if progress is not None:
            counts = writer.counts()
            left = len(queue) + len(by_key)
            progress(counts, now - start, (now - start) / finished * left)


def _record(spec, writer: DatasetWriter, case, run: dict) -> None:
    """Features and files of one finished case (client side)."""
    from exudyn_gearbox.results import SimulationResult

    if "error" in run:
        writer.record_failed(case, run["error"], run)
        return
    result = SimulationResult(run["time"], run["channels"], run["metadata"])
    try:
        features = compute_features(result, spec.features, spec.channels, spec.transient)
    except Exception as exc:  # noqa: BLE001 - e.g. a user feature that raises
        writer.record_failed(case, f"features: {type(exc).__name__}: {exc}", run)
        return
    writer.record_complete(case, run, features)
