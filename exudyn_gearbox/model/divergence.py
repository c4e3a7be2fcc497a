"""The bounds that declare a run diverged, and the test of a state against them.

Shared by every backend, so that the same parameter set is stopped with the same message
whichever engine runs it: :func:`state_limits` gives the per-DOF bounds, :func:`diverged` the
test of the backends' Python paths (the compiled loops code the same test per DOF).
"""

from __future__ import annotations

import numpy as np

TRANSLATION_LIMIT = 1e-3
"""[m] A translation beyond 1 mm is far outside this model's physics: the run has diverged."""

ROTATION_LIMIT = 1.0
"""[rad] Vibratory angles beyond 1 rad mean divergence (the nominal rotation is not in the state)."""


def state_limits(system) -> np.ndarray:
    """Per-DOF bound (n,) beyond which a run counts as diverged [m] or [rad]."""
    return np.array([ROTATION_LIMIT if system.dofs.is_rotation(n) else TRANSLATION_LIMIT
                     for n in system.dof_names])


def diverged(q: np.ndarray, v: np.ndarray, limits: np.ndarray) -> np.ndarray:
    """Where a state has diverged: q or v not finite, or |q| > ``limits`` (:func:`state_limits`,
    [m] or [rad]); a boolean array of q's shape (one state (n,) or a history (steps, n)).

    The one test of both backends' Python paths; the compiled loops (``rk4_chunk`` and
    ``exudyn_force``) call its per-coordinate form,
    :func:`~exudyn_gearbox.model.kernel_templates.state_status`, as compiled code cannot call
    this vectorised function.
    """
    return ~np.isfinite(q) | ~np.isfinite(v) | (np.abs(q) > limits)
