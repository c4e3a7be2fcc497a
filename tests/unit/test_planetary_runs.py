"""Runs of a planetary stage (issue 26): the time-varying meshes through the mesh kernel with
signed levers, Delta a from the planets' centres, the Hertz bearings in the carrier frame, the
fixed-frame channels, the drive trim, the torque balance and Parker's mesh-phasing rule."""

from __future__ import annotations

import math

import numpy as np
import pytest

from exudyn_gearbox.analysis.planetary_loads import member_mesh_loads, phasing_rule
from exudyn_gearbox.errors import ParameterError
from exudyn_gearbox.model.equations import auxiliary_outputs, nonlinear_force_vector
from exudyn_gearbox.model.linearization import residual, static_equilibrium
from exudyn_gearbox.model.planetary import mesh_geometry
from exudyn_gearbox.parameters.loading import load_run
from exudyn_gearbox.parameters.planetary_kinematics import stage_geometry, stage_speeds
from exudyn_gearbox.parameters.train_overrides import override_train
from exudyn_gearbox.physics.bearing import cage_angular_speed
from exudyn_gearbox.simulation import simulate, system_for, with_overrides

SET = "planetary"
T_SUN = 120.0 * 7.0 / 30.0  # [N m]: the carrier's 120 N m times f_c / f_s (Willis: 7 / 30)


@pytest.fixture(scope="module")
def train():
    return load_run(SET).params


@pytest.fixture(scope="module")
def system(train):
    return system_for(train, 0.1)


def _term(system, name):
    return next(t for t in system.terms if t.name == name)


def _deflection_gradient(system, name, t=1e-4):
    """d(mesh deflection)/dq of mesh term ``name`` by central differences at q = 0 (the
    deflection is linear in q: the differences are exact to round-off)."""
    n = system.n_dof
    key = f"mesh_deflection{name[len('mesh'):]}"
    grad = np.zeros(n)
    h = 1e-9
    for i in range(n):
        q = np.zeros(n)
        q[i] = h
        up = auxiliary_outputs(system, t, q, np.zeros(n))[key]
        q[i] = -h
        grad[i] = (up - auxiliary_outputs(system, t, q, np.zeros(n))[key]) / (2 * h)
    return grad


def test_mesh_deflection_is_the_tooth_compression(train, system):
    """Each mesh's deflection grows as its teeth are pressed together (docs/planetary.md,
    "Time-varying meshes"): the sun turning counterclockwise (the way it drives) presses the sun
    teeth into the planet's, +r_b,sun; the planet turning counterclockwise presses its teeth into
    the sun's, +r_b,planet, and moves them off the ring's, -r_b,planet; the ring turning
    counterclockwise presses its teeth into the planet's, +r_b,ring. Translations: the member
    moving along the line of action d_s of the force on the planet presses (+d_s), the planet
    moving along it relieves (-d_s); for the ring mesh (d_r the force on the ring) the ring
    moving along d_r relieves, the planet moving along it presses."""
    stage = train.planetary[0]
    geo = stage_geometry(train, stage)
    ix = system.dofs.index
    for n, psi in enumerate(stage.angles, start=1):
        p = f"stage_p{n}"
        g_s = _deflection_gradient(system, f"mesh_stage_sun{n}")
        d_s = mesh_geometry("sun", psi, geo)["d"]
        expected = {"theta_sun": geo.sun_base_radius, f"theta_{p}": geo.planet_base_radius,
                    "x_sun": d_s[0], "y_sun": d_s[1], f"x_{p}": -d_s[0], f"y_{p}": -d_s[1]}
        for dof, value in expected.items():
            assert g_s[ix(dof)] == pytest.approx(value, rel=1e-6, abs=1e-12), (n, dof)
        assert np.count_nonzero(np.abs(g_s) > 1e-9) == len(expected)
        g_r = _deflection_gradient(system, f"mesh_stage_ring{n}")
        d_r = mesh_geometry("ring", psi, geo)["d"]
        expected = {"theta_ring": geo.ring_base_radius, f"theta_{p}": -geo.planet_base_radius,
                    "x_ring": -d_r[0], "y_ring": -d_r[1], f"x_{p}": d_r[0], f"y_{p}": d_r[1]}
        for dof, value in expected.items():
            assert g_r[ix(dof)] == pytest.approx(value, rel=1e-6, abs=1e-12), (n, dof)


