"""Reading parameter sets from TOML: the shipped sets and users' files.

A TOML file has the tables ``[gear]``, ``[shafts]``, ``[operating]``, ``[solver]`` and
``[bearings.1]`` ... ``[bearings.4]``; keys are the dataclass field names of
:mod:`exudyn_gearbox.parameters.core`, in SI units, except angles, which are given in degrees
under the field name with a ``_deg`` suffix (``pressure_angle_deg = 20``). Each table may hold
a ``source`` sub-table, mapping field names to a citation or the reasoning behind the value.

A user's file is merged over a base set: ``default`` unless the file says ``base = "printed"``.
So a file may override only a few values. An optional ``[outputs]`` table (``channels``,
``sample_rate``) says what a run writes. A result file (``.npz``, ``.csv``) gives the complete
parameter set it was run with (:mod:`exudyn_gearbox.parameters.document`).
"""

from __future__ import annotations

import copy
import dataclasses
import difflib
import functools
import math
import os
import tomllib
import typing
from importlib import resources
from pathlib import Path

from exudyn_gearbox.errors import ParameterError
from exudyn_gearbox.parameters.options import BEARING_OPTION_NAMES, OPTION_NAMES, SWITCH_KEYS, ModelOptions
from exudyn_gearbox.parameters.core import (
    BearingParams,
    GearboxParameters,
    GearParams,
    OperatingPoint,
    ShaftParams,
    SolverSettings,
)
from exudyn_gearbox.parameters.output_table import OutputSettings

SHIPPED_SETS: tuple[str, ...] = ("default", "printed", "flexible")
_SECTIONS: dict[str, type] = {
    "gear": GearParams,
    "shafts": ShaftParams,
    "operating": OperatingPoint,
    "solver": SolverSettings,
    "outputs": OutputSettings,
}
def bearing_labels(n: int) -> tuple[str, ...]:
    """Labels of the bearing tables of a set with ``n`` bearings: ``"1"`` ... ``"n"``."""
    return tuple(str(j) for j in range(1, n + 1))


def _labels_of(bearings_raw: dict, origin: str) -> tuple[str, ...]:
    """The bearing labels of a ``[bearings]`` table: consecutive integers from 1."""
    labels = bearing_labels(len(bearings_raw))
    for key in bearings_raw:
        if key not in labels:
            raise ParameterError(f"{origin}: unknown bearing {key!r}: bearings are labelled 1, 2, ... "
                                 f"consecutively (this set has {len(bearings_raw)} bearing tables)")
    return labels
_TOP_LEVEL_KEYS = ("name", "base", "description", "paper_case", *_SECTIONS, "bearings")


def _read_toml_text(text: str, origin: str) -> dict:
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"{origin}: TOML syntax error: {exc}") from None


def _shipped_raw(name: str) -> dict:
    """The TOML dict of a shipped set; a set with ``base = "<set>"`` is merged over that set
    (``flexible`` holds only what it changes in ``default``)."""
    text = resources.files("exudyn_gearbox.parameters").joinpath(f"sets/{name}.toml").read_text()
    raw = _read_toml_text(text, f"parameter set {name!r}")
    base = raw.pop("base", None)
    if base is None:
        return raw
    merged = _merge(_shipped_raw(base), raw)
    merged["name"] = raw.get("name", name)
    merged["paper_case"] = raw.get("paper_case", False)  # not inherited from the base set
    return merged


def _suggest(key: str, valid: typing.Iterable[str]) -> str:
    match = difflib.get_close_matches(key, list(valid), n=1, cutoff=0.5)
    return f" (did you mean {match[0]!r}?)" if match else ""


@functools.cache
def _field_types(cls: type) -> dict[str, object]:
    """Value fields of a dataclass (not bookkeeping ``_`` fields, not sub-table fields).

    Cached per class (read it, do not modify it): ``typing.get_type_hints`` evaluates every
    annotation and was about 70 % of an override's cost, i.e. of validating a sweep's cases."""
    hints = typing.get_type_hints(cls)
    return {f.name: hints[f.name] for f in dataclasses.fields(cls)
            if not f.name.startswith("_") and not f.metadata.get("subtables")}


