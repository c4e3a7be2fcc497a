"""Parameter dataclasses (SI units), the shipped parameter sets, and what a run takes besides
the physics (:class:`RunSetup`: solver settings and outputs)."""

from exudyn_gearbox.parameters.core import (
    BearingParams,
    GearboxParameters,
    GearParams,
    OperatingPoint,
    ShaftParams,
)
from exudyn_gearbox.parameters.document import parameters_document, physics_document, to_toml_dict
from exudyn_gearbox.parameters.loading import (
    SHIPPED_SETS,
    load_parameters,
    load_run,
    parameters_from_dict,
    run_from_dict,
)
from exudyn_gearbox.parameters.output_table import OutputSettings
from exudyn_gearbox.parameters.overrides import (
    overridden_paths,
    override_parameters,
    override_run,
    parse_assignment,
)
from exudyn_gearbox.parameters.run_setup import RunSetup, SolverSettings

__all__ = [
    "BearingParams",
    "GearboxParameters",
    "GearParams",
    "OperatingPoint",
    "OutputSettings",
    "RunSetup",
    "SHIPPED_SETS",
    "ShaftParams",
    "SolverSettings",
    "load_parameters",
    "load_run",
    "overridden_paths",
    "override_parameters",
    "override_run",
    "parameters_document",
    "parameters_from_dict",
    "parse_assignment",
    "physics_document",
    "run_from_dict",
    "to_toml_dict",
]
