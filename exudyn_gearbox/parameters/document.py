"""The parameter document: what a parameter file describes, as the nested dict of a complete file.

:func:`parameters_document` writes a :class:`~exudyn_gearbox.parameters.run_setup.RunSetup`
in the layout the loader reads (:func:`~exudyn_gearbox.parameters.loading.run_from_dict`, the
shipped ``sets/*.toml``): the tables ``gear`` (with ``errors`` and ``crack``), ``shafts`` (the
shaft geometries, their segments as tables), ``operating``, ``solver`` (with its backend
sub-tables ``numpy``, ``exudyn``), ``outputs`` and ``bearings`` by label (``"1"`` ...), with
``defect``; every model option under its TOML key in its table (``gear.contact_loss``,
``shafts.model``, ``bearings.1.resonator_direction``, ``solver.coupling``, ...); angles in
degrees under their ``_deg`` keys; and the top-level ``name``, ``base`` and ``paper_case``.
Optional values that are absent (None) are left out, as in a file; ``source`` tables are not
written. :func:`physics_document` writes the physics alone (a ``solver`` table of the model
options only, no ``outputs``), which :func:`~exudyn_gearbox.parameters.loading.parameters_from_dict`
reads back.

It is the exact inverse of the loader: ``run_from_dict(parameters_document(s), ...)`` equals
``s`` in every field, and its document is the same document again. A result file records it
as ``metadata["parameters"]`` (``exudyn-gearbox simulate --params RUN.npz`` reads it back:
:func:`~exudyn_gearbox.parameters.loading.run_from_result`), a sweep's parameter hash is
computed from it, and the override machinery edits it.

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

from exudyn_gearbox.parameters.core import GearboxParameters
from exudyn_gearbox.parameters.loading import (  # noqa: F401 - DOCUMENT_FORMAT, RESULT_SUFFIXES re-exported
    DOCUMENT_FORMAT,
    RESULT_SUFFIXES,
    RUN_SECTIONS,
    SECTIONS,
    angle_fields,
    bearing_labels,
)
from exudyn_gearbox.parameters.run_setup import RunSetup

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


def table_of(obj: object) -> dict:
    """The TOML table of one parameter dataclass (angles under ``<name>_deg``, None left out)."""
    angles = angle_fields(type(obj))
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
        return table_of(value)
    if isinstance(value, (tuple, list)):
        return [_value(v) for v in value]
    return value


def _document(params: GearboxParameters, run: RunSetup | None) -> dict:
    doc: dict[str, object] = {"name": params.name, "base": params.base, "paper_case": params.paper_case}
    for section in SECTIONS:
        if section not in RUN_SECTIONS:
            doc[section] = table_of(getattr(params, section))
        elif run is not None:
            doc[section] = table_of(getattr(run, section))
        elif section == "solver":
            doc[section] = {}  # the model options only (below)
    doc["bearings"] = {label: table_of(b) for label, b in zip(bearing_labels(len(params.bearings)),
                                                             params.bearings)}
    for name, entries in params.options.table_entries().items():
        if name == "bearings":
            for label, values in entries.items():
                doc["bearings"][label].update(values)
        else:
            doc[name].update(entries)
    return doc


def parameters_document(setup: RunSetup) -> dict:
    """The complete parameter file of ``setup`` as a nested dict (see the module docstring).

    JSON- and TOML-serialisable (str, bool, int, float, lists and tables only).
    """
    if not isinstance(setup, RunSetup):
        raise TypeError(f"parameters_document takes a RunSetup (physics_document: the physics alone), "
                        f"not {type(setup).__name__}")
    from exudyn_gearbox.parameters.train_run import is_train, train_run_document

    if is_train(setup.params):  # a gear train: its train file with the setup's [solver], [outputs]
        return train_run_document(setup)
    return _document(setup.params, setup)


def physics_document(params: GearboxParameters) -> dict:
    """The document of the physics alone: :func:`parameters_document` without the solver
    settings (``solver`` holds the model options ``coupling`` and ``feedback_gain``) and without
    ``outputs``."""
    return _document(params, None)


def to_toml_dict(part: RunSetup | GearboxParameters) -> dict:
    """The parameter document of a :class:`RunSetup` (:func:`parameters_document`, which
    :func:`~exudyn_gearbox.parameters.loading.run_from_dict` reads back into an equal setup),
    or of a :class:`GearboxParameters` (:func:`physics_document`, read back by
    :func:`~exudyn_gearbox.parameters.loading.parameters_from_dict`)."""
    return parameters_document(part) if isinstance(part, RunSetup) else physics_document(part)
