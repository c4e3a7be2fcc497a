"""A progress bar on stderr for long runs, and the announcement of a long adaptive run.

Backends report the fraction done; :class:`Progress` draws it once a run has taken a second,
redraws it from a heartbeat thread while a solver is silent, and, given a
:class:`~exudyn_gearbox.runtime.RunRate`, rates the run from its own progress and announces a
long one once (the bar then shows the same estimate).
"""

from __future__ import annotations

import sys
import threading
import time

from exudyn_gearbox.runtime import LONG_RUN_S, duration_text, long_run_notice


class Progress:
    """A progress bar on stderr that appears once a run has taken ``delay`` seconds.

    Backends call it with the fraction done. Used as a context manager it also redraws the bar
    every ``HEARTBEAT_TTY_S`` (terminal) or ``HEARTBEAT_LOG_S`` (log file) seconds from a
    thread, so that a solver that reports rarely (scipy's Radau: every 1 % of simulated time)
    still shows that it is running. ``expected_s`` [s], if known, is shown beside the elapsed
    time.
    """

    HEARTBEAT_TTY_S = 1.0
    HEARTBEAT_LOG_S = 5.0

    def __init__(self, label: str, enabled: bool = True, delay: float = 1.0, expected_s: float | None = None,
                 rate=None, method: str = ""):
        self.label = label
        self.enabled = enabled
        self.delay = delay
        self.expected_s = expected_s
        self.rate = rate  # a runtime.RunRate: the run rates itself (adaptive solvers)
        self.method = method
        self.announced = False
        self.start = time.perf_counter()
        self.last_bucket = -1
        self.fraction = 0.0
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread = None

    def __call__(self, fraction: float) -> None:
        self.fraction = fraction
        if self.rate is not None:
            self._rate(fraction)
        self._draw(fraction, redraw=False)

    def _rate(self, fraction: float) -> None:
        """Feed the run's own rate; announce a long run once, and show the same figure."""
        self.rate.report(fraction)
        estimate = self.rate.estimate()
        if estimate is None:
            return
        self.expected_s = estimate.wall_s
        if not self.announced and self.enabled and estimate.wall_s > LONG_RUN_S:
            self.announced = True
            with self._lock:
                lead = "\n" if sys.stderr.isatty() and self.last_bucket >= 0 else ""
                sys.stderr.write(lead + long_run_notice(estimate, self.method) + "\n")
                sys.stderr.flush()
                self.last_bucket = -1

    def _draw(self, fraction: float, redraw: bool) -> None:
        if not self.enabled:
            return
        elapsed = time.perf_counter() - self.start
        if elapsed < self.delay and fraction < 1.0:
            return
        tty = sys.stderr.isatty()
        bucket = int(fraction * (50 if tty else 10))
        with self._lock:
            if bucket == self.last_bucket and not redraw:
                return
            self.last_bucket = bucket
            bar = "#" * int(fraction * 30)
            expected = f" of about {duration_text(self.expected_s)}" if self.expected_s else ""
            line = f"{self.label} [{bar:<30}] {fraction * 100:5.1f}% {elapsed:6.1f} s{expected}"
            sys.stderr.write(("\r" + line) if tty else (line + "\n"))
            if tty and fraction >= 1.0:
                sys.stderr.write("\n")
            sys.stderr.flush()

    def _beat(self) -> None:
        interval = self.HEARTBEAT_TTY_S if sys.stderr.isatty() else self.HEARTBEAT_LOG_S
        while not self._stop.wait(interval):
            if self.fraction < 1.0:
                self._draw(self.fraction, redraw=True)

    def __enter__(self) -> Progress:
        if self.enabled:
            self._thread = threading.Thread(target=self._beat, name="progress", daemon=True)
            self._thread.start()
        return self

    def __exit__(self, *exc) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join()
