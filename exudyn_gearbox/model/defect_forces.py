"""Force term of a ball bearing with a localized defect and/or random cage slip.

The healthy bearing's term (:func:`~exudyn_gearbox.model.forces.bearing_contact_term`) with
two additions (:mod:`exudyn_gearbox.physics.bearing_defects`): the cage angle may slip from
revolution to revolution, and the ball over a spall (or the spalled ball facing a race) gets
extra clearance. It is used only for bearings that have a ``[bearings.N.defect]`` table or a
non-zero ``cage_slip``, so healthy models keep their kernel; with a spall of zero size and no
slip it gives the healthy forces to the bit (test).

DOFs (x_s, y_s, x_p, y_p) and aux (F_x, F_y) as the healthy term.
"""

from __future__ import annotations

import math

import numpy as np

from exudyn_gearbox._compiled import njit
from exudyn_gearbox.layout import PackedLayout
from exudyn_gearbox.model.forces import BEARING_LAYOUT, apply_ring_force, bearing_data, dof
from exudyn_gearbox.model.kernel_templates import ZONE_BITS
from exudyn_gearbox.physics.bearing import bearing_force_with_defect
from exudyn_gearbox.physics.bearing_defects import (
    LOCATION_CODE,
    PROFILE_CODE,
    cage_angle_kernel,
    contact_radius,
    defect_drop,
    defect_shape,
    effective_depth,
    in_defect_zone,
    slip_table,
)

DEFECT_HEADER = tuple(BEARING_LAYOUT.blocks) + (
    ("defect_location", 1),    # LOCATION_CODE (0: no spall)
    ("defect_angle", 1),       # spall centre [rad] (housing / inner ring at t = 0 / ball spin)
    ("defect_half_width", 1),  # half angular width [rad]
    ("defect_depth", 1),       # largest extra clearance [m] (ball_path: capped)
    ("defect_profile", 1),     # PROFILE_CODE
    ("defect_ball", 1),        # index of the spalled ball (-1: none)
    ("ring_speed", 1),         # inner-ring angular speed [rad/s]
    ("spin_speed", 1),         # ball spin relative to the cage, 2 pi BSF [rad/s]
    ("slip", 1),               # mean cage slip s [-]
    ("slip_variation", 1),     # relative variation v [-]
    ("slip_seed", 1),          # generator seed (an integer below 2^53) [-]
    ("n_starts", 1),           # entries of the revolution-start table [-]
)


def defect_layout(n_starts: int) -> PackedLayout:
    """Layout of the term's data: the healthy bearing's block, the defect header, the table of
    cage-revolution start times [s]."""
    return PackedLayout(DEFECT_HEADER + (("starts", n_starts),))


_L = defect_layout(0)
_B = {name: BEARING_LAYOUT.offset(name) for name in BEARING_LAYOUT.names}
_LOC, _ANG, _HW, _DEPTH, _PROF, _BALL = (_L.offset(n) for n in (
    "defect_location", "defect_angle", "defect_half_width", "defect_depth", "defect_profile", "defect_ball"))
_RING, _SPIN, _SLIP, _VAR, _SEED, _NST, _STARTS = (_L.offset(n) for n in (
    "ring_speed", "spin_speed", "slip", "slip_variation", "slip_seed", "n_starts", "starts"))
_B_SPEED, _B_PHASE, _B_BALLS, _B_CLEAR = _B["cage_speed"], _B["cage_phase"], _B["balls"], _B["clearance"]
_B_KRE, _B_EXP, _B_PCOS, _B_PSIN = _B["hertz_constant"], _B["exponent"], _B["pitch_cos"], _B["pitch_sin"]


SLIP_HORIZON_FLOOR_S = 10.0
"""[s] the cage-slip table covers at least (:func:`slip_horizon`)."""


def slip_horizon(duration: float) -> float:
    """[s] the cage-slip table of a system built for runs of ``duration`` [s] covers:
    max(2 duration, :data:`SLIP_HORIZON_FLOOR_S`). The table is a cache: the kernel continues
    it beyond its end by the same formula, with the same numbers
    (:func:`~exudyn_gearbox.physics.bearing_defects.cage_angle_kernel`), so the horizon sets
    the cost of a long run, never its result."""
    return max(2.0 * duration, SLIP_HORIZON_FLOOR_S)


