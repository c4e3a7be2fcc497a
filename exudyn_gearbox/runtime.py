"""How long a simulation will take: measured, not modelled, and the process's own times.

* Fixed-step solvers (``rk4``, ``rk4-aligned``; on Exudyn every method): before the run,
  :func:`estimate_run` runs a discarded probe of ``WARMUP_STEPS`` steps (first calls into
  compiled code, cache loads), then times two probe runs of ``PROBE_STEPS`` and
  ``PROBE_GROWTH * PROBE_STEPS`` steps and takes the cost of a step from their difference,
  which cancels what does not grow with the step count (building an Exudyn model, allocating
  the outputs). The cost of a step does not depend on t,
  so this is accurate to the timing noise. A probe whose first part alone already takes
  ``PROBE_BUDGET_S`` is extrapolated from that part.
* Adaptive stiff solvers (numpy ``radau``, ``bdf``): the first steps from the zero state are
  the start-up transient, where the step size is far below its settled value; a probe of
  them over-estimated a run by 40 times (issue 21). So no probe is run: :class:`RunRate`
  follows the real run's own progress reports and, once the run has taken ``SETTLE_S``, takes
  the rate over the latest half of the elapsed wall time, after the start-up. The CLI
  announces a long run from it and the progress bar shows the same figure.

:func:`process_seconds` is the wall time of the whole process, for the summary's
``wall_time_s`` (with ``compile_time_s`` from :func:`exudyn_gearbox._compiled.compile_seconds`
and ``loop_time_s`` from the backends' and probes' loops).
"""

from __future__ import annotations

import bisect
import math
import os
import time
from dataclasses import dataclass, replace

WARMUP_STEPS = 10            # steps of the discarded first probe (first calls, cache loads) [-]
PROBE_STEPS = 1000           # steps of the first timed fixed-step probe [-]
PROBE_GROWTH = 4             # the second probe runs this many times as many steps [-]
PROBE_BUDGET_S = 2.0         # a first probe this long is extrapolated alone [s]
SETTLE_S = 4.0               # an adaptive run is rated after this much wall time [s]
LONG_RUN_S = 30.0            # a run estimated longer than this is announced [s]
ADAPTIVE_METHODS = ("radau", "bdf")

_IMPORT_TIME = time.perf_counter()


def process_seconds() -> float:
    """Wall time [s] since this process started (Linux: from ``/proc/self/stat``; elsewhere
    since this module was imported)."""
    try:
        with open("/proc/self/stat", "rb") as handle:
            fields = handle.read().rsplit(b")", 1)[1].split()
        started = int(fields[19]) / os.sysconf("SC_CLK_TCK")  # field 22: start time after boot
        return max(time.clock_gettime(time.CLOCK_BOOTTIME) - started, 0.0)
    except (OSError, ValueError, IndexError, AttributeError):
        return time.perf_counter() - _IMPORT_TIME


@dataclass(frozen=True)
class RunEstimate:
    """Estimated cost of a run.

    Attributes
    ----------
    wall_s : float
        Estimated wall time of the whole run [s].
    per_simulated_s : float
        Wall time per simulated second [s/s].
    probe_simulated_s, probe_wall_s : float
        Simulated time the measurement covered and the wall time it took [s].
    probe_loop_s : float
        Wall time the probe runs spent in their integration loops [s] (0 for an estimate
        taken from the run itself).
    source : str
        How it was measured, for the announcement.
    """

    wall_s: float
    per_simulated_s: float
    probe_simulated_s: float
    probe_wall_s: float
    probe_loop_s: float = 0.0
    source: str = "probe"


def adaptive(backend: str, method: str) -> bool:
    """True for a method whose step size adapts (estimated from the run, :class:`RunRate`)."""
    return backend == "numpy" and method in ADAPTIVE_METHODS


def _timed_probe(run, settings, steps: int) -> tuple[float, float, float]:
    """(simulated [s], wall [s], loop [s]) of a probe run of ``steps`` steps."""
    probe = replace(settings, t_end=steps * settings.dt)
    start = time.perf_counter()
    meta = run(probe).metadata
    wall = time.perf_counter() - start
    return probe.t_end, wall, float(meta.get("loop_time_s") or 0.0)