def _alone(system, name):
    """The system's force data with every force term but ``name`` switched off (a mesh as a
    constant mesh of stiffness 0, a bearing with Hertz constant 0): its forces are 0 at v = 0."""
    data = system.force_data.copy()
    for term in system.terms:
        if term.name == name:
            continue
        start = system.term_offsets(term.name)[0]
        if term.kernel.endswith(":mesh_term"):
            data[start + term.layout.offset("constant")] = 1.0
            data[start + term.layout.offset("table")] = 0.0
        else:
            data[start + term.layout.offset("hertz_constant")] = 0.0
    return data


def test_mesh_force_is_minus_the_deflection_gradient(system):
    """Energy consistency: a mesh's generalised force is -F d(delta)/dq (its force and its
    deflection use the same signed levers and line of action), for each of planet 2's meshes
    alone in a state that deflects it by 2 um."""
    n = system.n_dof
    for name in ("mesh_stage_sun2", "mesh_stage_ring2"):
        grad = _deflection_gradient(system, name)
        q = 2e-6 * grad / np.dot(grad, grad)
        aux = auxiliary_outputs(system, 1e-4, q, np.zeros(n))
        force = aux[f"mesh_force{name[len('mesh'):]}"]
        assert force > 1e2 and aux[f"mesh_deflection{name[len('mesh'):]}"] == pytest.approx(2e-6, rel=1e-9)
        f = nonlinear_force_vector(system, 1e-4, q, np.zeros(n), data=_alone(system, name))
        assert np.max(np.abs(f + force * grad)) < 1e-9 * force


def test_delta_a_is_the_planets_radial_motion(train, system):
    """Delta a of both meshes of planet n is its centre's radial motion relative to the member
    (both centre distances are R_c: a' = |c_planet - c_member|): +1 um radially gives +1 um on
    both; 1 um tangentially gives (1 um)^2 / (2 R_c), nothing at first order."""
    stage = train.planetary[0]
    r_c = stage_geometry(train, stage).centre_radius
    n, ix = system.n_dof, system.dofs.index
    for k, psi in enumerate(stage.angles, start=1):
        e = np.array([math.cos(psi), math.sin(psi)])
        for direction, expected in ((e, 1e-6), (np.array([-e[1], e[0]]), 0.5e-12 / r_c)):
            q = np.zeros(n)
            q[ix(f"x_stage_p{k}")], q[ix(f"y_stage_p{k}")] = 1e-6 * direction
            aux = auxiliary_outputs(system, 1e-4, q, np.zeros(n))
            for kind in ("sun", "ring"):
                assert aux[f"delta_a_stage_{kind}{k}"] == pytest.approx(expected, rel=1e-6, abs=1e-18)


def test_cage_speeds_in_the_carrier_frame(train, system):
    """The balls turn relative to the carrier: a member's bearing at w_cage(f_member) - Omega;
    a planet's, whose outer ring turns with the planet at w_o = 2 pi (f_p - f_c) about its pin,
    at w_o (1 + d cos(a) / D) / 2 (its cage then runs at the outer ring's speed minus the cage
    speed of an inner ring turning at w_o, by the same relative motion)."""
    f = stage_speeds(train, train.planetary[0])
    omega = 2 * math.pi * f["carrier"]
    b1 = train.bearings[0].params
    term = _term(system, "bearing_1")
    assert term.data[term.layout.offset("cage_speed")] == pytest.approx(
        cage_angular_speed(b1, f["sun"]) - omega, rel=1e-12)
    bp = train.planetary[0].planet_bearing.params
    w_o = 2 * math.pi * (f["planet"] - f["carrier"])
    gamma = bp.ball_diameter * math.cos(bp.contact_angle) / bp.pitch_diameter
    term = _term(system, "bearing_stage_p2")
    assert term.data[term.layout.offset("cage_speed")] == pytest.approx(w_o * (1 + gamma) / 2, rel=1e-12)


