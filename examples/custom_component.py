"""Extend the model with components of your own: a linear absorber and a nonlinear force term.

Each addition is made in one place, as a :class:`~exudyn_gearbox.model.components.Component`
appended to the paper's topology; no module of the package is edited.

* A **linear component**: a tuned mass absorber (its own DOF ``y_abs``, a point mass, a
  spring-damper to bearing 1's outer ring). Its DOF, node, link and output channel are
  declared by the component and appear in the DOF map, both backends and the result.
* A **force term**: a hardening (cubic) support spring under the pinion, F = -k3 y_pin^3. Its
  compiled kernel (below, :func:`cubic_spring_term`) has the signature every force term has;
  its data is a one-block :class:`~exudyn_gearbox.layout.PackedLayout`; it declares a
  plain-numpy reference (:func:`cubic_spring_reference`) that the tests compare the kernel
  with. The fused kernel of the system is generated with it included.

Run::

    python examples/custom_component.py [--t-end 0.05]
"""

from __future__ import annotations

import argparse

import numba
import numpy as np

from exudyn_gearbox.layout import PackedLayout
from exudyn_gearbox.model.components import Channel, Component, Dof, ForceTerm, LinearLink, Node
from exudyn_gearbox.model.gearbox import paper_components
from exudyn_gearbox.model.system import build_system
from exudyn_gearbox.parameters import load_run

CUBIC_LAYOUT = PackedLayout((("k3", 1),))  # [N/m^3]


@numba.njit(inline="always", cache=True)
def cubic_spring_term(t, q, v, data, d0, idx, i0, out, aux, a0, mask):
    """F = -k3 y^3 on the one DOF ``idx[i0]``; aux: the force [N]."""
    y = q[idx[i0]]
    force = -data[d0] * y * y * y
    out[idx[i0]] += force
    aux[a0] = force


def cubic_spring_reference(system, term, t, q, v):
    """The same force in plain numpy: (forces on term.dofs, {aux name: value})."""
    y = q[system.dofs.index(term.dofs[0])]
    force = -term.data[0] * y**3
    return np.array([force]), {term.aux[0].key: force}


def absorber(mass: float, stiffness: float, damping: float, on: str = "y_p1") -> Component:
    """A tuned mass absorber on the DOF ``on``: one DOF, one node, one link, one channel."""
    return Component(
        name="absorber",
        dofs=(Dof("y_abs", "translation", f"absorber mass on {on}"),),
        nodes=(Node("absorber", "coordinate", ("y_abs",), mass),),
        links=(LinearLink("k_abs", "y_abs", on, stiffness, damping),),
        channels=(Channel("a_abs", "m/s^2", "absorber acceleration", "a", "y_abs"),),
    )


def cubic_support(k3: float, dof: str = "y_pin") -> Component:
    """A hardening spring from ``dof`` to the ground, as a nonlinear force term."""
    return Component(name="cubic_support", terms=(ForceTerm(
        name="cubic_support",
        kernel="custom_component:cubic_spring_term",  # importable: examples/ is on sys.path
        dofs=(dof,),
        layout=CUBIC_LAYOUT,
        data=CUBIC_LAYOUT.pack(k3=k3),
        aux=(Channel("F_cubic", "N", "force of the cubic support spring", "aux", "F_cubic"),),
        reference="custom_component:cubic_spring_reference",
    ),))


def topology(params, derived):
    """The paper's gearbox with the two additions."""
    f_abs = 2000.0  # [Hz], tuned near the 3 f_m line at 30 Hz
    m_abs = 0.05
    k_abs = m_abs * (2 * np.pi * f_abs) ** 2
    return paper_components(params, derived) + [absorber(m_abs, k_abs, 2 * 0.05 * np.sqrt(k_abs * m_abs)),
                                                cubic_support(1e18)]


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--t-end", type=float, default=0.05, help="simulated time [s]")
    args = parser.parse_args(argv)
    from exudyn_gearbox.backends import numpy_backend
    from exudyn_gearbox.simulation import with_overrides

    setup = with_overrides(load_run("default"), t_end=args.t_end)  # physics, solver settings, outputs
    system = build_system(setup.params, components=topology)
    result = numpy_backend.simulate(system, setup.solver)
    summary = {
        "n_dof": system.n_dof,
        "terms": [t.name for t in system.terms],
        "rms_a_abs": result.rms("a_abs", 0.5 * args.t_end),
        "rms_a_r1": result.rms("a_r1", 0.5 * args.t_end),
        "max_F_cubic": float(np.max(np.abs(result["F_cubic"]))),
        "unit_a_abs": result.metadata["channels"]["a_abs"]["unit"],
    }
    print(f"{summary['n_dof']} DOFs, force terms {', '.join(summary['terms'])}")
    print(f"RMS a_abs {summary['rms_a_abs']:.4g} m/s^2, a_r1 {summary['rms_a_r1']:.4g} m/s^2, "
          f"largest cubic-spring force {summary['max_F_cubic']:.4g} N")
    return summary


if __name__ == "__main__":
    main()
