"""Benchmark: the first runs after a fresh install, from an empty cache (prints, writes JSON).

Each entry is the README's first command (`exudyn-gearbox simulate --json --quiet`, the
paper's 2 s run) on one model, run as a fresh process in the order below, all sharing one
cache folder that starts empty (``EXUDYN_GEARBOX_CACHE_DIR`` in a temporary folder): so an
entry compiles only what the ones before it have not. Recorded per entry: the process's wall
time (measured outside it), its own ``compile_time_s`` (time in numba's compiler, compiling or
loading compiled code), and its peak memory (the child's ``ru_maxrss``, from ``wait4``). The last entry is the
default set again, now warm. ``--t-end`` shortens the runs (the compile work is the same).

Targets of issue 22 (this project's 2-core machine): the first run at most 12 times the warm
run; every later set at most 1.5 times its own warm time (nothing new compiled); the first
run's peak memory at most 500 MB.

Usage::

    python validation/benchmark_coldstart.py [--t-end 2] [--out validation/benchmark_coldstart.json]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from exudyn_gearbox.files import write_text_atomically
from exudyn_gearbox.warmup import WARMUP_SETS

def _assignments(overrides: dict) -> list[str]:
    """``--set`` strings of a dict of overrides (TOML spelling of booleans)."""
    def text(value):
        return str(value).lower() if isinstance(value, bool) else str(value) if isinstance(value, str) else repr(value)
    return [f"{path}={text(value)}" for path, value in overrides.items()]


_SLIP = dict(next(o for label, _, o in WARMUP_SETS if label == "cage slip"))
ENTRIES = (
    (("default (cold)", "default", []),)
    + tuple((label, name, _assignments(o)) for label, name, o in WARMUP_SETS if label != "default")
    + (("cage slip at 40 Hz", "default", _assignments({**_SLIP, "operating.input_speed": 40.0})),
       ("default (warm)", "default", []))
)
"""The README's first command on each model of :data:`exudyn_gearbox.warmup.WARMUP_SETS` (the
cold default first), then cage slip at another speed (another slip-table length), then the
default again, warm."""


def _run(params: str, sets: list[str], t_end: float, env: dict) -> dict:
    """One fresh process: wall time, its own compile and loop times, its peak memory (the
    child's own ``ru_maxrss`` from ``wait4``)."""
    argv = [sys.executable, "-m", "exudyn_gearbox.cli", "simulate", "--params", params, "--json",
            "--quiet", "--t-end", repr(t_end)]
    for item in sets:
        argv += ["--set", item]
    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err:
        start = time.perf_counter()
        proc = subprocess.Popen(argv, stdout=out, stderr=err, env=env)
        _, status, usage = os.wait4(proc.pid, 0)
        wall = time.perf_counter() - start
        proc.returncode = os.waitstatus_to_exitcode(status)
        out.seek(0)
        err.seek(0)
        if proc.returncode != 0:
            raise SystemExit(f"{' '.join(argv)} failed:\n{err.read().decode()}")
        summary = json.loads(out.read())
    return {"wall_s": wall, "compile_time_s": summary["compile_time_s"], "loop_time_s": summary["loop_time_s"],
            "peak_mb": usage.ru_maxrss / 1024}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--t-end", type=float, default=2.0)
    parser.add_argument("--out", default=str(Path(__file__).with_name("benchmark_coldstart.json")))
    args = parser.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        env = dict(os.environ, EXUDYN_GEARBOX_CACHE_DIR=str(Path(tmp) / "cache"))
        for label, params, sets in ENTRIES:
            row = {"label": label, "params": params, "set": sets, **_run(params, sets, args.t_end, env)}
            rows.append(row)
            print(f"{label:<28} {row['wall_s']:7.1f} s wall, {row['compile_time_s']:7.1f} s compiling or "
                  f"loading, peak {row['peak_mb']:6.0f} MB",
                  flush=True)
        warm = {}
        for label, params, sets in ENTRIES[1:-1]:  # each set's own warm time, cache now full
            warm[label] = _run(params, sets, args.t_end, env)["wall_s"]
    warm_default = rows[-1]["wall_s"]
    for row in rows[1:-1]:
        row["warm_wall_s"] = warm[row["label"]]
        row["times_warm"] = row["wall_s"] / warm[row["label"]]
    rows[0]["times_warm"] = rows[0]["wall_s"] / warm_default
    data = {"t_end_s": args.t_end, "cpu_count": os.cpu_count(), "entries": rows,
            "first_run_over_warm": rows[0]["times_warm"],
            "later_sets_over_their_warm": {r["label"]: r["times_warm"] for r in rows[1:-1]}}
    print(f"first run / warm run: {data['first_run_over_warm']:.1f} x")
    for label, ratio in data["later_sets_over_their_warm"].items():
        print(f"  {label:<28} {ratio:5.2f} x its warm time")
    write_text_atomically(args.out, json.dumps(data, indent=2) + "\n", force=True)
    print(f"written: {args.out}")


if __name__ == "__main__":
    main()