def _subtable_field(cls: type) -> str | None:
    """The field that holds a table's sub-tables (``[solver.numpy]``, ...), if it has one."""
    return next((f.name for f in dataclasses.fields(cls) if f.metadata.get("subtables")), None)


def _angle_fields(cls: type) -> tuple[str, ...]:
    """Fields stored in radians and written in degrees under ``<name>_deg``."""
    return tuple(f.name for f in dataclasses.fields(cls) if f.metadata.get("angle"))


def _switch_keys(cls: type) -> tuple[str, ...]:
    """The model-option keys that a table of dataclass ``cls`` holds (:data:`SWITCH_KEYS`)."""
    table = "bearings" if cls is BearingParams else next(
        (name for name, c in _SECTIONS.items() if c is cls), None)
    return SWITCH_KEYS.get(table, ())


def _valid_keys(cls: type) -> list[str]:
    """Keys of a table: one per dataclass field (angles under ``_deg``), then its switches."""
    angles = _angle_fields(cls)
    return [f"{name}_deg" if name in angles else name for name in _field_types(cls)] + list(_switch_keys(cls))


def _nested_dataclass(hint: object):
    """The dataclass a field holds as a sub-table (``ShaftGeometry | None``), or None."""
    if typing.get_origin(hint) is tuple:
        return None
    for t in (typing.get_args(hint) or (hint,)):
        if dataclasses.is_dataclass(t):
            return t
    return None


def _tuple_item(hint: object):
    """The item type of a ``tuple[X, ...]`` field (a TOML list), or None."""
    return typing.get_args(hint)[0] if typing.get_origin(hint) is tuple else None


def _coerce_nested(value: object, hint: object, where: str, label: str, sources: dict) -> object:
    """A sub-table (nested dataclass) or a list field of a table, built and checked."""
    cls = _nested_dataclass(hint)
    if cls is not None:
        if not isinstance(value, dict):
            raise ParameterError(f"{where} = {value!r}: must be a table")
        obj, src = _build_section(cls, value, where, where)
        sources.update(src)
        return obj
    item = _tuple_item(hint)
    if not isinstance(value, list):
        raise ParameterError(f"{where} = {value!r}: must be a list")
    out = []
    for i, v in enumerate(value):
        if dataclasses.is_dataclass(item):
            if not isinstance(v, dict):
                raise ParameterError(f"{where}[{i}] = {v!r}: must be a table {{key = value, ...}}")
            obj, src = _build_section(item, v, f"{where}.{i}", f"{where}.{i}")
            sources.update(src)
            out.append(obj)
        else:
            out.append(_coerce(v, item, f"{where}[{i}]"))
    return tuple(out)


def _coerce(value: object, hint: object, where: str) -> object:
    """Check a TOML value against a dataclass field's type hint, converting int -> float."""
    allowed = typing.get_args(hint) if typing.get_origin(hint) in (typing.Union, type(int | None)) else (hint,)
    if bool in allowed or hint is bool:
        if isinstance(value, bool):
            return value
        raise ParameterError(f"{where} = {value!r}: must be true or false")
    if int in allowed and float not in allowed:
        if isinstance(value, int) and not isinstance(value, bool):
            return value
        raise ParameterError(f"{where} = {value!r}: must be an integer")
    if float in allowed:
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            return float(value)
        raise ParameterError(f"{where} = {value!r}: must be a number")
    if str in allowed:
        if isinstance(value, str):
            return value
        raise ParameterError(f"{where} = {value!r}: must be a string (in quotes)")
    return value


def _radian_key_message(where: str, key: str) -> str:
    return (f"{where}.{key}: angles are given in degrees, under {where}.{key}_deg "
            f"(the key {key!r} would be radians and is not accepted)")


