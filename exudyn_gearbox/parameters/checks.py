"""Validation helpers of the parameter dataclasses: one-line :class:`ParameterError` messages
naming the field (with its table label) and the allowed range, and the angle conventions.

Angles are stored in radians; the fields marked with :data:`ANGLE` metadata are given in
degrees in TOML files and override paths, under the field name with ``_deg`` appended.
"""

from __future__ import annotations

import math

from exudyn_gearbox.errors import ParameterError

#: Field metadata of an angle: stored in radians, written in degrees under ``<name>_deg``.
ANGLE = {"angle": True}


def check_positive(obj: object, *names: str) -> None:
    for name in names:
        value = getattr(obj, name)
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
            raise ParameterError(
                f"{label_prefix(obj)}{name} = {value!r}: must be a finite number > 0"
            )


def check_non_negative(obj: object, *names: str) -> None:
    for name in names:
        value = getattr(obj, name)
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
            raise ParameterError(
                f"{label_prefix(obj)}{name} = {value!r}: must be a finite number >= 0"
            )


def check_finite(obj: object, *names: str) -> None:
    for name in names:
        value = getattr(obj, name)
        if not (isinstance(value, (int, float)) and math.isfinite(value)):
            raise ParameterError(f"{label_prefix(obj)}{name} = {value!r}: must be a finite number")


def check_int_at_least(obj: object, name: str, minimum: int) -> None:
    value = getattr(obj, name)
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise ParameterError(f"{label_prefix(obj)}{name} = {value!r}: must be an integer >= {minimum}")


#: Upper limits of the geometric angles [deg] (also used to spot radians typed as degrees:
#: :func:`~exudyn_gearbox.physics.validity.angle_unit_warnings`).
PRESSURE_ANGLE_MAX_DEG = 45.0
CONTACT_ANGLE_MAX_DEG = 45.0
CRACK_ANGLE_MAX_DEG = 90.0

#: Largest |value| of a phase or position angle [deg]: whole turns beyond it add nothing, and
#: a huge value loses the angle itself to rounding (1e300 deg keeps no digit below one turn).
PHASE_LIMIT_DEG = 360.0


def check_angle(obj: object, name: str, low_deg: float, high_deg: float, *, low_open: bool = False,
                 high_open: bool = False, what: str = "") -> None:
    """Refuse an angle field (stored in radians) outside its range [low_deg, high_deg] (open
    ends as flagged), naming the key the user typed (``<name>_deg``) and the value in degrees."""
    value = getattr(obj, name)
    ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
    if ok:
        low, high = math.radians(low_deg), math.radians(high_deg)
        ok = (low < value if low_open else low <= value) and (value < high if high_open else value <= high)
    if not ok:
        shown = f"{math.degrees(value):.6g}" if isinstance(value, (int, float)) else repr(value)
        raise ParameterError(f"{label_prefix(obj)}{name}_deg = {shown}: must be in "
                             f"{'(' if low_open else '['}{low_deg:g}, {high_deg:g}{')' if high_open else ']'}"
                             f" deg{what}")


def check_phase(obj: object, *names: str) -> None:
    """Refuse phase or position angles outside +-:data:`PHASE_LIMIT_DEG`."""
    for name in names:
        check_angle(obj, name, -PHASE_LIMIT_DEG, PHASE_LIMIT_DEG,
                     what=" (an angle of position or phase: add or remove whole turns)")


def label_prefix(obj: object) -> str:
    label = getattr(obj, "_label", None)
    return f"{label}." if label else ""
