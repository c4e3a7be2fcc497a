"""Reading parameter files: the shipped sets, users' TOML files, result files' documents.

A TOML file has the tables ``[gear]``, ``[shafts]``, ``[operating]``, ``[solver]`` and
``[bearings.1]`` ... ``[bearings.4]``; keys are the dataclass field names of
:mod:`exudyn_gearbox.parameters.core` (and of its bearing and shaft modules, and of
:class:`~exudyn_gearbox.parameters.run_setup.SolverSettings`), in SI units, except angles,
which are given in degrees under the field name with a ``_deg`` suffix
(``pressure_angle_deg = 20``). Each table may hold a ``source`` sub-table, mapping field names
to a citation or the reasoning behind the value.

A user's file is merged over a base set: ``default`` unless the file says ``base = "printed"``.
So a file may override only a few values. An optional ``[outputs]`` table (``channels``,
``sample_rate``) says what a run writes. A result file (``.npz``, ``.csv``) gives the complete
parameter set it was run with (its parameter document:
:mod:`exudyn_gearbox.parameters.document`).

A file describes a run: :func:`load_run` returns its
:class:`~exudyn_gearbox.parameters.run_setup.RunSetup` (physics, solver settings, outputs);
:func:`load_parameters` returns the physics alone. Overrides by dotted path:
:mod:`exudyn_gearbox.parameters.overrides`.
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

from exudyn_gearbox.errors import GearboxError, ParameterError
from exudyn_gearbox.parameters.options import BEARING_OPTION_NAMES, OPTION_NAMES, SWITCH_KEYS, ModelOptions
from exudyn_gearbox.parameters.core import (
    BearingParams,
    GearboxParameters,
    GearParams,
    OperatingPoint,
    ShaftParams,
)
from exudyn_gearbox.parameters.output_table import OutputSettings
from exudyn_gearbox.parameters.run_setup import RunSetup, SolverSettings

SHIPPED_SETS: tuple[str, ...] = ("default", "printed", "flexible")
SHIPPED_TRAINS: tuple[str, ...] = ("two_stage", "two_stage_beam", "default_train", "flexible_train", "lin_parker_1999",
                                   "planetary")
"""The shipped gear-train files (``docs/gear_trains.md``): complete, no base set."""
SECTIONS: dict[str, type] = {
    "gear": GearParams,
    "shafts": ShaftParams,
    "operating": OperatingPoint,
    "solver": SolverSettings,
    "outputs": OutputSettings,
}
"""The tables of a parameter file other than ``[bearings]``, in file order, and their dataclasses."""
RUN_SECTIONS: tuple[str, ...] = ("solver", "outputs")
"""The tables that are no physics: a run's settings (:class:`RunSetup`), apart from the model
options ``solver.coupling`` and ``solver.feedback_gain``, which are physics."""

DOCUMENT_FORMAT = 1
"""``metadata["parameters_format"]`` of a result whose ``metadata["parameters"]`` is a
parameter document (results of earlier versions held the dataclass fields, in radians)."""

RESULT_SUFFIXES = (".npz", ".csv")
"""Suffixes of result files, which ``--params`` reads the parameters of."""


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
_TOP_LEVEL_KEYS = ("name", "base", "description", "paper_case", *SECTIONS, "bearings")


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


def shipped_document(name: str) -> dict:
    """The TOML dict of a shipped file ``sets/<name>.toml`` (merged over its base set, if any)."""
    return _shipped_raw(name)


def _suggest(key: str, valid: typing.Iterable[str]) -> str:
    match = difflib.get_close_matches(key, list(valid), n=1, cutoff=0.5)
    return f" (did you mean {match[0]!r}?)" if match else ""


@functools.cache
def field_types(cls: type) -> dict[str, object]:
    """Value fields of a dataclass (not bookkeeping ``_`` fields, not sub-table fields).

    Cached per class (read it, do not modify it): ``typing.get_type_hints`` evaluates every
    annotation and was about 70 % of an override's cost, i.e. of validating a sweep's cases."""
    hints = typing.get_type_hints(cls)
    return {f.name: hints[f.name] for f in dataclasses.fields(cls)
            if not f.name.startswith("_") and not f.metadata.get("subtables")}


def subtable_field(cls: type) -> str | None:
    """The field that holds a table's sub-tables (``[solver.numpy]``, ...), if it has one."""
    return next((f.name for f in dataclasses.fields(cls) if f.metadata.get("subtables")), None)