def test_fixed_frame_resonator_acceleration(system):
    """``a_r<j>`` is the absolute acceleration of the resonator along y: a point at rest in the
    fixed frame, X = (1 mm, 2 mm), seen from the carrier frame (r = R(-Omega t) X) reads 0; a point
    whirling at w on a circle of radius rho in the fixed frame reads -rho w^2 sin(w t)."""
    omega = 2 * math.pi * system.carrier_speed_hz
    t = np.linspace(0.0, 0.05, 501)
    for name, x_fixed, w in (("at rest", lambda tt: np.array([1e-3 + 0 * tt, 2e-3 + 0 * tt]), 0.0),
                             ("whirl", lambda tt: 1e-6 * np.array([np.cos(300 * tt), np.sin(300 * tt)]), 300.0)):
        c, s = np.cos(-omega * t), np.sin(-omega * t)

        def carrier(tt, c=c, s=s, x_fixed=x_fixed):
            X = x_fixed(tt)
            return np.array([c * X[0] - s * X[1], s * X[0] + c * X[1]])

        h = 1e-6  # central differences of the carrier-frame motion: error h^2 r''' ~ 1e-12 of r''
        r = carrier(t)
        c_p, s_p = np.cos(-omega * (t + h)), np.sin(-omega * (t + h))
        c_m, s_m = np.cos(-omega * (t - h)), np.sin(-omega * (t - h))
        Xp, Xm = x_fixed(t + h), x_fixed(t - h)
        rp = np.array([c_p * Xp[0] - s_p * Xp[1], s_p * Xp[0] + c_p * Xp[1]])
        rm = np.array([c_m * Xm[0] - s_m * Xm[1], s_m * Xm[0] + c_m * Xm[1]])
        v, a = (rp - rm) / (2 * h), (rp - 2 * r + rm) / h ** 2
        rows = {"x_r1": r[0], "y_r1": r[1], "v_x_r1": v[0], "v_y_r1": v[1], "a_x_r1": a[0], "a_y_r1": a[1]}
        out = system.fixed_frame_row("a_r1", t, rows)
        expected = -1e-6 * w ** 2 * np.sin(w * t)
        scale = max(1e-6 * w ** 2, 1e-3 * omega ** 2)
        assert np.max(np.abs(out - expected)) < 1e-5 * scale, name


def test_sensor_window(train, system):
    """``sensor_<stage>``: each planet's ring-mesh force weighted by the Hann window of its angle
    from the sensor (90 deg, half-width 90 deg): 1 on the sensor, 1/2 at 45 deg from it, 0 from
    90 deg on. Planet 1 (at 0 deg at t = 0) reaches the sensor at t = 1 / (4 f_c)."""
    f_c = system.carrier_speed_hz
    t = np.array([0.25, 0.125, 0.375, 0.0, 0.75]) / f_c
    rows = {"mesh_force_stage_ring1": np.ones(5), "mesh_force_stage_ring2": np.zeros(5),
            "mesh_force_stage_ring3": np.zeros(5)}
    assert system.fixed_frame_row("sensor_stage", t, rows) == pytest.approx([1.0, 0.5, 0.5, 0.0, 0.0], abs=1e-12)


def test_the_drive_trim_balances_the_free_rotation(system):
    """At the static equilibrium of the trimmed system no force is left on the held rotation
    (without the trim 0.0085 N m on the planet's rotation: docs/planetary.md, "The drive trim");
    the trim is small against the drive torque (second order in the deflections)."""
    t, q0 = static_equilibrium(system)
    r = residual(system, t, q0)
    assert np.max(np.abs(r)) < 1e-8
    assert 1e-6 < abs(system.drive_trim) / T_SUN < 1e-3


@pytest.mark.parametrize("teeth, planets, torque, force", [
    (28, 3, (3, 6), (1, 2, 4, 5)),      # z/N = 28/3: l z mod 3 = l mod 3
    (28, 4, (1, 2, 3, 4, 5, 6), ()),    # z/N = 7: in phase, every harmonic in the torque
    (30, 4, (2, 4, 6), ()),             # 30 l mod 4 = 2 for odd l: neither torque nor force
    (28, 5, (5,), (2, 3)),              # 28 l mod 5 = 3, 1, 4, 2, 0, 3: force where +-1
])
def test_phasing_rule(teeth, planets, torque, force):
    """Parker (2000) by hand: l z / N integer (torque), integer +- 1 (force)."""
    for harmonic in range(1, 7):
        rule = phasing_rule(teeth, planets, harmonic)
        assert rule["torque"] == (harmonic in torque) and rule["force"] == (harmonic in force), harmonic


