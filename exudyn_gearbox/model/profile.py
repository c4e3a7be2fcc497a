"""The speed profile as data for the compiled code (issue 25): the table that
:func:`~exudyn_gearbox.model.kernel_templates.nominal_time` reads.

A run with an ``[operating.speed_profile]`` appends :func:`profile_table` to its force data
and names its offset in the plan (``PLAN_PROFILE``); the generated dispatchers then hand every
force term the nominal time tau(t) = int_0^t f dt / f(0) in place of t, so that each phase
(packed as a rate at the start speed f(0) times t) becomes the integral of its own rate. A run
at constant speed has no table (``PLAN_PROFILE`` = -1) and its terms see t itself, bit for bit.
The same profile is data, not code: two profiles compile nothing new.
"""

from __future__ import annotations

import numpy as np

__all__ = ["profile_table", "system_speed_profile"]


def profile_table(times, speeds) -> np.ndarray:
    """The table of the piecewise-linear speed (``times`` [s], from 0, increasing; ``speeds``
    [Hz], > 0; held after the last point): n, the n times, the n ratios s_k = f_k / f_0 [-], the
    n nominal times tau_k = int_0^{t_k} s dt [s] and the n slopes of s [1/s] (the last 0)."""
    tk = np.asarray(times, dtype=float)
    s = np.asarray(speeds, dtype=float) / float(speeds[0])
    dt = np.diff(tk)
    slope = np.append(np.diff(s) / dt, 0.0)
    tau = np.concatenate(([0.0], np.cumsum(0.5 * (s[:-1] + s[1:]) * dt)))
    return np.concatenate(([float(tk.size)], tk, s, tau, slope))


def system_speed_profile(system):
    """The :class:`~exudyn_gearbox.parameters.profiles.SpeedProfile` of a system's operating
    point, or None (constant speed; also for a system whose operating data has none)."""
    op = getattr(getattr(system, "params", None), "operating", None)
    return getattr(op, "speed_profile", None)