def slip_revolutions(cage_speed: float, duration: float) -> int:
    """Cage revolutions tabulated: those of :func:`slip_horizon` at the kinematic speed, + 16."""
    return int(math.ceil(cage_speed * slip_horizon(duration) / (2.0 * math.pi))) + 16


def defect_data(bearing, hertz_constant: float, cage_speed: float, shaft_speed_hz: float,
                spin_speed: float, duration: float) -> tuple[PackedLayout, np.ndarray]:
    """(layout, packed data) of the term for ``bearing`` (its ``defect`` and cage slip), its
    cage-slip table for runs of ``duration`` [s] (:func:`slip_revolutions`)."""
    d = bearing.defect
    slip = bearing.cage_slip
    starts = (slip_table(bearing.cage_slip_seed, slip, bearing.cage_slip_variation, cage_speed,
                         slip_revolutions(cage_speed, duration)) if slip else np.zeros(1))
    layout = defect_layout(starts.size)
    values = dict(zip(BEARING_LAYOUT.names, bearing_data(bearing, hertz_constant, cage_speed)))
    if d is None:
        spall = {"defect_location": 0.0, "defect_angle": 0.0, "defect_half_width": 0.0,
                 "defect_depth": 0.0, "defect_profile": 0.0, "defect_ball": -1.0}
    else:
        spall = {"defect_location": LOCATION_CODE[d.location], "defect_angle": d.angle,
                 "defect_half_width": 0.5 * d.width / contact_radius(bearing, d.location),
                 "defect_depth": effective_depth(bearing, d.depth, d.width, d.profile),
                 "defect_profile": PROFILE_CODE[d.profile],
                 "defect_ball": float(d.ball) if d.location == "ball" else -1.0}
    data = layout.pack(**values, **spall, ring_speed=2.0 * math.pi * shaft_speed_hz,
                       spin_speed=spin_speed, slip=slip, slip_variation=bearing.cage_slip_variation,
                       slip_seed=float(bearing.cage_slip_seed), n_starts=starts.size, starts=starts)
    return layout, data


@njit(inline="always")
def defect_geometry(t, data, d0):
    """(cage angle [rad], ball 0's offset from a race spall [rad], race spall depth [m] (0: no
    race spall), the spalled ball's spin angle [rad], the spalled ball (-1: none)) at time t."""
    cage = cage_angle_kernel(t, data[d0 + _B_PHASE], data[d0 + _B_SPEED], int(data[d0 + _SEED]),
                             data[d0 + _SLIP], data[d0 + _VAR], data[d0 + _STARTS:],
                             int(data[d0 + _NST]))
    location = data[d0 + _LOC]
    race_angle0 = 0.0
    race_depth = 0.0
    psi = 0.0
    gap_ball = -1
    if location == 1.0:    # outer race, fixed
        race_angle0 = cage - data[d0 + _ANG]
        race_depth = data[d0 + _DEPTH]
    elif location == 2.0:  # inner race, turning with the shaft
        race_angle0 = cage - data[d0 + _ANG] - data[d0 + _RING] * t
        race_depth = data[d0 + _DEPTH]
    elif location == 3.0:  # one ball: against the outer race at psi = 0, the inner at pi
        psi = data[d0 + _SPIN] * t + data[d0 + _ANG]
        gap_ball = int(data[d0 + _BALL])
    return cage, race_angle0, race_depth, psi, gap_ball


@njit(inline="always")
def defective_bearing_contact_term(t, q, v, data, d0, idx, i0, out, aux, a0, mask):
    """Ball-contact force of a bearing with a spall and/or cage slip; DOFs (x_s, y_s, x_p, y_p).

    ``mask`` > 0 freezes which ball is over the spall (:func:`defect_zone_mask`, rk4-aligned);
    otherwise (-1, 0) each ball's position decides."""
    ixs, iys, ixp, iyp = dof(idx, i0), dof(idx, i0 + 1), dof(idx, i0 + 2), dof(idx, i0 + 3)
    cage, race_angle0, race_depth, psi, gap_ball = defect_geometry(t, data, d0)
    balls = int(data[d0 + _B_BALLS])
    half_width, depth = data[d0 + _HW], data[d0 + _DEPTH]
    profile = int(data[d0 + _PROF])
    ball_gap = 0.0
    zone_ball = -2
    if gap_ball >= 0:
        if mask <= 0:
            ball_gap = (defect_drop(psi, half_width, depth, profile)
                        + defect_drop(psi - math.pi, half_width, depth, profile))
        elif mask == 2:
            ball_gap = defect_shape(psi, half_width, depth, profile)
        elif mask == 3:
            ball_gap = defect_shape(psi - math.pi, half_width, depth, profile)
    elif mask > 0:
        zone_ball = mask - 2
    fx, fy = bearing_force_with_defect(
        q[ixs] - q[ixp], q[iys] - q[iyp], math.cos(cage), math.sin(cage), data[d0 + _B_PCOS],
        data[d0 + _B_PSIN], balls, data[d0 + _B_CLEAR], data[d0 + _B_KRE], data[d0 + _B_EXP],
        race_angle0, 2.0 * math.pi / balls, half_width, race_depth, profile, gap_ball, ball_gap,
        zone_ball,
    )
    apply_ring_force(fx, fy, ixs, iys, ixp, iyp, out, aux, a0)


