"""Reading a gear-train file (``docs/gear_trains.md``) into a :class:`GearTrain`.

A train file holds the top-level ``name``, ``description``, ``paper_case`` and ``gears`` (an
array of inline tables, before the first table), the tables ``[operating]``,
``[defaults.gear]``, ``[defaults.mesh]``, ``[defaults.bearing]``, ``[defaults.shaft]``,
``[solver]``, ``[outputs]`` and the arrays of tables ``[[shafts]]``, ``[[meshes]]``,
``[[bearings]]``. A part takes every key of its ``defaults`` table that it does not set
itself (sub-tables are merged key by key). Keys, units and ``_deg`` angles are those of
today's tables (:mod:`~exudyn_gearbox.parameters.train`); every table may hold a ``source``
table, as today. A train file is complete: it has no ``base``.

Each part is built with today's table builder
(:func:`~exudyn_gearbox.parameters.loading.build_section`: types, unknown keys with the
nearest valid one, angles in degrees, required keys), so that a train file refuses what a
file of today's format refuses, with the part named (``gears.g2: unknown key 'mas' (did you
mean 'mass'?)``).
"""

from __future__ import annotations

import copy
import dataclasses
import typing

from exudyn_gearbox.errors import ParameterError
from exudyn_gearbox.parameters.bearings import BearingParams
from exudyn_gearbox.parameters.loading import build_section, shipped_document, valid_keys
from exudyn_gearbox.parameters.planetary import PLANETARY_MESH_KEYS, RESONATOR_KEYS, PlanetBearing, TrainPlanetary
from exudyn_gearbox.parameters.train import (
    ROTOR_KEYS,
    GearTrain,
    TrainBearing,
    TrainGear,
    TrainMesh,
    TrainOperating,
    TrainShaft,
)
from exudyn_gearbox.parameters.train_checks import nearest

TOP_LEVEL_KEYS = ("name", "description", "paper_case", "gears", "operating", "defaults", "shafts",
                  "meshes", "bearings", "planetary", "solver", "outputs")
"""The top-level keys and tables of a train file."""
PART_ARRAYS = {"gears": TrainGear, "shafts": TrainShaft, "meshes": TrainMesh, "bearings": BearingParams,
               "planetary": TrainPlanetary}
"""The arrays of parts and the dataclass whose keys they take (a bearing: also ``shaft``, ``position``)."""
BEARING_KEYS = ("shaft", "position")
"""A bearing's keys besides those of today's ``[bearings.N]`` table."""
DEFAULT_TABLES = {"gear": "gears", "mesh": "meshes", "bearing": "bearings", "shaft": "shafts"}
"""``[defaults.<kind>]`` -> the array of parts it fills."""
SPRING_BEARING_KEYS = ("shaft", "position", "model", "stiffness", "damping", "source")
"""The keys of a ``model = "spring"`` bearing (one isotropic spring and damper to ground)."""
UNUSED_RESONATOR = {"mass_resonator": 1.0, "stiffness_resonator": 1.0, "damping_resonator": 0.0}
"""The resonator values a planet bearing's :class:`BearingParams` holds and no model reads (it
has no resonator; :func:`_planet_hertz_bearing`, left out of the document it writes)."""
PLANETARY_DEFAULTS = "planetary_defaults"
"""The shipped file (``sets/planetary_defaults.toml``) whose ``[defaults.*]`` and ``[solver]``
keys a train file with ``[[planetary]]`` stages may leave out (docs/planetary.md)."""
PLANET_GEAR_OWN = ("name", "shaft", "position", "internal", "diametral_inertia")
"""``[defaults.gear]`` keys a stage's planet does not take."""
SOLVER_SWITCHES = ("coupling", "feedback_gain")
"""The model options of ``[solver]`` (train-wide physics); its other keys are the run's."""


def is_train_document(raw: object) -> bool:
    """True when the nested dict of a parameter file is a train file: a top-level ``gears``
    array or an array of ``[[shafts]]`` tables (today's ``[shafts]`` is a table)."""
    return isinstance(raw, dict) and (isinstance(raw.get("gears"), list) or isinstance(raw.get("shafts"), list))


def part_keys(kind: str) -> list[str]:
    """The keys a part of ``kind`` (``"gears"``, ``"shafts"``, ``"meshes"``, ``"bearings"``)
    takes in a file (angles under ``_deg``; sub-tables by their key)."""
    keys = valid_keys(PART_ARRAYS[kind])
    return [*BEARING_KEYS, *keys] if kind == "bearings" else keys