def _harmonics(signal, t, f_m, count=6):
    """Amplitudes of harmonics 1..count of f_m in ``signal`` (mean removed, Hann)."""
    x = signal - signal.mean()
    w = np.hanning(x.size)
    spec = 2 * np.abs(np.fft.rfft(x * w)) / w.sum()
    f = np.fft.rfftfreq(x.size, t[1] - t[0])
    bins = [int(np.argmin(np.abs(f - h * f_m))) for h in range(1, count + 1)]
    return np.array([spec[max(i - 2, 0):i + 3].max() for i in bins])


@pytest.fixture(scope="module")
def run():
    setup = with_overrides(load_run(SET), {"solver.t_end": 0.15})
    return setup, simulate(setup)


def test_mean_mesh_forces_follow_the_torque_balance(train, run):
    """Done-means: every sun-planet and ring-planet mesh carries T_sun / (N r_b,sun) = 283.8 N
    on average (the sun torque shared by the planets), within 1 % (the issue's bound; measured
    2e-4 over 0.05-0.15 s)."""
    _, res = run
    r_b = stage_geometry(train, train.planetary[0]).sun_base_radius
    keep = res.time > 0.05
    for kind in ("sun", "ring"):
        for n in (1, 2, 3):
            mean = res.channels[f"mesh_force_stage_{kind}{n}"][keep].mean()
            assert mean == pytest.approx(T_SUN / (3 * r_b), rel=0.01), (kind, n)


def test_the_mesh_phasing_rule_in_a_run(train, run):
    """Done-means: Parker's rule on the sun's net mesh torque and force of a simulated run with
    potential-energy meshes (z_s = 28, N = 3: torque at l = 3, 6, force at l = 1, 2, 4, 5).
    Suppressed harmonics stay below 5 % of the smallest present one of the same load (measured:
    torque 1.0 %, force 0.9 %; the rest comes mostly from the Delta a feedback, which differs
    between the planets as the sun floats)."""
    setup, res = run
    system = system_for(setup.params, setup.solver.t_end)
    loads = member_mesh_loads(system, res, "sun")
    keep = res.time > 0.05
    r_b = stage_geometry(train, train.planetary[0]).sun_base_radius
    torque = _harmonics(loads["torque"][keep] / r_b, res.time[keep], system.mesh_frequency)
    force = _harmonics(loads["force_x"][keep], res.time[keep], system.mesh_frequency)
    for amplitudes, key in ((torque, "torque"), (force, "force")):
        present = [a for h, a in enumerate(amplitudes, start=1) if phasing_rule(28, 3, h)[key]]
        absent = [a for h, a in enumerate(amplitudes, start=1) if not phasing_rule(28, 3, h)[key]]
        assert max(absent) < 0.05 * min(present), (key, amplitudes)


def test_a_cracked_sun_tooth_meets_each_planet_in_turn(train):
    """The cracked sun tooth 0 softens planet 1's sun mesh in the cycles it is in contact there
    (cycle 0 and the next, at a contact ratio of about 1.6) and planet n's in its own cycles 0
    and 1, which come z_s psi_n / 2 pi cycles later in planet 1's count (28/3 = 9.33 and 18.67
    for 120 and 240 deg): the sun meshes share the sun's tooth numbering."""
    cracked = system_for(override_train(train, {"planetary.stage.sun_crack.tooth": 0,
                                                "planetary.stage.sun_crack.depth": 1.5e-3,
                                                "planetary.stage.sun_crack.angle_deg": 45.0}), 0.1)
    healthy = system_for(train, 0.1)
    f_m = healthy.mesh_frequency
    n = healthy.n_dof
    cycles = np.arange(28)
    for k, offset in ((1, 0.0), (2, 28 / 3), (3, 56 / 3)):
        softer = []
        for c in cycles:
            t = (c + 0.5) / f_m
            key = f"mesh_stiffness_stage_sun{k}"
            a = auxiliary_outputs(cracked, t, np.zeros(n), np.zeros(n))[key]
            b = auxiliary_outputs(healthy, t, np.zeros(n), np.zeros(n))[key]
            softer.append(a < b * (1 - 1e-6))
        own = (cycles - offset) % 28  # the mesh's own cycle count at planet 1's cycle c (+ 1/2)
        hit = {int(math.floor(o + 0.5 - 1e-9)) % 28 for o, s in zip(own, softer) if s}
        assert hit and hit <= {0, 1}, (k, sorted(hit))


