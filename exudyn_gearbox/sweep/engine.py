"""The sweep engine on dask.distributed: workers simulate, the client computes features and writes.

:func:`run_sweep` takes a validated :class:`~exudyn_gearbox.sweep.spec.SweepSpec` and an output
folder, and

0. with ``scheduler``, connects to it first (:func:`connect_scheduler`: address format, a
   bounded TCP connection and Dask identity call), so that a sweep that cannot start touches
   no folder;
1. opens the folder (:class:`~exudyn_gearbox.sweep.dataset.DatasetWriter`, which locks it): a
   new one, or with ``resume`` one of the same spec hash, whose complete cases are skipped
   (removed again if the sweep fails before its first case is recorded);
2. warms the numba cache: one short run (a few steps) of the first pending case in the client
   process compiles the kernels of the sweep's topology into the package's on-disk cache
   (:mod:`exudyn_gearbox._compiled`), which local workers then load instead of each compiling
   (tens of seconds each). With ``scheduler`` (a cluster that may not share this machine's
   disk) the cache folder is also shipped to every worker, present and joining, by a worker
   plugin that unpacks the files a worker lacks; numba uses them where the package is
   installed at the same path and the CPU is the same, and compiles otherwise;
3. starts a ``LocalCluster`` of ``workers`` processes (one thread each), or uses the
   ``scheduler``'s client; submits the pending cases (at most two per worker in flight) as
   :func:`run_case` tasks, which return the stored arrays and the run's metadata, or the
   error message of a failed case;
4. for each finished case, in the client: the features (:mod:`~exudyn_gearbox.sweep.features`,
   so user-registered features work on any cluster), the waveforms into the Zarr store, then
   the journal line (a run's error with the spec keys in place of the ``simulate`` options
   it advises: :func:`~exudyn_gearbox.sweep.spec.spec_advice`); ``manifest.json`` and
   ``features.csv`` are rewritten every few seconds and at the end. A kill loses only the
   cases in flight.
"""

from __future__ import annotations

import hashlib
import io
import logging
import os
import re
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
#: [s] bound of each step of connecting to a ``--scheduler`` (TCP, Dask's identity call, client).
SCHEDULER_TIMEOUT_S = 10.0
SCHEDULER_PROTOCOLS = ("tcp", "tls", "ws", "wss", "ucx")
_ADDRESS = re.compile(r"^(?:(" + "|".join(SCHEDULER_PROTOCOLS) + r")://)?"
                      r"(\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9](?:[A-Za-z0-9.-]*[A-Za-z0-9])?):(\d{1,5})$")


def run_case(setup, channels, sample_rate, backend: str = "numpy", reduce=None) -> dict:
    """Simulate one case (a :class:`~exudyn_gearbox.parameters.run_setup.RunSetup`) on a worker;
    return its arrays, or its error (never raises). A worker builds the system of a case's
    physics once for consecutive cases with the same physics
    (:func:`~exudyn_gearbox.simulation.system_for`): a sweep over solver keys builds it once.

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
    out = {"worker": _worker_name(), "parameter_hash": parameter_hash(setup)}
    try:
        result = simulate(setup, backend=backend,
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
    setup = case.setup
    short = with_overrides(setup, t_end=WARM_STEPS * setup.solver.dt)
    try:
        simulate(short, backend=spec.backend, outputs=OutputSpec(spec.channels, None))
    except GearboxError:
        pass  # the case itself will fail and be recorded; the kernels are compiled either way
    return time.perf_counter() - start


def pack_cache() -> tuple[bytes, dict[str, str]]:
    """The compiled code this process uses (:func:`~exudyn_gearbox._compiled.used_cache_files`:
    after :func:`warm_cache`, every kernel of the sweep) as a gzipped tar, and the SHA-256 of
    each file in it (path relative to the cache folder -> hex digest), computed here while
    packing. Entries of other versions or of functions whose source moved stay behind.

    Each folder is checked first (:func:`~exudyn_gearbox.cache_folders.check_trusted`): a cache
    that others could have written is refused, not shipped."""
    from exudyn_gearbox._compiled import cache_root, used_cache_files
    from exudyn_gearbox.cache_folders import check_trusted

    buf = io.BytesIO()
    digests: dict[str, str] = {}
    root = cache_root()
    checked: set = set()
    with tarfile.open(fileobj=buf, mode="w:gz") as tar:
        for path in used_cache_files():
            if not path.is_file() or path.is_symlink() or not path.is_relative_to(root):
                continue
            folders = [root]
            for part in path.relative_to(root).parts[:-1]:
                folders.append(folders[-1] / part)
            for folder in folders:
                if folder not in checked:
                    check_trusted(folder, entries=True)  # the folder and what is in it, as the locator does
                    checked.add(folder)
            data = path.read_bytes()
            name = path.relative_to(root).as_posix()
            digests[name] = hashlib.sha256(data).hexdigest()
            info = tarfile.TarInfo(name)
            info.size, info.mode = len(data), 0o600
            tar.addfile(info, io.BytesIO(data))
    return buf.getvalue(), digests


def install_cache(blob: bytes, digests: dict[str, str]) -> int:
    """Unpack the files of :func:`pack_cache`'s tar whose SHA-256 equals the digest the client
    sent for that path into this machine's cache folder (mode 0700). A member with no digest,
    or another digest, is not unpacked; files present are kept. Returns the number written."""
    from exudyn_gearbox._compiled import cache_root
    from exudyn_gearbox.cache_folders import private_folder
    from exudyn_gearbox.files import write_private_file

    root = private_folder(cache_root())
    written = 0
    with tarfile.open(fileobj=io.BytesIO(blob), mode="r:gz") as tar:
        for member in tar.getmembers():
            expected = digests.get(member.name)
            target = root / member.name
            if (expected is None or not member.isfile() or target.exists()
                    or not target.resolve().is_relative_to(root.resolve())):
                continue
            data = tar.extractfile(member).read()
            if hashlib.sha256(data).hexdigest() != expected:
                continue
            private_folder(target.parent)
            write_private_file(target, data)
            written += 1
    return written


def _cache_plugin(blob: bytes, digests: dict[str, str]):
    from distributed.diagnostics.plugin import WorkerPlugin

    class ShipCache(WorkerPlugin):
        """Unpacks the client's numba cache on each worker (present and joining)."""

        name = "exudyn-gearbox-numba-cache"

        def __init__(self, data: bytes, digests: dict[str, str]):
            self.data = data
            self.digests = digests

        def setup(self, worker):
            install_cache(self.data, self.digests)

    return ShipCache(blob, digests)


