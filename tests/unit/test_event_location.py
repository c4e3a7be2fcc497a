"""rk4-aligned's event location: the switch code of separating teeth, the frozen force law,
the spall edges, and the convergence order across tooth impacts (``docs/model.md`` section 8,
"Event location"; ``docs/faults.md``)."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from exudyn_gearbox.backends import numpy_backend
from exudyn_gearbox.model.linear_structure import linear_arguments
from exudyn_gearbox.model.forces import MESH_CLIP, MESH_FLANK_SHIFT, MESH_SWITCHES
from exudyn_gearbox.model.kernel_templates import ZONE_BITS, ZONE_SHIFT
from exudyn_gearbox.model.system import build_system
from exudyn_gearbox.parameters import load_parameters, load_run, override_parameters
from exudyn_gearbox.physics.bearing_defects import contact_radius
from exudyn_gearbox.physics.mesh_table import MASK_FLAG_FIRST_QUARTER
from exudyn_gearbox.simulation import with_overrides

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "validation"))
import event_order  # noqa: E402

BASE = load_parameters("default")
T = 1.0e-4  # s: mesh phase 0.069, the pinion's pair n_lo + 1 alone in the first quarter


def _mesh_outputs(system, t, q, v, mask):
    """(mesh force [N], mesh deflection [m], k_t [N/m]) at (t, q, v) with ``mask`` (-1: unfrozen)."""
    k = system.kernel
    acc = np.empty(system.n_dof)
    aux = np.empty(k.N_AUX)
    k.acceleration(t, q, v, linear_arguments(system), system.force_data, system.force_index,
                   mask, acc, aux)
    names = list(k.AUX_NAMES)
    return tuple(aux[names.index(n)] for n in ("mesh_force", "mesh_deflection", "mesh_stiffness"))


def _state_with_deflection(system, t, delta):
    """A state with the teeth's deflection delta [m] (by the pinion rotation alone), at rest."""
    q = np.zeros(system.n_dof)
    v = np.zeros_like(q)
    i = system.dofs.index("theta_pin")
    d0 = _mesh_outputs(system, t, q, v, -1)[1]
    q[i] = 1e-6
    d1 = _mesh_outputs(system, t, q, v, -1)[1]
    slope = (d1 - d0) / 1e-6  # = R_pin [m/rad]: delta is linear in theta_pin
    q[i] = (delta - d0) / slope
    return q, v


def _flank_bits(code, system):
    mask = system.kernel.contact_mask_at(T, np.zeros(system.n_dof), system.force_data, system.force_index)
    pairs = [i for i in range(13) if (mask >> i) & 1]
    return [(code >> (MESH_FLANK_SHIFT + 2 * i)) & 3 for i in pairs]


@pytest.mark.parametrize("backlash", [None, 2e-5])
def test_switch_code_changes_where_the_deflection_crosses_zero_and_minus_the_gap(backlash):
    """The flank state of each pair in contact (no pitch errors: e_pair = 0) is 1 (drive) for
    delta > 0, 0 (apart) between, 2 (back flank) below -j; the code of the healthy model is 0.
    The crossings are checked at +-1e-12 m of 0 and of -j (j = j_bn at zero Delta a): a
    deflection resolved to round-off of the 30 um e_o (4e-21 m) would do; 1e-12 m is far above
    that and far below any deflection the model resolves."""
    healthy = build_system(BASE)
    zeros = np.zeros(healthy.n_dof)
    assert healthy.kernel.switch_state_at(T, zeros, zeros, healthy.force_data, healthy.force_index, 0) == 0
    changes = {"gear.contact_loss": True} if backlash is None else {"gear.backlash": backlash}
    system = build_system(override_parameters(BASE, changes))
    k = system.kernel
    data, idx = system.force_data, system.force_index
    gap = 0.0 if backlash is None else backlash

    def flanks(delta):
        q, v = _state_with_deflection(system, T, delta)
        mask = k.contact_mask_at(T, q, data, idx)
        code = k.switch_state_at(T, q, v, data, idx, mask)
        assert code & MESH_SWITCHES
        return set(_flank_bits(code, system))

    assert flanks(1e-12) == {1}
    assert flanks(-1e-12) == {0}
    if backlash is not None:
        assert flanks(-gap + 1e-12) == {0}
        assert flanks(-gap - 1e-12) == {2}


def test_frozen_flank_state_continues_the_force_law_across_the_crossing():
    """Unfrozen, the teeth 1 nm apart carry nothing; with the drive flank frozen (rk4-aligned's
    sub-step that ends at the closing), the same state gives the linear law k_t delta < 0, and
    with the clip frozen the force is 0 whatever the state. e_m = 0 and the state at rest, so
    that d(delta)/dt = 0 and the law is k_t delta to round-off (1e-12 relative)."""
    system = build_system(override_parameters(BASE, {"gear.contact_loss": True, "gear.te_amplitude": 0.0}))
    k = system.kernel
    data, idx = system.force_data, system.force_index
    q, v = _state_with_deflection(system, T, -1e-9)
    contact = k.contact_mask_at(T, q, data, idx)
    assert contact & MASK_FLAG_FIRST_QUARTER
    force, delta, _ = _mesh_outputs(system, T, q, v, -1)
    assert force == 0.0 and delta == pytest.approx(-1e-9, abs=1e-15)
    drive = contact | MESH_SWITCHES
    for i in range(13):
        if (contact >> i) & 1:
            drive |= 1 << (MESH_FLANK_SHIFT + 2 * i)
    frozen, _, k_t = _mesh_outputs(system, T, q, v, drive)
    assert k_t > 1e8 and frozen == pytest.approx(k_t * delta, rel=1e-12)
    clipped, _, _ = _mesh_outputs(system, T, q, v, drive | MESH_CLIP)
    assert clipped == 0.0