def _probe_fixed(run, settings) -> RunEstimate:
    """Two probes of n and PROBE_GROWTH n steps; the rate from their difference."""
    total = max(1, round(settings.t_end / settings.dt))
    small = min(PROBE_STEPS, total)
    _, w0, l0 = _timed_probe(run, settings, min(WARMUP_STEPS, total))  # pays the first calls' costs
    s1, w1, l1 = _timed_probe(run, settings, small)
    if small == total or (l1 or w1) >= PROBE_BUDGET_S:  # slow steps: the loop alone suffices
        rate = (l1 or w1) / s1
        return RunEstimate(rate * settings.t_end, rate, s1, w0 + w1, l0 + l1)
    large = min(PROBE_GROWTH * small, total)
    s2, w2, l2 = _timed_probe(run, settings, large)
    rate = (w2 - w1) / (s2 - s1)
    if rate <= 0.0:  # timing noise swamped the difference: the larger probe alone
        rate = w2 / s2
    return RunEstimate(rate * settings.t_end, rate, s1 + s2, w0 + w1 + w2, l0 + l1 + l2)


def estimate_run(system, settings, backend: str = "numpy") -> RunEstimate | None:
    """Estimate the wall time of ``backend.simulate(system, settings)`` from probe runs
    (fixed-step methods; see the module docstring).

    Returns
    -------
    RunEstimate or None
        None for an adaptive method (rated from the run itself, :class:`RunRate`) and if a
        probe failed (the run itself will say why).
    """
    if adaptive(backend, settings.method):
        return None
    from exudyn_gearbox.backends import get_backend

    module = get_backend(backend)

    def run(probe_settings):
        return module.simulate(system, probe_settings, progress=None, check_stability=False)

    try:
        return _probe_fixed(run, settings)
    except Exception:
        return None


class RunRate:
    """The rate of a running simulation from its progress reports (fraction done).

    After ``settle_s`` of wall time, :meth:`estimate` extrapolates the remaining simulated
    time at the rate of the latest half of the elapsed wall time: the start-up transient of
    an adaptive solver, with its small steps, is left behind.
    """

    def __init__(self, t_end: float, settle_s: float = SETTLE_S):
        self.t_end = float(t_end)
        self.settle_s = float(settle_s)
        self.start = time.perf_counter()
        self.reports: list[tuple[float, float]] = [(0.0, 0.0)]  # (wall [s], fraction)

    def report(self, fraction: float) -> None:
        """Record that ``fraction`` of the run is done now."""
        self.reports.append((time.perf_counter() - self.start, float(fraction)))

    def estimate(self) -> RunEstimate | None:
        """The estimate of the whole run's wall time, or None before ``settle_s`` or progress."""
        wall, done = self.reports[-1]
        if wall < self.settle_s or done <= 0.0:
            return None
        earlier = self.reports[bisect.bisect_right(self.reports, (0.5 * wall, math.inf)) - 1]  # last at <= half
        span = done - earlier[1]
        if span <= 0.0:
            return None
        rate = (wall - earlier[0]) / (span * self.t_end)  # wall s per simulated s
        total = wall + rate * (1.0 - done) * self.t_end
        return RunEstimate(total, rate, span * self.t_end, wall - earlier[0], source="run")


def duration_text(seconds: float) -> str:
    """A duration for people: "45 s", "12 min", "2.5 h"."""
    if seconds < 90:
        return f"{seconds:.0f} s"
    if seconds < 5400:
        return f"{seconds / 60:.0f} min"
    return f"{seconds / 3600:.2g} h"


def long_run_notice(estimate: RunEstimate, method: str) -> str:
    """The stderr line announcing a long run: estimate, its source, how to shorten it."""
    t_fit = LONG_RUN_S / estimate.per_simulated_s
    measured = (f"from {estimate.probe_wall_s:.2g} s of probe runs" if estimate.source == "probe" else
                f"measured over the last {estimate.probe_wall_s:.2g} s of this run")
    return (
        f"note: this run takes about {duration_text(estimate.wall_s)} "
        f"({estimate.per_simulated_s:.3g} s of wall time per simulated second with --method {method}, "
        f"{measured}); to shorten it use --t-end {t_fit:.2g} "
        f"(about {LONG_RUN_S:.0f} s) or another --method (rk4 for non-stiff sets, radau or bdf for stiff ones)"
    )
