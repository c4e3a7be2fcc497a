"""The report's case protocol: what a case module provides and the typed results it returns.

A case is one module of :mod:`exudyn_gearbox.report.cases` with

* ``ID``, ``TITLE`` (str) and ``PAPER`` (bool: runs only on a set marked ``paper_case``);
* ``run(ctx) -> list[Task]``: the simulations it needs, each a picklable function call that
  reduces its run inside the worker process (tasks of several cases with the same ``key`` run
  once; :func:`exudyn_gearbox.sweep.engine.run_case` with a ``reduce`` hook for plain runs);
* ``evaluate(ctx, outputs) -> CaseResult``: checks, verdict, metrics, text and tables from
  ``outputs`` (task key -> the task's return value), no plotting;
* ``render(ctx, outputs, result) -> list[Figure]``: the figures, written into
  ``ctx.out_dir``.

:class:`LegacyCase` wraps a case written as one function returning the old dict form (the
shafts, gear-error and fault cases) until it is migrated (``docs/validation.md``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

VERDICTS = ("reproduced", "partly", "not reproduced", "not available", "not run")
"""``not run``: a paper case on a set that is not the paper's case (the summary says why)."""


@dataclass(frozen=True)
class Task:
    """One independent job: ``fn(*args)`` in a worker process.

    ``key`` is a tuple naming the job (``("speed", 30.0, "full")``), ``cost`` its estimated
    wall time [s] (costliest jobs are started first).
    """

    key: tuple
    fn: Callable
    args: tuple
    cost: float = 1.0


@dataclass
class Table:
    """A table of the report: ``rows`` of already formatted cells."""

    caption: str
    header: tuple
    rows: list
    text_columns: tuple = (0,)


@dataclass
class Figure:
    """A PNG file in the report folder and its caption."""

    file: str
    caption: str


@dataclass
class CaseResult:
    """What a case found. ``verdict`` is one of :data:`VERDICTS`, or None for a section
    without a verdict (the deviation list); ``metrics`` is JSON-able and goes to metrics.json."""

    id: str
    title: str
    claim: str = ""
    verdict: str | None = None
    summary: str = ""
    findings: list = field(default_factory=list)
    tables: list = field(default_factory=list)
    figures: list = field(default_factory=list)
    metrics: dict = field(default_factory=dict)
    html: list = field(default_factory=list)
    time_s: dict = field(default_factory=dict)
    """Seconds: ``simulations`` (sum of its tasks' worker wall times), ``evaluate_render``."""
    data: dict = field(default_factory=dict, repr=False)
    """What ``evaluate`` computed for ``render`` beyond ``metrics`` (arrays; not written)."""

    @classmethod
    def not_available(cls, case_id: str, title: str, reason: str) -> CaseResult:
        """A case that could not be built, with the reason as its summary."""
        return cls(case_id, title, verdict="not available", summary=reason,
                   metrics={"available": False, "error": reason})

    @classmethod
    def from_dict(cls, d: dict) -> CaseResult:
        """A case in the legacy dict form (``{"id", "title", ..., "metrics"}``)."""
        tables = [Table(t.get("caption", ""), tuple(t["header"]), list(t["rows"]),
                        tuple(t.get("text_columns", (0,)))) for t in d.get("tables", [])]
        figures = [Figure(f["file"], f["caption"]) for f in d.get("figures", [])]
        return cls(d["id"], d["title"], d.get("claim", ""), d.get("verdict"), d.get("summary", ""),
                   list(d.get("findings", [])), tables, figures, dict(d.get("metrics", {})),
                   list(d.get("html", [])))


@dataclass(frozen=True)
class LegacyCase:
    """Adapter: a case function ``fn(*args(ctx, outputs), ctx.out_dir) -> dict`` as a case.

    ``tasks(ctx)`` gives its worker jobs and ``args(ctx, outputs)`` the arguments before
    ``out_dir``. The function writes its figures itself, so evaluate and render are one step
    (``render`` returns the figures it already listed).
    """

    ID: str
    TITLE: str
    fn: Callable
    tasks: Callable = lambda ctx: []
    args: Callable = lambda ctx, outputs: ()
    PAPER: bool = False
    generic: bool = False
    """True when the case reads its gearbox from the report's parameter set."""

    def run(self, ctx) -> list[Task]:
        return list(self.tasks(ctx))

    def evaluate(self, ctx, outputs) -> CaseResult:
        return CaseResult.from_dict(self.fn(*self.args(ctx, outputs), ctx.out_dir))

    def render(self, ctx, outputs, result) -> list[Figure]:
        return result.figures