def _build_section(cls: type, raw: dict, where: str, label: str,
                   switches: dict | None = None) -> tuple[object, dict]:
    """The dataclass of one table; its model-option keys are moved into ``switches``
    (``"<where>.<key>" -> value``) and checked by :class:`ModelOptions`."""
    raw = dict(raw)
    for key in _switch_keys(cls):
        if key in raw and switches is not None:
            switches[f"{where}.{key}"] = raw.pop(key)
    subtables = {}
    holder = _subtable_field(cls)
    if holder is not None:  # [solver.numpy], [solver.exudyn]: backend options, checked where used
        for key in [k for k, v in raw.items() if isinstance(v, dict) and k != "source"]:
            subtables[key] = dict(raw.pop(key))
    sources = raw.pop("source", {})
    if not isinstance(sources, dict):
        raise ParameterError(f"{where}.source: must be a table of field = \"text\"")
    types = _field_types(cls)
    valid = _valid_keys(cls)
    angles = _angle_fields(cls)
    kwargs: dict[str, object] = {}
    nested_sources: dict[str, str] = {}
    for key, value in raw.items():
        if key in angles:
            raise ParameterError(_radian_key_message(where, key))
        if key not in valid:
            raise ParameterError(f"{where}: unknown key {key!r}{_suggest(key, valid)}")
        if key.endswith("_deg") and key[: -len("_deg")] in angles:
            name = key[: -len("_deg")]
            value = math.radians(float(_coerce(value, float, f"{where}.{key}")))
        elif _nested_dataclass(types[key]) is not None or _tuple_item(types[key]) is not None:
            name = key
            value = _coerce_nested(value, types[key], f"{where}.{key}", label, nested_sources)
        else:
            name = key
            value = _coerce(value, types[name], f"{where}.{key}")
        kwargs[name] = value
    missing = [k for k, name in zip(valid, types) if name not in kwargs and _is_required(cls, name)]
    if missing:
        raise ParameterError(f"[{where}] is missing required key{'s' if len(missing) > 1 else ''} "
                             f"{', '.join(f'{where}.{k}' for k in missing)}")
    for key in sources:
        if key in valid and isinstance(sources[key], dict):
            continue  # the source table of a sub-table is given inside that sub-table
        if key not in valid:
            raise ParameterError(f"{where}.source: unknown key {key!r}{_suggest(key, valid)}")
    if holder is not None:
        kwargs[holder] = subtables or None
    obj = cls(**kwargs, _label=label)
    return obj, {**{f"{label}.{k}": v for k, v in sources.items() if not isinstance(v, dict)},
                 **nested_sources}


def _is_required(cls: type, name: str) -> bool:
    f = next(f for f in dataclasses.fields(cls) if f.name == name)
    return f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING


def _merge(base: dict, override: dict) -> dict:
    out = copy.deepcopy(base)
    for key, value in override.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = _merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def parameters_from_dict(raw: dict, origin: str, *, base: str = "default") -> GearboxParameters:
    """Build and validate a :class:`GearboxParameters` from a nested dict (TOML layout).

    ``raw`` must hold every required key (a user's file is merged over its base set first);
    ``base`` names the shipped set that ``overridden`` compares with.
    """
    for key in raw:
        if key not in _TOP_LEVEL_KEYS:
            raise ParameterError(f"{origin}: unknown top-level key {key!r}{_suggest(key, _TOP_LEVEL_KEYS)}")
    sections: dict[str, object] = {}
    sources: dict[str, str] = {}
    switches: dict[str, object] = {}
    for section, cls in _SECTIONS.items():
        value = raw.get(section, {})
        if not isinstance(value, dict):
            raise ParameterError(f"{origin}: [{section}] must be a table")
        sections[section], src = _build_section(cls, value, section, section, switches)
        sources.update(src)
    bearings_raw = raw.get("bearings", {})
    if not isinstance(bearings_raw, dict) or not bearings_raw:
        raise ParameterError(f"{origin}: [bearings] must be a table with sub-tables 1, 2, ...")
    labels = _labels_of(bearings_raw, origin)
    bearings = []
    for key in labels:
        if not isinstance(bearings_raw[key], dict):
            raise ParameterError(f"{origin}: [bearings.{key}] must be a table")
        bearing, src = _build_section(BearingParams, bearings_raw[key], f"bearings.{key}",
                                      f"bearings.{key}", switches)
        bearings.append(bearing)
        sources.update(src)
    return GearboxParameters(
        options=_model_options(switches, labels),
        name=str(raw.get("name", origin)),
        paper_case=_coerce(raw.get("paper_case", False), bool, "paper_case"),
        bearings=tuple(bearings),
        sources=sources,
        base=base,
        toml=copy.deepcopy(raw),
        **sections,
    )


