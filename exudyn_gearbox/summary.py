"""The summary of a simulation: what ``simulate`` prints and what ``simulate --json`` holds.

:func:`simulation_summary` reduces a :class:`~exudyn_gearbox.results.SimulationResult` to RMS
values, means, the largest spectral lines of ``a_r1`` with their units, the tooth-contact
statistics and warnings, and the process's times (:func:`process_timing`); :func:`peak_line`
and :func:`mesh_unresolved_line` are its lines for people.
"""

from __future__ import annotations

SUMMARY_RMS = ("a_r1", "delta_a", "misalignment")
SUMMARY_MEAN = ("delta_a", "misalignment", "mesh_stiffness", "mesh_force")



def simulation_summary(result, transient: float | None = None, n_peaks: int = 10, timing: dict | None = None) -> dict:
    """The summary dict of ``simulate --json``; ``units`` gives the unit of every channel in
    ``rms`` and ``mean``, each peak carries its amplitude's ``unit``. ``timing`` (keys
    ``wall_time_s``, ``compile_time_s``, ``loop_time_s`` [s]) replaces the run's own times,
    e.g. by the whole process's (:func:`process_timing`)."""
    from exudyn_gearbox.signal import default_transient

    from exudyn_gearbox.contact import contact_statistics, contact_warnings

    meta = result.metadata
    t_start = default_transient(float(result.time[-1])) if transient is None else transient
    spec = result.spectrum("a_r1", t_start=t_start)
    contact = contact_statistics(result, t_start)
    unresolved = mesh_unresolved_line(spec.resolution, meta.get("mesh_frequency_hz"))
    return {
        "parameter_set": meta.get("parameter_set"),
        "backend": meta.get("backend"),
        "solver": meta.get("solver"),
        "coupling": meta.get("coupling"),
        "input_speed_hz": meta.get("input_speed_hz"),
        "mesh_frequency_hz": meta.get("mesh_frequency_hz"),
        "t_end_s": meta.get("t_end_s"),
        "dt_s": meta.get("dt_s"),
        "steps": meta.get("steps"),
        **{key: meta.get(key) for key in TIMING_KEYS},
        **(timing or {}),
        "transient_s": t_start,
        "rms": {name: result.rms(name, t_start) for name in SUMMARY_RMS},
        "mean": {name: float(result.after(t_start)[name].mean()) for name in SUMMARY_MEAN},
        "units": {name: result.unit(name) for name in dict.fromkeys(SUMMARY_RMS + SUMMARY_MEAN)},
        "frequency_resolution_hz": spec.resolution,
        "peaks": [] if unresolved else spec.peaks(n_peaks),
        "peaks_note": unresolved,
        "bearing_frequencies_hz": meta.get("bearing_frequencies_hz"),
        **contact,
        "warnings": contact_warnings(contact),
        "note": meta.get("note"),
    }


TIMING_KEYS = ("wall_time_s", "compile_time_s", "loop_time_s")


def process_timing(loop_s: float) -> dict:
    """The process's own times [s]: wall time since it started, time in numba's compiler
    (compiling or loading compiled code, every run of the process included) and ``loop_s``,
    the time its integration loops took (probe runs included)."""
    from exudyn_gearbox._compiled import compile_seconds
    from exudyn_gearbox.runtime import process_seconds

    return {"wall_time_s": process_seconds(), "compile_time_s": compile_seconds(), "loop_time_s": float(loop_s)}


def peak_line(peak: dict, resolution_hz: float, input_speed_hz: float, mesh_frequency_hz: float) -> str:
    """One spectral peak, each number rounded to what the frequency resolution supports.

    The line lies within half a bin (``resolution_hz`` / 2) of the peak bin, so the frequency
    is printed +- that, and the order (F / f_r1) and the multiple of f_m to the digit their
    share of it supports.
    """
    from exudyn_gearbox.signal import round_to_uncertainty

    half = 0.5 * resolution_hz
    f = peak["freq_hz"]
    freq = round_to_uncertainty(f, half)
    order = round_to_uncertainty(f / input_speed_hz, half / input_speed_hz)
    multiple = round_to_uncertainty(f / mesh_frequency_hz, half / mesh_frequency_hz)
    return (f"  {freq:>7} Hz +- {half:.2g} Hz  (order {order}, {multiple} f_m)  "
            f"{peak['amplitude']:.4g} {peak['unit']}")


def mesh_unresolved_line(resolution_hz: float, mesh_frequency_hz: float | None) -> str | None:
    """The line printed instead of the spectral peaks when the spectrum's ``resolution_hz`` [Hz]
    is too coarse to tell f_m [Hz] from 0 Hz and 2 f_m (fewer than
    :data:`~exudyn_gearbox.signal.LINE_SEPARATION_BINS` bins apart), with the signal length
    that resolves it; None when it is resolved (or f_m is not known)."""
    from exudyn_gearbox.signal import LINE_SEPARATION_BINS

    if not mesh_frequency_hz or LINE_SEPARATION_BINS * resolution_hz <= mesh_frequency_hz:
        return None
    return (f"spectral peaks of a_r1: none listed: the run is too short to resolve f_m = {mesh_frequency_hz:.5g} Hz "
            f"(frequency resolution {resolution_hz:.3g} Hz, more than f_m / {LINE_SEPARATION_BINS:g}); that needs "
            f">= {LINE_SEPARATION_BINS / mesh_frequency_hz:.3g} s of signal after the transient: a longer --t-end")