def angle_fields(cls: type) -> tuple[str, ...]:
    """Fields stored in radians and written in degrees under ``<name>_deg``."""
    return tuple(f.name for f in dataclasses.fields(cls) if f.metadata.get("angle"))


def _switch_keys(cls: type) -> tuple[str, ...]:
    """The model-option keys that a table of dataclass ``cls`` holds (:data:`SWITCH_KEYS`)."""
    table = "bearings" if cls is BearingParams else next(
        (name for name, c in SECTIONS.items() if c is cls), None)
    return SWITCH_KEYS.get(table, ())


def valid_keys(cls: type) -> list[str]:
    """Keys of a table: one per dataclass field (angles under ``_deg``), then its switches."""
    angles = angle_fields(cls)
    return [f"{name}_deg" if name in angles else name for name in field_types(cls)] + list(_switch_keys(cls))


def nested_dataclass(hint: object):
    """The dataclass a field holds as a sub-table (``ShaftGeometry | None``), or None."""
    if typing.get_origin(hint) is tuple:
        return None
    for t in (typing.get_args(hint) or (hint,)):
        if dataclasses.is_dataclass(t):
            return t
    return None


def tuple_item(hint: object):
    """The item type of a ``tuple[X, ...]`` field (a TOML list), or None."""
    return typing.get_args(hint)[0] if typing.get_origin(hint) is tuple else None


def _coerce_nested(value: object, hint: object, where: str, label: str, sources: dict) -> object:
    """A sub-table (nested dataclass) or a list field of a table, built and checked."""
    cls = nested_dataclass(hint)
    if cls is not None:
        if not isinstance(value, dict):
            raise ParameterError(f"{where} = {value!r}: must be a table")
        obj, src = build_section(cls, value, where, where)
        sources.update(src)
        return obj
    item = tuple_item(hint)
    if not isinstance(value, list):
        raise ParameterError(f"{where} = {value!r}: must be a list")
    out = []
    for i, v in enumerate(value):
        if dataclasses.is_dataclass(item):
            if not isinstance(v, dict):
                raise ParameterError(f"{where}[{i}] = {v!r}: must be a table {{key = value, ...}}")
            obj, src = build_section(item, v, f"{where}.{i}", f"{where}.{i}")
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


def build_section(cls: type, raw: dict, where: str, label: str,
                   switches: dict | None = None) -> tuple[object, dict]:
    """The dataclass of one table; its model-option keys are moved into ``switches``
    (``"<where>.<key>" -> value``) and checked by :class:`ModelOptions`."""
    raw = dict(raw)
    for key in _switch_keys(cls):
        if key in raw and switches is not None:
            switches[f"{where}.{key}"] = raw.pop(key)
    subtables = {}
    holder = subtable_field(cls)
    if holder is not None:  # [solver.numpy], [solver.exudyn]: backend options, checked where used
        for key in [k for k, v in raw.items() if isinstance(v, dict) and k != "source"]:
            subtables[key] = dict(raw.pop(key))
    sources = raw.pop("source", {})
    if not isinstance(sources, dict):
        raise ParameterError(f"{where}.source: must be a table of field = \"text\"")
    types = field_types(cls)
    valid = valid_keys(cls)
    angles = angle_fields(cls)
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
        elif nested_dataclass(types[key]) is not None or tuple_item(types[key]) is not None:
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



