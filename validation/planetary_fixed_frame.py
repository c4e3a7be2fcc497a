"""A fixed-frame reference of the planetary stage with time-varying meshes (issue 26,
docs/planetary.md, "Fixed-frame reference (validation)").

The package writes the stage in the frame that turns with the carrier at its nominal speed,
linearised about the nominal motion (every rotation a small deviation, every moment arm and
line of action at its nominal position, the Coriolis, centripetal and circulatory terms
written out, the mesh phase f_m t + phase0 from the nominal motion). This script writes the
same stage from the kinematics in the FIXED frame, with large rotations and exact geometry,
and none of those terms: each body is a rigid disk with its centre (X, Y) in the fixed frame
and its absolute angle phi, and Newton's laws M q'' = Q hold as written (the centrifugal and
Coriolis effects of the planets come out of the motion of the pins). Both models are run from
the same state over the same time, and the mesh forces, the planets' positions and the members'
rotations are compared.

The stage: the shipped ``planetary`` set (sun input at 30 Hz, carrier load 120 N m, ring held,
three planets, potential-energy meshes) with linear bearings (:func:`spring_train`): the sun's
and the carrier's bearings ``model = "spring"`` (:data:`MEMBER_STIFFNESS`, :data:`MEMBER_DAMPING`),
the planets' ``{model = "spring", stiffness = 1e8, damping = 0}``. Spring bearings make both
models carry the same bearing law; the meshes are the package's tables.

The reference's equations (sun s, ring r, carrier c, drive rotor d on the sun, load rotor l on
the carrier, planets n = 1 ... N at psi_n on the carrier):

* **Members**: a spring bearing -k X - c X' (its damper to ground acts on the absolute
  velocity, as the package's: docs/planetary.md); the ring's torsional support -k_t phi_r -
  c_t phi_r'; the drive and load rotors on torsion springs and dampers to their members, the
  drive rotor driven by T_load |f_c / f_s| + ``system.drive_trim`` (the package's drive torque,
  trim included; :func:`main` also runs the reference without the trim, which the exact model
  does not need: the trim balances a term of the package's linearisation), the load rotor
  braked by -T_load.
* **Planet bearing**: a spring and damper between the planet centre X_n and its pin
  P_n = X_c + R_c R(phi_c) e(psi_n) on the carrier at its actual angle; the damper acts on the
  rate of the relative displacement seen from the carrier, r' - phi_c' J r (J = z x), as the
  package's planet-bearing damper, which turns with the carrier. The reaction acts on the
  carrier at P_n (force and moment).
* **Meshes**, for each planet its sun mesh (external) and ring mesh (internal), from involute
  kinematics: the line of action is the common tangent of the base circles, at the operating
  pressure angle alpha' = arccos((r_bs + r_bp) / a) (sun; ring: arccos((r_br - r_bp) / a)) to
  the tangent of the actual line of centres (angle beta from the member's centre to the
  planet's, length a). The flank of an involute moves along its line of action by r_b dphi
  and the tangent points move with beta and alpha', so the compression of the teeth along the
  line of action is, exactly,
  delta_s = r_bs phi_s + r_bp phi_n - (r_bs + r_bp) (beta_sn + inv alpha'_s) + C_s and
  delta_r = r_br phi_r - r_bp phi_n - (r_br - r_bp) (beta_rn - inv alpha'_r) + C_r
  (inv a = tan a - a; the constants give 0 in the nominal motion). Their gradients are the
  lines of action at the actual geometry: d delta_s / d X_n = -d_s, d_s = cos(alpha') t +
  sin(alpha') u (u along the line of centres, t = z x u), d delta_r / d X_n = d_r =
  -cos(alpha') t + sin(alpha') u, the levers +-r_b: the package's linear deflections
  (docs/planetary.md, "Meshes") are their first-order terms about the nominal state. The force
  F = k(phase, Delta a) delta + c_t d delta / dt (no separation), -F times the gradient on the
  DOFs, with the package's tables (``system.meshes[kind]["table"]``, evaluated by the table's
  own compiled kernel) and the package's c_t (the mesh terms' ``damping``). Delta a = a - R_c
  (times the package's feedback gain, 1). The phase is the position of the teeth of the
  table's pinion (the sun for the sun mesh, the planet for the internal table of the ring
  mesh) relative to the actual line of centres: phase_sn = phase0_sn + z_s (phi_s - beta_sn
  - (phi_s(0) - beta_sn(0))) / 2 pi, phase_rn = phase0_rn - z_p (phi_n - beta_rn - (phi_n(0)
  - beta_rn(0))) / 2 pi, with the package's offsets phase0 (the terms' data), so that both
  models start on the same tooth position. The package's phase is f_m t + phase0: the two
  differ by the members' rotation deviations (z / 2 pi times them, 1e-3 cycles here).

The package's run starts at t = 0 from the zero state (every deviation and its rate 0:
``numpy_backend.simulate``), that is the nominal motion with unloaded teeth; the reference
starts from that state mapped into the fixed frame (planets on their pins at R_c e(psi_n)
moving at Omega R_c t_n, every body at its nominal speed). The package's translations are
measured in the frame turning at the nominal carrier angle Omega t, so the reference's
positions are rotated by -Omega t (not by the carrier's actual angle) for the comparison; its
rotations are compared as phi - (nominal angle).

Both integrate with RK4 at the package's dt (1e-6 s); the reference's right-hand side is
compiled with numba (the same equations run as plain Python, about 100x slower), in every
process anew (about 6 s): numba's cache of a function outside the package does not notice a
change of the package's table kernel it calls (exudyn_gearbox/_compiled.py).

Usage::

    PYTHONPATH=. .venv/bin/python validation/planetary_fixed_frame.py [--t-end 0.1]
        [--out validation/planetary_fixed_frame.json]
"""

