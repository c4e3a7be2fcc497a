"""The net mesh loads on a planetary stage's members from a run (issue 26, docs/planetary.md,
"Mesh phasing"): the sum over the planets of each mesh's force on the member, as the mesh
terms apply it (:func:`~exudyn_gearbox.model.forces.apply_mesh_force`: +F d on the term's
"pinion", the member, and -R_pin F on its rotation), in the carrier frame.

Parker (2000, J. Sound Vib. 236:561-573) and Parker & Lin (2004): with N equally spaced
planets, harmonic l of the mesh frequency is in the member's net mesh torque only where
l z / N is an integer, and in its net mesh force only where l z / N is an integer +- 1 (z the
member's teeth), for a symmetric stage at steady state. :func:`phasing_rule` says which.
"""

from __future__ import annotations

import numpy as np

__all__ = ["member_mesh_loads", "phasing_rule"]


def member_mesh_loads(system, result, member: str = "sun") -> dict[str, np.ndarray]:
    """``{"torque": T(t) [N m], "force_x": F_x(t) [N], "force_y": F_y(t) [N]}``: the net load
    of the ``member`` ("sun" or "ring") meshes of the system's stage on that member, from the
    result's ``mesh_force_<stage>_<member><n>`` channels (KeyError naming the first missing one)."""
    stage = system.params.planetary[0].name
    torque = np.zeros_like(result.time)
    fx, fy = np.zeros_like(result.time), np.zeros_like(result.time)
    for term in system.terms:
        if not term.name.startswith(f"mesh_{stage}_{member}"):
            continue
        channel = f"mesh_force{term.name[len('mesh'):]}"
        if channel not in result.channels:
            raise KeyError(f"the result has no channel {channel!r} (run with every channel, or with the mesh "
                           "forces among --channels)")
        force = np.asarray(result.channels[channel], dtype=float)
        value = dict(zip(term.layout.names, (term.data[term.layout.offset(n)] for n in term.layout.names)))
        torque -= value["base_radius_pinion"] * force
        fx += value["loa_x"] * force
        fy += value["loa_y"] * force
    return {"torque": torque, "force_x": fx, "force_y": fy}


def phasing_rule(teeth: int, planets: int, harmonic: int) -> dict[str, bool]:
    """Which net loads of a member with ``teeth`` teeth and ``planets`` equally spaced planets
    carry mesh harmonic ``harmonic`` (l >= 1): ``{"torque": l z / N integer, "force": l z / N
    an integer +- 1}`` (Parker 2000)."""
    r = (harmonic * teeth) % planets
    return {"torque": r == 0, "force": r in (1 % planets, planets - 1)}
