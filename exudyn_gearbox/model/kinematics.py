"""Nominal shaft kinematics: the rigid-body angle and speed of each shaft over time.

The model's rotation DOFs (``theta_pin``, ``theta_ge``, ...) are the vibration about the
nominal rotation; the nominal rotation itself is given by the operating point. This module is
the one place that turns the operating data into shaft angles and speeds over a time axis:

* :func:`shaft_kinematics`: angle and speed of the input and output shafts for an input-shaft
  speed that is piecewise linear in time (held after its last point), and the gear ratio;
* :func:`nominal_kinematics`: the same for a system, from its operating data;
* :data:`NOMINAL_CHANNELS`: the output channels ``angle_input``, ``angle_output`` [rad] and
  ``speed_input``, ``speed_output`` [Hz] (source ``"nominal"``) that every system's channel
  registry holds, evaluated from the time axis by :func:`nominal_rows`.

Every run today is at constant speed: the speed profile of a system is one point,
``((0.0,), (f_r1,))``, so the angles are ``2 pi f_r1 t`` and ``2 pi f_r1 (z1 / z2) t``
(:func:`speed_profile`). A speed profile only changes that function's output: the angle is
always 2 pi times the integral of the speed, integrated exactly for a piecewise-linear speed.

Sign convention: each angle counts positive in its own shaft's sense of rotation (the gear
turns the other way round from the pinion); the angles are unwrapped (they grow without bound).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from exudyn_gearbox.model.components import Channel

__all__ = ["NOMINAL_CHANNELS", "ShaftKinematics", "nominal_kinematics", "nominal_rows", "shaft_kinematics",
           "speed_profile", "with_nominal_channels"]

NOMINAL_CHANNELS = (
    Channel("angle_input", "rad", "nominal angle of the input (pinion) shaft, 2 pi times the integral of "
            "its speed, unwrapped", "nominal", "angle_input"),
    Channel("angle_output", "rad", "nominal angle of the output (gear) shaft, 2 pi times the integral of "
            "its speed, unwrapped", "nominal", "angle_output"),
    Channel("speed_input", "Hz", "nominal rotation speed of the input (pinion) shaft, f_r1", "nominal",
            "speed_input"),
    Channel("speed_output", "Hz", "nominal rotation speed of the output (gear) shaft, f_r2 = f_r1 z1 / z2",
            "nominal", "speed_output"),
)
"""The tacho and speed channels of every system (source ``"nominal"``: computed from the time
axis and the operating data, not from the state)."""


@dataclass(frozen=True)
class ShaftKinematics:
    """Nominal angles [rad] and speeds [Hz] of the input and output shafts at the times of a run.

    Attributes
    ----------
    time : np.ndarray
        [s].
    angle_input, angle_output : np.ndarray
        [rad], unwrapped; 0 at t = 0.
    speed_input, speed_output : np.ndarray
        [Hz] (revolutions per second).
    """

    time: np.ndarray
    angle_input: np.ndarray
    angle_output: np.ndarray
    speed_input: np.ndarray
    speed_output: np.ndarray

    def channel(self, key: str) -> np.ndarray:
        """The values of the nominal channel ``key`` (a name of :data:`NOMINAL_CHANNELS`)."""
        if key not in _KEYS:
            raise KeyError(f"no nominal channel {key!r}; nominal channels: {', '.join(_KEYS)}")
        return getattr(self, key)


_KEYS = tuple(ch.key for ch in NOMINAL_CHANNELS)


def shaft_kinematics(time, knot_times, knot_speeds, ratio: float) -> ShaftKinematics:
    """Angles and speeds of both shafts for a piecewise-linear input-shaft speed.

    Parameters
    ----------
    time : array_like
        Sample times [s], >= 0.
    knot_times : sequence of float
        Times of the profile's points [s]: increasing, the first 0.
    knot_speeds : sequence of float
        Input-shaft speed at those times [Hz]; linear in between, held after the last point.
    ratio : float
        Output over input speed, z1 / z2 [-].

    Returns
    -------
    ShaftKinematics
        ``speed_input`` = f(t); ``angle_input`` = 2 pi int_0^t f dt, integrated exactly (the
        integral of a linear piece is a quadratic); the output shaft's are ``ratio`` times those.
        A one-point profile gives ``2 pi f t`` and ``f`` exactly.
    """
    t = np.asarray(time, dtype=float)
    tk = np.asarray(knot_times, dtype=float)
    fk = np.asarray(knot_speeds, dtype=float)
    if tk.ndim != 1 or tk.shape != fk.shape or tk.size == 0:
        raise ValueError(f"speed profile: times and speeds must be equal-length lists (got {tk.shape} and "
                         f"{fk.shape})")
    if tk[0] != 0.0 or np.any(np.diff(tk) <= 0.0):
        raise ValueError(f"speed profile: times must increase from 0 (got {tk.tolist()})")
    # per piece k (from tk[k]): speed fk[k] + slope[k] (t - tk[k]); the last piece is held
    slope = np.append(np.diff(fk) / np.diff(tk), 0.0)
    revs_at_knot = np.concatenate(([0.0], np.cumsum(0.5 * (fk[:-1] + fk[1:]) * np.diff(tk))))
    k = np.clip(np.searchsorted(tk, t, side="right") - 1, 0, tk.size - 1)
    tau = t - tk[k]
    speed = fk[k] + slope[k] * tau
    revolutions = revs_at_knot[k] + fk[k] * tau + 0.5 * slope[k] * tau * tau
    angle = 2.0 * math.pi * revolutions
    return ShaftKinematics(t, angle, ratio * angle, speed, ratio * speed)


def speed_profile(system) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """The input-shaft speed profile of ``system``: (times [s], speeds [Hz]) of its points.

    Today every run is at the constant speed ``operating.input_speed``: one point."""
    return (0.0,), (float(system.input_speed),)


def nominal_kinematics(system, time) -> ShaftKinematics:
    """The nominal shaft kinematics of ``system`` at ``time`` [s] (:func:`shaft_kinematics` of
    its :func:`speed_profile` and its gear ratio z1 / z2)."""
    times, speeds = speed_profile(system)
    gear = system.params.gear
    return shaft_kinematics(time, times, speeds, gear.teeth_pinion / gear.teeth_gear)


def nominal_rows(system, channels, time) -> np.ndarray:
    """Rows (n_nominal, n_samples) of the channels of source ``"nominal"`` among ``channels``
    (:class:`~exudyn_gearbox.model.components.Channel` objects, in their order) at ``time`` [s]."""
    keys = [ch.key for ch in channels if ch.source == "nominal"]
    t = np.asarray(time, dtype=float)
    if not keys:
        return np.zeros((0, t.size))
    kin = nominal_kinematics(system, t)
    return np.ascontiguousarray(np.array([kin.channel(key) for key in keys], dtype=float).reshape(len(keys), t.size))


def with_nominal_channels(channels) -> tuple[Channel, ...]:
    """A channel registry (tuple of Channel) followed by :data:`NOMINAL_CHANNELS`; a component
    channel of the same name as a nominal one is refused (ValueError, as :func:`~exudyn_gearbox.
    model.components.assemble` refuses a name declared twice)."""
    channels = tuple(channels)
    clash = sorted({ch.name for ch in channels} & {ch.name for ch in NOMINAL_CHANNELS})
    if clash:
        raise ValueError(f"channel names declared twice: {clash} (every system has the nominal shaft "
                         "channels of exudyn_gearbox.model.kinematics)")
    return channels + NOMINAL_CHANNELS