def test_planetary_bearing_refusals(train):
    """One line each, naming the key: supports that differ in x and y (they would turn in the
    carrier frame), cage slip, a ball spall, a crack on constant meshes, a defect planet beyond
    N, a resonator key on a planet bearing."""
    cases = [
        ({"bearings.1.stiffness_inner_y": 7e7}, "bearings.1.stiffness_inner_x = 6.56e+07 != stiffness_inner_y"),
        ({"bearings.3.cage_slip": 0.01}, "bearings.3.cage_slip = 0.01: cage slip is not built for the bearings of "
                                         "planetary stages"),
        ({"planetary.stage.planet_bearing.defect.location": "ball",
          "planetary.stage.planet_bearing.defect.angle_deg": 0.0, "planetary.stage.planet_bearing.defect.width": 1e-3,
          "planetary.stage.planet_bearing.defect.depth": 5e-5,
          "planetary.stage.planet_bearing.defect.profile": "rectangular"},
         "planetary.stage.planet_bearing.defect.location = 'ball': a ball spall is not built"),
        ({"planetary.stage.defect_planet": 4}, "planetary.stage.defect_planet = 4: must be in 1 ... 3"),
        ({"planetary.stage.planet_bearing.mass_resonator": 0.1}, "planetary.stage.planet_bearing"),
    ]
    for overrides, message in cases:
        with pytest.raises(ParameterError) as err:
            system_for(override_train(train, overrides), 0.1)
        assert message in str(err.value) and "\n" not in str(err.value), overrides


def test_the_planetary_set_writes_itself_back(train):
    """``train_document`` of the set (a Hertz planet bearing's keys flat, no resonator) loads
    back to the same train."""
    from exudyn_gearbox.parameters.train_loading import train_from_toml
    from exudyn_gearbox.parameters.train_overrides import train_document

    doc = train_document(train)
    assert "mass_resonator" not in doc["planetary"][0]["planet_bearing"]
    again = train_from_toml(doc, "again")
    assert again.planetary == train.planetary and again.bearings == train.bearings


@pytest.mark.slow
def test_the_free_rotation_does_not_speed_up():
    """With the drive trim the carrier's deviation from its nominal angle has no t^2 part: a
    quadratic fit over 0.1-0.4 s has |c| < 0.01 rad/s^2 (without the trim 0.137 rad/s^2 from the
    0.016 N m on J ~ 0.1 kg m^2; with it 2.5e-5; the start's transient leaves a constant
    speed offset of about 2e-3 rad/s, the linear part)."""
    setup = with_overrides(load_run(SET), {"solver.t_end": 0.4})
    res = simulate(setup, outputs=None)
    keep = res.time > 0.1
    c, _, _ = np.polyfit(res.time[keep], res.channels["theta_carrier"][keep], 2)
    assert abs(c) < 0.01


def test_a_profile_on_a_stage_is_refused(train):
    """The carrier frame turns at a constant speed: a speed profile is refused in one line."""
    setup = with_overrides(load_run(SET), {"operating.speed_profile.times": [0.0, 0.1],
                                           "operating.speed_profile.speeds": [20.0, 30.0], "solver.t_end": 0.01})
    with pytest.raises(ParameterError, match="not built for planetary stages yet"):
        simulate(setup)