def _model_options(switches: dict, labels: tuple[str, ...]) -> ModelOptions:
    """ModelOptions from the switch keys collected from the tables (all required)."""
    hints = typing.get_type_hints(ModelOptions)
    kwargs: dict[str, object] = {}
    missing = []
    for table, keys in SWITCH_KEYS.items():
        for key in keys:
            if table == "bearings":
                paths = [f"bearings.{j}.{key}" for j in labels]
                name = BEARING_OPTION_NAMES[key]
                if key == "model":  # optional: absent means the paper's Hertz contact
                    kwargs[name] = tuple(_coerce(switches.get(p, "hertz"), str, p) for p in paths)
                    continue
                missing += [p for p in paths if p not in switches]
                kwargs[name] = tuple(_coerce(switches[p], str, p) for p in paths if p in switches)
            elif f"{table}.{key}" in switches:
                name = OPTION_NAMES.get(key, key)
                kwargs[name] = _coerce(switches[f"{table}.{key}"], hints[name], f"{table}.{key}")
            elif _is_required(ModelOptions, OPTION_NAMES.get(key, key)):
                missing.append(f"{table}.{key}")
    if missing:
        raise ParameterError(f"missing required key{'s' if len(missing) > 1 else ''} {', '.join(missing)}")
    return ModelOptions(**kwargs)