def default_keys(kind: str) -> list[str]:
    """The keys ``[defaults.<kind>]`` may hold: those of its parts but the ones that name or
    join a part (``name``, a mesh's ``driver`` and ``driven``) and a shaft's drive and load."""
    array = DEFAULT_TABLES[kind]
    own = {"name", "driver", "driven", *(f"{side}_{k}" for side in ("drive", "load") for k in ROTOR_KEYS)}
    return [k for k in part_keys(array) if k not in own]


def train_from_toml(raw: dict, origin: str) -> GearTrain:
    """Build and validate the :class:`GearTrain` of the nested dict of a train file.

    ``origin`` names the file in messages and is the train's name when the file has none.
    Raises :class:`ParameterError` with one line naming the part for every refusal of
    :mod:`~exudyn_gearbox.parameters.train_checks` and of the parts' own checks.
    """
    if not isinstance(raw, dict):
        raise ParameterError(f"{origin}: a train file must be a table, not {type(raw).__name__}")
    for key in raw:
        if key not in TOP_LEVEL_KEYS:
            hint = " (a train file is complete: it has no base set)" if key == "base" else nearest(key, TOP_LEVEL_KEYS)
            raise ParameterError(f"{origin}: unknown top-level key {key!r}{hint}")
    defaults = _defaults(raw.get("defaults", {}), origin)
    planetary = "planetary" in raw
    if planetary:  # a planetary train may leave out what its model does not use (docs/planetary.md)
        base = shipped_document(PLANETARY_DEFAULTS)
        for kind, table in _defaults(base["defaults"], PLANETARY_DEFAULTS).items():
            defaults[kind] = {**table, **defaults[kind]}
    sources: dict[str, str] = {}
    operating, src = build_section(TrainOperating, _table(raw, "operating", origin), "operating", "operating")
    sources.update(src)
    parts: dict[str, list] = {}
    for kind in ("shafts", "gears", "meshes", "bearings", "planetary"):
        parts[kind] = []
        if kind in ("meshes", "planetary") and not raw.get(kind) and (planetary or kind == "planetary"):
            continue  # a planetary train needs no [[meshes]]; a parallel one no [[planetary]]
        for where, entry in _entries(raw, kind, origin):
            if kind == "planetary":
                part, src = _planetary(entry, defaults, where)
            elif kind == "bearings" and entry.get("model", defaults[kind].get("model")) == "spring":
                part, src = _spring_bearing(entry, defaults[kind], where)
            else:
                merged = _with_defaults(defaults[kind], entry)
                part, src = (_bearing(merged, where) if kind == "bearings"
                             else build_section(PART_ARRAYS[kind], merged, where, where))
            parts[kind].append(part)
            sources.update(src)
    solver, outputs = dict(_table(raw, "solver", origin)), dict(_table(raw, "outputs", origin))
    if planetary:
        solver = {**shipped_document(PLANETARY_DEFAULTS)["solver"], **solver}
    for key, table in (("solver", solver), ("outputs", outputs)):
        src = table.pop("source", {})
        if not isinstance(src, dict):
            raise ParameterError(f"{key}.source: must be a table of field = \"text\"")
        sources.update({f"{key}.{k}": v for k, v in src.items() if not isinstance(v, dict)})
    switches = {}
    for key in SOLVER_SWITCHES:
        if key not in solver:
            raise ParameterError(f"{origin}: [solver] is missing required key solver.{key}")
        switches[key] = solver.pop(key)
    if isinstance(switches["feedback_gain"], int) and not isinstance(switches["feedback_gain"], bool):
        switches["feedback_gain"] = float(switches["feedback_gain"])
    name, description, paper_case = raw.get("name", origin), raw.get("description", ""), raw.get("paper_case", False)
    for key, value, kind in (("name", name, str), ("description", description, str), ("paper_case", paper_case, bool)):
        if not isinstance(value, kind):
            what = "a string" if kind is str else "true or false"
            raise ParameterError(f"{origin}: {key} = {value!r}: must be {what}")
    return GearTrain(name=name, description=description, paper_case=paper_case, operating=operating,
                     **parts, **switches, solver=solver, outputs=outputs,
                     sources=sources, toml=copy.deepcopy(raw))


def _table(raw: dict, key: str, origin: str) -> dict:
    value = raw.get(key, {})
    if not isinstance(value, dict):
        raise ParameterError(f"{origin}: [{key}] must be a table")
    return value


