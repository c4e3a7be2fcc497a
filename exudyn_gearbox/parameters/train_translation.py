"""Today's one-pair format as a one-stage gear train (:func:`train_from_parameters`).

A parameter set of today's format (the shipped ``default``, ``printed``, ``flexible`` sets and
every file of that format) is the train of

- shafts ``"input"`` (the motor side: today's ``..._input`` keys as ``drive_...``) and
  ``"output"`` (the load side: ``..._output`` as ``load_...``), each with today's common
  ``[shafts]`` keys and its beam geometry (``[shafts.input]``, ``[shafts.output]``);
- gears ``"pinion"`` on the input shaft and ``"gear"`` on the output shaft (today's
  ``..._pinion`` and ``..._gear`` keys, and the pair's keys on both);
- one mesh ``"mesh"``, driver ``"pinion"``, driven ``"gear"``, with today's mesh keys and
  switches, ``[gear.errors]`` and ``[gear.crack]``;
- bearings ``"1"``, ``"2"`` on the input shaft and ``"3"``, ``"4"`` on the output shaft, at
  the positions of ``bearing_positions`` (beam shafts), with the same values.

Today's model has the pinion turn clockwise in its frame (its line of action is y, the tooth
force on the gear -y, the gear at +x or at a (cos alpha', -sin alpha')). The train's convention
has the input turn counterclockwise (:mod:`~exudyn_gearbox.parameters.train_kinematics`): the
one-stage train is today's gearbox turned by 180 deg about the y axis, with the gear shaft at
``centre_angle_deg = 180`` (``mesh_geometry = "paper"``) or ``180 + pressure_angle_deg``
(``"consistent"``; the nominal operating pressure angle of an unshifted pair). Then y, the
line of action (-y), the resonators' directions and the pinion's rotation are today's; x and
the gear's rotation (the train's counterclockwise angle) change sign.
"""

from __future__ import annotations

import re

from exudyn_gearbox.errors import ParameterError
from exudyn_gearbox.parameters.core import GearboxParameters
from exudyn_gearbox.parameters.document import to_toml_dict
from exudyn_gearbox.parameters.overrides import set_path
from exudyn_gearbox.parameters.run_setup import RunSetup
from exudyn_gearbox.parameters.train import GearTrain
from exudyn_gearbox.parameters.train_checks import MEMBER_KEYS, PAIR_KEYS
from exudyn_gearbox.parameters.train_loading import train_from_toml

SHAFTS = ("input", "output")
"""Names of today's two shafts in the one-stage train (index 0: motor side)."""
GEARS = ("pinion", "gear")
"""Names of today's two gears (index 0: the driver, on the input shaft)."""
MESH = "mesh"
"""Name of today's mesh."""
BEARING_SHAFTS = ("input", "input", "output", "output")
"""The shafts of bearings 1 ... 4 in the paper's topology."""
#: The centre angle of today's gear shaft in the train's frame [deg] (module docstring).
CENTRE_ANGLE_DEG = 180.0

_ROTOR = re.compile(r"(inertia|torsional_stiffness|torsional_damping)_(input|output)")


