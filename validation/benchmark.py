"""Benchmark: wall time of the paper's case on each backend (prints, and writes JSON).

The paper's case: default parameters, 30 Hz, 2 s at dt = 1e-5 s (2e5 RK4 steps), every step
stored. Each measurement runs in a fresh subprocess (so peak memory, ru_maxrss, is that of
one run); the median of ``--repeat`` runs is reported, as the machines are shared and noisy.

* numpy backend, compiled: compilation (or numba cache load) is timed separately from the
  step loop;
* numpy backend, plain numpy right-hand side: a shorter run (``--python-t-end``), the time
  extrapolated linearly to 2 s and marked as such;
* Exudyn backend (RK44 with the compiled force kernel in one user function), and the same
  with one Exudyn object and user function per force term (``connectors="separate"``).

Usage::

    python validation/benchmark.py [--repeat 5] [--out validation/benchmark_results.json]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from exudyn_gearbox.files import write_text_atomically

_WORKER = r"""
import json, resource, sys, time
from exudyn_gearbox.parameters import load_run
from exudyn_gearbox.simulation import with_overrides
from exudyn_gearbox.model.system import build_system
backend, engine, t_end = sys.argv[1], sys.argv[2], float(sys.argv[3])
setup = with_overrides(load_run(sys.argv[4] if len(sys.argv) > 4 else "default"), t_end=t_end)
t0 = time.perf_counter()
system = build_system(setup.params, duration=t_end)
build = time.perf_counter() - t0
if backend == "numpy":
    from exudyn_gearbox.backends import numpy_backend
    t0 = time.perf_counter()
    r = numpy_backend.simulate(system, setup.solver, engine=engine, check_stability=False)
    total = time.perf_counter() - t0
else:
    from exudyn_gearbox.backends import exudyn_backend
    options = {"connectors": "separate"} if backend == "exudyn-separate" else {}
    t0 = time.perf_counter()
    r = exudyn_backend.simulate(system, setup.solver, **options)
    total = time.perf_counter() - t0
m = r.metadata
print(json.dumps({"build_s": build, "simulate_s": total, "steps": m.get("steps"),
                  "loop_s": m.get("loop_time_s", total), "compile_s": m.get("compile_time_s", 0.0),
                  "maxrss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))
"""


def _run_worker(backend: str, engine: str, t_end: float, params: str = "default") -> dict:
    with tempfile.NamedTemporaryFile("w", suffix=".py", delete=False) as fh:
        fh.write(_WORKER)
        script = fh.name
    try:
        proc = subprocess.run([sys.executable, script, backend, engine, str(t_end), params],
                              capture_output=True, text=True, check=False)
    finally:
        os.unlink(script)
    if proc.returncode != 0:
        raise RuntimeError(f"benchmark worker failed ({backend}/{engine}):\n{proc.stderr}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def _median(runs: list[dict], key: str) -> float:
    return statistics.median(r[key] for r in runs)


def alternated_runs(jobs: dict, repeat: int) -> tuple[dict, dict]:
    """Run each of ``jobs`` (name -> callable returning a time) ``repeat`` times, in the given
    order and reversed every other round, so that the load of the shared machine affects all
    alike; returns (name -> list of times, name -> median)."""
    runs = {name: [] for name in jobs}
    names = list(jobs)
    for i in range(repeat):
        for name in (names if i % 2 == 0 else names[::-1]):
            runs[name].append(jobs[name]())
    return runs, {name: statistics.median(v) for name, v in runs.items()}


def write_results(results: dict, path) -> None:
    """Print ``results`` as JSON and write them to ``path`` (whole or not at all)."""
    text = json.dumps(results, indent=2)
    print(text)
    write_text_atomically(path, text + "\n", force=True)


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--t-end", type=float, default=2.0)
    parser.add_argument("--python-t-end", type=float, default=0.01)
    parser.add_argument("--skip-exudyn", action="store_true")
    parser.add_argument("--out", default=str(Path(__file__).with_name("benchmark_results.json")))
    args = parser.parse_args(argv)

    results: dict = {"case": f"default parameters, 30 Hz, {args.t_end} s at dt 1e-5 s, every step stored",
                     "repeat": args.repeat, "cpu_count": os.cpu_count()}
    print("numpy backend, compiled ...", file=sys.stderr)
    _run_worker("numpy", "numba", 0.01)  # fill numba's cache once
    runs = [_run_worker("numpy", "numba", args.t_end) for _ in range(args.repeat)]
    steps = runs[0]["steps"]
    results["numpy_compiled"] = {
        "median_simulate_s": _median(runs, "simulate_s"),
        "median_loop_s": _median(runs, "loop_s"),
        "median_compile_or_cache_load_s": _median(runs, "compile_s"),
        "median_build_system_s": _median(runs, "build_s"),
        "steps": steps,
        "steps_per_s": steps / _median(runs, "loop_s"),
        "peak_memory_mb": max(r["maxrss_mb"] for r in runs),
        "runs_simulate_s": [r["simulate_s"] for r in runs],
    }
    print("numpy backend, plain numpy (short run, extrapolated) ...", file=sys.stderr)
    py_runs = [_run_worker("numpy", "python", args.python_t_end) for _ in range(max(1, min(3, args.repeat)))]
    py_time = _median(py_runs, "simulate_s")
    results["numpy_plain"] = {
        "t_end_s": args.python_t_end,
        "median_simulate_s": py_time,
        "extrapolated_to_t_end_s": py_time * args.t_end / args.python_t_end,
        "note": "linear extrapolation of the short run to the full case",
    }
    if not args.skip_exudyn:
        print("Exudyn backend ...", file=sys.stderr)
        ex_runs = [_run_worker("exudyn", "-", args.t_end) for _ in range(args.repeat)]
        ex_time = _median(ex_runs, "simulate_s")
        results["exudyn"] = {
            "median_simulate_s": ex_time,
            "us_per_step": ex_time / steps * 1e6,
            "peak_memory_mb": max(r["maxrss_mb"] for r in ex_runs),
            "runs_simulate_s": [r["simulate_s"] for r in ex_runs],
            "ratio_to_numpy_compiled": ex_time / results["numpy_compiled"]["median_simulate_s"],
        }
        print("Exudyn backend, one object per force term ...", file=sys.stderr)
        sep_runs = [_run_worker("exudyn-separate", "-", args.t_end) for _ in range(args.repeat)]
        sep_time = _median(sep_runs, "simulate_s")
        results["exudyn_separate_connectors"] = {
            "median_simulate_s": sep_time,
            "us_per_step": sep_time / steps * 1e6,
            "runs_simulate_s": [r["simulate_s"] for r in sep_runs],
            "ratio_to_fused": sep_time / ex_time,
        }
    write_results(results, args.out)
    return results


if __name__ == "__main__":
    main()
