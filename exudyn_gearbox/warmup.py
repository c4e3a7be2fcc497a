"""Compile the model's kernels ahead of use: ``exudyn-gearbox warmup``.

Each entry of :data:`WARMUP_SETS` is a model of the built-in component kinds (the paper's
gearbox, beam shafts, a race spall, a cracked tooth, gear errors with backlash, teeth that
separate, cage slip) run for a few steps on the numpy backend, which compiles its kernels
into the cache (:mod:`exudyn_gearbox._compiled`) or loads them from it. Later runs of the same
kinds then start in seconds. The times are measured: the time in numba's compiler and the
number of compilations (cache misses) each entry caused.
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
"""(label, parameter set, overrides) of each warm-up run."""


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
    """Run every entry of :data:`WARMUP_SETS` for :data:`WARMUP_STEPS` steps; ``progress``
    is called with (label, index, count) before each."""
    from exudyn_gearbox import _compiled
    from exudyn_gearbox.parameters import load_run
    from exudyn_gearbox.simulation import simulate, with_overrides

    entries = []
    for k, (label, name, overrides) in enumerate(WARMUP_SETS):
        if progress is not None:
            progress(label, k, len(WARMUP_SETS))
        start, compiled, misses = time.perf_counter(), _compiled.compile_seconds(), _compiled.compilations()
        base = load_run(name)
        simulate(with_overrides(base, overrides, t_end=WARMUP_STEPS * base.solver.dt), backend="numpy")
        entries.append(WarmupEntry(label, _compiled.compile_seconds() - compiled,
                                   _compiled.compilations() - misses, time.perf_counter() - start))
    return entries
