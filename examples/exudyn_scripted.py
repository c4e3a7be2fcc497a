"""Extend the gearbox in Exudyn: a vibration absorber on the housing at bearing 1.

The model is built into an Exudyn ``MainSystem`` with :func:`build_gearbox`; from there on it is
an ordinary Exudyn model. This script adds a small mass on a spring-damper to the outer ring of
bearing 1 in y (a tuned absorber at the resonator's frequency, sqrt(k_r / m_r)), adds a sensor
on it, runs both the plain and the extended gearbox and prints a short summary.

    python examples/exudyn_scripted.py --t-end 0.1
"""

from __future__ import annotations

import argparse
import math
from dataclasses import replace

import exudyn as exu
import numpy as np
from exudyn.itemInterface import (
    MarkerNodeCoordinate,
    Node1D,
    ObjectConnectorCoordinateSpringDamper,
    ObjectMass1D,
    SensorNode,
)

from exudyn_gearbox.backends.exudyn_backend import build_gearbox
from exudyn_gearbox.model.system import build_system
from exudyn_gearbox.parameters import load_run


def add_absorber(gearbox, mass: float, frequency: float, damping_ratio: float) -> dict:
    """Add a mass [kg] tuned to ``frequency`` [Hz] between y_p1 and a new 1-D node.

    Returns the numbers of the new node, marker, spring-damper and acceleration sensor.
    """
    mbs = gearbox.mbs
    stiffness = mass * (2.0 * math.pi * frequency) ** 2
    damping = 2.0 * damping_ratio * math.sqrt(stiffness * mass)
    node = mbs.AddNode(Node1D(name="absorber", referenceCoordinates=[0.0],
                              initialCoordinates=[0.0], initialVelocities=[0.0]))
    mbs.AddObject(ObjectMass1D(name="absorber_mass", nodeNumber=node, mass=mass))
    marker = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node, coordinate=0))
    spring = mbs.AddObject(ObjectConnectorCoordinateSpringDamper(
        name="absorber_spring", markerNumbers=[gearbox.markers["y_p1"], marker],
        stiffness=stiffness, damping=damping))
    sensor = mbs.AddSensor(SensorNode(nodeNumber=node, storeInternal=True, writeToFile=False,
                                      outputVariableType=exu.OutputVariableType.Coordinates_tt))
    mbs.Assemble()
    return {"node": node, "marker": marker, "spring": spring, "sensor": sensor,
            "stiffness": stiffness, "damping": damping}


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--t-end", type=float, default=0.1, help="simulated time [s]")
    parser.add_argument("--dt", type=float, default=1e-5, help="RK44 step [s]")
    parser.add_argument("--mass", type=float, default=0.02, help="absorber mass [kg]")
    args = parser.parse_args(argv)

    setup = load_run("default")  # the physics, its solver settings and outputs
    params = setup.params
    system = build_system(params)
    settings = replace(setup.solver, method="rk4", dt=args.dt, t_end=args.t_end)
    bearing = params.bearings[0]
    f_resonator = math.sqrt(bearing.stiffness_resonator / bearing.mass_resonator) / (2 * math.pi)

    plain = build_gearbox(system).simulate(settings)

    gearbox = build_gearbox(system)
    absorber = add_absorber(gearbox, args.mass, f_resonator, damping_ratio=0.05)
    extended = gearbox.simulate(settings)
    a_absorber = gearbox.mbs.GetSensorStoredData(absorber["sensor"])[:, 1]

    t_start = 0.25 * args.t_end
    summary = {
        "items": gearbox.item_counts(),
        "absorber_tuned_hz": f_resonator,
        "rms_a_r1_plain": plain.rms("a_r1", t_start),
        "rms_a_r1_with_absorber": extended.rms("a_r1", t_start),
        "rms_a_absorber": float(np.sqrt(np.mean(a_absorber[extended.time >= t_start] ** 2))),
        "us_per_step": extended.metadata["us_per_step"],
    }
    print(f"gearbox + absorber ({args.mass:g} kg at {f_resonator:.0f} Hz on y_p1), "
          f"{args.t_end:g} s at dt = {args.dt:g} s:")
    print(f"  Exudyn items: {sum(sum(c.values()) for c in summary['items'].values())} from the "
          f"builder, plus 1 node, 1 mass, 1 marker, 1 spring-damper, 1 sensor added here")
    print(f"  RMS a_r1 without absorber: {summary['rms_a_r1_plain']:.4g} m/s^2")
    print(f"  RMS a_r1 with absorber:    {summary['rms_a_r1_with_absorber']:.4g} m/s^2")
    print(f"  RMS absorber acceleration: {summary['rms_a_absorber']:.4g} m/s^2")
    print(f"  speed: {summary['us_per_step']:.1f} us per step")
    return summary


if __name__ == "__main__":
    main()
