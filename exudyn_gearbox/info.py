"""Derived quantities of a parameter set (what ``exudyn-gearbox info`` prints), SI units."""

from __future__ import annotations

import math

import numpy as np

from exudyn_gearbox.errors import ParameterError
from exudyn_gearbox.model.system import build_system, input_torque
from exudyn_gearbox.parameters import GearboxParameters, overridden_paths
from exudyn_gearbox.physics.iso6336 import iso6336_stiffness


def gear_input(params: GearboxParameters) -> dict:
    """The input gear data a run uses, as loaded (SI units; the pressure angle in degrees)."""
    g, o = params.gear, params.options
    return {
        "module_m": g.module,
        "teeth_pinion": g.teeth_pinion,
        "teeth_gear": g.teeth_gear,
        "pressure_angle_deg": math.degrees(g.pressure_angle),
        "face_width_m": g.face_width,
        "bore_radius_pinion_m": g.bore_radius_pinion,
        "bore_radius_gear_m": g.bore_radius_gear,
        "tooth_model": o.tooth_model,
        "tooth_torsion": o.tooth_torsion,
    }


def derived_quantities(params: GearboxParameters, system=None, overridden=None) -> dict:
    """Input gear data, gear geometry, mesh stiffness, ISO 6336 check, bearing constants and
    frequencies; ``system`` (built from ``params`` if not given) supplies the derived ones.
    ``overridden``: the paths the parameter file changed, its solver settings' too
    (:func:`~exudyn_gearbox.parameters.overrides.overridden_paths` of its run setup; default:
    those of the physics ``params``).

    Raises :class:`~exudyn_gearbox.errors.ParameterError` for a gear pair refused by
    :func:`~exudyn_gearbox.physics.validity.check_gear_pair` (the system builder runs it before
    anything is built); ``"warnings"`` lists the system's warnings (that check's and
    :func:`~exudyn_gearbox.physics.validity.check_mesh_stiffness`'s, one line each).
    """
    system = build_system(params) if system is None else system
    warnings = list(system.warnings)
    geo = system.geometry
    f_r1 = params.operating.input_speed
    mesh = system.mesh_table.nominal_summary()
    iso = iso6336_stiffness(params.gear)
    bearings = []
    for j, (bearing, freqs) in enumerate(zip(params.bearings, system.bearing_frequencies())):
        bearings.append({
            "name": f"bearing {j + 1}",
            "designation": bearing.designation,
            "shaft_speed_hz": system.shaft_speed_of_bearing(j),
            "balls": bearing.balls,
            "ball_diameter_m": bearing.ball_diameter,
            "pitch_diameter_m": bearing.pitch_diameter,
            "clearance_m": bearing.clearance,
            "radial_clearance_m": bearing.radial_clearance,
            "hertz_constant_n_per_m1.5": system.hertz_constants[j],
            "ftf_hz": freqs["ftf"],
            "bpfo_hz": freqs["bpfo"],
            "bpfi_hz": freqs["bpfi"],
            "bsf_hz": freqs["bsf"],
        })
    return {
        "parameter_set": params.name,
        "overridden": list(overridden_paths(params) if overridden is None else overridden),
        "input_gear": gear_input(params),
        "operating": {
            "input_speed_hz": f_r1,
            "output_speed_hz": geo.output_speed(f_r1),
            "load_torque_n_m": params.operating.load_torque,
            "input_torque_n_m": input_torque(params, geo),
            "static_mesh_force_n": params.operating.load_torque / geo.base_radius_gear,
        },
        "gear": {
            "center_distance_m": geo.center_distance,
            "base_radius_pinion_m": geo.base_radius_pinion,
            "base_radius_gear_m": geo.base_radius_gear,
            "contact_ratio": geo.contact_ratio(),
            "mesh_frequency_hz": geo.mesh_frequency(f_r1),
            "base_pitch_m": geo.base_pitch,
        },
        "mesh_stiffness": {
            **mesh,
            "mesh_damping_n_s_per_m": system.mesh_damping,
            "nominal_jump_phases": [float(p) for p in system.mesh_table.nominal_jump_phases],
        },
        "iso6336": iso,
        "tooth_contact": _tooth_contact(params),
        "bearings": bearings,
        "shafts": _shafts(params, system),
        "warnings": warnings,
    }


def _shafts(params: GearboxParameters, system) -> dict:
    """Shaft model, mesh geometry, DOF count and, for beam shafts, each shaft's nodes and torsion."""
    out = {"model": params.options.shaft_model, "mesh_geometry": params.options.mesh_geometry,
           "dofs": system.n_dof}
    for c in system.components:
        if c.info.get("model") == "beam":
            out[c.name] = {"node_positions_m": list(c.info["node_positions"]),
                           "shaft_torsional_stiffness_n_m_per_rad": c.info["shaft_torsional_stiffness"],
                           "torsional_stiffness_with_coupling_n_m_per_rad": c.info["torsional_stiffness_series"]}
    return out


