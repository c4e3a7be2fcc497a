"""What a run keeps: the output specification, and the result assembled from a backend's arrays.

An :class:`OutputSpec` names the channels (``None``: all of the system's channel registry) and
the sample rate (``None``: every step). A rate keeps every n-th step, n = (1/dt) / rate, which
must be an integer to within 1e-9; no filter is applied (as :meth:`SimulationResult.decimate`).
Both backends honour it; :func:`make_result` turns what a backend stored into the one result
type, with the units and descriptions of the channel registry in its metadata.
"""

from __future__ import annotations

import difflib
import math
from dataclasses import dataclass

import numpy as np

from exudyn_gearbox.errors import ParameterError


@dataclass(frozen=True)
class OutputSpec:
    """Channels and sample rate a run keeps.

    Attributes
    ----------
    channels : tuple of str or None
        Channel names (see ``exudyn-gearbox info --channels`` or ``system.channels``); None: all.
    sample_rate : float or None
        [Hz]; None: every step.
    """

    channels: tuple[str, ...] | None = None
    sample_rate: float | None = None

    @classmethod
    def parse(cls, channels: str | None = None, sample_rate: float | None = None) -> OutputSpec:
        """From the command line's ``--channels a_r1,delta_a`` and ``--sample-rate``."""
        names = None
        if channels is not None:
            names = tuple(n.strip() for n in channels.split(",") if n.strip())
            if not names:
                raise ParameterError("--channels: give at least one channel name (comma-separated)")
        return cls(names, sample_rate)


@dataclass(frozen=True)
class ResolvedOutputs:
    """An :class:`OutputSpec` checked against a system and a run's solver settings: what the
    backend stores, and the settings the result records (:func:`make_result`)."""

    channels: tuple  # Channel objects, in the order asked for (then the inputs of "fixed" ones)
    store_every: int
    requested: OutputSpec = OutputSpec()  # what was asked for (a result's [outputs] table)
    settings: object = None  # the SolverSettings of the run (a result's [solver] table)
    hidden: tuple = ()  # names of channels stored only as inputs of "fixed" channels, not kept

    def select(self, source: str, system) -> np.ndarray:
        """Indices the backend reads for the channels of ``source`` (q, v, a: DOF; aux: output)."""
        if source == "aux":
            names = system.aux_names
            return np.array([names.index(ch.key) for ch in self.channels if ch.source == "aux"],
                            dtype=np.int64)
        return np.array([system.dofs.index(ch.key) for ch in self.channels if ch.source == source],
                        dtype=np.int64)


def nearest_names(name: str, names, n: int = 3, cutoff: float = 0.5) -> list[str]:
    """Up to ``n`` of ``names`` nearest to ``name`` (a mistyped channel): the names equal to it
    but for case first (``A_R1`` gives ``a_r1``), then :func:`difflib.get_close_matches` of the
    lower-cased names with ``cutoff``."""
    names = list(names)
    by_lower: dict[str, str] = {}
    for candidate in names:
        by_lower.setdefault(candidate.lower(), candidate)
    same = [c for c in names if c.lower() == name.lower()]
    close = [by_lower[m] for m in difflib.get_close_matches(name.lower(), list(by_lower), n=n, cutoff=cutoff)]
    return list(dict.fromkeys(same + close))[:n]


def resolve(spec: OutputSpec | None, system, settings) -> ResolvedOutputs:
    """Check ``spec`` against ``system``'s channels and the step and length of a run with the
    :class:`~exudyn_gearbox.parameters.run_setup.SolverSettings` ``settings``."""
    dt = settings.dt
    spec = spec or OutputSpec()
    registry = system.channel_index
    if spec.channels is None:
        channels = tuple(system.channels)
    else:
        unknown = [n for n in spec.channels if n not in registry]
        if unknown:
            near = nearest_names(unknown[0], registry)
            hint = f"; nearest: {', '.join(near)}" if near else ""
            raise ParameterError(f"channel {unknown[0]!r} does not exist{hint} "
                                 "(exudyn-gearbox info --channels lists them)")
        channels = tuple(registry[n] for n in dict.fromkeys(spec.channels))
    every = store_every(spec.sample_rate, dt)
    check_sample_count(spec.sample_rate, settings.t_end)
    shown = {ch.name for ch in channels}
    hidden = tuple(dict.fromkeys(name for ch in channels if ch.source == "fixed"
                                 for name in system.fixed_frame_inputs(ch.name) if name not in shown))
    return ResolvedOutputs(channels + tuple(registry[n] for n in hidden), every, spec, settings, hidden)


