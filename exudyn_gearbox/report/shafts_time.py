"""Time runs of rigid against beam shafts, and of the paper's against the consistent mesh geometry.

One report job (:func:`run_rigid_vs_beam`) and the script ``validation/shafts_rigid_vs_beam.py``
share these functions. Four variants (the ``default`` set: rigid shafts; ``flexible``: beam
shafts; each with ``gear.mesh_geometry`` "paper" and "consistent") run the paper's case, coupled
and decoupled (``coupling = "none"``), on the numpy backend; each run is reduced in the worker
after the start-up transient (:func:`exudyn_gearbox.signal.default_transient`) to the RMS and
mean of Delta a and theta, the mean and RMS of the mesh stiffness, the amplitudes of a_r1 at
f_m and 2 f_m, and the spectrum of a_r1 up to :data:`SPECTRUM_MAX_HZ` (coupled runs only).

:func:`quasi_static_stiffness_change` is the prediction the report checks the coupled runs
against: the relative change of the mesh stiffness, averaged over a mesh period, when the
pair sits at the static equilibrium's Delta a and theta instead of at 0 (``docs/shafts.md``,
section 7).
"""

from __future__ import annotations

import numpy as np

VARIANTS = (("rigid, paper geometry", "default", "paper"), ("rigid, consistent", "default", "consistent"),
            ("beam, paper geometry", "flexible", "paper"), ("beam, consistent", "flexible", "consistent"))
"""(label, parameter set, ``gear.mesh_geometry``) of the four variants."""
CHANNELS = ("a_r1", "delta_a", "misalignment", "mesh_stiffness")
SPECTRUM_MAX_HZ = 5000.0
"""Upper end of the a_r1 spectra kept for the report's figure [Hz]."""
PHASE_SAMPLES = 4096
"""Points per mesh period for the period mean of the mesh stiffness (the table's cubic
interpolation makes the mean converge fast; 4096 points resolve the contact-ratio jumps to
2.4e-4 of a period)."""


def variant_parameters(base: str, geometry: str, coupling: str, t_end: float, dt: float):
    """The parameter set of one run: ``base`` with the mesh geometry, coupling, length and step."""
    from exudyn_gearbox.parameters import load_parameters, override_parameters
    from exudyn_gearbox.simulation import with_overrides

    params = override_parameters(load_parameters(base), {"gear.mesh_geometry": geometry})
    return with_overrides(params, t_end=t_end, dt=dt, coupling=coupling)


def _rms(x: np.ndarray) -> float:
    return float(np.sqrt(np.mean((x - x.mean()) ** 2)))


def run_variant(base: str, geometry: str, coupling: str, t_end: float, dt: float,
                keep_spectrum: bool = False) -> dict:
    """One run, reduced: RMS/mean of Delta a [um] and theta [urad], mesh stiffness [N/m], a_r1 [m/s^2]."""
    from exudyn_gearbox.outputs import OutputSpec
    from exudyn_gearbox.signal import default_transient
    from exudyn_gearbox.simulation import simulate

    params = variant_parameters(base, geometry, coupling, t_end, dt)
    r = simulate(params, outputs=OutputSpec(CHANNELS))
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


def quasi_static_stiffness_change(base: str, geometry: str) -> dict:
    """Relative change of the period-mean mesh stiffness at the static Delta a and theta [-].

    k_bar(Delta a, theta) / k_bar(0, 0) - 1, with k_bar the mean of the system's mesh-stiffness
    table over one mesh period and (Delta a, theta) from the static equilibrium at the set's
    load (:func:`exudyn_gearbox.model.linearization.static_equilibrium`). It is what the coupled
    run's mean stiffness should differ from the decoupled run's by when the dynamic Delta a
    stays near its static value.
    """
    from exudyn_gearbox.model.equations import auxiliary_outputs
    from exudyn_gearbox.model.linearization import static_equilibrium
    from exudyn_gearbox.model.system import build_system

    system = build_system(variant_parameters(base, geometry, "full", 1.0, 1e-5))
    t, q = static_equilibrium(system)
    aux = auxiliary_outputs(system, t, q, 0 * q)
    phase = (np.arange(PHASE_SAMPLES) + 0.5) / PHASE_SAMPLES
    table = system.mesh_table
    k_static = float(np.mean(table.stiffness(phase, aux["delta_a"], aux["misalignment"])))
    k_zero = float(np.mean(table.stiffness(phase, 0.0, 0.0)))
    return {"static_delta_a_um": aux["delta_a"] * 1e6, "static_theta_urad": aux["misalignment"] * 1e6,
            "predicted_rel_change": k_static / k_zero - 1.0}


def run_rigid_vs_beam(t_end: float, dt: float) -> dict:
    """All variants, coupled and decoupled, with the quasi-static prediction (the report job)."""
    out = {}
    for label, base, geometry in VARIANTS:
        c = run_variant(base, geometry, "full", t_end, dt, keep_spectrum=True)
        d = run_variant(base, geometry, "none", t_end, dt)
        c["coupled_minus_decoupled_mean_k_rel"] = c["mean_k_n_per_m"] / d["mean_k_n_per_m"] - 1.0
        c["decoupled"] = d
        c.update(quasi_static_stiffness_change(base, geometry))
        out[label] = c
    return out
