"""Workers of the flexible-shafts case: modes, statics and time runs, reduced in the worker.

* :func:`run_linear`: the modes of the shipped ``default`` (rigid) and ``flexible`` (beam) sets
  and of the report's set, the static centre-distance error from the gear centres and from the
  inner rings, the Campbell data of the flexible set, and the ROSS 2.3.0 MultiRotor comparison
  of the stored linear case (``validation/ross_multirotor_reference.py``).
* :func:`run_rigid_vs_beam`: four variants (``default``: rigid shafts; ``flexible``: beam
  shafts; each with ``gear.mesh_geometry`` "paper" and "consistent"), coupled and decoupled
  (``coupling = "none"``), on the numpy backend; ``validation/shafts_rigid_vs_beam.py`` runs it
  alone. :func:`run_own` does the same for the report's set when it is not the paper's case.

Each time run is reduced after the start-up transient
(:func:`exudyn_gearbox.signal.default_transient`) to the RMS and mean of Delta a and theta, the
mean and RMS of the mesh stiffness, the amplitudes of a_r1 at f_m and 2 f_m, and the spectrum of
a_r1 up to :data:`SPECTRUM_MAX_HZ` (coupled runs). :func:`quasi_static_stiffness_change` is the
prediction the case checks the coupled runs against: the relative change of the mesh
stiffness, averaged over a mesh period, when the pair sits at the static equilibrium's Delta a
and theta instead of at 0 (``docs/shafts.md``, section 7).
"""

from __future__ import annotations

import json
import time as _time
from importlib import resources

import numpy as np

VARIANTS = (("rigid, paper geometry", "default", "paper"), ("rigid, consistent", "default", "consistent"),
            ("beam, paper geometry", "flexible", "paper"), ("beam, consistent", "flexible", "consistent"))
"""(label, parameter set, ``gear.mesh_geometry``) of the four variants."""
CHANNELS = ("a_r1", "delta_a", "misalignment", "mesh_stiffness")
SPECTRUM_MAX_HZ = 5000.0
"""Upper end of the a_r1 spectra kept for the case's figure [Hz]."""
PHASE_SAMPLES = 4096
"""Points per mesh period for the period mean of the mesh stiffness (the table's cubic
interpolation makes the mean converge fast; 4096 points resolve the contact-ratio jumps to
2.4e-4 of a period)."""
CAMPBELL_SPEEDS_HZ = (10.0, 30.0, 50.0, 70.0)
"""Input speeds of the flexible set's Campbell diagram [Hz]."""


def variant_run(base: str, geometry: str):
    """The run setup of the shipped set ``base`` with ``gear.mesh_geometry = geometry``."""
    from exudyn_gearbox.parameters import load_run, override_run

    return override_run(load_run(base), {"gear.mesh_geometry": geometry})


def variant_parameters(base: str, geometry: str):
    """The physics of :func:`variant_run`."""
    return variant_run(base, geometry).params


def _rms(x: np.ndarray) -> float:
    return float(np.sqrt(np.mean((x - x.mean()) ** 2)))


def run_variant(setup, coupling: str, t_end: float, dt: float, keep_spectrum: bool = False) -> dict:
    """One run of the run setup ``setup``, reduced: RMS/mean of Delta a [um] and theta [urad], mesh stiffness
    [N/m], a_r1 [m/s^2] (RMS and at f_m, 2 f_m); the a_r1 spectrum with ``keep_spectrum``."""
    from exudyn_gearbox.outputs import OutputSpec
    from exudyn_gearbox.signal import default_transient
    from exudyn_gearbox.simulation import simulate, with_overrides

    r = simulate(with_overrides(setup, t_end=t_end, dt=dt, coupling=coupling), outputs=OutputSpec(CHANNELS))
    keep = r.time >= default_transient(t_end)
    f_m = float(r.metadata["mesh_frequency_hz"])
    spec = r.spectrum("a_r1")
    k = r["mesh_stiffness"][keep]
    out = {"rms_delta_a_um": _rms(r["delta_a"][keep]) * 1e6,
           "mean_delta_a_um": float(r["delta_a"][keep].mean() * 1e6),
           "rms_theta_urad": _rms(r["misalignment"][keep]) * 1e6,
           "mean_theta_urad": float(r["misalignment"][keep].mean() * 1e6),
           "mean_k_n_per_m": float(k.mean()), "rms_k_n_per_m": _rms(k),
           "rms_a_r1": _rms(r["a_r1"][keep]), "mesh_frequency_hz": f_m,
           "a_r1_at_fm": spec.amplitude_at(f_m), "a_r1_at_2fm": spec.amplitude_at(2 * f_m)}
    if keep_spectrum:
        n = int(np.searchsorted(spec.frequency, SPECTRUM_MAX_HZ)) + 1
        out["spectrum_hz"] = spec.frequency[:n].copy()
        out["spectrum_a_r1"] = spec.amplitude[:n].copy()
    return out