@pytest.mark.slow
def test_a_speed_increaser_carries_the_torque_balance():
    """The carrier drives (7 Hz), the sun is the load (28 N m): the external torque on the sun
    turns it clockwise, so both meshes' loaded flanks are the other ones (sun_torque_sense -1,
    docs/planetary.md, "Meshes"). The meshes stay in contact, carry the same 283.8 N on average
    (within 1 %; measured 2e-4) and the trim, now on the carrier's drive, keeps the free rotation
    from speeding up (quadratic part < 0.01 rad/s^2; measured 1.5e-4)."""
    import copy

    from exudyn_gearbox.parameters.loading import shipped_document
    from exudyn_gearbox.parameters.train_loading import train_from_toml
    from exudyn_gearbox.parameters.train_run import train_run

    doc = copy.deepcopy(shipped_document(SET))
    doc["operating"] = {"input_shaft": "carrier", "load_shaft": "sun", "input_speed": 7.0, "load_torque": T_SUN}
    shafts = {s["name"]: s for s in doc["shafts"]}
    for key in ("inertia", "torsional_stiffness", "torsional_damping"):
        shafts["carrier"][f"drive_{key}"] = shafts["carrier"].pop(f"load_{key}")
        shafts["sun"][f"load_{key}"] = shafts["sun"].pop(f"drive_{key}")
    train = train_from_toml(doc, "speed_increaser")
    setup = with_overrides(train_run(train), {"solver.t_end": 0.1})
    res = simulate(setup)
    system = system_for(setup.params, 0.1)
    assert system.stage_info["sun_torque_sense"] == -1.0 and system.drive_trim > 0
    keep = res.time > 0.05
    r_b = stage_geometry(train, train.planetary[0]).sun_base_radius
    for kind in ("sun", "ring"):
        for n in (1, 2, 3):
            mean = res.channels[f"mesh_force_stage_{kind}{n}"][keep].mean()
            assert mean == pytest.approx(T_SUN / (3 * r_b), rel=0.01)
            assert res.channels[f"mesh_contact_stage_{kind}{n}"][keep].min() == 1.0
    assert abs(np.polyfit(res.time[keep], res.channels["theta_carrier"][keep], 2)[0]) < 0.01


def test_ring_sun_phase_from_the_planets_teeth(train, system):
    """gamma_rs (docs/planetary.md, "Mesh phases"): (1) by brute force over a planet's teeth
    (standard teeth: flanks at 2 pi i / z_p +- pi / 2 z_p), the rotation from a flank of one side
    at the sun's pitch point (angle pi) to a flank of the other side at the ring's (angle 0) is
    half a pitch for even z_p and a whole one for odd z_p, either way round; (2) the sun table's
    pitch-point phase lies in its single-pair zone (a standard external pair: approach and recess
    each below one base pitch); (3) planet 1's ring mesh starts at gamma_rs (its own sun mesh at 0)."""
    from exudyn_gearbox.model.planetary_physics import pitch_point_phase, ring_sun_phase

    for z_p in (31, 32, 39, 40):
        pitch = 2 * math.pi / z_p
        side_a = np.array([2 * math.pi * i / z_p + math.pi / (2 * z_p) for i in range(z_p)])
        side_b = np.array([2 * math.pi * i / z_p - math.pi / (2 * z_p) for i in range(z_p)])
        for first, second in ((side_a, side_b), (side_b, side_a)):
            # turn the planet so that first[0] sits at pi; the offsets of the other side's flanks from 0
            offsets = ((second - first[0] + math.pi) % (2 * math.pi)) / pitch
            frac = float(np.min(np.abs(((offsets + 0.5) % 1.0) - 0.5)))  # distance to a whole pitch
            assert frac == pytest.approx(0.5 if z_p % 2 == 0 else 0.0, abs=1e-12), z_p
    sun, ring = system.meshes["sun"]["table"], system.meshes["ring"]["table"]
    assert sun.contact_pairs(pitch_point_phase(sun)) == 1
    gamma = ring_sun_phase(sun, ring, train.planetary[0].planet.teeth)
    assert ring_sun_phase(sun, ring, 33) == pytest.approx((gamma + 0.5) % 1.0)
    n = system.n_dof
    aux = auxiliary_outputs(system, 0.0, np.zeros(n), np.zeros(n))
    assert aux["mesh_phase_stage_sun1"] == 0.0 and aux["mesh_phase_stage_ring1"] == pytest.approx(gamma, abs=1e-12)