def test_spall_edges_are_located_at_their_analytic_times():
    """Outer-race spall on bearing 1, no cage slip: ball i is over it while
    |wrap(w_c t + phi_c + i 2 pi / Z - angle)| < Delta / 2, so ball 0 enters at
    t = (angle - Delta / 2 - phi_c) / w_c (+ k 2 pi / w_c). next_contact_change must return that
    time to the bisection's resolution (1e-15 relative, 60 halvings of a 2e-7 s bracket)."""
    from exudyn_gearbox.report.fault_signatures import fault_parameters

    setup = fault_parameters(load_run("default"), "outer", angle=1.0, t_end=0.1)  # no cage slip in the default set
    system = build_system(setup.params)
    k = system.kernel
    data, idx = system.force_data, system.force_index
    info = system.assembly.component("bearing_1").info
    b = info["bearing"]
    w_c = info["cage_speed"]
    half = 0.5 * b.defect.width / contact_radius(b, "outer")
    t_enter = (b.defect.angle - half - b.cage_phase) / w_c
    t_leave = (b.defect.angle + half - b.cage_phase) / w_c
    assert 0.0 < t_enter < t_leave
    q = np.zeros(system.n_dof)
    for t_edge, before, after in ((t_enter, 1, 2), (t_leave, 2, 1)):
        lo, hi = t_edge - 1e-7, t_edge + 1e-7
        m_lo, m_hi = k.contact_mask_at(lo, q, data, idx), k.contact_mask_at(hi, q, data, idx)
        zone = (1 << ZONE_BITS) - 1
        assert (m_lo >> ZONE_SHIFT) & zone == before and (m_hi >> ZONE_SHIFT) & zone == after
        low_bits = (1 << ZONE_SHIFT) - 1
        assert m_lo & low_bits == m_hi & low_bits  # no mesh-contact change in the bracket
        t_found = k.next_contact_change(lo, hi, q, data, idx)
        assert t_found == pytest.approx(t_edge, rel=1e-12, abs=0.0)


def _end_errors(setup, method, dts, ref_dt):
    system = build_system(setup.params)
    ref = numpy_backend.simulate(system, with_overrides(setup, dt=ref_dt, method="rk4-aligned").solver)
    out = []
    for dt in dts:
        r = numpy_backend.simulate(system, with_overrides(setup, dt=dt, method=method).solver)
        out.append(abs(r["y_pin"][-1] - ref["y_pin"][-1]))
    return np.array(out), ref


def test_aligned_rk4_is_fourth_order_across_tooth_impacts():
    """Contact loss with linear bearings (the ball contacts are a switch not located:
    event_order.LINEAR_BEARINGS), 10 ms from the zero state with the teeth apart part of the
    time: rk4-aligned's error of y_pin at the end against dt / 8 converges at order > 3.3
    between the steps 2e-5, 1e-5, 5e-6 s (fourth order with a margin for the pre-asymptotic
    range; measured 5.9 and 4.2 here, 3.7-4.0 over 30 ms by validation/event_order.py; at
    smaller steps this short run's errors reach 3e-14 m, where other error sources show), and
    at the finest step it is 10 times smaller than plain rk4's (which straddles the impacts;
    measured 800 times)."""
    setup = with_overrides(event_order.case_parameters("contact_loss_linear_bearings"), t_end=0.01)
    dts = [2e-5, 1e-5, 5e-6]
    e_aligned, ref = _end_errors(setup, "rk4-aligned", dts, dts[-1] / 8)
    apart = ref["mesh_contact"] == 0.0
    assert np.count_nonzero(apart[1:] != apart[:-1]) >= 2  # the teeth open and close again
    e_plain, _ = _end_errors(setup, "rk4", dts[-1:], dts[-1] / 8)
    orders = np.log2(e_aligned[:-1] / e_aligned[1:])
    assert orders.mean() > 3.3, (e_aligned, orders)
    assert e_aligned[-1] < 0.1 * e_plain[-1], (e_aligned, e_plain)


@pytest.mark.slow
def test_measured_order_of_the_event_study():
    """validation/event_order.py's mesh cases with linear bearings: the least-squares slope of
    log(error) against log(dt) of rk4-aligned over dt = 2e-5 ... 1.25e-6 s (30 ms) is above
    3.5 on y_pin and theta_pin (fourth order or better: measured 4.0 and 4.1 with contact
    loss, 4.3 and 5.3 with backlash, whose finest errors reach 1e-14 m, near the reference's)."""
    for case in ("contact_loss_linear_bearings", "backlash_linear_bearings"):
        res = event_order.study(case)["methods"]["rk4-aligned"]
        for ch in ("y_pin", "theta_pin"):
            slope = np.polyfit(np.log(res["dt_s"]), np.log(res["error"][ch]), 1)[0]
            assert slope > 3.5, (case, ch, res["error"][ch], res["order"][ch])