def _read_tables(raw: dict, origin: str, base: str, *, run: bool) -> tuple[GearboxParameters, dict]:
    """The physics of a nested TOML-layout dict, and with ``run`` its run tables built too
    (``{"solver": SolverSettings, "outputs": OutputSettings}``), table by table in file order,
    so that the first error of a file is the same whichever is asked for. Without ``run``,
    the settings of ``[solver]`` are checked by name only and ``[outputs]`` is not read."""
    for key in raw:
        if key not in _TOP_LEVEL_KEYS:
            raise ParameterError(f"{origin}: unknown top-level key {key!r}{_suggest(key, _TOP_LEVEL_KEYS)}")
    sections: dict[str, object] = {}
    sources: dict[str, str] = {}
    switches: dict[str, object] = {}
    for section, cls in SECTIONS.items():
        value = raw.get(section, {})
        if not isinstance(value, dict):
            raise ParameterError(f"{origin}: [{section}] must be a table")
        if section in RUN_SECTIONS and not run:
            sources.update(_switches_only(cls, value, section, switches))
            continue
        sections[section], src = build_section(cls, value, section, section, switches)
        sources.update(src)
    bearings_raw = raw.get("bearings", {})
    if not isinstance(bearings_raw, dict) or not bearings_raw:
        raise ParameterError(f"{origin}: [bearings] must be a table with sub-tables 1, 2, ...")
    labels = _labels_of(bearings_raw, origin)
    bearings = []
    for key in labels:
        if not isinstance(bearings_raw[key], dict):
            raise ParameterError(f"{origin}: [bearings.{key}] must be a table")
        bearing, src = build_section(BearingParams, bearings_raw[key], f"bearings.{key}",
                                     f"bearings.{key}", switches)
        bearings.append(bearing)
        sources.update(src)
    parts = {name: sections.pop(name) for name in RUN_SECTIONS if name in sections}
    params = GearboxParameters(
        options=_model_options(switches, labels),
        name=str(raw.get("name", origin)),
        paper_case=_coerce(raw.get("paper_case", False), bool, "paper_case"),
        bearings=tuple(bearings),
        sources=sources,
        base=base,
        toml=copy.deepcopy(raw),
        **sections,
    )
    return params, parts


def _switches_only(cls: type, raw: dict, where: str, switches: dict) -> dict:
    """A run's table read for the physics alone: its model-option keys moved into ``switches``,
    its other keys checked by name (their values are the run's, :func:`run_from_dict`); returns
    its sources as :func:`build_section` does."""
    raw = dict(raw)
    for key in _switch_keys(cls):
        if key in raw:
            switches[f"{where}.{key}"] = raw.pop(key)
    sources = raw.pop("source", {})
    valid = valid_keys(cls)
    holder = subtable_field(cls)
    for key, value in raw.items():
        if key not in valid and not (holder is not None and isinstance(value, dict)):
            raise ParameterError(f"{where}: unknown key {key!r}{_suggest(key, valid)}")
    if not isinstance(sources, dict):
        raise ParameterError(f"{where}.source: must be a table of field = \"text\"")
    return {f"{where}.{k}": v for k, v in sources.items() if not isinstance(v, dict)}


def run_from_dict(raw: dict, origin: str, *, base: str = "default") -> RunSetup:
    """Build and validate the :class:`RunSetup` of a nested dict (TOML layout): the physics,
    the ``[solver]`` settings and the ``[outputs]`` table.

    ``raw`` must hold every required key (a user's file is merged over its base set first);
    ``base`` names the shipped set that ``overridden`` compares with.
    """
    params, parts = _read_tables(raw, origin, base, run=True)
    return RunSetup(params, parts["solver"], parts["outputs"])


def parameters_from_dict(raw: dict, origin: str, *, base: str = "default") -> GearboxParameters:
    """Build and validate the physics (:class:`GearboxParameters`) of a nested dict (TOML
    layout); of ``[solver]`` only the model options are read (the settings' keys are checked
    by name), ``[outputs]`` not at all (:func:`run_from_dict` reads them)."""
    return _read_tables(raw, origin, base, run=False)[0]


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