def _tooth_contact(params: GearboxParameters) -> dict:
    """Separation, backlash and the resolved gear errors (``docs/model.md``, sections 8, 9)."""
    from exudyn_gearbox.physics.gear_errors import resolve_gear_errors

    g = params.gear
    err = resolve_gear_errors(g)
    return {
        "teeth_separate": bool(params.options.contact_loss or g.backlash is not None),
        "backlash_m": g.backlash,
        "runout_pinion_m": 2.0 * err.eccentricity_pinion,
        "runout_gear_m": 2.0 * err.eccentricity_gear,
        "runout_phase_pinion_deg": math.degrees(err.phase_pinion),
        "runout_phase_gear_deg": math.degrees(err.phase_gear),
        "max_abs_single_pitch_deviation_pinion_m": float(np.max(np.abs(err.pitch_pinion), initial=0.0)),
        "max_abs_single_pitch_deviation_gear_m": float(np.max(np.abs(err.pitch_gear), initial=0.0)),
        "sources": err.source,
    }


ZONE_NAMES = {1: "single", 2: "double", 3: "triple"}
"""Name of the contact zone by the number of tooth pairs in contact."""

MAX_MESH_SAMPLES = 1_000_000
"""Most samples of one mesh period in the mesh-stiffness CSV [-] (about 50 MB)."""
CSV_ROW_BYTES = 50
"""Approximate length of one CSV row of :func:`mesh_stiffness_csv` [bytes]."""


def mesh_stiffness_curve(table, teeth_pinion: int, samples: int = 1000) -> dict:
    """The nominal mesh-stiffness curve (Delta a = 0, theta = 0) over one mesh period.

    Parameters
    ----------
    table : MeshStiffnessTable
        The system's table (``system.mesh_table``).
    teeth_pinion : int
        z1; one mesh period is a pinion rotation of 2 pi / z1.
    samples : int
        Uniform samples of the period, phase = i / samples.

    Returns
    -------
    dict
        ``mesh_phase`` [-], ``pinion_angle`` [rad] (rotation from phase 0, 2 pi phase / z1),
        ``k`` [N/m], ``pairs`` (tooth pairs in contact) [-].

    Raises :class:`~exudyn_gearbox.errors.ParameterError` for ``samples`` outside
    [2, :data:`MAX_MESH_SAMPLES`].
    """
    if not 2 <= samples <= MAX_MESH_SAMPLES:
        raise ParameterError(f"mesh-stiffness samples = {samples} (--mesh-samples): must be in "
                             f"[2, {MAX_MESH_SAMPLES:.0e}] (the CSV takes about {CSV_ROW_BYTES} bytes a "
                             "sample; 1000 resolve the curve's steps "
                             "to 0.1 % of the mesh period)")
    phase = np.arange(samples) / samples
    return {
        "mesh_phase": phase,
        "pinion_angle": 2.0 * np.pi * phase / teeth_pinion,
        "k": table.stiffness(phase),
        "pairs": table.contact_pairs(phase),
    }


def mesh_stiffness_csv(curve: dict, parameter_set: str) -> str:
    """The curve of :func:`mesh_stiffness_curve` as CSV text: a comment line, a header line
    with the units, one row per sample (the zone named after the number of pairs)."""
    return meshes_stiffness_csv({None: curve}, parameter_set)


def meshes_stiffness_csv(curves: dict, parameter_set: str) -> str:
    """The curves of several meshes (mesh name -> :func:`mesh_stiffness_curve` of its table and
    its driver's teeth) as one CSV text: with one curve :func:`mesh_stiffness_csv`'s format;
    with several a first column ``mesh`` and the driver's angle as ``driver_angle`` (each
    mesh's period is its driver's rotation by 2 pi / z_driver), mesh after mesh."""
    several = len(curves) > 1
    lines = [
        f"# exudyn_gearbox nominal mesh stiffness (Delta a = 0, theta = 0), parameter set {parameter_set}",
        ("mesh,mesh_phase [-],driver_angle [rad]" if several else "mesh_phase [-],pinion_angle [rad]")
        + ",k [N/m],pairs_in_contact [-],zone",
    ]
    for name, curve in curves.items():
        head = f"{name}," if several else ""
        for p, a, k, n in zip(curve["mesh_phase"], curve["pinion_angle"], curve["k"], curve["pairs"]):
            lines.append(f"{head}{p:.9g},{a:.9e},{k:.9e},{int(n)},{ZONE_NAMES.get(int(n), str(int(n)))}")
    return "\n".join(lines) + "\n"


def system_mesh_stiffness_csv(system, samples: int = 1000) -> str:
    """The ``info --mesh-stiffness`` CSV of ``system``: its mesh's nominal curve
    (:func:`mesh_stiffness_csv`), or a gear train's meshes' (:func:`meshes_stiffness_csv`; a
    train of one mesh writes today's format)."""
    params = system.params
    meshes = getattr(system, "meshes", None)
    if meshes is None:
        return mesh_stiffness_csv(mesh_stiffness_curve(system.mesh_table, params.gear.teeth_pinion, samples),
                                  params.name)
    if getattr(params, "planetary", ()):  # a planetary stage: its sun-planet and ring-planet meshes
        curves = {kind: mesh_stiffness_curve(m["table"], m["pair"].teeth_pinion, samples) for kind, m in meshes.items()}
        if not curves:
            from exudyn_gearbox.errors import ParameterError

            raise ParameterError("--mesh-stiffness: the stage's meshes have constant stiffness (mesh_model = "
                                 "'constant'): no curve to write")
        return meshes_stiffness_csv(curves, params.name)
    curves = {m.name: mesh_stiffness_curve(meshes[m.name]["table"], params.pair(m.name).teeth_pinion, samples)
              for m in params.meshes}
    return meshes_stiffness_csv(curves, params.name)
