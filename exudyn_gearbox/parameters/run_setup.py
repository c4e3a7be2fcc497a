"""What a parameter file describes besides the physics: how to integrate it, what to keep.

A parameter file (a shipped set, a user's TOML file, a result file's parameter document) holds
the physics (:class:`~exudyn_gearbox.parameters.core.GearboxParameters`), the ``[solver]``
table (:class:`SolverSettings`) and the ``[outputs]`` table
(:class:`~exudyn_gearbox.parameters.output_table.OutputSettings`). In code they stay apart, as
PyBaMM keeps its model, parameter values, solver and experiment apart: a run takes the three
(:class:`RunSetup`), the system and the derived-physics caches are built from the physics
alone, so that a sweep over solver settings builds its physics once and a sweep over the
physics never hashes a solver setting. The TOML layout is unchanged: ``[solver]`` keeps the
model options ``coupling`` and ``feedback_gain`` (physics:
:class:`~exudyn_gearbox.parameters.options.ModelOptions`) beside the settings, and dotted
paths ``solver.dt``, ``outputs.channels`` address the settings as before
(:func:`~exudyn_gearbox.parameters.overrides.override_run`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from exudyn_gearbox.errors import ParameterError
from exudyn_gearbox.parameters.checks import check_positive
from exudyn_gearbox.parameters.core import GearboxParameters
from exudyn_gearbox.parameters.output_table import OutputSettings

#: Relative tolerance on t_end / dt being a whole number [-]: far above the rounding of the
#: quotient (about 1e-16 n) and far below the smallest real mismatch of one step in 5e7 (2e-8).
STEP_COUNT_TOLERANCE = 1e-9


@dataclass(frozen=True, kw_only=True)
class SolverSettings:
    """How to integrate the equations of motion.

    Attributes
    ----------
    method : str
        ``"rk4"`` (fixed-step classical Runge-Kutta, the paper's method), ``"rk4-aligned"``
        (RK4 with steps split at the nominal mesh-stiffness jumps), ``"radau"`` or ``"bdf"``
        (scipy's implicit adaptive solvers, for stiff sets such as ``printed``), and for the
        Exudyn backend ``"generalized-alpha"``.
    dt : float
        Fixed step, or the output step of adaptive solvers [s].
    t_end : float
        End time [s], a whole number of steps dt (to a relative :data:`STEP_COUNT_TOLERANCE`),
        so that the run ends where its metadata says.
    (``coupling`` and ``feedback_gain`` are model options: :class:`ModelOptions`.)
    backend_options : dict
        Backend name -> its own options, from the ``[solver.numpy]`` and ``[solver.exudyn]``
        tables (e.g. ``spectral_radius``, ``connectors``); None (no table) means the backends'
        defaults. Keys are checked against the backend registry where a run uses them
        (:func:`exudyn_gearbox.backends.resolve_options`).
    rtol, atol : float
        Tolerances of the adaptive solvers [-], [m].
    """

    method: str
    dt: float
    t_end: float
    rtol: float
    atol: float
    backend_options: dict | None = field(default=None, metadata={"subtables": True})
    _label: str = field(default="solver", repr=False, compare=False)

    METHODS = ("rk4", "rk4-aligned", "radau", "bdf", "generalized-alpha")

    def __post_init__(self) -> None:
        check_positive(self, "dt", "t_end", "rtol", "atol")
        if self.method not in self.METHODS:
            raise ParameterError(
                f"solver.method = {self.method!r}: must be one of {', '.join(self.METHODS)}"
            )
        if self.dt > 1e-3:
            raise ParameterError(f"solver.dt = {self.dt!r} s: must be in (0, 1e-3] s")
        if self.t_end < self.dt:
            raise ParameterError(f"solver.t_end = {self.t_end!r} s: must be at least dt = {self.dt!r} s")
        if self.t_end / self.dt > 5e7:
            raise ParameterError(
                f"solver.t_end / solver.dt = {self.t_end / self.dt:.3g} steps: at most 5e7"
            )
        steps = self.t_end / self.dt
        if abs(steps - round(steps)) > STEP_COUNT_TOLERANCE * steps:
            below, above = math.floor(steps) * self.dt, math.ceil(steps) * self.dt
            raise ParameterError(
                f"solver.t_end = {self.t_end!r} s is not a whole number of steps of solver.dt = "
                f"{self.dt!r} s ({steps:.12g} steps; a run would end at {round(steps) * self.dt:.12g} s): "
                f"give t_end = {below:.12g} or {above:.12g} s (--t-end), or a dt that divides it (--dt)")


@dataclass(frozen=True)
class RunSetup:
    """What a parameter file describes: the physics, the solver settings, the outputs.

    Attributes
    ----------
    params : GearboxParameters or GearTrain
        The physics (gear pair, bearings, shafts, operating point, model options).
    solver : SolverSettings
        The ``[solver]`` settings: method, step, end time, tolerances, backend tables.
    outputs : OutputSettings
        The ``[outputs]`` table: channels and sample rate a run writes (default: all, every step).
    overrides : dict
        Dotted path -> value of every override applied to the file since it was loaded, of
        whichever part it addressed (:func:`~exudyn_gearbox.simulation.with_overrides`,
        ``--set``, the CLI's flags by the path they set), in order; recorded beside the
        parameters in a result's metadata. ``params.overrides`` holds those of the physics.
    """

    params: GearboxParameters
    solver: SolverSettings
    outputs: OutputSettings = field(default_factory=OutputSettings)
    overrides: dict = field(default_factory=dict, repr=False, compare=False)

    def __post_init__(self) -> None:
        from exudyn_gearbox.parameters.train import GearTrain

        physics = (GearboxParameters, GearTrain)
        for name, cls in (("params", physics), ("solver", SolverSettings), ("outputs", OutputSettings)):
            value = getattr(self, name)
            if not isinstance(value, cls):
                names = " or ".join(c.__name__ for c in (cls if isinstance(cls, tuple) else (cls,)))
                raise TypeError(f"RunSetup.{name} must be a {names}, not {type(value).__name__}")

    @property
    def name(self) -> str:
        """The set's name (``params.name``)."""
        return self.params.name
