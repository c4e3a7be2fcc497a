"""The ``exudyn-gearbox sweep`` command: spec -> validated cases -> run -> summary.

Progress on stderr: cases complete, failed and remaining, elapsed time and an ETA (the mean
time per finished case so far times the cases left). ``--json`` prints one JSON object on
stdout: ``{"out", "spec_hash", "n_cases", "counts", "wall_time_s", "failed": [{"case_id",
"error"}]}``. Exit status 0 when the sweep ran (failed cases are recorded in the manifest and
counted in the summary), 2 for an invalid spec or ``--out``.
"""

from __future__ import annotations

import json
import sys
import time

from exudyn_gearbox.runtime import duration_text


class SweepProgress:
    """One line per finished case on stderr (redrawn in place on a terminal)."""

    def __init__(self, total: int, enabled: bool = True):
        self.total = total
        self.enabled = enabled

    def __call__(self, counts: dict, elapsed: float, eta: float) -> None:
        if not self.enabled:
            return
        tty = sys.stderr.isatty()
        done = counts["complete"] + counts["failed"]
        bar = "#" * int(30 * done / max(1, self.total))
        line = (f"sweep [{bar:<30}] {counts['complete']} complete, {counts['failed']} failed, "
                f"{counts['pending']} remaining; {duration_text(elapsed)} elapsed, ETA {duration_text(eta)}")
        sys.stderr.write(("\r" + line + "\033[K") if tty else (line + "\n"))
        if tty and counts["pending"] == 0:
            sys.stderr.write("\n")
        sys.stderr.flush()


class ValidationProgress:
    """``validating cases: 3,000 of 100,000 (6 s)`` on stderr while a spec's cases are
    validated (:func:`~exudyn_gearbox.sweep.spec.load_spec`'s ``progress``), once the
    validation has taken :data:`QUIET_S` and then every :data:`QUIET_S`: silent for small sweeps."""

    QUIET_S = 2.0

    def __init__(self, enabled: bool = True):
        self.enabled = enabled
        self.start = self.last = time.perf_counter()
        self.shown = False

    def __call__(self, done: int, total: int) -> None:
        now = time.perf_counter()
        if not self.enabled or (now - self.last < self.QUIET_S and not (self.shown and done == total)):
            return
        self.last, self.shown = now, True
        sys.stderr.write(f"validating cases: {done:,} of {total:,} ({duration_text(now - self.start)})\n")
        sys.stderr.flush()


def _print_warning(text: str) -> None:
    print(f"warning: {text}", file=sys.stderr)


def require_sweep_dependencies() -> None:
    """Refuse with one line when the ``sweep`` extra (dask.distributed, xarray, zarr) is missing."""
    import importlib.util

    from exudyn_gearbox.errors import GearboxError

    missing = [m for m in ("distributed", "xarray", "zarr") if importlib.util.find_spec(m) is None]
    if missing:
        raise GearboxError(f"sweep needs {', '.join(missing)}: pip install 'exudyn_gearbox[sweep]'")


def run_command(args) -> int:
    """``exudyn-gearbox sweep SPEC --out DIR [--workers N] [--scheduler ADDR] [--resume] [--json]``."""
    require_sweep_dependencies()
    from exudyn_gearbox.sweep.engine import check_scheduler_address, run_sweep
    from exudyn_gearbox.sweep.spec import load_spec

    if args.scheduler is not None:
        check_scheduler_address(args.scheduler)  # its format before anything else
    spec = load_spec(args.spec, progress=ValidationProgress(enabled=not args.quiet))  # before anything runs
    start = time.perf_counter()
    progress = SweepProgress(len(spec.cases), enabled=not args.quiet)
    result = run_sweep(spec, args.out, workers=args.workers, scheduler=args.scheduler, resume=args.resume,
                       progress=progress, warn=_print_warning)
    counts = result.counts
    failed = [{"case_id": c["case_id"], "error": c["error"]} for c in result.manifest["cases"]
              if c["status"] == "failed"]
    summary = {"out": str(result.path), "spec_hash": spec.spec_hash, "n_cases": len(spec.cases), "counts": counts,
               "wall_time_s": time.perf_counter() - start, "failed": failed}
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        print(f"sweep {spec.name}: {counts['complete']} of {len(spec.cases)} cases complete, "
              f"{counts['failed']} failed, {counts['pending']} pending ({duration_text(summary['wall_time_s'])})")
        for f in failed[:10]:
            print(f"  case {f['case_id']} failed: {f['error']}")
        if len(failed) > 10:
            print(f"  ... {len(failed) - 10} more in {result.path / 'manifest.json'}")
        print(f"written: {result.path} (waveforms.zarr, features.csv, manifest.json)")
    return 0
