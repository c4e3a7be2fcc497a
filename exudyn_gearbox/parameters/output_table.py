"""The ``[outputs]`` table of a parameter set: which channels a run keeps, at what rate.

A result file records it in its parameter document (``metadata["parameters"]["outputs"]``),
so that ``simulate --params RUN.npz`` writes the same channels at the same rate; in a
parameter file it is the default of ``--channels`` and ``--sample-rate``. Both keys are
optional: no table keeps every channel at every step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from exudyn_gearbox.errors import ParameterError


@dataclass(frozen=True, kw_only=True)
class OutputSettings:
    """What a run writes: the ``[outputs]`` table (both keys optional).

    Attributes
    ----------
    channels : tuple of str or None
        Channel names, in file order (``exudyn-gearbox info --channels`` lists them); None:
        every channel of the model.
    sample_rate : float or None
        Samples per second kept [Hz]: every n-th step with n = (1/dt) / rate an integer
        (no filter); None: every step.

    The names and the rate are checked against the model and the step where a run uses them
    (:func:`exudyn_gearbox.outputs.resolve`).
    """

    channels: tuple | None = None
    sample_rate: float | None = None
    _label: str = field(default="outputs", repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.channels is not None:
            value = self.channels
            items = () if isinstance(value, (str, bytes)) or not hasattr(value, "__iter__") else tuple(value)
            if not items or not all(isinstance(name, str) and name for name in items):
                raise ParameterError(f"outputs.channels = {value!r}: must be a non-empty list of channel "
                                     "names (exudyn-gearbox info --channels lists them)")
            object.__setattr__(self, "channels", items)
        rate = self.sample_rate
        if rate is not None and not (isinstance(rate, (int, float)) and not isinstance(rate, bool)
                                     and math.isfinite(rate) and rate > 0):
            raise ParameterError(f"outputs.sample_rate = {rate!r}: must be a finite number > 0 [Hz] "
                                 "(leave it out to keep every step)")
