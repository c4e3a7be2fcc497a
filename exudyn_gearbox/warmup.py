"""Compile the model's kernels ahead of use: ``exudyn-gearbox warmup``.

Each entry of :data:`WARMUP_SETS` is a model of the built-in component kinds (the paper's
gearbox, beam shafts, a race spall, a cracked tooth, gear errors with backlash, teeth that
separate, cage slip) run for a few steps on the numpy backend, which compiles its kernels
into the cache (:mod:`exudyn_gearbox._compiled`) or loads them from it. Later runs of the same
kinds then start in seconds. :data:`WARMUP_LOOPS` compiles the other loops: the aligned RK4
with its event location, and the Exudyn backend's user function. The times are measured: the
time in numba's compiler and the number of compilations (cache misses) each entry caused.
:func:`prune` then removes what the compiled cache holds beyond what these use
(``exudyn-gearbox warmup --prune``).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

WARMUP_STEPS = 20
"""Steps of each warm-up run [-]: enough to call every kernel once."""

WARMUP_SETS: tuple[tuple[str, str, dict], ...] = (
    ("default", "default", {}),
    ("flexible shafts", "flexible", {}),
    ("outer-race spall", "default", {"bearings.1.defect.location": "outer", "bearings.1.defect.angle_deg": 0.0,
                                     "bearings.1.defect.width": 1e-3, "bearings.1.defect.depth": 5e-6,
                                     "bearings.1.defect.profile": "rectangular"}),
    ("cracked tooth", "default", {"gear.crack.member": "pinion", "gear.crack.tooth": 0,
                                  "gear.crack.depth": 1e-3, "gear.crack.angle_deg": 45.0}),
    ("ISO grade 6 with backlash", "default", {"gear.backlash": 1.33e-4, "gear.errors.iso1328_grade": 6}),
    ("tooth separation", "default", {"gear.contact_loss": True}),
    ("cage slip", "default", {"bearings.1.cage_slip": 0.01}),
)
"""(label, parameter set, overrides) of each warm-up model, run with the numpy backend's RK4."""

WARMUP_LOOPS: tuple[tuple[str, str, dict, str, str], ...] = (
    ("rk4-aligned, teeth that separate", "default", {"gear.contact_loss": True}, "numpy", "rk4-aligned"),
    ("Exudyn backend", "default", {}, "exudyn", "rk4"),
)
"""(label, parameter set, overrides, backend, method) of the other compiled loops: the aligned
RK4 with its event location, and the Exudyn user function."""


@dataclass(frozen=True)
class WarmupEntry:
    """What warming one model took: ``compile_s`` [s] in numba's compiler (compiling or
    loading), ``compilations`` (cache misses), ``wall_s`` [s] of the whole entry."""

    label: str
    compile_s: float
    compilations: int
    wall_s: float

    def to_json(self) -> dict:
        return {"label": self.label, "compile_time_s": self.compile_s, "compilations": self.compilations,
                "wall_time_s": self.wall_s}


def warm_up(progress=None) -> list[WarmupEntry]:
    """Run every entry of :data:`WARMUP_SETS` and :data:`WARMUP_LOOPS` for
    :data:`WARMUP_STEPS` steps; ``progress`` is called with (label, index, count) before each."""
    from exudyn_gearbox import _compiled
    from exudyn_gearbox.parameters import load_run
    from exudyn_gearbox.simulation import simulate, with_overrides

    runs = [(label, name, overrides, "numpy", None) for label, name, overrides in WARMUP_SETS] + list(WARMUP_LOOPS)
    entries = []
    for k, (label, name, overrides, backend, method) in enumerate(runs):
        if progress is not None:
            progress(label, k, len(runs))
        start, compiled, misses = time.perf_counter(), _compiled.compile_seconds(), _compiled.compilations()
        base = load_run(name)
        setup = with_overrides(base, overrides, t_end=WARMUP_STEPS * base.solver.dt, method=method)
        simulate(setup, backend=backend)
        entries.append(WarmupEntry(label, _compiled.compile_seconds() - compiled,
                                   _compiled.compilations() - misses, time.perf_counter() - start))
    return entries


def import_compiled_modules() -> None:
    """Import every module of the package that defines compiled kernels (``@njit``), so that
    each of its functions is a numba dispatcher of this process (and its cache files count
    as used: :func:`exudyn_gearbox._compiled.used_cache_files`)."""
    import importlib

    from exudyn_gearbox._compiled import PACKAGE_ROOT, activate

    activate()
    for path in sorted(PACKAGE_ROOT.rglob("*.py")):
        if "@njit" in path.read_text(encoding="utf-8"):
            parts = path.relative_to(PACKAGE_ROOT.parent).with_suffix("").parts
            importlib.import_module(".".join(parts[:-1] if parts[-1] == "__init__" else parts))


def prune() -> tuple[int, int]:
    """Remove what the compiled cache holds beyond this installation's kernels (after
    :func:`warm_up`): (files removed, bytes freed). :func:`exudyn_gearbox._compiled.prune_cache`."""
    from exudyn_gearbox._compiled import prune_cache

    import_compiled_modules()
    return prune_cache()


def warmup_report(prune_after: bool = False, progress=None) -> dict:
    """What ``exudyn-gearbox warmup`` reports (its ``--json``): each entry of :func:`warm_up`,
    the totals, and with ``prune_after`` what :func:`prune` removed."""
    entries = warm_up(progress=progress)
    data = {"entries": [e.to_json() for e in entries], "compile_time_s": sum(e.compile_s for e in entries),
            "compilations": sum(e.compilations for e in entries), "wall_time_s": sum(e.wall_s for e in entries)}
    if prune_after:
        removed, freed = prune()
        data["pruned"] = {"files": removed, "bytes": freed}
    return data


def warmup_lines(data: dict) -> list[str]:
    """The readable summary of :func:`warmup_report`."""
    lines = []
    for e in data["entries"]:
        what = f"{e['compilations']} compiled" if e["compilations"] else "all loaded from the cache"
        lines.append(f"{e['label']:<34} {e['compile_time_s']:7.2f} s in numba ({what}), "
                     f"{e['wall_time_s']:7.2f} s in all")
    lines.append(f"warmed {len(data['entries'])} models in {data['wall_time_s']:.1f} s, of which "
                 f"{data['compile_time_s']:.1f} s compiling or loading compiled code ({data['compilations']} "
                 "compilations)")
    if "pruned" in data:
        lines.append(f"pruned the compiled cache: {data['pruned']['files']} files no kernel of this installation "
                     f"uses ({data['pruned']['bytes'] / 1e6:.1f} MB)")
    return lines
