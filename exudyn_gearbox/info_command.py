"""The ``info`` command: the derived quantities of a parameter set or a gear train, as text or
JSON (:mod:`exudyn_gearbox.info`, :mod:`exudyn_gearbox.train_info`), with ``--channels``,
``--mesh-stiffness FILE.csv`` and ``--backend exudyn`` (the Exudyn build's items)."""

from __future__ import annotations

import sys

from exudyn_gearbox.cli_setup import load_setup, print_json
from exudyn_gearbox.info_text import channel_entries, info_lines
from exudyn_gearbox.parameters.overrides import overridden_paths
from exudyn_gearbox.parameters.train_run import is_train

__all__ = ["cmd_info"]


def _info_train(args, setup, system) -> int:
    """``info`` of a gear train: shafts, meshes, bearings (:mod:`exudyn_gearbox.train_info`), or of
    a planetary one (:mod:`exudyn_gearbox.planetary_info`)."""
    if setup.params.planetary:
        from exudyn_gearbox.planetary_info import planetary_info_data as info_data
        from exudyn_gearbox.planetary_info import planetary_info_lines as info_lines_of
    else:
        from exudyn_gearbox.train_info import train_info_data as info_data
        from exudyn_gearbox.train_info import train_info_lines as info_lines_of

    data = info_data(setup, system, channels=args.channels)
    _info_exudyn_items(args, system, data)
    _info_mesh_stiffness(args, system, data)
    return _print_info(args, data, info_lines_of)


def _info_exudyn_items(args, system, data: dict) -> None:
    """``info --backend exudyn``: the Exudyn build's items by kind (``data["exudyn"]``)."""
    if args.backend == "exudyn":
        from exudyn_gearbox.backends.exudyn_backend import build_gearbox

        data["exudyn"] = build_gearbox(system).item_counts()


def _info_mesh_stiffness(args, system, data: dict) -> None:
    """``info --mesh-stiffness FILE.csv``: the nominal curve of every mesh written."""
    if args.mesh_stiffness is not None:
        from exudyn_gearbox.files import write_text_atomically
        from exudyn_gearbox.info import system_mesh_stiffness_csv

        written = write_text_atomically(args.mesh_stiffness, system_mesh_stiffness_csv(system, args.mesh_samples),
                                        args.force, "--mesh-stiffness")
        data["mesh_stiffness_csv"] = str(written)


def _print_info(args, data: dict, lines) -> int:
    """Print an ``info`` report: JSON, or its readable ``lines(data)`` with the warnings on stderr."""
    if args.json:
        print_json(data)
        return 0
    print("\n".join(lines(data)))
    for text in data["warnings"]:
        print(f"warning: {text}", file=sys.stderr)
    return 0


def cmd_info(args) -> int:
    from exudyn_gearbox.files import check_output_file
    from exudyn_gearbox.info import derived_quantities
    from exudyn_gearbox.model.system import build_system

    if args.mesh_stiffness is not None:
        check_output_file(args.mesh_stiffness, args.force, (".csv",), "--mesh-stiffness")
    setup = load_setup(args)
    params = setup.params
    system = build_system(params)
    if is_train(params):  # a gear train (docs/gear_trains.md)
        return _info_train(args, setup, system)
    data = derived_quantities(params, system, overridden=overridden_paths(setup))
    _info_exudyn_items(args, system, data)
    if args.channels:
        data["channels"] = channel_entries(system)
    _info_mesh_stiffness(args, system, data)
    return _print_info(args, data, info_lines)