@njit(inline="always")
def defect_zone_mask(t, q, data, d0, idx, i0):
    """Which ball is over the spall at time t, for rk4-aligned (a pure function of t).

    1: none; 2 + i: ball i over a race spall; 2 (3): the spalled ball's spall faces the outer
    (inner) race; 0 (nothing frozen) for more balls than :data:`ZONE_BITS` can number. A race
    spall narrower than the ball spacing holds at most one ball (``check_defect``). The aligned
    RK4 splits its steps where this changes, as it does where the tooth-contact set changes.
    """
    _, race_angle0, race_depth, psi, gap_ball = defect_geometry(t, data, d0)
    half_width, depth = data[d0 + _HW], data[d0 + _DEPTH]
    if depth == 0.0:
        return 1
    if gap_ball >= 0:
        if in_defect_zone(psi, half_width):
            return 2
        if in_defect_zone(psi - math.pi, half_width):
            return 3
        return 1
    if race_depth == 0.0:
        return 1
    balls = int(data[d0 + _B_BALLS])
    if balls + 2 > (1 << ZONE_BITS) - 1:
        return 0
    pitch = 2.0 * math.pi / balls
    for i in range(balls):
        if in_defect_zone(race_angle0 + i * pitch, half_width):
            return 2 + i
    return 1


def defective_bearing_term_reference(system, term, t: float, q: np.ndarray, v: np.ndarray):
    """The same force in plain numpy, ball by ball with explicit azimuths (Eq. 2-5 with the
    spall's extra clearance and the slipping cage of :mod:`~exudyn_gearbox.physics.bearing_defects`)."""
    from exudyn_gearbox.physics.bearing_defects import cage_angle_reference, defect_drop_reference

    info = system.assembly.component(term.name).info
    b, k_re = info["bearing"], info["hertz_constant"]
    xs, ys, xp, yp = (q[system.dofs.index(n)] for n in term.dofs)
    cage = cage_angle_reference(t, b.cage_phase, info["cage_speed"], b.cage_slip_seed, b.cage_slip,
                                b.cage_slip_variation)
    theta = cage + 2.0 * np.pi * np.arange(b.balls) / b.balls
    gap = np.zeros(b.balls)
    d = b.defect
    if d is not None:
        half_width = 0.5 * d.width / contact_radius(b, d.location)
        depth = effective_depth(b, d.depth, d.width, d.profile)
        if d.location == "outer":
            gap = defect_drop_reference(theta - d.angle, half_width, depth, d.profile)
        elif d.location == "inner":
            ring = 2.0 * np.pi * info["shaft_speed_hz"] * t
            gap = defect_drop_reference(theta - d.angle - ring, half_width, depth, d.profile)
        else:
            psi = info["spin_speed"] * t + d.angle
            gap[d.ball] = float(defect_drop_reference(psi, half_width, depth, d.profile)
                                + defect_drop_reference(psi - np.pi, half_width, depth, d.profile))
    eps = (xs - xp) * np.cos(theta) + (ys - yp) * np.sin(theta) - b.clearance - gap
    load = k_re * np.where(eps > 0.0, np.maximum(eps, 0.0) ** b.contact_exponent, 0.0)
    fx, fy = float(np.sum(load * np.cos(theta))), float(np.sum(load * np.sin(theta)))
    names = [ch.key for ch in term.aux]
    return np.array([-fx, -fy, fx, fy]), dict(zip(names, (fx, fy)))