from __future__ import annotations

import argparse
import contextlib
import copy
import dataclasses
import json
import math
import sys
from pathlib import Path

import numba
import numpy as np

from exudyn_gearbox import _compiled
from exudyn_gearbox.physics.mesh_table import mesh_stiffness_kernel

_compiled.activate()  # the package's kernels as numba dispatchers (this module's name rebound too)

OUT = Path(__file__).with_name("planetary_fixed_frame.json")
BASE_SET = "planetary"
MEMBER_STIFFNESS = 1e8
"""[N/m] The sun's and the carrier's spring bearings (the ring keeps the set's 1e9 N/m)."""
MEMBER_DAMPING = 1e3
"""[N s/m] Their dampers to ground (the package adds their circulatory terms c Omega J)."""
PLANET_STIFFNESS = 1e8
"""[N/m] The planets' spring bearings on their pins."""
PLANET_DAMPING = 0.0
"""[N s/m] The planets' bearing dampers (the brief's case; :func:`main` also runs 500)."""
T_END = 0.1
"""[s] Compared span of :func:`main`: 64 mesh periods, 0.7 of a carrier turn (252 deg)."""
SKIP = 0.0
"""[s] From where the differences are taken (0: from the start, the transient included)."""

# parameter vector of the compiled right-hand side: names in order (one place)
PAR_NAMES = ("m_s", "J_s", "J_d", "m_r", "J_r", "m_c", "J_c", "J_l", "m_p", "J_p",
             "k_bs", "c_bs", "k_br", "c_br", "k_bc", "c_bc", "k_tr", "c_tr", "k_d", "c_d", "k_l", "c_l",
             "T_d", "T_l", "k_pb", "c_pb", "R_c", "r_bs", "r_bp", "r_br", "alpha", "w_s", "w_c", "w_p",
             "c_ms", "c_mr", "z_s", "z_p", "gain", "N", "actual_phase")
P = {name: i for i, name in enumerate(PAR_NAMES)}
P_PLANETS = len(PAR_NAMES)  # then per planet: psi_n, phase0 of its sun mesh, phase0 of its ring mesh
# :func:`acceleration` reads the vector by these positions literally
assert (P["m_s"], P["T_d"], P["c_ms"], P["N"], P["actual_phase"], P_PLANETS) == (0, 22, 34, 39, 40, 41)
N_AUX = 4  # per mesh: force [N], deflection [m], phase [-], Delta a [m]


