"""What ``exudyn-gearbox info`` prints for a train of planetary stages (issue 26), SI.

The planetary counterpart of :mod:`exudyn_gearbox.train_info`: the members (signed speeds,
mean torques), the stage (planets, their angles, the planet-centre radius, mesh and
planet-pass frequencies, each planet's mesh phases, the drive trim), the two meshes (contact
ratio, mean stiffness, the mean tooth force of the torque balance, damping) and the bearings
(each one's race speed and lines), from the
:class:`~exudyn_gearbox.model.planetary.PlanetarySystem`.
"""

from __future__ import annotations

import math

from exudyn_gearbox.info_text import channel_entries, channel_lines, extra_lines

__all__ = ["planetary_info_data", "planetary_info_lines"]


def planetary_info_data(setup, system, channels: bool = False) -> dict:
    """The ``info`` data of the planetary train of ``setup`` and its system (JSON-serialisable;
    keys with units); with ``channels`` the channel registry."""
    from exudyn_gearbox.frequencies import planetary_bearing_lines, planetary_frequencies
    from exudyn_gearbox.parameters.planetary import stage_gear
    from exudyn_gearbox.parameters.planetary_kinematics import stage_geometry, stage_speeds, stage_torques

    train = setup.params
    stage = train.planetary[0]
    geo = stage_geometry(train, stage)
    speeds = stage_speeds(train, stage)
    torques = stage_torques(train)
    role = stage.roles
    registry = {e.name: e.hz for e in planetary_frequencies(train).entries}
    t_sun = abs(torques[stage.sun])
    meshes = []
    for kind in ("sun", "ring"):
        entry = {"mesh": kind, "mean_mesh_force_n": t_sun / (stage.planets * geo.sun_base_radius)}
        phys = (system.meshes or {}).get(kind)
        if phys is not None:
            entry.update(contact_ratio=phys["geometry"].contact_ratio(), mean_mesh_stiffness=phys["k_mean"])
        else:
            entry.update(mean_mesh_stiffness=stage.constant_mesh_stiffness)
        meshes.append(entry)
    bearings = [{"name": f"bearing {label}", **{f"{k}_hz": v for k, v in lines.items()}}
                for label, lines in planetary_bearing_lines(train)]
    op = train.operating
    return {
        "parameter_set": train.name,
        "overridden": list(setup.overrides),
        "operating": {"input_shaft": op.input_shaft, "load_shaft": op.load_shaft, "input_speed_hz": op.input_speed,
                      "load_torque_n_m": op.load_torque},
        "members": [{"name": s, "role": role[s], "speed_hz": speeds[role[s]], "mean_torque_n_m": abs(torques[s]),
                     "torque_is": {op.input_shaft: "input", op.load_shaft: "load"}.get(s, "reaction (held)")}
                    for s in (stage.sun, stage.ring, stage.carrier)],
        "stage": {"name": stage.name, "planets": stage.planets,
                  "angles_deg": [math.degrees(a) for a in stage.angles],
                  "teeth": {"sun": stage_gear(train, stage, "sun").teeth, "planet": stage.planet.teeth,
                            "ring": stage_gear(train, stage, "ring").teeth},
                  "centre_radius_m": geo.centre_radius, "mesh_model": stage.mesh_model,
                  "planet_speed_hz": speeds["planet"], "mesh_frequency_hz": system.mesh_frequency,
                  "planet_pass_hz": registry.get(f"f_pp({stage.name})"),
                  "mesh_phases": {k: list(v) for k, v in system.mesh_phases.items()},
                  "ring_sun_phase": system.stage_info["ring_sun_phase"],
                  "drive_trim_n_m": system.drive_trim},
        "meshes": meshes,
        "bearings": bearings,
        "dofs": system.n_dof,
        "warnings": list(system.warnings),
        **({"channels": channel_entries(system)} if channels else {}),
    }


def planetary_info_lines(data: dict) -> list[str]:
    """The readable form of :func:`planetary_info_data`."""
    op, st = data["operating"], data["stage"]
    over = ", ".join(data["overridden"]) or "no overrides"
    lines = [f"planetary train: {data['parameter_set']} ({over}); {data['dofs']} DOFs",
             f"operating: input shaft {op['input_shaft']!r} at {op['input_speed_hz']:.4g} Hz, load shaft "
             f"{op['load_shaft']!r} with {op['load_torque_n_m']:.4g} N m"]
    for m in data["members"]:
        lines.append(f"  {m['role']} {m['name']!r}: {m['speed_hz']:+.4g} Hz (counterclockwise > 0), "
                     f"{m['torque_is']} torque {m['mean_torque_n_m']:.4g} N m")
    teeth = st["teeth"]
    lines.append(f"  stage {st['name']}: {st['planets']} planets at {', '.join(f'{a:.4g}' for a in st['angles_deg'])} "
                 f"deg, teeth sun {teeth['sun']} / planet {teeth['planet']} / ring {teeth['ring']}, planet centres at "
                 f"{st['centre_radius_m'] * 1e3:.4g} mm, planets at {st['planet_speed_hz']:+.4g} Hz")
    pp = "" if st["planet_pass_hz"] is None else f", planet pass {st['planet_pass_hz']:.5g} Hz"
    lines.append(f"  mesh frequency {st['mesh_frequency_hz']:.5g} Hz{pp}; mesh phases of the planets [cycles]: sun "
                 f"{', '.join(f'{p:.4g}' for p in st['mesh_phases']['sun'])}, ring "
                 f"{', '.join(f'{p:.4g}' for p in st['mesh_phases']['ring'])}; each ring mesh "
                 f"{st['ring_sun_phase']:.4g} cycles ahead of its sun mesh; drive trim {st['drive_trim_n_m']:.3g} N m")
    for m in data["meshes"]:
        ratio = f"contact ratio {m['contact_ratio']:.4f}, " if "contact_ratio" in m else ""
        lines.append(f"  {m['mesh']}-planet meshes ({st['mesh_model']}): {ratio}mean stiffness "
                     f"{m['mean_mesh_stiffness']:.4g} N/m, mean force {m['mean_mesh_force_n']:.4g} N")
    for b in data["bearings"]:
        lines.append(f"  {b['name']}: FTF {b['ftf_hz']:.4g} Hz, BPFO {b['bpfo_hz']:.4g} Hz, "
                     f"BPFI {b['bpfi_hz']:.4g} Hz, BSF {b['bsf_hz']:.4g} Hz")
    return lines + extra_lines(data) + channel_lines(data)