def quasi_static_stiffness_change(params) -> dict:
    """Relative change of the period-mean mesh stiffness at the static Delta a and theta [-].

    k_bar(Delta a, theta) / k_bar(0, 0) - 1, with k_bar the mean of the system's mesh-stiffness
    table over one mesh period and (Delta a, theta) from the static equilibrium of the coupled
    model at the set's load (:func:`exudyn_gearbox.model.linearization.static_equilibrium`). It is
    what the coupled run's mean stiffness should differ from the decoupled run's by when the
    dynamic Delta a stays near its static value.
    """
    from exudyn_gearbox.model.equations import auxiliary_outputs
    from exudyn_gearbox.model.linearization import static_equilibrium
    from exudyn_gearbox.model.system import build_system
    from exudyn_gearbox.parameters import override_parameters

    system = build_system(override_parameters(params, {"solver.coupling": "full"}))
    t, q = static_equilibrium(system)
    aux = auxiliary_outputs(system, t, q, 0 * q)
    phase = (np.arange(PHASE_SAMPLES) + 0.5) / PHASE_SAMPLES
    table = system.mesh_table
    k_static = float(np.mean(table.stiffness(phase, aux["delta_a"], aux["misalignment"])))
    k_zero = float(np.mean(table.stiffness(phase, 0.0, 0.0)))
    return {"static_delta_a_um": aux["delta_a"] * 1e6, "static_theta_urad": aux["misalignment"] * 1e6,
            "predicted_rel_change": k_static / k_zero - 1.0}


def coupled_against_decoupled(setup, t_end: float, dt: float) -> dict:
    """The coupled run (with its spectrum), the decoupled one, their mean-stiffness difference
    and its quasi-static prediction, for one run setup."""
    c = run_variant(setup, "full", t_end, dt, keep_spectrum=True)
    d = run_variant(setup, "none", t_end, dt)
    c["coupled_minus_decoupled_mean_k_rel"] = c["mean_k_n_per_m"] / d["mean_k_n_per_m"] - 1.0
    c["decoupled"] = d
    c.update(quasi_static_stiffness_change(setup.params))
    return c


def run_rigid_vs_beam(t_end: float, dt: float) -> dict:
    """All :data:`VARIANTS`, coupled and decoupled, with the quasi-static prediction."""
    start = _time.perf_counter()
    out = {"variants": {label: coupled_against_decoupled(variant_run(base, geometry), t_end, dt)
                        for label, base, geometry in VARIANTS}}
    out["wall_time_s"] = _time.perf_counter() - start
    return out


def run_own(setup, t_end: float, dt: float) -> dict:
    """:func:`coupled_against_decoupled` for the report's own set (its run setup)."""
    start = _time.perf_counter()
    out = {"run": coupled_against_decoupled(setup, t_end, dt)}
    out["wall_time_s"] = _time.perf_counter() - start
    return out


def static_delta_a(params) -> dict:
    """Static Delta a [um] from the gear centres and from the inner-ring means, and theta [urad]."""
    from exudyn_gearbox.model.equations import auxiliary_outputs
    from exudyn_gearbox.model.linearization import static_equilibrium
    from exudyn_gearbox.model.system import build_system
    from exudyn_gearbox.physics.gear_geometry import centres_angle
    from exudyn_gearbox.physics.coupling import gear_centre_distance_error

    s = build_system(params)
    t, q = static_equilibrium(s)
    x = dict(zip(s.dof_names, q))
    rings = gear_centre_distance_error(
        0.5 * (x["x_s1"] + x["x_s2"]), 0.5 * (x["y_s1"] + x["y_s2"]), 0.5 * (x["x_s3"] + x["x_s4"]),
        0.5 * (x["y_s3"] + x["y_s4"]), s.geometry.center_distance, centres_angle(params, s.geometry))
    aux = auxiliary_outputs(s, t, q, 0 * q)
    return {"delta_a_um": aux["delta_a"] * 1e6, "delta_a_rings_um": float(rings) * 1e6,
            "misalignment_urad": aux["misalignment"] * 1e6}


def ross_comparison() -> dict:
    """This model's modes of the stored ROSS case against ROSS's (frequencies [Hz])."""
    from exudyn_gearbox import modal
    from exudyn_gearbox.model.system import build_system
    from exudyn_gearbox.parameters import load_parameters, override_parameters

    ref = json.loads(resources.files("exudyn_gearbox.report").joinpath(
        "data/ross_multirotor_flexible.json").read_text())
    params = override_parameters(load_parameters(ref["base_set"]), ref["overrides"])
    ours = [m.frequency_hz for m in modal.modes(build_system(params)).modes if m.frequency_hz < ref["f_max_hz"]]
    ross = ref["frequency_hz"]
    rel = [a / b - 1 for a, b in zip(ours, ross)] if len(ours) == len(ross) else []
    return {"ross_hz": ross, "model_hz": ours, "rel_diff": rel, "ross_version": ref["ross_version"],
            "max_abs_rel_diff": max(abs(r) for r in rel) if rel else float("nan")}


def run_linear(params) -> dict:
    """Modes (shipped sets and ``params``: tuples of :class:`~exudyn_gearbox.modal.Mode`), statics,
    the flexible set's Campbell data (:class:`~exudyn_gearbox.modal.CampbellResult`), ROSS."""
    from exudyn_gearbox import modal
    from exudyn_gearbox.model.system import build_system
    from exudyn_gearbox.parameters import load_parameters

    start = _time.perf_counter()
    modes = {name: modal.modes(build_system(load_parameters(name))).modes for name in ("default", "flexible")}
    modes["own"] = modal.modes(build_system(params)).modes
    static = {f"{name}:{g}": static_delta_a(variant_parameters(name, g))
              for name in ("default", "flexible") for g in ("paper", "consistent")}
    static["own"] = static_delta_a(params)
    return {"modes": modes, "static": static, "ross": ross_comparison(),
            "campbell": modal.campbell(load_parameters("flexible"), CAMPBELL_SPEEDS_HZ),
            "wall_time_s": _time.perf_counter() - start}
