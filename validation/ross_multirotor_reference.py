"""Regenerate the ROSS MultiRotor reference of the two-shaft system (flexible set, linear case).

ROSS, the Rotordynamic Open Source Software (Timbo et al. 2020, J. Open Source Softw. 5(48)
2120, doi:10.21105/joss.02120), models rotors with Timoshenko shaft elements (6 DOF per
node), disks, linear bearings and, in ``ross.MultiRotor``, two rotors coupled by a gear mesh
of constant stiffness along the inclined line of action. This script builds the comparison
case :data:`CASE` of exudyn_gearbox's ``flexible`` set in ROSS 2.3.0, runs its modal analysis
at the case's speed and writes the natural frequencies (|lambda| / 2 pi) below
:data:`F_MAX_HZ` to ``exudyn_gearbox/report/data/ross_multirotor_flexible.json``, which
``tests/cross_model/test_ross_multirotor.py`` compares with ``exudyn_gearbox.modal.modes``.

The case (what both codes model the same way):

* the flexible set's shafts (20 mm and 40 mm steel, 205 mm, gear at mid-span), one Timoshenko
  element per bearing-to-gear span in both codes;
* linear isotropic bearings (``bearings.N.model = "linear"``) between the shaft and an outer
  ring held by a housing 1e13 N/m stiff (ROSS: the bearing to ground); the inner rings' masses
  as point masses on the bearing nodes (ROSS: disks with no inertia);
* the gears as rigid disks (mass, polar and diametral inertia), the constant mesh stiffness
  (``gear.mesh_model = "constant"``) along the line of action at the 20 deg pressure angle
  (exudyn_gearbox: ``gear.mesh_geometry = "consistent"``, which is ROSS's geometry turned by
  the pressure angle about the shaft axis; with isotropic supports that changes no
  eigenvalue), torsion through the pinion's base radius in both (ROSS: pitch radius times
  cos of the pressure angle);
* the drive and load inertias I_f1, I_f2 as disks on the shaft starts (bearings 1 and 3) with
  no translational mass; the coupling stiffness k_f made 1e12 N m/rad so that only the
  shaft's own torsion acts (ROSS has no coupling element here);
* no damping anywhere (ROSS's mesh has none), and the shafts not turning (speed 0 in ROSS,
  1e-6 Hz in exudyn_gearbox, whose operating point needs a positive speed). At speed ROSS's
  drive and load disks, which carry I_f1 and I_f2 for the torsion, would also act
  gyroscopically on the shaft tilt at the shaft starts, which the motor and brake of the test
  rig do not (in ROSS at 30 Hz the pinion-tilt pair splits by 72 Hz, in exudyn_gearbox by
  30 Hz); the gyroscopic matrices are checked in ``tests/unit/test_timoshenko.py``.

Known differences, small below 3 kHz: ROSS's shaft elements also carry axial motion (the
first axial mode of these rods is above 12 kHz), ROSS's torsion element has consistent polar
inertia where exudyn_gearbox lumps the shaft's polar inertia on the drive inertia and the gear
(2.5e-5 kg m^2 of the input shaft against 2.5e-3 kg m^2 at its ends), and the resonators of
exudyn_gearbox (4.1 kHz on the rigid housing) have no counterpart: they lie above 3 kHz.

ROSS is *not* a dependency of exudyn_gearbox. Run this in a separate environment:

    python3 -m venv /work/ross-venv
    /work/ross-venv/bin/pip install "ross-rotordynamics==2.3.0" "plotly<6"
    PYTHONPATH=. /work/ross-venv/bin/python validation/ross_multirotor_reference.py          # check
    PYTHONPATH=. /work/ross-venv/bin/python validation/ross_multirotor_reference.py --write  # store

It reads the case from exudyn_gearbox's parameter sets (``exudyn_gearbox.parameters`` needs
no compiled code), so that the stored file and the package cannot describe different cases.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "exudyn_gearbox" / "report" / "data" / "ross_multirotor_flexible.json"
F_MAX_HZ = 3000.0
SPEED_HZ = 0.0  # ROSS's run_modal speed [Hz]
CASE_SPEED_HZ = 1e-6  # exudyn_gearbox's operating point needs a positive speed: effectively 0
BEARING_STIFFNESS = 1.0e8  # [N/m], a ball bearing's order of magnitude
MESH_STIFFNESS = 4.0e8  # [N/m], about the mean of the default set's potential-energy curve
HOUSING_STIFFNESS = 1.0e13  # [N/m]: the outer rings held (ROSS: bearing to ground)


def case_overrides() -> dict:
    """The override paths that turn the ``flexible`` set into the comparison case."""
    out = {
        "operating.input_speed": CASE_SPEED_HZ,
        "gear.mesh_model": "constant", "gear.constant_mesh_stiffness": MESH_STIFFNESS,
        "gear.mesh_damping_ratio": 0.0, "gear.te_amplitude": 0.0, "gear.te_mean": 0.0,
        "shafts.torsional_stiffness_input": 1e12, "shafts.torsional_stiffness_output": 1e12,
        "shafts.torsional_damping_input": 0.0, "shafts.torsional_damping_output": 0.0,
        "operating.load_torque": 0.0,
    }
    out.update(linear_bearing_overrides("1234"))
    return out


def linear_bearing_overrides(labels) -> dict:
    """The override paths that make each bearing of ``labels`` ("1234") an undamped linear
    spring of BEARING_STIFFNESS between rings, its outer ring held (HOUSING_STIFFNESS): ROSS's
    bearing to ground."""
    out = {}
    for j in labels:
        out.update({f"bearings.{j}.model": "linear", f"bearings.{j}.linear_stiffness": BEARING_STIFFNESS,
                    f"bearings.{j}.linear_damping": 0.0,
                    f"bearings.{j}.stiffness_outer_x": HOUSING_STIFFNESS,
                    f"bearings.{j}.stiffness_outer_y": HOUSING_STIFFNESS,
                    f"bearings.{j}.damping_outer_x": 0.0, f"bearings.{j}.damping_outer_y": 0.0,
                    f"bearings.{j}.damping_resonator": 0.0})
    return out


def shaft_elements(rs, segments, z, material) -> list:
    """ROSS Timoshenko elements (shear, rotary inertia, gyroscopic), one per span between the
    sorted node positions ``z`` [m], each with the section of the segment that holds its middle."""
    elements = []
    for za, zb in zip(z[:-1], z[1:]):
        start, seg = 0.0, segments[-1]
        for s in segments:
            if 0.5 * (za + zb) <= start + s.length:
                seg = s
                break
            start += s.length
        elements.append(rs.ShaftElement(L=zb - za, idl=seg.inner_diameter, odl=seg.outer_diameter,
                                        material=material, shear_effects=True, rotary_inertia=True,
                                        gyroscopic=True))
    return elements


def _rotor(rs, geometry, shafts, bearings, gear_mass, gear_ip, gear_id, teeth, pitch_diameter,
           pressure_angle, rotor_inertia, material):
    """A ROSS rotor: nodes at the bearings and the gear, one element per span."""
    z = sorted({0.0, *geometry.bearing_positions, geometry.gear_position, geometry.length})
    elements = shaft_elements(rs, geometry.segments, z, material)
    node = {round(p, 12): i for i, p in enumerate(z)}
    n_gear = node[round(geometry.gear_position, 12)]
    disks = [rs.GearElement(n=n_gear, m=gear_mass, Id=gear_id, Ip=gear_ip, n_teeth=teeth,
                            pitch_diameter=pitch_diameter, pr_angle=pressure_angle)]
    n_rotor = node[round(geometry.rotor_position, 12)]
    disks.append(rs.DiskElement(n=n_rotor, m=0.0, Id=0.0, Ip=rotor_inertia))
    brgs = []
    for zb, b in zip(geometry.bearing_positions, bearings):
        n = node[round(zb, 12)]
        disks.append(rs.DiskElement(n=n, m=b.mass_inner, Id=0.0, Ip=0.0))
        brgs.append(rs.BearingElement(n=n, kxx=b.linear_stiffness, kyy=b.linear_stiffness, cxx=0.0))
    return rs.Rotor(elements, disks, brgs), n_gear


def ross_frequencies() -> list[float]:
    """Natural frequencies [Hz] of the case in ROSS, below :data:`F_MAX_HZ`, ascending."""
    import warnings

    warnings.filterwarnings("ignore")
    import numpy as np
    import ross as rs

    from exudyn_gearbox.parameters import load_parameters, override_parameters

    p = override_parameters(load_parameters("flexible"), case_overrides())
    s, g = p.shafts, p.gear
    material = rs.Material(name="shaft_steel", rho=s.density, E=s.young_modulus, G_s=s.material_shear_modulus)
    alpha = g.pressure_angle
    d1, d2 = g.module * g.teeth_pinion, g.module * g.teeth_gear
    r1, n1 = _rotor(rs, s.input, s, p.bearings[:2], g.mass_pinion, g.inertia_pinion,
                    g.diametral_inertia_pinion, g.teeth_pinion, d1, alpha, s.inertia_input, material)
    r2, n2 = _rotor(rs, s.output, s, p.bearings[2:], g.mass_gear, g.inertia_gear,
                    g.diametral_inertia_gear, g.teeth_gear, d2, alpha, s.inertia_output, material)
    multi = rs.MultiRotor(r1, r2, coupled_nodes=(n1, n2), gear_mesh_stiffness=MESH_STIFFNESS,
                          orientation_angle=0.0, position="below")
    modal = multi.run_modal(speed=2 * math.pi * SPEED_HZ, sparse=False)
    f = np.sort(np.abs(np.asarray(modal.evalues))) / (2 * math.pi)
    f = f[(f > 1.0) & (f < F_MAX_HZ)]
    # complex pairs: each frequency twice
    return [float(x) for x in f[::2]], rs.__version__


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", action="store_true", help="store the result")
    args = parser.parse_args(argv)
    freqs, version = ross_frequencies()
    data = {
        "description": "natural frequencies |lambda|/2pi [Hz] below 3 kHz of the flexible set's linear "
                       "comparison case in ROSS MultiRotor (validation/ross_multirotor_reference.py)",
        "citation": "Timbo et al. 2020, J. Open Source Softw. 5(48) 2120, doi:10.21105/joss.02120",
        "ross_version": version, "base_set": "flexible", "overrides": case_overrides(),
        "ross_speed_hz": SPEED_HZ, "f_max_hz": F_MAX_HZ, "frequency_hz": freqs,
    }
    report_and_store(data, OUT, args.write)
    return 0


def report_and_store(data: dict, out: Path, write: bool) -> None:
    """Print the ROSS frequencies of ``data``, their largest relative difference to the file
    ``out`` stored before, and with ``write`` store ``data`` there (JSON)."""
    freqs = data["frequency_hz"]
    print("ROSS frequencies [Hz]:", ", ".join(f"{x:.2f}" for x in freqs))
    if out.exists():
        old = json.loads(out.read_text())["frequency_hz"]
        if len(old) == len(freqs):
            print("largest relative difference to the stored file:",
                  max(abs(a / b - 1) for a, b in zip(freqs, old)))
        else:
            print(f"stored file has {len(old)} frequencies, this run {len(freqs)}")
    if write:
        out.write_text(json.dumps(data, indent=1) + "\n")
        print(f"written {out}")


if __name__ == "__main__":
    sys.exit(main())
