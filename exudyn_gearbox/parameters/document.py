"""The parameter document: a parameter set as the nested dict of a complete parameter file.

:func:`parameters_document` writes a :class:`GearboxParameters` in the layout the loader reads
(:func:`~exudyn_gearbox.parameters.loading.parameters_from_dict`, the shipped
``sets/*.toml``): the tables ``gear`` (with ``errors`` and ``crack``), ``shafts`` (the shaft
geometries, their segments as tables), ``operating``, ``solver`` (with its backend sub-tables
``numpy``, ``exudyn``), ``outputs`` and ``bearings`` by label (``"1"`` ...), with ``defect``;
every model option under its TOML key in its table (``gear.contact_loss``, ``shafts.model``,
``bearings.1.resonator_direction``, ...); angles in degrees under their ``_deg`` keys; and
the top-level ``name``, ``base`` and ``paper_case``. Optional values that are absent (None)
are left out, as in a file; ``source`` tables are not written.

It is the exact inverse of the loader: ``parameters_from_dict(parameters_document(p), ...)``
equals ``p`` in every field, and its document is the same document again. A result file
records it as ``metadata["parameters"]`` (``exudyn-gearbox simulate --params RUN.npz`` reads
it back: :func:`parameters_from_result`), a sweep's parameter hash is computed from it, and the
override machinery edits it.

Degrees: each angle is written as the shortest decimal number of degrees whose
``math.radians`` is the stored radian value exactly (20.0 for ``math.radians(20)``). Every
angle that was read in degrees (all of a file's, a ``--set``'s, a result's) converts back
exactly; of radian values computed otherwise (``dataclasses.replace(gear, pressure_angle=x)``)
about 1 in 10 is no ``math.radians`` of any float, and is written as the nearest degrees, so
that it reads back 1 ulp off.
"""

from __future__ import annotations

import copy
import dataclasses
import math
from pathlib import Path

from exudyn_gearbox.errors import GearboxError, ParameterError
from exudyn_gearbox.parameters.core import GearboxParameters
from exudyn_gearbox.parameters.loading import (
    _SECTIONS,
    SHIPPED_SETS,
    _angle_fields,
    bearing_labels,
    parameters_from_dict,
)

DOCUMENT_FORMAT = 1
"""``metadata["parameters_format"]`` of a result whose ``metadata["parameters"]`` is a
parameter document (results of earlier versions held the dataclass fields, in radians)."""

RESULT_SUFFIXES = (".npz", ".csv")
"""Suffixes of result files, which ``--params`` reads the parameters of."""

_NEIGHBOURS = 8  # floats either side of math.degrees(x) tried when no short decimal fits


def exact_degrees(angle: float) -> float:
    """Degrees [deg] of ``angle`` [rad]: the shortest decimal d with ``math.radians(d) == angle``.

    Falls back to the nearest float to ``math.degrees(angle)`` that converts back exactly, then
    to ``math.degrees(angle)`` itself (see the module docstring).
    """
    degrees = math.degrees(angle)
    for digits in range(1, 18):
        candidate = float(f"{degrees:.{digits}g}")
        if math.radians(candidate) == angle:
            return candidate
    for direction in (math.inf, -math.inf):
        candidate = degrees
        for _ in range(_NEIGHBOURS):
            candidate = math.nextafter(candidate, direction)
            if math.radians(candidate) == angle:
                return candidate
    return degrees


def _table(obj: object) -> dict:
    """The TOML table of one parameter dataclass (angles under ``<name>_deg``, None left out)."""
    angles = _angle_fields(type(obj))
    out: dict[str, object] = {}
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        if f.name.startswith("_") or value is None:
            continue
        if f.metadata.get("subtables"):  # [solver.numpy], [solver.exudyn]
            out.update(copy.deepcopy(value))
        elif f.name in angles:
            out[f"{f.name}_deg"] = exact_degrees(value)
        else:
            out[f.name] = _value(value)
    return out


def _value(value: object) -> object:
    """A field's value in TOML terms: a sub-table, a list (of tables), or the value itself."""
    if dataclasses.is_dataclass(value):
        return _table(value)
    if isinstance(value, (tuple, list)):
        return [_value(v) for v in value]
    return value


def parameters_document(params: GearboxParameters) -> dict:
    """The complete parameter file of ``params`` as a nested dict (see the module docstring).

    JSON- and TOML-serialisable (str, bool, int, float, lists and tables only).
    """
    doc: dict[str, object] = {"name": params.name, "base": params.base, "paper_case": params.paper_case}
    for section in _SECTIONS:
        doc[section] = _table(getattr(params, section))
    doc["bearings"] = {label: _table(b) for label, b in zip(bearing_labels(len(params.bearings)),
                                                             params.bearings)}
    for table, entries in params.options.table_entries().items():
        if table == "bearings":
            for label, values in entries.items():
                doc["bearings"][label].update(values)
        else:
            doc[table].update(entries)
    return doc


def parameters_from_document(doc: object, origin: str) -> GearboxParameters:
    """The parameter set of a complete document (as :func:`parameters_document` writes it).

    ``origin`` names where it came from in messages; its ``base`` must be a shipped set.
    """
    if not isinstance(doc, dict):
        raise ParameterError(f"{origin}: the parameters must be a table, not {type(doc).__name__}")
    base = doc.get("base", "default")
    if base not in SHIPPED_SETS:
        raise ParameterError(f"{origin}: base = {base!r}: must be one of {', '.join(SHIPPED_SETS)}")
    return parameters_from_dict(doc, origin, base=base)


def parameters_from_result(path: str | Path) -> GearboxParameters:
    """The parameter set a result file (``.npz`` or ``.csv`` written by ``simulate --out``) was
    run with, from its ``metadata["parameters"]``; one-line :class:`ParameterError` for a file
    that is not a result file or whose metadata holds no parameter document."""
    from exudyn_gearbox.results import read_metadata

    where = f"result file {str(path)!r}"
    try:
        meta = read_metadata(path)
    except ParameterError:
        raise
    except GearboxError as exc:
        raise ParameterError(f"--params: {exc}") from None
    if meta.get("parameters_format") != DOCUMENT_FORMAT:
        raise ParameterError(f"--params: {where} records no complete parameter set (metadata "
                             f"parameters_format = {meta.get('parameters_format')!r}, expected "
                             f"{DOCUMENT_FORMAT}: written by an earlier version?); run it again from its "
                             "parameter file")
    try:
        return parameters_from_document(meta.get("parameters"), "metadata['parameters']")
    except ParameterError as exc:
        raise ParameterError(f"--params: {where}: {exc}") from None