def _quiet_dask_logs() -> None:
    for name in ("distributed", "tornado", "bokeh"):
        logging.getLogger(name).setLevel(logging.ERROR)


def _local_client(workers: int | None):
    """A ``LocalCluster`` of ``workers`` processes (default: the cores), one thread each, and its client."""
    from distributed import Client, LocalCluster

    _quiet_dask_logs()
    n = workers or os.cpu_count() or 1
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None,
                           silence_logs=logging.ERROR)
    return Client(cluster), cluster


def check_scheduler_address(address) -> tuple[str, str, int]:
    """``(protocol, host, port)`` of a Dask scheduler address, ``[PROTOCOL://]HOST:PORT`` with
    PROTOCOL one of :data:`SCHEDULER_PROTOCOLS` (default tcp) and PORT in [1, 65535]; checked
    before anything else, one-line :class:`GearboxError` naming ``--scheduler`` otherwise."""
    match = _ADDRESS.match(address) if isinstance(address, str) else None
    port = int(match.group(3)) if match else 0
    if not 1 <= port <= 65535:
        raise GearboxError(f"--scheduler {address!r}: not a scheduler address; give [PROTOCOL://]HOST:PORT with "
                           f"PORT in [1, 65535] and PROTOCOL {', '.join(SCHEDULER_PROTOCOLS)} "
                           "(e.g. tcp://127.0.0.1:8786)")
    return match.group(1) or "tcp", match.group(2).strip("[]"), port


def connect_scheduler(address: str, timeout: float = SCHEDULER_TIMEOUT_S):
    """A ``distributed.Client`` of the running scheduler at ``address``, or a one-line
    :class:`GearboxError` naming ``--scheduler``, within about ``timeout`` [s] per step: the
    address format (:func:`check_scheduler_address`), a TCP connection (nothing listening is
    said at once), Dask's ``identity`` call answered by a scheduler (a server that answers
    something else, or nothing, is refused: Dask's own connect can hang on a plain HTTP server
    or try to allocate exabytes for a garbage reply), then the client."""
    protocol, host, port = check_scheduler_address(address)
    if protocol != "ucx":
        try:
            socket.create_connection((host, port), timeout=timeout).close()
        except OSError as exc:
            raise GearboxError(f"--scheduler {address!r}: cannot connect to {host}:{port} "
                               f"({exc.strerror or exc}): is a Dask scheduler running there?") from None
    _quiet_dask_logs()
    try:
        reply = _identity(address, timeout)
    except TimeoutError:
        raise GearboxError(f"--scheduler {address!r}: {host}:{port} accepts connections but gives no Dask answer "
                           f"within {timeout:g} s: not a Dask scheduler? check the address and port") from None
    except Exception as exc:  # noqa: BLE001 - a garbage reply raises anything (ValueError, MemoryError, ...)
        raise GearboxError(f"--scheduler {address!r}: {host}:{port} answers, but not as a Dask scheduler "
                           f"({type(exc).__name__}); check the address and port") from None
    if not (isinstance(reply, dict) and reply.get("type") == "Scheduler"):
        kind = reply.get("type") if isinstance(reply, dict) else type(reply).__name__
        raise GearboxError(f"--scheduler {address!r}: {host}:{port} answers as {kind!r}, not as a Dask "
                           "scheduler; give the scheduler's address (dask scheduler prints it)")
    from distributed import Client

    try:
        return Client(address, timeout=timeout)
    except Exception as exc:  # noqa: BLE001 - one line, whatever the client's failure
        raise GearboxError(f"--scheduler {address!r}: cannot connect: {type(exc).__name__}: {exc}") from None