def train_from_parameters(part: GearboxParameters | RunSetup) -> GearTrain:
    """The one-stage :class:`GearTrain` of a parameter set of today's format (module docstring),
    with the same values; of a :class:`RunSetup` also its ``[solver]`` settings and ``[outputs]``.

    ``train_from_toml`` reads the translated document, so the train is checked as a train file
    is; its sources are today's, under the train's paths (``gear.mass_pinion`` ->
    ``gears.pinion.mass``). Refuses a set whose bearings are not the paper's four.
    """
    params = part.params if isinstance(part, RunSetup) else part
    if not isinstance(params, GearboxParameters):
        raise TypeError(f"train_from_parameters takes GearboxParameters or a RunSetup, not {type(part).__name__}")
    if len(params.bearings) != len(BEARING_SHAFTS):
        raise ParameterError(f"{params.name}: {len(params.bearings)} bearings; today's format is a one-stage "
                             f"train with the paper's four (1, 2 on the input shaft, 3, 4 on the output shaft)")
    doc = to_toml_dict(part)
    raw = _skeleton(doc, (params.toml or {}).get("description", ""))
    for path, value in _leaves(doc):
        for target, element in train_paths(path):
            set_path(raw, target, value if element is None else value[element])
    angle = CENTRE_ANGLE_DEG
    if doc["gear"].get("mesh_geometry", "paper") == "consistent":
        angle += doc["gear"]["pressure_angle_deg"]
    raw["meshes"][0]["centre_angle_deg"] = angle
    for path, text in params.sources.items():
        for target, _ in train_paths(path):
            table, _, key = target.rpartition(".")
            set_path(raw, f"{table}.source.{key}" if table else f"source.{key}", text)
    return train_from_toml(raw, params.name)


def _skeleton(doc: dict, description: str) -> dict:
    """The train file's parts and their names, before today's values are filled in."""
    return {
        "name": doc["name"], "description": description, "paper_case": doc.get("paper_case", False),
        "gears": [{"name": g, "shaft": s} for g, s in zip(GEARS, SHAFTS)],
        "operating": {"input_shaft": SHAFTS[0], "load_shaft": SHAFTS[1]},
        "shafts": [{"name": s} for s in SHAFTS],
        "meshes": [{"name": MESH, "driver": GEARS[0], "driven": GEARS[1]}],
        "bearings": [{"shaft": s} for s in BEARING_SHAFTS],
        "solver": {}, "outputs": {},
    }


def _leaves(doc: dict, prefix: str = ""):
    """(dotted path, value) of every value of today's document but the top-level ones."""
    for key, value in doc.items():
        if not prefix and key in ("name", "base", "paper_case"):
            continue
        if isinstance(value, dict):
            yield from _leaves(value, f"{prefix}{key}.")
        else:
            yield f"{prefix}{key}", value


def train_paths(path: str) -> list[tuple[str, int | None]]:
    """Where a dotted path of today's format goes in the one-stage train: a list of (train path
    with parts by index, element of a list value or None). ``gear.mass_pinion`` ->
    ``gears.0.mass``; ``gear.module`` -> both gears; ``shafts.inertia_input`` ->
    ``shafts.0.drive_inertia``; ``shafts.input.bearing_positions`` -> the positions of bearings
    1 and 2 (elements 0 and 1)."""
    table, _, key = path.partition(".")
    if table in ("operating", "solver", "outputs"):
        return [(path, None)]
    if table == "bearings":
        label, _, rest = key.partition(".")
        return [(f"bearings.{int(label) - 1}.{rest}", None)]
    head, _, tail = key.partition(".")
    if table == "gear":
        plain = head[: -len("_deg")] if head.endswith("_deg") else head
        base, _, member = plain.rpartition("_")
        if member in ("pinion", "gear") and base in MEMBER_KEYS:
            return [(f"gears.{GEARS.index(member)}.{base}", None)]
        if plain in PAIR_KEYS:
            return [(f"gears.{i}.{key}", None) for i in range(len(GEARS))]
        return [(f"meshes.0.{key}", None)]
    if table == "shafts":
        if head in SHAFTS:
            i = SHAFTS.index(head)
            if tail == "bearing_positions":
                return [(f"bearings.{2 * i + j}.position", j) for j in range(2)]
            if tail == "gear_position":
                return [(f"gears.{i}.position", None)]
            return [(f"shafts.{i}.{tail}", None)]
        rotor = _ROTOR.fullmatch(head)
        if rotor:
            i = SHAFTS.index(rotor[2])
            return [(f"shafts.{i}.{'drive' if i == 0 else 'load'}_{rotor[1]}", None)]
        return [(f"shafts.{i}.{key}", None) for i in range(len(SHAFTS))]
    raise ParameterError(f"{path!r}: not a path of today's parameter format")

