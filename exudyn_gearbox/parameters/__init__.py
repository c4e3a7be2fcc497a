"""Parameter dataclasses (SI units) and the shipped parameter sets."""

from exudyn_gearbox.parameters.core import (
    BearingParams,
    GearboxParameters,
    GearParams,
    OperatingPoint,
    ShaftParams,
    SolverSettings,
)
from exudyn_gearbox.parameters.loading import (
    SHIPPED_SETS,
    load_parameters,
    overridden_paths,
    override_parameters,
    parameters_from_dict,
    parse_assignment,
    to_toml_dict,
)

__all__ = [
    "BearingParams",
    "GearboxParameters",
    "GearParams",
    "OperatingPoint",
    "SHIPPED_SETS",
    "ShaftParams",
    "SolverSettings",
    "load_parameters",
    "overridden_paths",
    "override_parameters",
    "parameters_from_dict",
    "parse_assignment",
    "to_toml_dict",
]