def load_parameters(spec: str | Path = "default") -> GearboxParameters:
    """Load a shipped set by name (``"default"``, ``"printed"``), a user's TOML file or the
    parameters of a result file (``.npz``, ``.csv`` written by ``simulate --out``).

    A user's file is merged over ``default`` (or over the set named by its ``base`` key), so it
    may set only some values; an empty file is the base set (its ``overridden`` is empty). A
    result file's ``metadata["parameters"]`` is complete and is read as it is.
    Raises :class:`ParameterError` with a one-line message for a missing file, a directory, a
    syntax error (with its line), an unknown key (with the nearest valid one), an angle under
    its radian key, a wrong type or a value out of range.
    """
    spec_str = str(spec)
    if spec_str in SHIPPED_SETS:
        return parameters_from_dict(_shipped_raw(spec_str), spec_str, base=spec_str)
    from exudyn_gearbox.files import check_input_file
    from exudyn_gearbox.parameters.document import RESULT_SUFFIXES, parameters_from_result

    if Path(spec_str).suffix not in (".toml", *RESULT_SUFFIXES) and not os.path.lexists(spec_str):
        raise ParameterError(
            f"--params {spec_str!r}: neither a shipped set ({', '.join(SHIPPED_SETS)}), a .toml file "
            f"nor a result file ({', '.join(RESULT_SUFFIXES)})"
        )
    path = check_input_file(spec_str, "parameter file", ParameterError, "a TOML file")  # a folder, a FIFO: said so
    if path.suffix in RESULT_SUFFIXES:  # the complete set a result was run with
        return parameters_from_result(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise ParameterError(f"parameter file {spec_str!r} cannot be read: {exc}") from None
    user = _read_toml_text(text, str(path))
    base_name = user.get("base", "default")
    if base_name not in SHIPPED_SETS:
        raise ParameterError(f"{path}: base = {base_name!r}: must be one of {', '.join(SHIPPED_SETS)}")
    base_raw = _shipped_raw(base_name)
    user_bearings = user.get("bearings")
    if isinstance(user_bearings, dict):
        known = tuple(base_raw["bearings"])
        for key in user_bearings:
            if key not in known:  # a file overrides values of its base set; it adds no bearing
                raise ParameterError(f"{path}: unknown bearing {key!r}: bearings are {', '.join(known)} "
                                     f"(those of the base set {base_name!r})")
    merged = _merge(base_raw, user)
    merged.pop("base", None)
    merged["name"] = user.get("name", path.stem)
    merged["paper_case"] = user.get("paper_case", False)  # a user's file is not the paper's case unless it says so
    params = parameters_from_dict(merged, str(path), base=base_name)
    if isinstance(user_bearings, dict):
        _refuse_inner_supports(params, [f"bearings.{j}.{k}" for j, table in user_bearings.items()
                                        if isinstance(table, dict) for k in table], str(path))
    return params


INNER_SUPPORT_KEYS = ("stiffness_inner_x", "stiffness_inner_y", "damping_inner_x", "damping_inner_y")
"""Bearing keys of the rigid shafts' inner-ring springs: not used by beam shafts."""


def _refuse_inner_supports(params: GearboxParameters, paths, origin: str) -> None:
    """With beam shafts, a user's value for an inner-ring spring would be silently unused: refuse it."""
    if params.options.shaft_model != "beam":
        return
    given = [p for p in paths if p.rsplit(".", 1)[-1] in INNER_SUPPORT_KEYS]
    if given:
        raise ParameterError(f"{origin}: {given[0]} is not used with shafts.model = 'beam' (the inner "
                             "ring rides on its shaft station); remove it")


# --- the TOML layout of a parameter set, and overrides by dotted path --------------------
def _schema(n_bearings: int) -> dict:
    """Tables of a parameter file: a dict of sub-tables, or a dataclass (its keys)."""
    return {**_SECTIONS, "bearings": {key: BearingParams for key in bearing_labels(n_bearings)}}


def to_toml_dict(params: GearboxParameters) -> dict:
    """The parameter document of ``params``, the nested TOML-layout dict that
    :func:`parameters_from_dict` reads back into an equal set
    (:func:`~exudyn_gearbox.parameters.document.parameters_document`)."""
    from exudyn_gearbox.parameters.document import parameters_document

    return parameters_document(params)


def _flat_values(obj: object, prefix: str) -> dict[str, object]:
    """Dotted path -> value (angles in radians, under their ``_deg`` path) of a dataclass."""
    angles = _angle_fields(type(obj))
    out: dict[str, object] = {}
    for f in dataclasses.fields(obj):
        if f.name.startswith("_"):
            continue
        value = getattr(obj, f.name)
        key = f"{prefix}{f.name}_deg" if f.name in angles else f"{prefix}{f.name}"
        if f.metadata.get("subtables"):
            out.update({f"{prefix}{name}.{k}": v for name, table in (value or {}).items()
                        for k, v in table.items()})
        elif dataclasses.is_dataclass(value):
            out.update(_flat_values(value, key + "."))
        elif value is None and _nested_dataclass(f.type if not isinstance(f.type, str) else
                                                 typing.get_type_hints(type(obj))[f.name]) is not None:
            continue  # an absent nested table: no values
        elif isinstance(value, tuple):
            for i, v in enumerate(value):
                out.update(_flat_values(v, f"{key}.{i}.") if dataclasses.is_dataclass(v)
                           else {f"{key}.{i}": v})
        else:
            out[key] = value
    return out


def _flat(params: GearboxParameters) -> dict[str, object]:
    """Dotted path -> value of every key, table by table, each table's switches after its values."""
    switches = params.options.table_entries()
    out: dict[str, object] = {}
    for section in _SECTIONS:
        out.update(_flat_values(getattr(params, section), f"{section}."))
        out.update({f"{section}.{k}": v for k, v in switches.get(section, {}).items()})
    for key, b in zip(bearing_labels(len(params.bearings)), params.bearings):
        out.update(_flat_values(b, f"bearings.{key}."))
        out.update({f"bearings.{key}.{k}": v for k, v in switches["bearings"].get(key, {}).items()})
    return out


@functools.lru_cache(maxsize=None)
def _shipped(name: str) -> GearboxParameters:
    return load_parameters(name)


def overridden_paths(params: GearboxParameters) -> tuple[str, ...]:
    """Dotted paths whose values in ``params`` differ from its base set, in file order."""
    base = _flat(_shipped(params.base if params.base in SHIPPED_SETS else "default"))
    mine = _flat(params)
    missing = object()
    # an optional value that is absent (None) in one set and missing in the other is no change
    paths = [k for k in mine if base.get(k, None if mine[k] is None else missing) != mine[k]]
    paths += [k for k in base if k not in mine and base[k] is not None]
    return tuple(paths)


def _leaf_paths(node: object, prefix: str) -> list[str]:
    if isinstance(node, tuple):  # a list of tables (see _check_path)
        node = node[0]
    if isinstance(node, dict):
        return [p for key, sub in node.items() for p in _leaf_paths(sub, f"{prefix}{key}.")]
    return [f"{prefix}{key}" for key in _valid_keys(node)]


def _nearest_path(path: str, node: object, prefix: str) -> str:
    candidates = _leaf_paths(node, prefix)
    match = difflib.get_close_matches(path, candidates, n=1, cutoff=0.6)
    return f" (did you mean {match[0]!r}?)" if match else ""


def _check_path(path: str, node: object) -> list[str]:
    """Segments of a valid override path; else one-line ParameterError with the nearest path."""
    where = f"override {path!r}"
    if not isinstance(path, str) or not path:
        raise ParameterError(f"override {path!r}: a path must be a non-empty string like 'gear.module'")
    segments = path.split(".")
    prefix = ""
    for i, seg in enumerate(segments):
        last = i == len(segments) - 1
        table = prefix[:-1] or "the top level"
        if isinstance(node, dict):
            if seg not in node:
                if prefix == "bearings.":
                    raise ParameterError(f"{where}: unknown bearing {seg!r}: bearings are "
                                         f"{', '.join(node)}")
                raise ParameterError(f"{where}: no key {seg!r} in {table}"
                                     f"{_nearest_path(path, node, prefix)}")
            if last:
                example = _leaf_paths(node[seg], f"{prefix}{seg}.")[0]
                raise ParameterError(f"{where} names a table, not a value (e.g. {example!r})")
            node, prefix = node[seg], f"{prefix}{seg}."
            continue
        # a dataclass: its keys are values, sub-tables (nested dataclasses) or lists
        if isinstance(node, tuple):  # a list of tables: this segment is the index
            if not seg.isdigit():
                raise ParameterError(f"{where}: {seg!r} must be a 0-based list index")
            if last:
                raise ParameterError(f"{where} names a list entry, not a value")
            node, prefix = node[0], f"{prefix}{seg}."
            continue
        if _subtable_field(node) is not None and not last and len(segments) == i + 2:
            break  # [solver.<backend>].<option>: checked by the backend where it is used
        if seg in _angle_fields(node):
            raise ParameterError(f"{where}: angles are given in degrees: use '{prefix}{seg}_deg'")
        if seg not in _valid_keys(node):
            raise ParameterError(f"{where}: no key {seg!r} in [{table}]"
                                 f"{_nearest_path(path, node, prefix)}")
        hint = _field_types(node).get(seg)
        if not last and hint is not None and _nested_dataclass(hint) is not None:
            node, prefix = _nested_dataclass(hint), f"{prefix}{seg}."
            continue
        if not last and hint is not None and _tuple_item(hint) is not None:
            item = _tuple_item(hint)
            if dataclasses.is_dataclass(item):
                node, prefix = (item,), f"{prefix}{seg}."
                continue
            if len(segments) == i + 2 and segments[-1].isdigit():
                break  # an element of a list of values
        if not last:
            raise ParameterError(f"{where}: {prefix}{seg} is a value, not a table")
        nested = _nested_dataclass(hint) if hint is not None else None
        if nested is not None:
            example = f"{prefix}{seg}.{_valid_keys(nested)[0]}"
            raise ParameterError(f"{where} names a table, not a value (e.g. {example!r})")
    return segments


def set_path(raw: dict, path: str, value: object) -> None:
    """Set a dotted ``path`` in a nested TOML dict in place, creating missing tables.

    A segment that is a 0-based integer indexes a list (``a.segments.0.length``); the index
    one past the end appends. Only the structure is checked here; the values and the required
    keys of a created table are checked when the dict is built.
    """
    segments = path.split(".")
    node: object = raw
    for i, seg in enumerate(segments):
        last = i == len(segments) - 1
        new: object = value if last else ([] if segments[i + 1].isdigit() else {})
        if isinstance(node, list):
            index = _list_index(node, seg, segments[: i + 1])
            if index == len(node):
                node.append(new)
            elif last:
                node[index] = value
            node = node[index]
        elif isinstance(node, dict):
            if last or seg not in node:
                node[seg] = new
            node = node[seg]
        else:
            raise ParameterError(f"override {path!r}: {'.'.join(segments[:i])} is a value, not a table")


def _list_index(items: list, seg: str, segments: list[str]) -> int:
    where = ".".join(segments)
    if not seg.isdigit():
        raise ParameterError(f"override {where!r}: {seg!r} must be a 0-based list index")
    index = int(seg)
    if index > len(items):
        raise ParameterError(f"override {where!r}: index {index} out of range, the list has "
                             f"{len(items)} element{'s' if len(items) != 1 else ''} (0-based; "
                             f"{len(items)} appends)")
    return index


def override_parameters(params: GearboxParameters, overrides: typing.Mapping[str, object]) -> GearboxParameters:
    """Copy of ``params`` with values set by dotted path, validated as the TOML loader does.

    Paths are the TOML keys: ``"operating.input_speed"``, ``"bearings.1.radial_clearance"``
    (bearings by their label 1-4), list elements by a 0-based index, angles only under their
    ``_deg`` key (``"gear.pressure_angle_deg"``). Values are as in TOML (an int is fine for a
    float). A bad path or value raises a one-line :class:`ParameterError` naming the path and,
    for an unknown path, the nearest valid one. Name, base and sources are kept, ``paper_case``
    is lost, and ``overrides`` of the copy records these overrides after those of ``params``.
    """
    if not overrides:
        return params
    schema = _schema(len(params.bearings))
    raw = to_toml_dict(params)
    raw["paper_case"] = False
    for path, value in overrides.items():
        _check_path(path, schema)
        set_path(raw, path, copy.deepcopy(value))
    new = parameters_from_dict(raw, params.name, base=params.base)
    _refuse_inner_supports(new, list(overrides), "override")
    return dataclasses.replace(new, sources=params.sources,
                               overrides={**params.overrides, **copy.deepcopy(dict(overrides))})


def parse_assignment(text: str) -> tuple[str, object]:
    """``"PATH=VALUE"`` (as given to ``--set``) -> (path, value), the value parsed as TOML.

    ``2e-5`` is a float, ``40`` an int, ``true`` a bool, ``'rk4'`` or ``"rk4"`` a string; a bare
    word that is no TOML value (``rk4``) is taken as the string itself.
    """
    path, sep, value_text = text.partition("=")
    path = path.strip()
    if not sep or not path:
        raise ParameterError(f"--set {text!r}: expected PATH=VALUE, e.g. operating.input_speed=40")
    value_text = value_text.strip()
    try:
        parsed = tomllib.loads("v = " + value_text)
    except tomllib.TOMLDecodeError:
        return path, value_text
    if set(parsed) != {"v"}:
        return path, value_text
    return path, parsed["v"]