MIN_SAMPLES = 16
"""Fewest samples a sample rate may keep of a run [-]: the fewest a spectrum of the file takes
(:func:`exudyn_gearbox.signal.amplitude_spectrum`; a rate below 1 / t_end kept a single one)."""


def check_sample_count(sample_rate: float | None, t_end: float) -> None:
    """Refuse a ``sample_rate`` [Hz] that keeps fewer than :data:`MIN_SAMPLES` samples of a run
    of ``t_end`` [s] (samples at t = 0, 1/rate, ... <= t_end); None keeps every step."""
    if sample_rate is None:
        return
    samples = math.floor(t_end * sample_rate * (1.0 + 1e-9)) + 1
    if samples < MIN_SAMPLES:
        raise ParameterError(
            f"sample rate = {sample_rate:g} Hz: keeps {samples} sample{'s' if samples > 1 else ''} of the "
            f"{t_end:g} s run, at least {MIN_SAMPLES} are needed (a rate >= {(MIN_SAMPLES - 1) / t_end:g} Hz, "
            "or a longer run)")


def store_every(sample_rate: float | None, dt: float) -> int:
    """n such that every n-th step gives ``sample_rate`` [Hz]; 1 for None."""
    if sample_rate is None:
        return 1
    step_rate = 1.0 / dt
    if not (sample_rate > 0 and np.isfinite(sample_rate)):
        raise ParameterError(f"sample rate = {sample_rate!r} Hz: must be > 0")
    if sample_rate > step_rate * (1 + 1e-9):
        raise ParameterError(f"sample rate = {sample_rate:g} Hz: must not exceed the step rate "
                             f"1/dt = {step_rate:g} Hz")
    ratio = step_rate / sample_rate
    n = round(ratio)
    if abs(ratio - n) > 1e-9 * ratio:
        raise ParameterError(f"sample rate = {sample_rate:g} Hz: the step rate 1/dt = {step_rate:g} Hz "
                             f"must be an integer multiple of it (it is {ratio:.6g} times)")
    return int(n)


def rows_from_histories(system, outputs: ResolvedOutputs, time, q, v, a, aux=None) -> dict:
    """Channel-major rows of the channels of ``outputs`` from (n_samples, n) histories of q, v,
    a; the auxiliary outputs from ``aux`` (n_samples, N_AUX), or computed along the trajectory
    by the system's kernel when not given and some are asked for."""
    rows = {key: np.ascontiguousarray(arr[:, outputs.select(key, system)].T)
            for key, arr in (("q", q), ("v", v), ("a", a))}
    aux_sel = outputs.select("aux", system)
    if aux_sel.size == 0:
        rows["aux"] = np.zeros((0, len(time)))
        return rows
    if aux is None:
        aux = system.kernel.aux_history(np.ascontiguousarray(time), np.ascontiguousarray(q),
                                        np.ascontiguousarray(v), system.force_data, system.force_index)
    rows["aux"] = np.ascontiguousarray(aux[:, aux_sel].T)
    return rows


def channel_metadata(channels) -> dict:
    """``{name: {"unit": ..., "description": ...}}`` of Channel objects (file headers, JSON)."""
    return {ch.name: {"unit": ch.unit, "description": ch.description} for ch in channels}


#: SI unit of each channel of the paper's gearbox by name prefix (the longest matching prefix
#: wins): only for results saved without a channel registry (files of earlier versions); every
#: result of this version carries its units in ``metadata["channels"]``.
UNIT_BY_PREFIX = {
    "a_r": "m/s^2", "delta_a": "m", "misalignment": "rad", "mesh_stiffness": "N/m",
    "mesh_force": "N", "mesh_phase": "-", "F_": "N", "theta": "rad", "v_theta": "rad/s",
    "v_": "m/s", "x_": "m", "y_": "m",
}


def unit_by_prefix(name: str) -> str:
    """SI unit of channel ``name`` from its name prefix (:data:`UNIT_BY_PREFIX`); ``""`` if none matches."""
    matches = [prefix for prefix in UNIT_BY_PREFIX if name.startswith(prefix)]
    return UNIT_BY_PREFIX[max(matches, key=len)] if matches else ""


_SAME_SETTING_RTOL = 1e-12  # a backend's dt_s / t_end_s that differ by rounding only are the set's


