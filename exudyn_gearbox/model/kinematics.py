"""Nominal shaft kinematics: the rigid-body angle and speed of each shaft over time.

The model's rotation DOFs (``theta_pin``, ``theta_ge``, ...) are the vibration about the
nominal rotation; the nominal rotation itself is given by the operating point. This module is
the one place that turns the operating data into shaft angles and speeds over a time axis:

* :func:`shaft_kinematics`: angle and speed of the input and output shafts for an input-shaft
  speed that is piecewise linear in time (held after its last point), and the gear ratio;
* :func:`nominal_kinematics`: the same for a system, from its operating data;
* :data:`NOMINAL_CHANNELS`: the output channels ``angle_input``, ``angle_output`` [rad] and
  ``speed_input``, ``speed_output`` [Hz] (source ``"nominal"``) that the channel registry of
  the paper's gearbox and of a one-stage train holds, evaluated from the time axis by
  :func:`nominal_rows`;
* :func:`shaft_channels`: those of a larger gear train, one angle and one speed per shaft,
  ``angle_<shaft>`` [rad] and ``speed_<shaft>`` [Hz] (:func:`train_shaft_ratios`).

Every run today is at constant speed: the speed profile of a system is one point,
``((0.0,), (f_r1,))``, so the angles are ``2 pi f_r1 t`` and ``2 pi f_r1 (z1 / z2) t``
(:func:`speed_profile`). A speed profile only changes that function's output: the angle is
always 2 pi times the integral of the speed, integrated exactly for a piecewise-linear speed.

Every nominal channel is its shaft's speed ratio (:func:`shaft_ratios`: speed over the input
speed) times the input shaft's angle or speed, so the input shaft's channels are those of the
profile itself, bit for bit.

Sign convention: for the paper's gearbox and a one-stage train each angle counts positive in
its own shaft's sense of rotation (the gear turns the other way round from the pinion); for a
larger train every angle and speed is signed, > 0 counterclockwise seen from +z (the train's
convention, ``docs/gear_trains.md``): a shaft that turns clockwise has a negative speed and a
decreasing angle. The angles are unwrapped (they grow without bound).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from exudyn_gearbox.model.components import Channel
from exudyn_gearbox.parameters.train_kinematics import shaft_layout

__all__ = ["NOMINAL_CHANNELS", "ShaftKinematics", "input_shaft_motion", "nominal_kinematics", "nominal_rows",
           "shaft_channels", "shaft_kinematics", "shaft_ratios", "speed_profile", "train_shaft_ratios",
           "with_nominal_channels"]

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


def shaft_channels(shafts) -> tuple[Channel, ...]:
    """The nominal channels of a gear train's shafts (names in ``shafts``, in order): every
    ``angle_<shaft>`` [rad], then every ``speed_<shaft>`` [Hz], signed (> 0 counterclockwise)."""
    angles = tuple(Channel(f"angle_{s}", "rad", f"nominal angle of shaft {s}, 2 pi times the integral of its "
                           "signed speed (> 0 counterclockwise), unwrapped", "nominal", f"angle_{s}") for s in shafts)
    speeds = tuple(Channel(f"speed_{s}", "Hz", f"nominal signed rotation speed of shaft {s} (> 0 "
                           "counterclockwise), its speed ratio times the input speed", "nominal", f"speed_{s}")
                   for s in shafts)
    return angles + speeds


def train_shaft_ratios(train, paper_labels: bool) -> dict[str, float]:
    """Label of each shaft's nominal channels -> its speed over the input speed [-], of a gear
    train. ``paper_labels`` (a one-stage train, which keeps today's names): ``{"input": 1,
    "output": z_driver / z_driven}``, today's ratio and sign; otherwise each shaft's name -> its
    signed ratio (exact fraction of the teeth, rounded once; > 0 counterclockwise)."""
    if paper_labels:
        pair = train.pair(train.meshes[0].name)
        return {"input": 1.0, "output": pair.teeth_pinion / pair.teeth_gear}
    ratios = shaft_layout(train).ratios
    return {s.name: float(ratios[s.name]) for s in train.shafts}


def shaft_ratios(system) -> dict[str, float]:
    """Label of each shaft's nominal channels -> its speed over the input speed [-]: a gear
    train's ``nominal_shaft_ratios`` (:func:`train_shaft_ratios`), else the paper's two shafts,
    ``{"input": 1, "output": z1 / z2}``."""
    ratios = getattr(system, "nominal_shaft_ratios", None)
    if ratios is not None:
        return dict(ratios)
    gear = system.params.gear
    return {"input": 1.0, "output": gear.teeth_pinion / gear.teeth_gear}


def input_shaft_motion(time, knot_times, knot_speeds) -> tuple[np.ndarray, np.ndarray]:
    """Angle [rad] (unwrapped, 0 at t = 0) and speed [Hz] of the input shaft at ``time`` [s] for
    a piecewise-linear speed (:func:`shaft_kinematics`, whose parameters these are)."""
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
    return 2.0 * math.pi * revolutions, speed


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
    angle, speed = input_shaft_motion(t, knot_times, knot_speeds)
    return ShaftKinematics(t, angle, ratio * angle, speed, ratio * speed)


def speed_profile(system) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """The input-shaft speed profile of ``system``: (times [s], speeds [Hz]) of its points.

    A run at the constant speed ``operating.input_speed`` has one point; one with an
    ``[operating.speed_profile]`` that profile's points."""
    op = getattr(getattr(system, "params", None), "operating", None)
    profile = getattr(op, "speed_profile", None)
    if profile is not None:
        return tuple(profile.times), tuple(profile.speeds)
    return (0.0,), (float(system.input_speed),)


