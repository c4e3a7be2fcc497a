"""The derived physics of a planetary stage (issue 26, docs/planetary.md), computed once per
system: the mesh-stiffness tables of its sun-planet (external) and ring-planet (internal)
meshes, a cracked sun tooth's table, the Hertz constants of its ball bearings
(:func:`planetary_physics`), and the drive trim that balances the free rotation of the
linearised carrier-frame model (:func:`drive_trim`). Components and backends read these; they
never recompute them.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

__all__ = ["drive_trim", "pitch_point_phase", "planetary_physics", "ring_sun_phase"]


def pitch_point_phase(table) -> float:
    """The mesh phase [cycles, in [0, 1)] at which a tooth pair of ``table`` passes the pitch
    point at Delta a = 0: the pinion's roll there is tan(alpha'), and a pair's pinion roll is
    rho_1,start + phase theta_p (the header's start of contact and angular pitch; the same for
    an external and an internal table, whose pinion is the planet)."""
    from exudyn_gearbox.physics.mesh_table import TABLE_HEADER

    data = table.kernel_data()
    head = {name: float(data[TABLE_HEADER.offset(name)]) for name in ("pressure_angle", "rho1_start", "pitch_angle")}
    return ((np.tan(head["pressure_angle"]) - head["rho1_start"]) / head["pitch_angle"]) % 1.0


def ring_sun_phase(sun_table, ring_table, planet_teeth: int) -> float:
    """gamma_rs [cycles]: how far each planet's ring-planet mesh phase runs ahead of its own
    sun-planet mesh phase (docs/planetary.md, "Mesh phases").

    A planet's sun side and ring side are half a turn apart, and its teeth meet the sun with one
    flank (the trailing one, the sun driving) and the ring with the other: with standard teeth
    (half a circular pitch thick at the pitch circle) a flank passes the sun's pitch point
    pi -+ pi / z_p of planet rotation before the opposite flank of a tooth passes the ring's,
    that is z_p / 2 -+ 1 / 2 pitches: half a mesh cycle for even z_p, 0 for odd z_p (the sign of
    the rotation does not matter, modulo one cycle). The tables count a mesh's phase from a
    pair's start of contact, so the offset between the two is the difference of their
    pitch-point phases (:func:`pitch_point_phase`) plus that half or whole cycle."""
    parity = 0.5 if planet_teeth % 2 == 0 else 0.0
    return (pitch_point_phase(ring_table) - pitch_point_phase(sun_table) + parity) % 1.0


def planetary_physics(train, duration: float = 0.0) -> dict:
    """The derived physics of a train's (first) planetary stage, computed once per system
    (backends and component functions read it, never recompute it): ``"meshes"``, for
    ``mesh_model = "pem"``, the ``"sun"`` and ``"ring"`` pair's ``pair`` (GearParams),
    ``geometry`` (the external pair's, or the internal one's), ``table`` (the external or the
    internal mesh-stiffness table) and ``k_mean`` [N/m]; ``"hertz_constants"``: k_re
    [N/m^1.5] by bearing label of each Hertz bearing (a planet bearing's under
    ``"planet"``); ``"duration_s"``."""
    from exudyn_gearbox.model.system import SHAFT_MOTION_RANGE, bearing_hertz_constants
    from exudyn_gearbox.parameters.planetary import stage_pair
    from exudyn_gearbox.physics.bearing_defects import check_defect
    from exudyn_gearbox.physics.gear_geometry import GearPairGeometry
    from exudyn_gearbox.physics.internal_geometry import InternalPairGeometry
    from exudyn_gearbox.physics.internal_mesh_table import build_internal_mesh_table
    from exudyn_gearbox.physics.mesh_table_build import build_mesh_stiffness_table
    from exudyn_gearbox.physics.tooth_crack import check_crack

    stage = train.planetary[0]
    meshes = {}
    if stage.mesh_model == "pem":
        for kind in ("sun", "ring"):
            pair = stage_pair(train, stage, kind)
            build, geometry = ((build_mesh_stiffness_table, GearPairGeometry) if kind == "sun"
                               else (build_internal_mesh_table, InternalPairGeometry))
            options = {"tooth_model": stage.tooth_model, "tooth_torsion": stage.tooth_torsion}
            table = build(replace(pair, crack=None), SHAFT_MOTION_RANGE, **options)
            meshes[kind] = {"pair": pair, "geometry": geometry.from_params(pair), "table": table,
                            "k_mean": float(table.nominal_summary()["mean_n_per_m"]), "crack": {}}
            if pair.crack is not None:  # a cracked sun tooth: its table, read by every sun mesh
                check_crack(pair, pair.crack, stage.tooth_model, f"planetary.{stage.name}.sun_crack")
                cracked = build(pair, SHAFT_MOTION_RANGE, crack=pair.crack, **options)
                meshes[kind]["crack"] = {"crack_table": cracked.kernel_data(), "crack_teeth": float(pair.teeth_pinion),
                                         "crack_tooth": float(pair.crack.tooth)}
    hertz = {b.label: b.params for b in train.bearings if b.model == "hertz"}
    if stage.planet_bearing.model == "hertz":
        hertz["planet"] = stage.planet_bearing.params
    for label, b in hertz.items():
        if b.defect is not None:
            where = f"planetary.{stage.name}.planet_bearing" if label == "planet" else f"bearings.{label}"
            check_defect(b, b.defect, f"{where}.defect")
    k_re = dict(zip(hertz, bearing_hertz_constants(tuple(hertz.values())))) if hertz else {}
    gamma_rs = ring_sun_phase(meshes["sun"]["table"], meshes["ring"]["table"], stage.planet.teeth) if meshes else 0.0
    return {"meshes": meshes, "hertz_constants": k_re, "duration_s": float(duration), "ring_sun_phase": gamma_rs}



def drive_trim(system) -> float:
    """The torque [N m] added to the drive rotor's so that the stage's free rotation carries no
    net torque at the static equilibrium of ``system`` (docs/planetary.md, "The drive trim").

    In the carrier frame the small-displacement equations take every moment arm and line of
    action at its nominal position. A planet that lags its pin by the bearing's deflection d
    under the transmitted load then gets a tangential centrifugal force m Omega^2 d that the
    exact kinematics would turn into the radius (its moment about the centre is 0): the
    linearised model's free rotation carries about sum m Omega^2 R_c d, second order in the
    deflections (0.016 N m, 1.3e-4 of the carrier torque, in the shipped set). Unbalanced, it
    speeds the free rotation up and the carrier's deviation grows as t^2 until the small-angle
    kinematics fail (0.4 s there). The trim is the residual of the held rotation at the
    static equilibrium, carried to the drive rotor through the free rotation's mode shape
    (the null vector of the tangent stiffness there)."""
    from exudyn_gearbox.model.linearization import linearized_matrices, residual, static_equilibrium

    t, q0 = static_equilibrium(system)
    r = residual(system, t, q0)
    held = int(np.argmax(np.abs(r)))
    _, k, _ = linearized_matrices(system, q0, np.zeros_like(q0), t)
    mode = np.linalg.svd(k)[2][-1]
    drive = system.dofs.index(f"theta_{system.params.operating.input_shaft}_drive")
    return float(-r[held] * mode[held] / mode[drive])
