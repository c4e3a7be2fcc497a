"""Sweep engine benchmark: per-case overhead against bare ``simulate``, throughput against workers.

    python validation/benchmark_sweep.py [--cases 12] [--t-end 1.0] [--workers 1 2] [--out validation]

Cases: the default set at ``--cases`` input speeds from 30 to 60 Hz, ``--t-end`` s each, the
channels a_r1, delta_a, misalignment, mesh_force at 20 kHz, features rms, kurtosis, line:f_m.

* bare: each case's ``simulate`` call in this process (kernels already compiled), wall time
  per call;
* sweep, N workers: ``run_sweep`` on a LocalCluster of N processes. Steady-state time per
  case = (time of the last completion - time of the (2N+1)-th) / (cases - 2N - 1): it leaves
  out the cluster start, each worker's first case (loading the compiled kernels, about 1 s)
  and the first 2N completions (the cases in flight while the client creates the store
  arrive in a burst), which are reported separately (``startup_s``: from the call to the
  first completion). Overhead =
  steady time per case x N / bare time per case - 1 (N workers share the machine's cores;
  with N = 1 this is the engine's own cost: pickling, transfer, features, Zarr and journal
  writes on the client, which overlap the next case's run). ``engine_overhead`` compares
  the same steady time with the median wall time of the ``simulate`` calls on the workers
  themselves (``manifest.json``), measured at the same moment under the same machine load:
  steady x N / worker median - 1, the median over the cases after each worker's first.
  On a machine shared with other jobs this is the figure that isolates the engine; the bare
  comparison also carries the load difference between the runs.
  The load average (``os.getloadavg``) before and after each sweep is recorded.

* client cost: the client's work per finished case (features, Zarr chunk, journal line:
  ``engine._record``) timed in this process on ``run_case`` results, and the worker's cost
  beyond ``simulate`` (``run_case`` - its ``simulate``): what the engine adds to each case
  whatever the machine's load (the client's share overlaps the next case's run).

Writes ``benchmark_sweep_results.json`` and ``benchmark_sweep.png`` into ``--out``. A
benchmark, not a test: the machine is shared, so compare ratios measured in one run.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import tempfile
import time
from pathlib import Path


def _spec(n_cases: int, t_end: float):
    from exudyn_gearbox.sweep import spec_from_dict

    speeds = [30.0 + 30.0 * i / max(1, n_cases - 1) for i in range(n_cases)]
    return spec_from_dict({
        "set": {"solver.t_end": t_end},
        "axes": {"operating.input_speed": speeds},
        "outputs": {"channels": ["a_r1", "delta_a", "misalignment", "mesh_force"], "sample_rate": 20000.0,
                    "transient": min(0.1, t_end / 4), "features": ["rms", "kurtosis", "line:f_m"]}})


def bare_times(spec) -> list[float]:
    """Wall time [s] of each case's simulate call in this process."""
    from exudyn_gearbox.outputs import OutputSpec
    from exudyn_gearbox.simulation import simulate

    simulate(spec.cases[0].setup, outputs=OutputSpec(spec.channels, spec.sample_rate))  # compile / load
    out = []
    for case in spec.cases:
        start = time.perf_counter()
        simulate(case.setup, outputs=OutputSpec(spec.channels, spec.sample_rate))
        out.append(time.perf_counter() - start)
    return out


def client_cost(spec, n: int = 4) -> dict:
    """Median client time per case (features + store + journal) and worker time beyond simulate [s]."""
    from exudyn_gearbox.sweep.dataset import DatasetWriter
    from exudyn_gearbox.sweep.engine import _record, run_case

    folder = Path(tempfile.mkdtemp(prefix="sweep-bench-"))
    record, extra = [], []
    try:
        writer = DatasetWriter(folder / "out", spec)
        for case in spec.cases[:n]:
            start = time.perf_counter()
            run = run_case(case.setup, spec.channels, spec.sample_rate, spec.backend)
            extra.append(time.perf_counter() - start - run["wall_time_s"])
            start = time.perf_counter()
            _record(spec, writer, case, run)
            record.append(time.perf_counter() - start)
        writer.close()
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    return {"client_record_s": record, "client_record_median_s": statistics.median(record[1:]),
            "worker_beyond_simulate_s": extra, "worker_beyond_simulate_median_s": statistics.median(extra)}


