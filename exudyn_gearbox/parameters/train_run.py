"""Gear-train files as runs: a train's :class:`RunSetup` and its document (issue 24).

:func:`~exudyn_gearbox.parameters.loading.load_run` hands a train file (``is_train_document``)
to :func:`train_run_from_dict`; the setup's ``params`` is the
:class:`~exudyn_gearbox.parameters.train.GearTrain`, its ``solver`` and ``outputs`` are built
from the train's raw ``[solver]`` and ``[outputs]`` tables as for today's files. This module
sits above both :mod:`~exudyn_gearbox.parameters.loading` and
:mod:`~exudyn_gearbox.parameters.train_loading` (which imports ``loading``), so that neither
imports the other's train side at import time.
"""

from __future__ import annotations

import copy
import typing

from exudyn_gearbox.parameters.loading import build_section
from exudyn_gearbox.parameters.output_table import OutputSettings
from exudyn_gearbox.parameters.run_setup import RunSetup, SolverSettings
from exudyn_gearbox.parameters.train import GearTrain
from exudyn_gearbox.parameters.train_loading import train_from_toml


def is_train(params: object) -> bool:
    """True when ``params`` (a run's physics) is a :class:`GearTrain`."""
    return isinstance(params, GearTrain)


def first_mesh_phase(params) -> float:
    """The mesh phase at t = 0 [-] of a physics' mesh: today's ``gear.mesh_phase``, of a gear
    train its first mesh's (the mesh whose table and frequency the system's single-mesh code
    paths read: :class:`~exudyn_gearbox.model.train_components.TrainSystem`); of a train of
    planetary stages 0, the phase of planet 1's sun-planet mesh (docs/planetary.md)."""
    if is_train(params) and not params.meshes:
        return 0.0
    return params.meshes[0].mesh_phase if is_train(params) else params.gear.mesh_phase


def train_run(train: GearTrain, overrides: dict | None = None) -> RunSetup:
    """The :class:`RunSetup` of ``train``: its solver settings and outputs from its raw tables."""
    solver, _ = build_section(SolverSettings, copy.deepcopy(train.solver), "solver", "solver")
    outputs, _ = build_section(OutputSettings, copy.deepcopy(train.outputs), "outputs", "outputs")
    return RunSetup(train, solver, outputs, overrides=dict(overrides or {}))


def train_run_from_dict(raw: dict, origin: str) -> RunSetup:
    """The :class:`RunSetup` of the nested dict of a train file (checked as a train file)."""
    return train_run(train_from_toml(raw, origin))


def override_train_run(setup: RunSetup, overrides: typing.Mapping[str, object]) -> RunSetup:
    """``setup`` (of a train) with the ``--set`` paths applied by
    :func:`~exudyn_gearbox.parameters.train_overrides.override_train` (parts by name,
    ``solver.*`` and ``outputs.*`` too), its solver and outputs rebuilt from the train."""
    from exudyn_gearbox.parameters.train_overrides import override_train

    train = override_train(setup.params, dict(overrides))
    return train_run(train, {**setup.overrides, **dict(overrides)})


def train_run_document(setup: RunSetup) -> dict:
    """The train file of a train's run (``train_document``), with the ``[solver]`` and
    ``[outputs]`` tables of the setup (the settings the run used)."""
    from dataclasses import fields

    from exudyn_gearbox.parameters.train_overrides import train_document

    doc = train_document(setup.params)
    solver = {f.name: getattr(setup.solver, f.name) for f in fields(setup.solver)
              if not f.name.startswith("_") and f.name != "backend_options"}
    if setup.solver.backend_options:
        solver.update(copy.deepcopy(setup.solver.backend_options))
    doc["solver"] = {**solver, "coupling": setup.params.coupling, "feedback_gain": setup.params.feedback_gain}
    out = {}
    if setup.outputs.channels is not None:
        out["channels"] = list(setup.outputs.channels)
    if setup.outputs.sample_rate is not None:
        out["sample_rate"] = setup.outputs.sample_rate
    doc["outputs"] = out
    return doc
