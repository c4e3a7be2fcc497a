"""Benchmark a git revision against the working tree: the numpy paper case, runs alternated.

The paper's case (default set, 30 Hz, 2 s at 1e-5 s, every step stored) on the numpy backend,
each run in a fresh process, the two versions one right after the other (the order swapped
each time, since the second of a pair is measurably biased on this shared machine),
``--repeat`` times;
prints and writes the medians of the whole ``simulate`` call and of the compiled loop. The
revision is checked out into a temporary git worktree and run through ``PYTHONPATH``, with
the same interpreter and packages. Used for the "not slower by more than 5 %" checks of
refactorings (issue 9).

Usage::

    python validation/benchmark_versions.py REV [--repeat 5] [--out validation/benchmark_versions.json]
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

ROOT = Path(__file__).resolve().parents[1]
_WORKER = r"""
import json, sys, time
from exudyn_gearbox.model.system import build_system
from exudyn_gearbox.backends import numpy_backend
import exudyn_gearbox
try:  # this version: physics and solver settings apart (RunSetup)
    from exudyn_gearbox.parameters import load_run
    from exudyn_gearbox.simulation import with_overrides
    setup = with_overrides(load_run("default"), t_end=float(sys.argv[1]))
    system, settings = build_system(setup.params), setup.solver
except ImportError:  # a version whose parameter set held its solver settings
    from exudyn_gearbox.parameters import load_parameters
    from exudyn_gearbox.simulation import with_overrides
    params = with_overrides(load_parameters("default"), t_end=float(sys.argv[1]))
    system, settings = build_system(params), params.solver
t0 = time.perf_counter()
r = numpy_backend.simulate(system, settings, check_stability=False)
print(json.dumps({"simulate_s": time.perf_counter() - t0, "loop_s": r.metadata["loop_time_s"],
                  "package": exudyn_gearbox.__file__}))
"""


def _run(tree: Path, t_end: float) -> dict:
    env = dict(os.environ, PYTHONPATH=str(tree))
    proc = subprocess.run([sys.executable, "-c", _WORKER, str(t_end)], capture_output=True, text=True,
                          env=env, cwd=tree, check=False)
    if proc.returncode != 0:
        raise RuntimeError(f"worker failed in {tree}:\n{proc.stderr}")
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    if not out["package"].startswith(str(tree)):
        raise RuntimeError(f"worker imported {out['package']}, not the tree {tree}")
    return out


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("rev", help="git revision to compare with the working tree")
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--t-end", type=float, default=2.0)
    parser.add_argument("--out", default=str(Path(__file__).with_name("benchmark_versions.json")))
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        before = Path(tmp) / "before"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(before), args.rev],
                       check=True, capture_output=True)
        try:
            trees = {"before": before, "after": ROOT}
            for tree in trees.values():
                _run(tree, 0.01)  # compile or load numba's cache once
            runs: dict[str, list[dict]] = {"before": [], "after": []}
            order = list(trees.items())
            for _ in range(args.repeat):
                for label, tree in order:
                    runs[label].append(_run(tree, args.t_end))
                order.reverse()  # ABBA...: a run's position in a pair biases it on a busy machine
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(before)],
                           check=False, capture_output=True)
    result = {"revision": args.rev, "repeat": args.repeat, "t_end_s": args.t_end, "cpu_count": os.cpu_count()}
    for label, rs in runs.items():
        result[label] = {key: statistics.median(r[key] for r in rs) for key in ("simulate_s", "loop_s")}
        result[label]["runs_simulate_s"] = [r["simulate_s"] for r in rs]
    result["ratio_simulate"] = result["after"]["simulate_s"] / result["before"]["simulate_s"]
    result["ratio_loop"] = result["after"]["loop_s"] / result["before"]["loop_s"]
    text = json.dumps(result, indent=2)
    print(text)
    Path(args.out).write_text(text + "\n")
    return result


if __name__ == "__main__":
    main()
