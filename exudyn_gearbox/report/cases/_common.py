"""Helpers shared by the report's cases: number formatting, figure saving, verdicts, spectra,
the bearings a case names, the linearised system's natural frequencies."""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg", force=False)
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from exudyn_gearbox import analysis  # noqa: E402
from exudyn_gearbox.signal import Spectrum  # noqa: E402

DPI = 110
SIGNAL = "a_r1"
"""The paper's signal: the resonator acceleration of bearing 1 (index 0 of the bearings)."""
SIGNAL_BEARING = 0


def fmt(x, digits: int = 4) -> str:
    """A number for a table cell; None and non-finite values are "n/a"."""
    if x is None:
        return "n/a"
    if isinstance(x, str):
        return x
    if isinstance(x, (bool, np.bool_)):
        return "yes" if x else "no"
    if not math.isfinite(x):
        return "n/a"
    if x == 0:
        return "0"
    return f"{x:.{digits}g}"


def save(fig, out_dir: Path, name: str) -> str:
    """Write ``fig`` as ``out_dir/name`` (PNG) and close it; returns ``name``."""
    fig.savefig(Path(out_dir) / name, dpi=DPI)
    plt.close(fig)
    return name


def truncate(spec: Spectrum, f_max: float) -> Spectrum:
    """The part of ``spec`` up to ``f_max`` [Hz] (one bin beyond)."""
    n = int(np.searchsorted(spec.frequency, f_max)) + 1
    return Spectrum(spec.frequency[:n].copy(), spec.amplitude[:n].copy(), spec.channel, spec.input_speed,
                    spec.t_start, spec.t_end, spec.window, spec.unit)


def checks_sentence(checks: dict) -> str:
    """The findings line listing each named check with yes / no."""
    return "Checks: " + "; ".join(f"{k}: {'yes' if v else 'no'}" for k, v in checks.items()) + "."


def verdict(parts: list[bool]) -> str:
    """All checks pass: reproduced; some: partly; none: not reproduced."""
    if parts and all(parts):
        return "reproduced"
    if any(parts):
        return "partly"
    return "not reproduced"


def candidate_frequencies(run: dict) -> dict:
    """Named frequencies a sideband spacing may match (:func:`analysis.candidate_frequencies`)."""
    return analysis.candidate_frequencies(run["f_r1"], run["f_r2"], run["bearing_frequencies"])


def other_shaft_bearing(run: dict) -> int | None:
    """Index of the first bearing on the other shaft than the signal's bearing (None: none)."""
    speeds = run["bearing_shaft_speeds_hz"]
    f0 = speeds[SIGNAL_BEARING]
    return next((j for j, f in enumerate(speeds) if abs(f - f0) > 1e-9 * f0), None)


def bearing_label(j: int) -> str:
    """The label of bearing index ``j`` (``[bearings.<j+1>]``)."""
    return str(j + 1)


def eigenvalues(system) -> np.ndarray:
    """Eigenvalues [1/s] of the system linearised at its static equilibrium."""
    from exudyn_gearbox.model.linearization import linearized_matrices, state_matrix, static_equilibrium

    t0, q0 = static_equilibrium(system)
    return np.linalg.eigvals(state_matrix(*linearized_matrices(system, q0, np.zeros_like(q0), t0)))


def natural_frequencies(params) -> list[float]:
    """Damped natural frequencies [Hz] of the linearised system (oscillatory modes); [] on failure."""
    from exudyn_gearbox.model.system import build_system

    try:
        lam = eigenvalues(build_system(params))
    except Exception:  # noqa: BLE001 - the table column is then "n/a"
        return []
    lam = lam[lam.imag > 1e-6 * np.max(np.abs(lam))]
    return sorted(float(x) for x in lam.imag / (2 * np.pi))


def run_failed(outputs: dict, keys) -> str | None:
    """The errors of the needed tasks that failed, as one line; None if all ran."""
    failed = [f"{'/'.join(str(k) for k in key)}: {outputs[key]['error']}" for key in keys
              if isinstance(outputs.get(key), dict) and "error" in outputs[key]]
    missing = [key for key in keys if key not in outputs]
    if missing:
        failed += [f"{'/'.join(str(k) for k in key)}: not run" for key in missing]
    return "a run this case needs failed: " + "; ".join(failed) if failed else None


def train_skip(ctx, why: str) -> str | None:
    """The reason (one sentence) a generic case does not run on the report's set when that set is
    a gear train, ``why`` saying what of the paper's one-pair format it needs; None on a set of
    today's format. A case's ``not_applicable(ctx)`` returns it (:mod:`~exudyn_gearbox.report.runner`)."""
    from exudyn_gearbox.parameters.train_run import is_train

    if not is_train(ctx.params):
        return None
    return f"not run on the gear train {ctx.label}: {why}"


def set_pair(params):
    """(the :class:`~exudyn_gearbox.parameters.core.GearParams` of the set's pair, a label): today's
    ``gear``, a gear train's first mesh (``train.pair``), or a planetary stage's sun-planet pair,
    named."""
    from exudyn_gearbox.parameters.train_run import is_train

    if not is_train(params):
        return params.gear, ""
    if params.planetary:  # a planetary stage: its sun-planet mesh, whose table is the system's mesh_table
        from exudyn_gearbox.parameters.planetary import stage_pair

        stage = params.planetary[0]
        return stage_pair(params, stage, "sun"), f"the sun-planet mesh of the planetary stage {stage.name}"
    mesh = params.meshes[0]
    return params.pair(mesh.name), f"mesh {mesh.name} ({mesh.driver} -> {mesh.driven}) of the gear train"