def run_parameters(params, settings, metadata: dict, requested: OutputSpec):
    """The :class:`~exudyn_gearbox.parameters.run_setup.RunSetup` a run used: the physics
    ``params``, the solver ``settings`` with the method, step and end time the backend reports
    in ``metadata`` (``solver``, ``dt_s``, ``t_end_s``: a backend may run other values than it
    was given, Exudyn's generalized-alpha for ``radau``) and ``requested`` as the ``[outputs]``
    table."""
    from dataclasses import replace

    from exudyn_gearbox.parameters.output_table import OutputSettings
    from exudyn_gearbox.parameters.run_setup import RunSetup

    solver = settings
    ran = {"dt": metadata.get("dt_s", solver.dt), "t_end": metadata.get("t_end_s", solver.t_end)}
    changed = {key: float(value) for key, value in ran.items()
               if abs(value - getattr(solver, key)) > _SAME_SETTING_RTOL * getattr(solver, key)}
    if metadata.get("solver", solver.method) != solver.method:
        changed["method"] = metadata["solver"]
    if changed:
        solver = replace(solver, **changed)
    table = OutputSettings(channels=requested.channels, sample_rate=requested.sample_rate)
    return RunSetup(params, solver, table)


def record_overrides(result, setup):
    """``result`` with ``metadata["overrides"]`` set to the overrides of the
    :class:`~exudyn_gearbox.parameters.run_setup.RunSetup` it ran (those of every part; a
    backend, given the physics and the solver settings apart, records the physics' only)."""
    result.metadata["overrides"] = dict(setup.overrides)
    return result


def make_result(system, time, rows: dict, outputs: ResolvedOutputs, metadata: dict):
    """The :class:`~exudyn_gearbox.results.SimulationResult` of a run.

    ``rows`` maps each source (``"q"``, ``"v"``, ``"a"``, ``"aux"``) to a channel-major array
    whose rows follow ``outputs.select(source, system)``. The channels of source ``"nominal"``
    (the shaft angles and speeds) are computed here from ``time``, for every backend and method
    (:func:`~exudyn_gearbox.model.kinematics.nominal_rows`).
    """
    from exudyn_gearbox.frequencies import named_frequencies
    from exudyn_gearbox.model.kinematics import nominal_rows
    from exudyn_gearbox.parameters.document import DOCUMENT_FORMAT, parameters_document
    from exudyn_gearbox.parameters.profiles import profile_metadata
    from exudyn_gearbox.results import SimulationResult, package_versions, source_commit

    rows = dict(rows, nominal=nominal_rows(system, outputs.channels, time))
    counters = {source: 0 for source in ("q", "v", "a", "aux", "nominal")}
    channels = {}
    for ch in outputs.channels:
        if ch.source == "fixed":
            continue
        block = rows[ch.source]
        channels[ch.name] = block[counters[ch.source]]
        counters[ch.source] += 1
    fixed = {ch.name: system.fixed_frame_row(ch.name, time, channels) for ch in outputs.channels
             if ch.source == "fixed"}  # from the stored rows: a planetary stage's fixed-frame signals
    channels = {ch.name: fixed[ch.name] if ch.source == "fixed" else channels[ch.name] for ch in outputs.channels
                if ch.name not in outputs.hidden}
    kept = tuple(ch for ch in outputs.channels if ch.name not in outputs.hidden)
    meta = {
        "parameter_set": system.params.name,
        "parameters": parameters_document(run_parameters(system.params, outputs.settings, metadata,
                                                         outputs.requested)),
        "parameters_format": DOCUMENT_FORMAT,
        "overrides": dict(system.params.overrides),
        "versions": package_versions(),
        "git_commit": source_commit(),
        "mesh_frequency_hz": system.mesh_frequency,
        "input_speed_hz": system.input_speed,
        "output_speed_hz": system.output_speed,
        "speed_profile": profile_metadata(getattr(system.params.operating, "speed_profile", None), "speeds"),
        "load_profile": profile_metadata(getattr(system.params.operating, "load_profile", None), "torques"),
        "bearing_frequencies_hz": system.bearing_frequencies(),
        "named_frequencies_hz": named_frequencies(system).as_dict(),  # exudyn_gearbox/frequencies.py
        "channels": channel_metadata(kept),
        "store_every": outputs.store_every,
    }
    meta.update(metadata)
    return SimulationResult(np.ascontiguousarray(time, dtype=float), channels, meta)
