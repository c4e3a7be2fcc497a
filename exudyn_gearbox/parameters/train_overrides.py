"""A gear train's dotted paths by part name (``--set``), and the train as a complete file.

Paths name the parts: ``meshes.stage2.te_amplitude``, ``bearings.3.radial_clearance``
(bearings by label), ``shafts.middle.model``, ``gears.g2.mass``,
``meshes.stage1.errors.iso1328_grade``, ``shafts.middle.segments.0.length`` (list elements by
a 0-based index), ``defaults.gear.module`` (every gear that does not set its own module),
``operating.input_speed``, ``solver.dt``, ``outputs.channels``; angles only under their
``_deg`` keys, as today. :func:`override_train` sets them in the train's file and reads it
again, so a value is checked as in a file; a path that names nothing is refused with the
nearest valid path.

:func:`train_document` writes a train as a complete file (every part with all its values, no
``defaults``), which :func:`~exudyn_gearbox.parameters.train_loading.train_from_toml` reads
back into an equal train.
"""

from __future__ import annotations

import copy
import dataclasses
import difflib
import typing

from exudyn_gearbox.errors import ParameterError
from exudyn_gearbox.parameters.document import table_of
from exudyn_gearbox.parameters.loading import angle_fields, field_types, nested_dataclass, tuple_item, valid_keys
from exudyn_gearbox.parameters.output_table import OutputSettings
from exudyn_gearbox.parameters.overrides import set_path
from exudyn_gearbox.parameters.profiles import refuse_replaced_constants
from exudyn_gearbox.parameters.run_setup import SolverSettings
from exudyn_gearbox.parameters.train import GearTrain, TrainBearing, TrainOperating
from exudyn_gearbox.parameters.train_loading import (
    DEFAULT_TABLES,
    PART_ARRAYS,
    default_keys,
    part_keys,
    train_from_toml,
)

TOP_LEVEL_VALUES = ("name", "description", "paper_case")
"""The top-level values of a train file (paths of one segment)."""


def train_document(train: GearTrain) -> dict:
    """The complete train file of ``train`` as a nested dict (parts with all their values,
    angles in degrees under ``_deg``, absent optional values left out, no ``source`` tables)."""
    return {
        "name": train.name, "description": train.description, "paper_case": train.paper_case,
        "gears": [table_of(g) for g in train.gears],
        "operating": table_of(train.operating),
        "shafts": [{k: v for k, v in table_of(s).items() if not (k == "segments" and not v)} for s in train.shafts],
        **({"meshes": [table_of(m) for m in train.meshes]} if train.meshes else {}),
        "bearings": [_bearing_table(b) for b in train.bearings],
        **({"planetary": [_planetary_table(p) for p in train.planetary]} if train.planetary else {}),
        "solver": {**copy.deepcopy(train.solver), "coupling": train.coupling, "feedback_gain": train.feedback_gain},
        "outputs": copy.deepcopy(train.outputs),
    }


def _planetary_table(stage) -> dict:
    """A stage's table; a Hertz planet bearing's keys flat beside its ``model``, without the
    resonator it does not have (as the file gives them)."""
    from exudyn_gearbox.parameters.train_loading import UNUSED_RESONATOR

    table = table_of(stage)
    if stage.planet_bearing.model == "hertz":
        params = {k: v for k, v in table_of(stage.planet_bearing.params).items() if k not in UNUSED_RESONATOR}
        table["planet_bearing"] = {"model": "hertz", **params}
    return table


def _bearing_table(b: TrainBearing) -> dict:
    table = {"shaft": b.shaft, **({} if b.position is None else {"position": b.position})}
    if b.model == "spring":
        return {**table, "model": "spring", "stiffness": b.stiffness, "damping": b.damping}
    return {**table, **table_of(b.params), "resonator_direction": b.resonator_direction, "model": b.model}


def override_train(train: GearTrain, overrides: typing.Mapping[str, object]) -> GearTrain:
    """Copy of ``train`` with values set by dotted path (module docstring), checked as the
    file's values are; ``paper_case`` is lost, as by any override today, and ``overrides`` of the
    copy records these after those of ``train``. One-line :class:`ParameterError` for a path
    that names no part or no key (with the nearest valid path) and for a value the train refuses.
    """
    if not overrides:
        return train
    raw = copy.deepcopy(train.toml) if train.toml is not None else train_document(train)
    for path, value in overrides.items():
        set_path(raw, _file_path(train, raw, path), copy.deepcopy(value))
    raw["paper_case"] = False
    new = train_from_toml(raw, train.name)
    refuse_replaced_constants(new, overrides)  # a constant that a profile replaces: as in today's format
    return dataclasses.replace(new, overrides={**train.overrides, **copy.deepcopy(dict(overrides))})