def sweep_times(spec, workers: int) -> dict:
    """Start-up, steady time per case and total of one sweep on ``workers`` local processes."""
    from exudyn_gearbox.sweep import run_sweep

    stamps = []
    folder = Path(tempfile.mkdtemp(prefix="sweep-bench-"))
    try:
        load_before = os.getloadavg()[0]
        start = time.perf_counter()
        result = run_sweep(spec, folder / "out", workers=workers,
                           progress=lambda counts, *_: stamps.append(time.perf_counter()))
        total = time.perf_counter() - start
        assert result.complete, result.counts
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    skip = 2 * workers
    if len(stamps) < skip + 3:
        raise SystemExit(f"--cases: give at least {skip + 3} cases for {workers} workers")
    steady = (stamps[-1] - stamps[skip]) / (len(stamps) - 1 - skip)
    firsts = {}
    for c in result.manifest["cases"]:
        firsts.setdefault(c["worker"], c["case_id"])
    walls = [c["wall_time_s"] for c in result.manifest["cases"] if c["case_id"] not in firsts.values()]
    return {"workers": workers, "total_s": total, "startup_s": stamps[0] - start,
            "steady_per_case_s": steady, "throughput_cases_per_s": 1.0 / steady,
            "completion_times_s": [t - start for t in stamps], "worker_walls_s": walls,
            "worker_wall_median_s": statistics.median(walls),
            "engine_overhead": steady * workers / statistics.median(walls) - 1.0,
            "load_average_before_after": [load_before, os.getloadavg()[0]]}


def plot(results: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    runs = results["sweeps"]
    n = [r["workers"] for r in runs]
    thr = [r["throughput_cases_per_s"] for r in runs]
    ideal = [thr[0] * k / n[0] for k in n]
    fig, ax = plt.subplots(1, 2, figsize=(9, 3.4))
    ax[0].plot(n, thr, "o-", label="sweep (steady state)")
    ax[0].plot(n, ideal, "k--", lw=0.8, label="linear from 1 worker")
    ax[0].axhline(1.0 / results["bare_median_s"], color="C1", lw=0.8, label="bare simulate, 1 process")
    ax[0].set_xlabel("local worker processes")
    ax[0].set_ylabel("cases per second")
    ax[0].set_xticks(n)
    ax[0].legend(fontsize=8)
    ax[1].bar([str(k) for k in n], [r["steady_per_case_s"] * r["workers"] for r in runs], label="sweep")
    ax[1].axhline(results["bare_median_s"], color="C1", label="bare simulate")
    ax[1].set_xlabel("local worker processes")
    ax[1].set_ylabel("worker-seconds per case\n(steady time x workers)")
    ax[1].legend(fontsize=8)
    fig.suptitle(f"{results['cases']} cases of {results['t_end_s']:g} s on {results['cores']} cores", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--cases", type=int, default=12)
    parser.add_argument("--t-end", type=float, default=1.0, help="simulated time per case [s]")
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--out", default=str(Path(__file__).resolve().parent))
    args = parser.parse_args(argv)
    spec = _spec(args.cases, args.t_end)
    bare = bare_times(spec)
    results = {"cases": args.cases, "t_end_s": args.t_end, "cores": os.cpu_count(), "bare_s": bare,
               "bare_median_s": statistics.median(bare), "sweeps": []}
    print(f"bare simulate: median {results['bare_median_s']:.3f} s per case ({args.cases} cases of {args.t_end:g} s)")
    results.update(client_cost(spec))
    added = (results["client_record_median_s"] + results["worker_beyond_simulate_median_s"]) / results["bare_median_s"]
    results["engine_added_fraction"] = added
    print(f"client per case (features, Zarr chunk, journal): median {results['client_record_median_s'] * 1e3:.1f} ms "
          f"(first case, store creation: {results['client_record_s'][0] * 1e3:.0f} ms); worker beyond simulate: "
          f"{results['worker_beyond_simulate_median_s'] * 1e3:.1f} ms; sum {100 * added:.1f} % of a bare case")
    for n in args.workers:
        r = sweep_times(spec, n)
        r["overhead"] = r["steady_per_case_s"] * n / results["bare_median_s"] - 1.0
        results["sweeps"].append(r)
        print(f"sweep, {n} worker(s): total {r['total_s']:.1f} s (start-up to first case {r['startup_s']:.1f} s), "
              f"steady {r['steady_per_case_s']:.3f} s per case = {r['throughput_cases_per_s']:.2f} cases/s, "
              f"against bare {100 * r['overhead']:+.1f} %; worker simulate median {r['worker_wall_median_s']:.3f} s, "
              f"engine overhead {100 * r['engine_overhead']:+.1f} %; load {r['load_average_before_after'][0]:.1f}"
              f" -> {r['load_average_before_after'][1]:.1f} on {os.cpu_count()} cores")
    base = results["sweeps"][0]
    for r in results["sweeps"][1:]:
        r["speedup"] = r["throughput_cases_per_s"] / base["throughput_cases_per_s"]
        print(f"speed-up {r['workers']} / {base['workers']} workers: {r['speedup']:.2f}")
    out = Path(args.out)
    (out / "benchmark_sweep_results.json").write_text(json.dumps(results, indent=2))
    plot(results, out / "benchmark_sweep.png")
    print(f"written: {out / 'benchmark_sweep_results.json'}, {out / 'benchmark_sweep.png'}")
    return results


if __name__ == "__main__":
    main()