def spring_train(member_stiffness: float = MEMBER_STIFFNESS, member_damping: float = MEMBER_DAMPING,
                 planet_stiffness: float = PLANET_STIFFNESS, planet_damping: float = PLANET_DAMPING,
                 overrides: dict | None = None):
    """The ``planetary`` set's train with spring bearings (module docstring): its document with
    bearings 1 (sun) and 3 (carrier) replaced by ``{shaft, model = "spring", stiffness,
    damping}`` [N/m, N s/m] and the planet bearing by ``{model = "spring", ...}`` (a Hertz
    table cannot become a spring one by ``--set``), then ``overrides`` (``--set`` paths)."""
    from exudyn_gearbox.parameters.loading import shipped_document
    from exudyn_gearbox.parameters.train_loading import train_from_toml
    from exudyn_gearbox.parameters.train_overrides import override_train

    doc = copy.deepcopy(shipped_document(BASE_SET))
    for i, bearing in enumerate(doc["bearings"]):
        if bearing["shaft"] in ("sun", "carrier"):
            doc["bearings"][i] = {"shaft": bearing["shaft"], "model": "spring", "stiffness": member_stiffness,
                                  "damping": member_damping}
    doc["planetary"][0]["planet_bearing"] = {"model": "spring", "stiffness": planet_stiffness,
                                             "damping": planet_damping}
    train = train_from_toml(doc, f"{BASE_SET}_spring")
    return override_train(train, overrides) if overrides else train


def _term_value(system, name: str, key: str) -> float:
    term = next(t for t in system.terms if t.name == name)
    return float(term.data[term.layout.offset(key)])