def nominal_kinematics(system, time) -> ShaftKinematics:
    """The nominal kinematics of the input and output shafts of ``system`` (the paper's
    gearbox or a one-stage train) at ``time`` [s] (:func:`shaft_kinematics` of its
    :func:`speed_profile` and its gear ratio z1 / z2)."""
    times, speeds = speed_profile(system)
    ratios = shaft_ratios(system)
    if set(ratios) != {"input", "output"}:
        raise ValueError(f"nominal_kinematics: the input and output shafts of a one-stage system; this one has "
                         f"the shafts {', '.join(ratios)} (use nominal_rows)")
    return shaft_kinematics(time, times, speeds, ratios["output"])


def nominal_rows(system, channels, time) -> np.ndarray:
    """Rows (n_nominal, n_samples) of the channels of source ``"nominal"`` among ``channels``
    (:class:`~exudyn_gearbox.model.components.Channel` objects, in their order) at ``time`` [s]."""
    keys = [ch.key for ch in channels if ch.source == "nominal"]
    t = np.asarray(time, dtype=float)
    if not keys:
        return np.zeros((0, t.size))
    angle, speed = input_shaft_motion(t, *speed_profile(system))
    ratios = shaft_ratios(system)
    rows = []
    for key in keys:
        kind, _, label = key.partition("_")
        if kind not in ("angle", "speed") or label not in ratios:
            raise KeyError(f"no nominal channel {key!r}; nominal channels: "
                           + ", ".join(f"{k}_{s}" for k in ("angle", "speed") for s in ratios))
        base = angle if kind == "angle" else speed
        rows.append(base if ratios[label] == 1.0 else ratios[label] * base)  # the input shaft's: bit for bit
    return np.ascontiguousarray(np.array(rows, dtype=float).reshape(len(keys), t.size))


def with_nominal_channels(channels, nominal=NOMINAL_CHANNELS) -> tuple[Channel, ...]:
    """A channel registry (tuple of Channel) followed by the nominal channels ``nominal``
    (:data:`NOMINAL_CHANNELS`, or a train's :func:`shaft_channels`); a component channel of the
    same name as a nominal one is refused (ValueError, as :func:`~exudyn_gearbox.
    model.components.assemble` refuses a name declared twice)."""
    channels, nominal = tuple(channels), tuple(nominal)
    clash = sorted({ch.name for ch in channels} & {ch.name for ch in nominal})
    if clash:
        raise ValueError(f"channel names declared twice: {clash} (every system has the nominal shaft "
                         "channels of exudyn_gearbox.model.kinematics)")
    return channels + nominal