def _entries(raw: dict, kind: str, origin: str) -> typing.Iterator[tuple[str, dict]]:
    """(where, table) of each part of the array ``kind``: ``gears.<name>``, ``bearings.<label>``."""
    entries = raw.get(kind, [])
    example = "gears = [{name = ...}, ...]" if kind == "gears" else f"[[{kind}]] tables"
    if not isinstance(entries, list) or not all(isinstance(e, dict) for e in entries):
        raise ParameterError(f"{origin}: {kind} must be an array of tables ({example})")
    if not entries:
        raise ParameterError(f"{origin}: a train needs {kind} ({example})")
    for i, entry in enumerate(entries):
        if kind == "bearings":
            yield f"bearings.{i + 1}", entry
            continue
        name = entry.get("name")
        if not isinstance(name, str):
            raise ParameterError(f"{origin}: {kind} entry {i + 1} has no name (name = \"...\")")
        yield f"{kind}.{name}", entry


def _defaults(raw: object, origin: str) -> dict[str, dict]:
    """The ``[defaults.<kind>]`` tables by array (``"gears"`` -> table), their keys checked."""
    if not isinstance(raw, dict):
        raise ParameterError(f"{origin}: [defaults] must be a table of the tables gear, mesh, bearing, shaft")
    out = {array: {} for array in DEFAULT_TABLES.values()}
    for kind, table in raw.items():
        if kind not in DEFAULT_TABLES:
            raise ParameterError(f"{origin}: unknown table [defaults.{kind}]{nearest(kind, DEFAULT_TABLES)}")
        if not isinstance(table, dict):
            raise ParameterError(f"{origin}: [defaults.{kind}] must be a table")
        valid = default_keys(kind)
        for key in table:
            if key == "source":
                continue
            if key not in valid:
                hint = (f" (set it on the {'input' if key.startswith('drive_') else 'load'} shaft)"
                        if key in part_keys(DEFAULT_TABLES[kind]) else nearest(key, valid))
                raise ParameterError(f"defaults.{kind}: unknown key {key!r}{hint}")
        out[DEFAULT_TABLES[kind]] = table
    return out


def _with_defaults(defaults: dict, entry: dict) -> dict:
    """A part's table over its defaults: sub-tables merged key by key; the default's sources
    only for the keys the part does not set itself."""
    merged = copy.deepcopy(defaults)
    default_sources = merged.pop("source", {})
    for key, value in entry.items():
        if isinstance(value, dict) and isinstance(merged.get(key), dict) and key != "source":
            merged[key] = _with_defaults(merged[key], value)
        else:
            merged[key] = copy.deepcopy(value)
    if isinstance(default_sources, dict) and default_sources:
        own = entry.get("source", {}) if isinstance(entry.get("source", {}), dict) else {}
        merged["source"] = {**{k: v for k, v in default_sources.items() if k not in entry}, **own}
    return merged


def _bearing(raw: dict, where: str) -> tuple[TrainBearing, dict]:
    """A bearing: today's table (:class:`BearingParams` and its switches) on a named shaft."""
    raw = dict(raw)
    shaft = raw.pop("shaft", None)
    if shaft is None:
        raise ParameterError(f"{where}: on no shaft (give shaft = \"<shaft name>\")")
    position = raw.pop("position", None)
    if position is not None:
        if isinstance(position, bool) or not isinstance(position, (int, float)):
            raise ParameterError(f"{where}.position = {position!r}: must be a number [m]")
        position = float(position)
    sources = raw.get("source", {})
    if isinstance(sources, dict):
        raw["source"] = {k: v for k, v in sources.items() if k not in BEARING_KEYS}
    switches: dict[str, object] = {}
    params, src = build_section(BearingParams, raw, where, where, switches)
    if f"{where}.resonator_direction" not in switches:
        raise ParameterError(f"[{where}] is missing required key {where}.resonator_direction")
    bearing = TrainBearing(label=where.rsplit(".", 1)[1], shaft=shaft, params=params, position=position,
                           resonator_direction=switches[f"{where}.resonator_direction"],
                           model=switches.get(f"{where}.model", "hertz"), _label=where)
    if isinstance(sources, dict):
        src.update({f"{where}.{k}": v for k, v in sources.items() if k in BEARING_KEYS})
    return bearing, src