def _identity(address: str, timeout: float):
    """Dask's ``identity`` reply of the server at ``address`` (one comm, bounded by ``timeout``
    [s] as a whole; run in a thread of its own, so that it works under a running event loop)."""
    import asyncio
    from concurrent.futures import ThreadPoolExecutor

    async def call():
        from distributed.comm import connect

        comm = await connect(address, timeout=timeout)
        try:
            await comm.write({"op": "identity", "reply": True})
            return await comm.read()
        finally:
            comm.abort()

    pool = ThreadPoolExecutor(1)
    try:
        return pool.submit(lambda: asyncio.run(asyncio.wait_for(call(), timeout))).result(timeout + 5.0)
    finally:
        pool.shutdown(wait=False)


def run_sweep(spec, out, *, workers: int | None = None, scheduler: str | None = None,
              resume: bool = False, progress=None, max_cases: int | None = None, warn=None) -> SweepResult:
    """Run the pending cases of ``spec`` into the folder ``out``; returns its :class:`SweepResult`.

    Parameters
    ----------
    spec : SweepSpec
        From :func:`~exudyn_gearbox.sweep.spec.load_spec`.
    out : path
        Output folder: must not exist, unless ``resume``; refused while another sweep has it
        open (:class:`~exudyn_gearbox.sweep.dataset.DatasetWriter`).
    workers : int, optional
        Local worker processes (default: the machine's cores); ignored with ``scheduler``.
    scheduler : str, optional
        Address of a running Dask scheduler (``tcp://host:8786``), connected to
        (:func:`connect_scheduler`) before ``out`` is touched.
    resume : bool
        Continue a sweep of the same spec in ``out`` (complete cases are skipped).
    progress : callable, optional
        ``progress(counts, elapsed_s, eta_s)`` after each finished case; counts of
        ``complete``, ``failed``, ``pending``.
    max_cases : int, optional
        Stop after this many cases have finished in this call (the rest stay pending).
    warn : callable, optional
        ``warn(text)`` for what ``resume`` repairs (a corrupt journal line, waveforms missing
        from the store); default :func:`warnings.warn`.

    A new ``out`` that this call created is removed again when the sweep fails or is
    interrupted before its first case is recorded: a failed start leaves nothing behind.
    """
    if workers is not None and not (isinstance(workers, int) and workers >= 1):
        raise ParameterError(f"workers = {workers!r}: must be an integer >= 1")
    client = connect_scheduler(scheduler) if scheduler else None
    cluster = None
    try:
        writer = DatasetWriter(out, spec, resume=resume, warn=warn)
        try:
            todo = writer.pending()
            if max_cases is not None:
                todo = todo[:max_cases]
            if todo:
                import dask.array  # noqa: F401 - imported before the cluster runs: the client's first
                import xarray  # noqa: F401 - store creation would otherwise stall it for seconds
                import zarr  # noqa: F401

                warm_cache(spec, todo[0])
                if scheduler:
                    client.register_plugin(_cache_plugin(*pack_cache()))
                else:
                    client, cluster = _local_client(workers)
                n_workers = max(1, len(client.scheduler_info()["workers"]))
                _run(client, spec, writer, todo, progress, IN_FLIGHT_PER_WORKER * n_workers)
        except BaseException:
            writer.close(failed=True)
            raise
        writer.close()
    finally:
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
    return SweepResult.open(Path(out))


def _run(client, spec, writer: DatasetWriter, todo: list, progress, in_flight: int) -> None:
    from distributed import as_completed

    queue = list(reversed(todo))
    by_key: dict[str, object] = {}

    def submit():
        case = queue.pop()
        fut = client.submit(run_case, case.setup, spec.channels, spec.sample_rate, spec.backend, pure=False)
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
    """Features and files of one finished case (client side). A run's error advises the
    simulate options (``--method``, ``--dt``): recorded with the spec keys instead."""
    from exudyn_gearbox.results import SimulationResult
    from exudyn_gearbox.sweep.spec import spec_advice

    if "error" in run:
        writer.record_failed(case, spec_advice(run["error"]), run)
        return
    result = SimulationResult(run["time"], run["channels"], run["metadata"])
    try:
        features = compute_features(result, spec.features, spec.channels, spec.transient)
    except Exception as exc:  # noqa: BLE001 - e.g. a user feature that raises
        writer.record_failed(case, f"features: {type(exc).__name__}: {exc}", run)
        return
    writer.record_complete(case, run, features)