def reference_parameters(system, trim: bool = False,
                         actual_phase: bool = False) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(parameter vector, sun-mesh table data, ring-mesh table data) of the reference for the
    package's ``system`` (a :class:`~exudyn_gearbox.model.planetary.PlanetarySystem` of one
    stage, sun input, carrier load, ring held). Geometry, masses and speeds are computed here
    from the train's parts; taken from the package: the tables, c_t, the phase offsets and
    the drive trim if ``trim`` (module docstring: the exact model needs none). ``actual_phase``:
    the meshes' phase from the teeth's actual position; False: the package's f_m t + phase0
    (the nominal motion's), so that the comparison checks the formulation alone."""
    train = system.params
    stage = train.planetary[0]
    op = train.operating
    if (op.input_shaft, op.load_shaft) != (stage.sun, stage.carrier) or stage.mesh_model != "pem":
        raise ValueError("the reference is written for a sun input, a carrier load, a held ring and pem meshes")
    gears = {g.shaft: g for g in train.gears}
    z_s, z_r, z_p = gears[stage.sun].teeth, gears[stage.ring].teeth, stage.planet.teeth
    m, alpha = stage.planet.module, stage.planet.pressure_angle
    if z_r != z_s + 2 * z_p:
        raise ValueError("the reference is written for gears without profile shift")
    f_s = float(op.input_speed)
    f_c = f_s * z_s / (z_s + z_r)  # Willis, ring held
    f_p = f_c - z_s / z_p * (f_s - f_c)
    par = np.zeros(P_PLANETS + 3 * stage.planets)

    def member(shaft):
        s = next(x for x in train.shafts if x.name == shaft)
        own = [g for g in train.gears if g.shaft == shaft]
        return s, (s.mass or 0.0) + sum(g.mass for g in own), (s.inertia or 0.0) + sum(g.inertia for g in own)

    def bearing(shaft):
        b = [x for x in train.bearings if x.shaft == shaft]
        if len(b) != 1 or b[0].model != "spring":
            raise ValueError(f"the reference needs one spring bearing on {shaft}")
        return b[0].stiffness, b[0].damping

    sun, par[P["m_s"]], par[P["J_s"]] = member(stage.sun)
    ring, par[P["m_r"]], par[P["J_r"]] = member(stage.ring)
    carrier, par[P["m_c"]], par[P["J_c"]] = member(stage.carrier)
    drive, load = sun.rotor("drive"), carrier.rotor("load")
    par[P["J_d"]], par[P["k_d"]], par[P["c_d"]] = drive["inertia"], drive["torsional_stiffness"], \
        drive["torsional_damping"]
    par[P["J_l"]], par[P["k_l"]], par[P["c_l"]] = load["inertia"], load["torsional_stiffness"], \
        load["torsional_damping"]
    par[P["m_p"]], par[P["J_p"]] = stage.planet.mass, stage.planet.inertia
    for key, shaft in (("s", stage.sun), ("r", stage.ring), ("c", stage.carrier)):
        par[P[f"k_b{key}"]], par[P[f"c_b{key}"]] = bearing(shaft)
    par[P["k_tr"]], par[P["c_tr"]] = ring.torsional_support_stiffness, ring.torsional_support_damping or 0.0
    par[P["T_d"]] = op.load_torque * f_c / f_s + (system.drive_trim if trim else 0.0)
    par[P["T_l"]] = -op.load_torque
    pb = stage.planet_bearing
    if pb.model != "spring":
        raise ValueError("the reference needs spring planet bearings")
    par[P["k_pb"]], par[P["c_pb"]] = pb.stiffness, pb.damping
    par[P["R_c"]] = m * (z_s + z_p) / 2.0
    par[P["r_bs"]], par[P["r_bp"]], par[P["r_br"]] = (m * z * math.cos(alpha) / 2.0 for z in (z_s, z_p, z_r))
    par[P["alpha"]] = alpha
    par[P["w_s"]], par[P["w_c"]], par[P["w_p"]] = (2.0 * math.pi * f for f in (f_s, f_c, f_p))
    name = stage.name
    par[P["c_ms"]] = _term_value(system, f"mesh_{name}_sun1", "damping")
    par[P["c_mr"]] = _term_value(system, f"mesh_{name}_ring1", "damping")
    par[P["z_s"]], par[P["z_p"]] = z_s, z_p
    par[P["gain"]] = float(train.feedback_gain)
    par[P["N"]] = stage.planets
    par[P["actual_phase"]] = 1.0 if actual_phase else 0.0
    for n, psi in enumerate(stage.angles):
        j = P_PLANETS + 3 * n
        par[j] = psi
        par[j + 1] = _term_value(system, f"mesh_{name}_sun{n + 1}", "phase0")
        par[j + 2] = _term_value(system, f"mesh_{name}_ring{n + 1}", "phase0")
    return par, system.meshes["sun"]["table"].kernel_data().copy(), system.meshes["ring"]["table"].kernel_data().copy()


def initial_state(par: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(q, v) of the package's zero state at t = 0 in the fixed frame: every body at its
    nominal position and speed, the planets on their pins R_c e(psi_n) moving at Omega R_c t_n."""
    n_pl = int(par[P["N"]])
    q, v = np.zeros(11 + 3 * n_pl), np.zeros(11 + 3 * n_pl)
    v[2] = v[3] = par[P["w_s"]]
    v[9] = v[10] = par[P["w_c"]]
    for n in range(n_pl):
        psi, i = par[P_PLANETS + 3 * n], 11 + 3 * n
        q[i], q[i + 1] = par[P["R_c"]] * math.cos(psi), par[P["R_c"]] * math.sin(psi)
        v[i], v[i + 1] = -par[P["w_c"]] * q[i + 1], par[P["w_c"]] * q[i]
        v[i + 2] = par[P["w_p"]]
    return q, v


@numba.njit
def _wrap(a):
    return math.atan2(math.sin(a), math.cos(a))


@numba.njit
def _inv(a):
    return math.tan(a) - a


@numba.njit  # not cached: numba's own cache would not see a change of the package's table kernel
def acceleration(t, q, v, par, tab_s, tab_r, acc, aux):
    """The fixed-frame equations (module docstring): q'' into ``acc``, per mesh (sun 1, ring 1,
    sun 2, ...) force, deflection, phase and Delta a into ``aux``. DOFs: X_s, Y_s, phi_s, phi_d,
    X_r, Y_r, phi_r, X_c, Y_c, phi_c, phi_l, then X_n, Y_n, phi_n per planet."""
    f = np.zeros(q.size)
    # members: spring bearings to ground (absolute velocity), ring torsion, rotors
    for i, k, c in ((0, par[10], par[11]), (4, par[12], par[13]), (7, par[14], par[15])):
        f[i] -= k * q[i] + c * v[i]
        f[i + 1] -= k * q[i + 1] + c * v[i + 1]
    f[6] -= par[16] * q[6] + par[17] * v[6]
    m_d = par[18] * (q[3] - q[2]) + par[19] * (v[3] - v[2])
    f[3] += par[22] - m_d
    f[2] += m_d
    m_l = par[20] * (q[10] - q[9]) + par[21] * (v[10] - v[9])
    f[10] += par[23] - m_l
    f[9] += m_l
    r_c, r_bs, r_bp, r_br, alpha = par[26], par[27], par[28], par[29], par[30]
    w_s, w_c, w_p = par[31], par[32], par[33]
    z_s, z_p, gain = par[36], par[37], par[38]
    inv0 = _inv(alpha)
    two_pi = 2.0 * math.pi
    cc, sc = math.cos(q[9]), math.sin(q[9])
    for n in range(int(par[39])):
        psi, ph_s, ph_r = par[41 + 3 * n], par[42 + 3 * n], par[43 + 3 * n]
        i = 11 + 3 * n
        # planet bearing: the pin on the carrier at its actual angle
        ex, ey = cc * math.cos(psi) - sc * math.sin(psi), sc * math.cos(psi) + cc * math.sin(psi)
        px, py = q[7] + r_c * ex, q[8] + r_c * ey
        rx, ry = q[i] - px, q[i + 1] - py
        vx = v[i] - (v[7] - v[9] * r_c * ey)
        vy = v[i + 1] - (v[8] + v[9] * r_c * ex)
        fx = -par[24] * rx - par[25] * (vx + v[9] * ry)  # rate seen from the carrier: r' - phi_c' J r
        fy = -par[24] * ry - par[25] * (vy - v[9] * rx)
        f[i] += fx
        f[i + 1] += fy
        f[7] -= fx
        f[8] -= fy
        f[9] -= r_c * (ex * fy - ey * fx)
        nominal = w_c * t + psi
        for kind in range(2):
            j = 0 if kind == 0 else 4  # the member: sun or ring
            dx, dy = q[i] - q[j], q[i + 1] - q[j + 1]
            a = math.hypot(dx, dy)
            ux, uy = dx / a, dy / a
            tx, ty = -uy, ux
            eps = _wrap(math.atan2(dy, dx) - nominal)  # beta - (Omega t + psi): the line of centres' deviation
            if kind == 0:
                alpha_op = math.acos((r_bs + r_bp) / a)
                ca, sa = math.cos(alpha_op), math.sin(alpha_op)
                gx, gy = -(ca * tx + sa * ux), -(ca * ty + sa * uy)  # d delta / d X_n = -d_s
                lever_m, lever_p, c_t, tab = r_bs, r_bp, par[34], tab_s
                delta = (r_bs * (q[2] - w_s * t) + r_bp * (q[i + 2] - w_p * t)
                         - (r_bs + r_bp) * (eps + _inv(alpha_op) - inv0))
                phase = ph_s + (w_s - w_c) * t * z_s / two_pi + par[40] * z_s * ((q[2] - w_s * t) - eps) / two_pi
            else:
                alpha_op = math.acos((r_br - r_bp) / a)
                ca, sa = math.cos(alpha_op), math.sin(alpha_op)
                gx, gy = -ca * tx + sa * ux, -ca * ty + sa * uy  # d delta / d X_n = d_r
                lever_m, lever_p, c_t, tab = r_br, -r_bp, par[35], tab_r
                delta = (r_br * q[6] - r_bp * (q[i + 2] - w_p * t)
                         - (r_br - r_bp) * (eps - (_inv(alpha_op) - inv0)))
                phase = ph_r + (w_c - w_p) * t * z_p / two_pi - par[40] * z_p * ((q[i + 2] - w_p * t) - eps) / two_pi
            rate = (lever_m * v[j + 2] + lever_p * v[i + 2] + gx * (v[i] - v[j]) + gy * (v[i + 1] - v[j + 1]))
            k = mesh_stiffness_kernel(phase, gain * (a - r_c), 0.0, tab, -1)
            force = k * delta + c_t * rate
            f[j + 2] -= force * lever_m
            f[i + 2] -= force * lever_p
            f[i] -= force * gx
            f[i + 1] -= force * gy
            f[j] += force * gx
            f[j + 1] += force * gy
            m = 4 * (2 * n + kind)
            aux[m], aux[m + 1], aux[m + 2], aux[m + 3] = force, delta, phase - math.floor(phase), a - r_c
    mass = (par[0], par[0], par[1], par[2], par[3], par[3], par[4], par[5], par[5], par[6], par[7])
    for i in range(11):
        acc[i] = f[i] / mass[i]
    for i in range(11, q.size):
        acc[i] = f[i] / (par[9] if (i - 11) % 3 == 2 else par[8])


@numba.njit
def _rk4(q, v, par, tab_s, tab_r, dt, n_steps, every, out_q, out_aux):
    n = q.size
    acc, a2, a3, a4 = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    aux, dummy = np.empty(out_aux.shape[0]), np.empty(out_aux.shape[0])
    for step in range(n_steps + 1):
        t = step * dt
        acceleration(t, q, v, par, tab_s, tab_r, acc, aux)
        if step % every == 0:
            out_q[:, step // every] = q
            out_aux[:, step // every] = aux
        if step == n_steps:
            break
        q2, v2 = q + 0.5 * dt * v, v + 0.5 * dt * acc
        acceleration(t + 0.5 * dt, q2, v2, par, tab_s, tab_r, a2, dummy)
        q3, v3 = q + 0.5 * dt * v2, v + 0.5 * dt * a2
        acceleration(t + 0.5 * dt, q3, v3, par, tab_s, tab_r, a3, dummy)
        q4, v4 = q + dt * v3, v + dt * a3
        acceleration(t + dt, q4, v4, par, tab_s, tab_r, a4, dummy)
        q = q + dt / 6.0 * (v + 2.0 * v2 + 2.0 * v3 + v4)
        v = v + dt / 6.0 * (acc + 2.0 * a2 + 2.0 * a3 + a4)
    return q, v


def run_reference(system, t_end: float, dt: float, every: int = 1, trim: bool = False, actual_phase: bool = False,
                  par: np.ndarray | None = None) -> dict:
    """The reference's run (RK4 at ``dt`` [s] over ``t_end`` [s], every ``every``-th step kept),
    as channels of the package's names: ``time``, ``mesh_force_<s>_sun<n>`` / ``_ring<n>``,
    ``mesh_phase_...``, ``delta_a_...``, ``mesh_deflection_...``, the translations
    ``x_<body>``, ``y_<body>`` in the frame turning at the nominal carrier angle (a planet's
    minus its nominal position R_c e(psi_n)), the rotations ``theta_<body>`` minus the nominal
    angles. ``par`` replaces :func:`reference_parameters` (a mutated case)."""
    tables = reference_parameters(system, trim, actual_phase)
    par = tables[0] if par is None else par
    q, v = initial_state(par)
    n_steps = int(round(t_end / dt))
    n_store = n_steps // every + 1
    n_pl = int(par[P["N"]])
    out_q, out_aux = np.empty((q.size, n_store)), np.empty((N_AUX * 2 * n_pl, n_store))
    _rk4(q, v, par, tables[1], tables[2], dt, n_steps, every, out_q, out_aux)
    t = np.arange(n_store) * every * dt
    stage = system.params.planetary[0]
    sun, ring, carrier = stage.sun, stage.ring, stage.carrier
    c, s = np.cos(par[P["w_c"]] * t), np.sin(par[P["w_c"]] * t)
    out = {"time": t}

    def turning(ix, x0=0.0, y0=0.0):
        return c * out_q[ix] + s * out_q[ix + 1] - x0, -s * out_q[ix] + c * out_q[ix + 1] - y0

    for ix, body in ((0, sun), (4, ring), (7, carrier)):
        out[f"x_{body}"], out[f"y_{body}"] = turning(ix)
    out[f"theta_{sun}"] = out_q[2] - par[P["w_s"]] * t
    out[f"theta_{sun}_drive"] = out_q[3] - par[P["w_s"]] * t
    out[f"theta_{ring}"] = out_q[6]
    out[f"theta_{carrier}"] = out_q[9] - par[P["w_c"]] * t
    out[f"theta_{carrier}_load"] = out_q[10] - par[P["w_c"]] * t
    for n in range(n_pl):
        label, psi, ix = f"{stage.name}_p{n + 1}", par[P_PLANETS + 3 * n], 11 + 3 * n
        r_c = par[P["R_c"]]
        out[f"x_{label}"], out[f"y_{label}"] = turning(ix, r_c * math.cos(psi), r_c * math.sin(psi))
        out[f"theta_{label}"] = out_q[ix + 2] - par[P["w_p"]] * t
        for kind in range(2):
            m = N_AUX * (2 * n + kind)
            mesh = f"{stage.name}_{('sun', 'ring')[kind]}{n + 1}"
            for k, what in enumerate(("mesh_force", "mesh_deflection", "mesh_phase", "delta_a")):
                out[f"{what}_{mesh}"] = out_aux[m + k]
    return out


def compared_channels(system) -> list[str]:
    """The channels compared: every mesh force, each planet's carrier-frame x and y and
    rotation, the sun's and the carrier's rotation and the sun's x, y."""
    stage = system.params.planetary[0]
    names = []
    for n in range(1, stage.planets + 1):
        names += [f"mesh_force_{stage.name}_sun{n}", f"mesh_force_{stage.name}_ring{n}"]
    for n in range(1, stage.planets + 1):
        names += [f"x_{stage.name}_p{n}", f"y_{stage.name}_p{n}", f"theta_{stage.name}_p{n}"]
    return names + [f"theta_{stage.sun}", f"theta_{stage.carrier}", f"x_{stage.sun}", f"y_{stage.sun}"]


def differences(reference: dict, package: dict, names, skip: float = SKIP) -> dict:
    """Per channel from ``skip`` [s] on: the package's dynamic range (max - min), and the
    largest, the 99th-percentile and the RMS difference relative to that range [-]. A mesh
    force jumps where a tooth pair enters or leaves contact; where the two models' pair changes
    fall in different steps (the contact interval depends on Delta a), one sample differs by
    the jump, about 10 % of the range: the percentile sees the rest."""
    t = reference["time"]
    keep = t >= skip - 1e-12
    out = {}
    for name in names:
        a, b = np.asarray(package[name])[keep], np.asarray(reference[name])[keep]
        span = float(np.max(a) - np.min(a))
        d = np.abs(a - b)
        out[name] = {"range": span, "max_abs": float(np.max(d)), "max_rel": float(np.max(d) / span),
                     "p99_rel": float(np.percentile(d, 99.0) / span), "rms_rel": float(np.sqrt(np.mean(d ** 2)) / span)}
    return out


@contextlib.contextmanager
def reversed_coriolis():
    """A mutation: the package's planetary builder with the sign of every Coriolis block
    reversed (``model.planetary.frame_blocks`` patched while the context is open); a system
    built inside must miss the reference (the check can fail)."""
    import exudyn_gearbox.model.planetary as planetary

    original = planetary.frame_blocks

    def flipped(*args, **kwargs):
        return [dataclasses.replace(b, gyroscopic=-b.gyroscopic) for b in original(*args, **kwargs)]

    planetary.frame_blocks = flipped
    try:
        yield
    finally:
        planetary.frame_blocks = original


def run_package(system, setup, t_end: float) -> dict:
    """The package's numpy run of ``system`` over ``t_end`` [s] at the setup's dt, every step."""
    from exudyn_gearbox.backends.numpy_backend import simulate

    result = simulate(system, dataclasses.replace(setup.solver, t_end=t_end))
    return {"time": result.time, **{k: np.asarray(v) for k, v in result.channels.items()}}


def compare_case(train, t_end: float = T_END, trim: bool = False, actual_phase: bool = False, skip: float = SKIP,
                 system=None) -> dict:
    """Build ``train``'s system (or take ``system``), run the package and the reference over
    ``t_end`` [s] at the package's dt, return their :func:`differences` and the runs."""
    from exudyn_gearbox.model.system import build_system
    from exudyn_gearbox.parameters.train_run import train_run

    setup = train_run(train)
    system = build_system(train) if system is None else system
    package = run_package(system, setup, t_end)
    reference = run_reference(system, t_end, setup.solver.dt, trim=trim, actual_phase=actual_phase)
    if not np.allclose(package["time"], reference["time"], rtol=0.0, atol=1e-12):
        raise RuntimeError("the two runs' time grids differ")
    return {"differences": differences(reference, package, compared_channels(system), skip),
            "package": package, "reference": reference, "system": system, "dt": setup.solver.dt}


GROUPS = {"mesh forces": ("mesh_force",), "planet x, y": ("x_stage", "y_stage"), "planet rotations": ("theta_stage",),
          "sun rotation": ("theta_sun",), "carrier rotation": ("theta_carrier",), "sun x, y": ("x_sun", "y_sun")}
"""The channel groups of the printed summary (the stage of the shipped set is ``stage``)."""


def summary(diffs: dict) -> dict:
    """The worst channel of each of :data:`GROUPS`: its range and relative differences."""
    out = {}
    for label, prefix in GROUPS.items():
        rows = [v for k, v in diffs.items() if k.startswith(prefix)]
        out[label] = {key: max(r[key] for r in rows) for key in ("range", "max_rel", "p99_rel", "rms_rel")}
    return out


CASES = {
    "formulation (package's phase, no trim in the reference)": ({}, {}),
    "reference with the package's drive trim": ({}, {"trim": True}),
    "reference with the teeth's actual phase": ({}, {"actual_phase": True}),
    "planet-bearing damping 500 N s/m": ({"planet_damping": 500.0}, {}),
    "mutation: package with the Coriolis sign reversed": ({}, {"mutation": True}),
}
"""The cases :func:`main` runs: (:func:`spring_train` keywords, :func:`compare_case` keywords)."""


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--t-end", type=float, default=T_END)
    parser.add_argument("--out", default=str(OUT))
    args = parser.parse_args(argv)
    from exudyn_gearbox.files import write_text_atomically
    from exudyn_gearbox.model.system import build_system

    results = {}
    for label, (train_kw, case_kw) in CASES.items():
        train = spring_train(**train_kw)
        case_kw = dict(case_kw)
        if case_kw.pop("mutation", False):
            with reversed_coriolis():
                case_kw["system"] = build_system(train)
        data = compare_case(train, args.t_end, **case_kw)
        results[label] = {"summary": summary(data["differences"]), "channels": data["differences"]}
        print(f"{label} (0 ... {args.t_end:g} s; differences relative to each signal's range):")
        print(f"  {'':18s} {'range':>10s} {'max':>9s} {'p99':>9s} {'rms':>9s}")
        for group, row in results[label]["summary"].items():
            print(f"  {group:18s} {row['range']:10.4g} {row['max_rel']:9.2e} {row['p99_rel']:9.2e} "
                  f"{row['rms_rel']:9.2e}")
    record = {"set": BASE_SET, "member_bearings": {"stiffness": MEMBER_STIFFNESS, "damping": MEMBER_DAMPING},
              "planet_bearing_stiffness": PLANET_STIFFNESS, "t_end_s": args.t_end, "dt_s": 1e-6,
              "summary_groups_worst_channel": True, "cases": results}
    write_text_atomically(Path(args.out), json.dumps(record, indent=1) + "\n")
    print(f"written {args.out}")
    return record


if __name__ == "__main__":
    sys.exit(main() and 0)