def _spring_bearing(entry: dict, defaults: dict, where: str) -> tuple[TrainBearing, dict]:
    """A ``model = "spring"`` bearing: its keys (:data:`SPRING_BEARING_KEYS`) over the spring
    keys of ``[defaults.bearing]`` (a default set's Hertz keys do not apply to it)."""
    merged = _with_defaults({k: v for k, v in defaults.items() if k in SPRING_BEARING_KEYS}, entry)
    for key in merged:
        if key not in SPRING_BEARING_KEYS:
            raise ParameterError(f"{where}: unknown key {key!r} of a model = 'spring' bearing (its keys: "
                                 f"{', '.join(k for k in SPRING_BEARING_KEYS if k != 'source')})"
                                 f"{nearest(key, SPRING_BEARING_KEYS)}")
    if "shaft" not in merged:
        raise ParameterError(f"{where}: on no shaft (give shaft = \"<shaft name>\")")
    for key in ("stiffness", "damping"):
        if key not in merged:
            raise ParameterError(f"[{where}] is missing required key {where}.{key} (model = 'spring')")
    values = {}
    for key in ("stiffness", "damping", "position"):
        value = merged.get(key)
        if value is not None:
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ParameterError(f"{where}.{key} = {value!r}: must be a number")
            value = float(value)
        values[key] = value
    sources = merged.get("source", {})
    bearing = TrainBearing(label=where.rsplit(".", 1)[1], shaft=merged["shaft"], params=None,
                           resonator_direction=None, model="spring", _label=where, **values)
    return bearing, ({f"{where}.{k}": v for k, v in sources.items()} if isinstance(sources, dict) else {})


def _planetary(entry: dict, defaults: dict, where: str) -> tuple[TrainPlanetary, dict]:
    """A ``[[planetary]]`` stage: its planet over ``[defaults.gear]`` (without the keys that
    name or place a gear), its mesh keys over those of ``[defaults.mesh]``; a mesh default that
    planetary meshes do not build is refused."""
    merged = dict(entry)
    for key, value in defaults["meshes"].items():
        if key == "source":
            continue
        if key not in PLANETARY_MESH_KEYS:
            raise ParameterError(f"defaults.mesh.{key}: not built for the meshes of planetary stages yet "
                                 f"({where}: they take {', '.join(PLANETARY_MESH_KEYS)})")
        merged.setdefault(key, value)
    planet = merged.get("planet")
    if isinstance(planet, dict):
        gear_defaults = {k: v for k, v in defaults["gears"].items() if k not in PLANET_GEAR_OWN}
        merged["planet"] = _with_defaults(gear_defaults, planet)
    bearing = merged.get("planet_bearing")
    hertz = None
    if isinstance(bearing, dict) and bearing.get("model") == "hertz":
        hertz, hertz_sources = _planet_hertz_bearing(bearing, defaults["bearings"], f"{where}.planet_bearing")
        merged["planet_bearing"] = {"model": "spring", "stiffness": 1.0, "damping": 0.0}  # replaced below
    part, src = build_section(TrainPlanetary, merged, where, where)
    if hertz is not None:
        part = dataclasses.replace(part, planet_bearing=hertz)
        src.update(hertz_sources)
    return part, src


def _planet_hertz_bearing(entry: dict, defaults: dict, where: str) -> tuple[PlanetBearing, dict]:
    """A ``model = "hertz"`` planet bearing: a ``[[bearings]]`` table's Hertz keys over those of
    ``[defaults.bearing]``, without the resonator's (:data:`RESONATOR_KEYS`: a planet bearing has
    none; refused when the entry gives one, filled from a placeholder when no default does)."""
    spring = [k for k in ("stiffness", "damping") if k in entry]
    if spring:
        raise ParameterError(f"{where}.{spring[0]}: a key of model = 'spring'; a 'hertz' planet bearing takes a "
                             "bearing table's keys (stiffness_inner_x, ..., over [defaults.bearing])")
    given = [k for k in entry if k in RESONATOR_KEYS or k in BEARING_KEYS]
    if given:
        raise ParameterError(f"{where}.{given[0]}: a planet bearing has no resonator and sits on its planet's pin "
                             "(its keys: the ball bearing's, without mass_resonator, stiffness_resonator, "
                             "damping_resonator, resonator_direction, shaft, position)")
    base = {k: v for k, v in defaults.items() if k not in SPRING_BEARING_KEYS and k not in RESONATOR_KEYS}
    raw = _with_defaults(base, {k: v for k, v in entry.items() if k != "model"})
    raw.update({k: v for k, v in UNUSED_RESONATOR.items()})
    params, src = build_section(BearingParams, raw, where, where, {})
    return PlanetBearing(model="hertz", params=params, _label=where), src
