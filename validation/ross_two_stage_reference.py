"""Regenerate the ROSS MultiRotor reference of the two-stage train on beam shafts (linear case).

ROSS 2.3.0 (Timbo et al. 2020, J. Open Source Softw. 5(48) 2120, doi:10.21105/joss.02120)
couples two rotors by a gear mesh in ``ross.MultiRotor``; a ``MultiRotor`` is itself a rotor,
and one may be the driving rotor of another (``MultiRotor.check_speed`` follows nested ones),
so three shafts and two meshes are ``MultiRotor(MultiRotor(input, middle), output)``. This
script builds the comparison case of exudyn_gearbox's ``two_stage_beam`` train in it, runs its
modal analysis at rest and writes the natural frequencies (|lambda| / 2 pi) below
:data:`F_MAX_HZ` to ``exudyn_gearbox/report/data/ross_multirotor_two_stage.json``, which
``tests/cross_model/test_ross_two_stage.py`` compares with ``exudyn_gearbox.modal.modes``.

The case is the one of ``validation/ross_multirotor_reference.py`` (the flexible set; its
docstring lists what both codes model alike and what differently), for three shafts: linear
bearings 1e8 N/m on outer rings held 1e13 N/m stiff, constant mesh stiffness 4e8 N/m per
stage, no damping, k_f 1e12 N m/rad (the shafts' own torsion only), not turning, the drive and
load inertias as disks at the shaft starts, the inner rings as point masses.

The meshes' directions. With constant stiffness only each mesh's deflection as a linear form
of the DOFs matters: delta = c_i theta_i + c_j theta_j + d . (u_i - u_j). Turning the plane,
mirroring it, changing the sign of one shaft's rotation or of one mesh's deflection leave the
eigenvalues as they are, so what the two stages fix is the angle between the directions
v = (u coefficient) / (theta coefficient) that the two meshes give the middle shaft. In
exudyn_gearbox (docs/gear_trains.md, "Conventions"): stage 1, driven gear g2, v1 along -n1,
n1 = (sin a, cos a); stage 2, driver g3 on the clockwise middle shaft, v2 along -n2, n2 =
(cos a, sin a): 50 deg apart (90 deg - 2 a, a = 20 deg). In ROSS's mesh (Stringer 2008),
delta = d . (u_1 - u_2) + r_b1 theta_1 - r_b2 theta_2 with d = (sin(a - phi), cos(a - phi)) for
the orientation angle phi: v1 along d(phi1) (middle shaft driven), v2 along d(phi2) (middle
shaft driving), phi2 - phi1 apart. ROSS takes one flank for every mesh whatever the driver's
sense, so the train's own angles (0, 90 deg) would load stage 2's other flank in ROSS; the case
gives ROSS phi1 = 0 and phi2 = :data:`STAGE2_ORIENTATION_DEG` = -50 deg, the train's angle
between the meshes (+50 deg gives the same frequencies, the mirror image; the script checks it).

ROSS is *not* a dependency of exudyn_gearbox. Run this in a separate environment:

    python3 -m venv /work/ross-env
    /work/ross-env/bin/pip install "ross-rotordynamics==2.3.0" "plotly<6"
    PYTHONPATH=. /work/ross-env/bin/python validation/ross_two_stage_reference.py          # check
    PYTHONPATH=. /work/ross-env/bin/python validation/ross_two_stage_reference.py --write  # store
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from ross_multirotor_reference import (  # noqa: E402 - the flexible case's constants, one copy
    CASE_SPEED_HZ,
    F_MAX_HZ,
    MESH_STIFFNESS,
    SPEED_HZ,
    linear_bearing_overrides,
    report_and_store,
    shaft_elements,
)

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "exudyn_gearbox" / "report" / "data" / "ross_multirotor_two_stage.json"
BASE_SET = "two_stage_beam"
STAGE2_ORIENTATION_DEG = -50.0  # ROSS's orientation of stage 2 (module docstring); stage 1: 0


def case_overrides() -> dict:
    """The override paths that turn the ``two_stage_beam`` train into the comparison case."""
    out = {"operating.input_speed": CASE_SPEED_HZ, "operating.load_torque": 0.0,
           "shafts.input.drive_torsional_stiffness": 1e12, "shafts.input.drive_torsional_damping": 0.0,
           "shafts.output.load_torsional_stiffness": 1e12, "shafts.output.load_torsional_damping": 0.0}
    for mesh in ("stage1", "stage2"):
        out.update({f"meshes.{mesh}.mesh_model": "constant", f"meshes.{mesh}.constant_mesh_stiffness": MESH_STIFFNESS,
                    f"meshes.{mesh}.mesh_damping_ratio": 0.0, f"meshes.{mesh}.te_amplitude": 0.0,
                    f"meshes.{mesh}.te_mean": 0.0})
    out.update(linear_bearing_overrides("123456"))
    return out


def case_train():
    """The comparison case as a :class:`~exudyn_gearbox.parameters.train.GearTrain`."""
    from exudyn_gearbox.parameters import load_run
    from exudyn_gearbox.parameters.train_overrides import override_train

    return override_train(load_run(BASE_SET).params, case_overrides())


def _rotor(rs, train, shaft, material, rotor_inertia: float, rotor_z: float):
    """A ROSS rotor of one beam shaft: nodes at its segment ends, bearings and gears (the
    stations of exudyn_gearbox's shaft), one element per span; its gears as GearElements."""
    gears, bearings = train.gears_on(shaft.name), train.bearings_on(shaft.name)
    ends, z = [0.0], 0.0
    for seg in shaft.segments:
        z += seg.length
        ends.append(z)
    z = sorted({round(p, 12) for p in (*ends, *(b.position for b in bearings), *(g.position for g in gears))})
    elements = shaft_elements(rs, shaft.segments, z, material)
    node = {p: i for i, p in enumerate(z)}
    disks, elements_of = [], {}
    for g in gears:
        element = rs.GearElement(n=node[round(g.position, 12)], m=g.mass, Id=g.diametral_inertia, Ip=g.inertia,
                                 n_teeth=g.teeth, pitch_diameter=g.module * g.teeth, pr_angle=g.pressure_angle)
        disks.append(element)
        elements_of[g.name] = element
    if rotor_inertia:
        disks.append(rs.DiskElement(n=node[round(rotor_z, 12)], m=0.0, Id=0.0, Ip=rotor_inertia))
    brgs = []
    for b in bearings:
        n = node[round(b.position, 12)]
        disks.append(rs.DiskElement(n=n, m=b.params.mass_inner, Id=0.0, Ip=0.0))
        brgs.append(rs.BearingElement(n=n, kxx=b.params.linear_stiffness, kyy=b.params.linear_stiffness, cxx=0.0))
    return rs.Rotor(elements, disks, brgs), elements_of


def ross_frequencies(stage2_orientation_deg: float = STAGE2_ORIENTATION_DEG):
    """(natural frequencies [Hz] of the case in ROSS below :data:`F_MAX_HZ`, ascending; ROSS's
    version)."""
    import warnings

    warnings.filterwarnings("ignore")
    import numpy as np
    import ross as rs

    train = case_train()
    rotors, gears = {}, {}
    for s in train.shafts:
        material = rs.Material(name=f"steel_{s.name}", rho=s.density, E=s.young_modulus,
                               G_s=s.material_shear_modulus)
        inertia = s.drive_inertia if s.drive_inertia is not None else (s.load_inertia or 0.0)
        z_rotor = s.drive_position if s.drive_inertia is not None else s.load_position
        rotors[s.name], found = _rotor(rs, train, s, material, inertia, 0.0 if z_rotor is None else z_rotor)
        gears.update(found)
    stage1 = rs.MultiRotor(rotors["input"], rotors["middle"], coupled_nodes=(gears["g1"].n, gears["g2"].n),
                           gear_mesh_stiffness=MESH_STIFFNESS, orientation_angle=0.0, position="below")
    # g3 in stage1's numbering: the middle rotor's nodes follow the input rotor's (driven_nodes)
    offset = stage1.driven_nodes[0] - rotors["middle"].nodes[0]
    (g3,) = [e for e in stage1.disk_elements if "GearElement" in type(e).__name__ and e.n == gears["g3"].n + offset]
    both = rs.MultiRotor(stage1, rotors["output"], coupled_nodes=(g3.n, gears["g4"].n),
                         gear_mesh_stiffness=MESH_STIFFNESS,
                         orientation_angle=math.radians(stage2_orientation_deg), position="below")
    modal = both.run_modal(speed=2 * math.pi * SPEED_HZ, sparse=False)
    f = np.sort(np.abs(np.asarray(modal.evalues))) / (2 * math.pi)
    f = f[(f > 1.0) & (f < F_MAX_HZ)]
    return [float(x) for x in f[::2]], rs.__version__  # complex pairs: each frequency twice


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", action="store_true", help="store the result")
    args = parser.parse_args(argv)
    freqs, version = ross_frequencies()
    mirror, _ = ross_frequencies(-STAGE2_ORIENTATION_DEG)
    worst = max(abs(a / b - 1) for a, b in zip(freqs, mirror)) if len(mirror) == len(freqs) else math.inf
    print(f"the mirror image (stage 2 at {-STAGE2_ORIENTATION_DEG:g} deg): largest relative difference {worst:.2e}")
    data = {
        "description": "natural frequencies |lambda|/2pi [Hz] below 3 kHz of the two_stage_beam train's linear "
                       "comparison case in ROSS MultiRotor, three rotors coupled by two meshes "
                       "(validation/ross_two_stage_reference.py)",
        "citation": "Timbo et al. 2020, J. Open Source Softw. 5(48) 2120, doi:10.21105/joss.02120",
        "ross_version": version, "base_set": BASE_SET, "overrides": case_overrides(),
        "ross_orientation_deg": [0.0, STAGE2_ORIENTATION_DEG], "ross_speed_hz": SPEED_HZ,
        "f_max_hz": F_MAX_HZ, "frequency_hz": freqs,
        "mirror_image_max_rel_diff": worst,
    }
    report_and_store(data, OUT, args.write)
    return 0


if __name__ == "__main__":
    sys.exit(main())