def _file_path(train: GearTrain, raw: dict, path: str) -> str:
    """The path in the train's file (parts by index) of a valid dotted path (parts by name)."""
    where = f"override {path!r}"
    if not isinstance(path, str) or not path:
        raise ParameterError(f"{where}: a path must be a non-empty string like 'meshes.stage1.te_mean'")
    segments = path.split(".")
    head = segments[0]
    if head in TOP_LEVEL_VALUES and len(segments) == 1:
        return path
    if head in ("operating", "solver", "outputs"):
        cls = {"operating": TrainOperating, "solver": SolverSettings, "outputs": OutputSettings}[head]
        if head == "solver" and len(segments) == 3:
            return path  # [solver.<backend>].<option>: checked by the backend where it is used
        _check_keys(train, path, segments[1:], cls, valid_keys(cls), head)
        return path
    if head == "defaults":
        if len(segments) < 3 or segments[1] not in DEFAULT_TABLES:
            raise ParameterError(f"{where}: defaults paths are defaults.<{'|'.join(DEFAULT_TABLES)}>.<key>"
                                 f"{_nearest_path(train, path)}")
        kind = DEFAULT_TABLES[segments[1]]
        _check_keys(train, path, segments[2:], PART_ARRAYS[kind], default_keys(segments[1]),
                    f"defaults.{segments[1]}")
        return path
    if head in PART_ARRAYS:
        if len(segments) < 3:
            raise ParameterError(f"{where}: a part's path is {head}.<name>.<key>{_nearest_path(train, path)}")
        names = _part_names(train, head)
        if segments[1] not in names:
            kind = head[:-1] if head != "meshes" else "mesh"
            raise ParameterError(f"{where}: no {kind} {segments[1]!r} ({head}: {', '.join(names)})"
                                 f"{_nearest_path(train, path)}")
        index = names.index(segments[1])
        if head == "planetary" and segments[2:3] == ["planet_bearing"] and len(segments) > 3 \
                and train.planetary[index].planet_bearing.model == "hertz":
            # a Hertz planet bearing's keys are a bearing table's, flat beside its model
            from exudyn_gearbox.parameters.bearings import BearingParams
            from exudyn_gearbox.parameters.train_loading import UNUSED_RESONATOR

            keys = ["model"] + [k for k in valid_keys(BearingParams) if k not in UNUSED_RESONATOR]
            _check_keys(train, path, segments[3:], BearingParams, keys, f"{head}.{segments[1]}.planet_bearing")
        elif head == "bearings" and train.bearings[index].model == "spring":
            from exudyn_gearbox.parameters.train_loading import SPRING_BEARING_KEYS

            keys = [k for k in SPRING_BEARING_KEYS if k != "source"]
            if len(segments) != 3 or segments[2] not in keys:
                raise ParameterError(f"{where}: a model = 'spring' bearing has the keys {', '.join(keys)}")
        else:
            _check_keys(train, path, segments[2:], PART_ARRAYS[head], part_keys(head), f"{head}.{segments[1]}")
        if len(raw.get(head, [])) <= index:
            raise ParameterError(f"{where}: the train's file has no entry {index + 1} of {head}")
        return ".".join([head, str(index), *segments[2:]])
    raise ParameterError(f"{where}: no table {head!r}{_nearest_path(train, path)}")


def _part_names(train: GearTrain, kind: str) -> list[str]:
    if kind == "bearings":
        return [b.label for b in train.bearings]
    return [p.name for p in getattr(train, kind)]


def _check_keys(train: GearTrain, path: str, segments: list[str], cls: type, keys: list[str], table: str) -> None:
    """Refuse the key segments of ``path`` below ``table`` (a part of dataclass ``cls``) unless
    they name a value: a key, a key of a sub-table, an element of a list."""
    where = f"override {path!r}"
    if not segments:
        raise ParameterError(f"{where} names a table, not a value{_nearest_path(train, path)}")
    key, rest = segments[0], segments[1:]
    if key in angle_fields(cls):
        raise ParameterError(f"{where}: angles are given in degrees: use '{table}.{key}_deg'")
    if key not in keys:
        raise ParameterError(f"{where}: no key {key!r} in {table}{_nearest_path(train, path)}")
    if not rest:
        nested = nested_dataclass(field_types(cls).get(key))
        if nested is not None:
            raise ParameterError(f"{where} names a table, not a value (e.g. "
                                 f"'{table}.{key}.{valid_keys(nested)[0]}')")
        return
    hint = field_types(cls).get(key)
    nested = nested_dataclass(hint) if hint is not None else None
    if nested is not None:
        _check_keys(train, path, rest, nested, valid_keys(nested), f"{table}.{key}")
        return
    item = tuple_item(hint) if hint is not None else None
    if item is not None and rest[0].isdigit():
        if dataclasses.is_dataclass(item):
            _check_keys(train, path, rest[1:], item, valid_keys(item), f"{table}.{key}.{rest[0]}")
            return
        if len(rest) == 1:
            return
    raise ParameterError(f"{where}: {table}.{key} is a value, not a table{_nearest_path(train, path)}")


def train_paths(train: GearTrain) -> list[str]:
    """Every valid dotted path of a value of ``train`` (lists by their element 0)."""
    paths = list(TOP_LEVEL_VALUES)
    for head, cls in (("operating", TrainOperating), ("solver", SolverSettings), ("outputs", OutputSettings)):
        paths += _leaf_paths(cls, valid_keys(cls), head)
    for kind, array in DEFAULT_TABLES.items():
        paths += _leaf_paths(PART_ARRAYS[array], default_keys(kind), f"defaults.{kind}")
    for array, cls in PART_ARRAYS.items():
        for name in _part_names(train, array):
            paths += _leaf_paths(cls, part_keys(array), f"{array}.{name}")
    return paths


def _leaf_paths(cls: type, keys: list[str], prefix: str) -> list[str]:
    out = []
    types = field_types(cls)
    for key in keys:
        hint = types.get(key)
        nested = nested_dataclass(hint) if hint is not None else None
        item = tuple_item(hint) if hint is not None else None
        if nested is not None:
            out += _leaf_paths(nested, valid_keys(nested), f"{prefix}.{key}")
        elif item is not None and dataclasses.is_dataclass(item):
            out += _leaf_paths(item, valid_keys(item), f"{prefix}.{key}.0")
        else:
            out.append(f"{prefix}.{key}")
    return out


def _nearest_path(train: GearTrain, path: str) -> str:
    match = difflib.get_close_matches(path, train_paths(train), n=1, cutoff=0.6)
    return f" (did you mean {match[0]!r}?)" if match else ""