def load_run(spec: str | Path = "default") -> RunSetup:
    """Load what a parameter file describes: a shipped set by name (``"default"``,
    ``"printed"``, ``"flexible"``), a user's TOML file or the parameters of a result file
    (``.npz``, ``.csv`` written by ``simulate --out``), as a :class:`RunSetup` (physics, solver
    settings, outputs).

    A user's file is merged over ``default`` (or over the set named by its ``base`` key), so it
    may set only some values; an empty file is the base set (its ``overridden`` is empty). A
    result file's ``metadata["parameters"]`` is complete and is read as it is.
    Raises :class:`ParameterError` with a one-line message for a missing file, a directory, a
    syntax error (with its line), an unknown key (with the nearest valid one), an angle under
    its radian key, a wrong type or a value out of range.
    """
    spec_str = str(spec)
    if spec_str in SHIPPED_SETS:
        return run_from_dict(_shipped_raw(spec_str), spec_str, base=spec_str)
    if spec_str in SHIPPED_TRAINS:
        from exudyn_gearbox.parameters.train_run import train_run_from_dict

        return train_run_from_dict(_shipped_raw(spec_str), spec_str)
    from exudyn_gearbox.files import check_input_file

    if Path(spec_str).suffix not in (".toml", *RESULT_SUFFIXES) and not os.path.lexists(spec_str):
        raise ParameterError(
            f"--params {spec_str!r}: neither a shipped set ({', '.join(SHIPPED_SETS + SHIPPED_TRAINS)}), a .toml file "
            f"nor a result file ({', '.join(RESULT_SUFFIXES)})"
        )
    stem = Path(spec_str).stem
    if Path(spec_str).suffix == ".toml" and not os.path.lexists(spec_str) and stem in SHIPPED_SETS + SHIPPED_TRAINS:
        raise ParameterError(f"parameter file {spec_str!r} not found (the shipped set of that name: --params {stem})")
    path = check_input_file(spec_str, "parameter file", ParameterError, "a TOML file")  # a folder, a FIFO: said so
    if path.suffix in RESULT_SUFFIXES:  # the complete set a result was run with
        return run_from_result(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise ParameterError(f"parameter file {spec_str!r} cannot be read: {exc}") from None
    user = _read_toml_text(text, str(path))
    from exudyn_gearbox.parameters.train_loading import is_train_document

    if is_train_document(user):  # a gear train: complete, read as it is
        from exudyn_gearbox.parameters.train_run import train_run_from_dict

        return train_run_from_dict({"name": path.stem, **user}, str(path))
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
    setup = run_from_dict(merged, str(path), base=base_name)
    if isinstance(user_bearings, dict):
        refuse_inner_supports(setup.params, [f"bearings.{j}.{k}" for j, table in user_bearings.items()
                                             if isinstance(table, dict) for k in table], str(path))
    return setup


def load_parameters(spec: str | Path = "default") -> GearboxParameters:
    """The physics of a parameter file (:func:`load_run`'s ``params``): a shipped set by name,
    a user's TOML file or a result file; the whole file is read and checked."""
    return load_run(spec).params


@functools.lru_cache(maxsize=None)
def shipped_run(name: str) -> RunSetup:
    """The shipped set ``name`` as loaded (one object per process: do not modify it)."""
    return load_run(name)


INNER_SUPPORT_KEYS = ("stiffness_inner_x", "stiffness_inner_y", "damping_inner_x", "damping_inner_y")
"""Bearing keys of the rigid shafts' inner-ring springs: not used by beam shafts."""


def refuse_inner_supports(params: GearboxParameters, paths, origin: str) -> None:
    """With beam shafts, a user's value for an inner-ring spring would be silently unused: refuse it."""
    if params.options.shaft_model != "beam":
        return
    given = [p for p in paths if p.rsplit(".", 1)[-1] in INNER_SUPPORT_KEYS]
    if given:
        raise ParameterError(f"{origin}: {given[0]} is not used with shafts.model = 'beam' (the inner "
                             "ring rides on its shaft station); remove it")



# --- the parameter document of a result file ------------------------------------------------
def run_from_document(doc: object, origin: str) -> RunSetup:
    """The :class:`RunSetup` of a complete parameter document (as
    :func:`~exudyn_gearbox.parameters.document.parameters_document` writes it).

    ``origin`` names where it came from in messages; its ``base`` must be a shipped set.
    """
    if not isinstance(doc, dict):
        raise ParameterError(f"{origin}: the parameters must be a table, not {type(doc).__name__}")
    from exudyn_gearbox.parameters.train_loading import is_train_document

    if is_train_document(doc):  # a gear train's run: its complete train file
        from exudyn_gearbox.parameters.train_run import train_run_from_dict

        return train_run_from_dict(doc, origin)
    base = doc.get("base", "default")
    if base not in SHIPPED_SETS:
        raise ParameterError(f"{origin}: base = {base!r}: must be one of {', '.join(SHIPPED_SETS)}")
    return run_from_dict(doc, origin, base=base)


def run_from_result(path: str | Path) -> RunSetup:
    """What a result file (``.npz`` or ``.csv`` written by ``simulate --out``) was run with: its
    physics, solver settings and ``[outputs]`` table, from its ``metadata["parameters"]``;
    one-line :class:`ParameterError` for a file that is not a result file or whose metadata
    holds no parameter document."""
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
        return run_from_document(meta.get("parameters"), "metadata['parameters']")
    except ParameterError as exc:
        raise ParameterError(f"--params: {where}: {exc}") from None
