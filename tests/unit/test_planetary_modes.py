"""The planetary model in the carrier frame (issue 26): Lin & Parker's modes at standstill, the
frame terms at speed, and ``modes --speed-hz 0`` for every train."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from exudyn_gearbox.model.components import Component, LinearLink, assemble
from exudyn_gearbox.model.linearization import state_matrix
from exudyn_gearbox.model.system import build_system
from exudyn_gearbox.modal import modes, standstill_system
from exudyn_gearbox.parameters.loading import load_run
from exudyn_gearbox.parameters.train_overrides import override_train

# Lin & Parker (1999), Table 1 system: their published frequencies [Hz] (Table 1 there)
LP_ROTATIONAL = (1475.7, 1930.3, 2658.3, 7462.8, 11775.3)
LP_TRANSLATIONAL = (743.2, 1102.4, 1896.0, 2276.4, 6986.3, 9647.9)
LP_PLANET_MODES_4 = (1808.2, 5963.8, 6981.7)
# The paper prints 0.1 Hz (6.7e-5 of 743 Hz at most) and the inertias have 5 digits
# (5e-5 of J, 2.5e-5 of a frequency): 2e-4 holds both with margin (the done-means asks 1e-3).
LP_TOLERANCE = 2e-4
ELASTIC_HZ = 100.0  # below: the drive and load rotors' modes, 1e-9 kg m^2 on 1e-6 N m/rad (5 Hz)


@pytest.fixture(scope="module")
def lp_modes():
    return modes(standstill_system(load_run("lin_parker_1999").params))


def _near(modes_list, f):
    return [m for m in modes_list if abs(m.frequency_hz / f - 1) < LP_TOLERANCE]


def test_lin_parker_three_planets(lp_modes):
    elastic = [m for m in lp_modes.modes if m.frequency_hz > ELASTIC_HZ]
    assert len(elastic) == 17  # 18 DOFs of their model, one rigid rotation
    for f in LP_ROTATIONAL:
        (mode,) = _near(elastic, f)
        assert mode.description.startswith("rotational:")
    for f in LP_TRANSLATIONAL:
        pair = _near(elastic, f)
        assert len(pair) == 2 and all(m.description.startswith("translational:") for m in pair)
    rotors = [m for m in lp_modes.modes if m.frequency_hz <= ELASTIC_HZ]
    # sqrt(k / J) / 2 pi of the tiny rotors (each on the large members: their own frequency)
    assert [m.frequency_hz for m in rotors] == pytest.approx([math.sqrt(1e-6 / 1e-9) / (2 * math.pi)] * 2, rel=1e-3)


def _four_planets():
    """Lin & Parker's system with four planets: teeth that assemble ((30 + 110) / 4 = 35), the
    inertias their J / r^2 times the new radii (their model is in u = r_b theta: the radii do
    not enter), the ring's torsion their k_ru r_b^2."""
    c = math.cos(math.radians(24.6))
    r_p, r_r, r_c = 1e-3 * 40 * c, 1e-3 * 110 * c, 1e-3 * 70
    lp = load_run("lin_parker_1999").params
    return override_train(lp, {"planetary.stage.planets": 4, "planetary.stage.planet.teeth": 40,
                               "gears.ring.teeth": 110, "planetary.stage.planet.inertia": 0.61 * r_p ** 2,
                               "gears.ring.inertia": 3.0 * r_r ** 2, "shafts.carrier.inertia": 6.29 * r_c ** 2,
                               "shafts.ring.torsional_support_stiffness": 1e9 * r_r ** 2})


def test_lin_parker_four_planets_planet_modes():
    result = modes(standstill_system(_four_planets()))
    for f in LP_PLANET_MODES_4:
        (mode,) = _near(result.modes, f)  # N - 3 = 1 planet mode at each frequency
        assert mode.description.startswith("planet mode:")
    # the rotational modes stay single, the translational doubled (their classes hold for N = 4)
    kinds = [m.description.split(":")[0] for m in result.modes if m.frequency_hz > ELASTIC_HZ]
    assert kinds.count("planet mode") == 3 and kinds.count("rotational") == 5 and kinds.count("translational") == 12


def test_planet_modes_do_not_need_equal_spacing():
    """In a planet mode the sun, ring and carrier stand still and each planet moves on its own
    bearing and meshes, whose equations in the planet's radial and tangential directions do not
    involve psi: the frequencies are the same at unequal assembling angles, here 0, 87.4, 180,
    270 deg (multiples of 360 / 140 deg: 0, 34, 70, 105)."""
    angles = [360.0 * k / 140 for k in (0, 34, 70, 105)]
    result = modes(standstill_system(override_train(_four_planets(), {"planetary.stage.angles_deg": angles})))
    for f in LP_PLANET_MODES_4:
        assert len(_near(result.modes, f)) == 1


def test_carrier_frame_terms_of_one_body():
    """One body on an isotropic spring k, seen from a frame turning at Omega: the frequencies
    are |omega_0 -+ Omega| (a fixed circular whirl seen from the turning frame), omega_0 =
    sqrt(k / m). Checks the signs and sizes of the Coriolis and centripetal blocks."""
    from exudyn_gearbox.model.planetary import PlanetarySystem, _body
    from exudyn_gearbox.model.planetary_terms import frame_blocks

    m, k, omega = 2.0, 8e6, 2 * math.pi * 50.0
    parts = [_body("b", "b", m, 1.0),
             Component("spring", links=(LinearLink("kx", "x_b", None, k, 0.0), LinearLink("ky", "y_b", None, k, 0.0),
                                        LinearLink("kt", "theta_b", None, 1.0, 0.0)),
                       blocks=tuple(frame_blocks("b", ("x_b", "y_b"), m, omega, 0.0)))]
    s = PlanetarySystem(params=None, assembly=assemble(parts), geometry=None, mesh_table=None, hertz_constants=(),
                        mesh_damping=0.0)
    lam = np.linalg.eigvals(state_matrix(s.mass_matrix, s.stiffness_matrix, s.damping_matrix))
    f = np.sort(np.abs(lam.imag[lam.imag > 1.0]))
    w0 = math.sqrt(k / m)
    assert f == pytest.approx(sorted([w0 - omega, w0 + omega]), rel=1e-10)  # [rad/s]; torsion at 1 rad/s left out


def test_at_speed_the_planets_carry_the_frame_terms():
    """At the operating point (sun 10 Hz, carrier 10 x 30 / 138 Hz) each planet's x-y block has
    the Coriolis 2 m Omega, the centripetal -m Omega^2, and its load m Omega^2 R_c e_psi."""
    s = build_system(load_run("lin_parker_1999").params)
    omega = 2 * math.pi * 10.0 * 30 / 138
    ix = s.dofs.index
    x, y = ix("x_stage_p2"), ix("y_stage_p2")
    assert s.damping_matrix[y, x] == pytest.approx(2 * 0.66 * omega, rel=1e-12)
    assert s.damping_matrix[x, y] == pytest.approx(-2 * 0.66 * omega, rel=1e-12)
    k_rest = standstill_system(s.params).stiffness_matrix
    assert s.stiffness_matrix[x, x] - k_rest[x, x] == pytest.approx(-0.66 * omega ** 2, rel=1e-9)
    psi = 2 * math.pi / 3
    assert s.load_vector[y] == pytest.approx(0.66 * omega ** 2 * 0.069 * math.sin(psi), rel=1e-12)
    at_speed = modes(s)  # the carrier's rotation enters: the translational pairs split
    f743 = [m.frequency_hz for m in at_speed.modes if 700 < m.frequency_hz < 800]
    assert len(f743) == 2 and abs(f743[1] - f743[0]) > 1.0


def test_modes_speed_zero_cli_planetary_and_paper(run_cli, default_system):
    proc = run_cli("modes", "--params", "lin_parker_1999", "--speed-hz", "0", "--json")
    assert proc.returncode == 0, proc.stderr
    freqs = [m["frequency_hz"] for m in json.loads(proc.stdout)["modes"]]
    for f in LP_ROTATIONAL + LP_TRANSLATIONAL:
        assert min(abs(np.array(freqs) / f - 1)) < LP_TOLERANCE
    # the paper's format: rigid shafts have no speed-dependent linear terms, so standstill is
    # the set's own linearisation
    at_rest = run_cli("modes", "--speed-hz", "0", "--json")
    at_speed = run_cli("modes", "--json")
    assert at_rest.returncode == 0, at_rest.stderr
    assert json.loads(at_rest.stdout) == json.loads(at_speed.stdout)
    text = run_cli("modes", "--params", "lin_parker_1999", "--speed-hz", "0").stdout
    assert "at standstill" in text and "rotational: " in text and "translational: " in text


def test_standstill_drops_the_gyroscopic_part():
    """A beam train at standstill: no gyroscopic coupling, so its damping matrix is symmetric
    (the gyroscopic part is antisymmetric); at speed it is not."""
    params = load_run("two_stage_beam").params
    at_speed = build_system(params)
    rest = standstill_system(params)
    c, c0 = at_speed.damping_matrix, rest.damping_matrix
    assert np.max(np.abs(c - c.T)) > 1e-6 * np.max(np.abs(c))
    assert np.max(np.abs(c0 - c0.T)) <= 1e-12 * np.max(np.abs(c0))


def test_at_speed_the_free_rotation_stays_free():
    """Turning the whole stage by a constant angle is an equilibrium at any speed (symmetry), so
    the zero eigenvalue of the free rotation persists in the carrier frame: with the pins'
    centrifugal preload turning with the carrier it is below 1e-3 rad/s (first order in
    m Omega^2 / k_p = 1e-6 of the 1.76 N m/rad the planets' centripetal term alone would leave
    as a negative stiffness, an unstable real pair at 5.8 1/s); no mode is unstable."""
    s = build_system(load_run("lin_parker_1999").params)
    lam = np.linalg.eigvals(state_matrix(s.mass_matrix, s.stiffness_matrix, s.damping_matrix))
    assert np.sort(np.abs(lam))[0] < 1e-3
    assert np.max(lam.real) < 1e-3
    assert not modes(s).overdamped


@pytest.mark.parametrize("backend", ["numpy", "exudyn"])
def test_the_done_means_command_on_a_users_copy(run_cli, tmp_path, backend):
    """`modes --params lin_parker_1999.toml --speed-hz 0 --json` on a user's copy of the
    issue's file, both backends: Lin & Parker's frequencies, each mode with its class."""
    if backend == "exudyn":
        pytest.importorskip("exudyn")
    import exudyn_gearbox

    source = Path(exudyn_gearbox.__file__).parent / "parameters" / "sets" / "lin_parker_1999.toml"
    copy = tmp_path / "lin_parker_1999.toml"
    copy.write_text(source.read_text(encoding="utf-8"), encoding="utf-8")
    proc = run_cli("modes", "--params", str(copy), "--speed-hz", "0", "--json", "--backend", backend)
    assert proc.returncode == 0, proc.stderr
    found = json.loads(proc.stdout)["modes"]
    elastic = [m for m in found if m["frequency_hz"] > ELASTIC_HZ]
    for f, kind in [(f, "rotational") for f in LP_ROTATIONAL] + [(f, "translational") for f in LP_TRANSLATIONAL]:
        near = [m for m in elastic if abs(m["frequency_hz"] / f - 1) < LP_TOLERANCE]
        assert near and all(m["description"].startswith(kind + ":") for m in near)
    assert len(elastic) == 17 and max(m["frequency_hz"] for m in elastic) < 15e3
    missing = run_cli("modes", "--params", "lin_parker_1999.toml", "--speed-hz", "0")
    assert missing.returncode != 0 and "--params lin_parker_1999" in missing.stderr


def test_the_loaded_flanks_follow_the_torque(monkeypatch):
    """The sun's external torque picks the flanks: counterclockwise for the sun driven
    counterclockwise (Lin & Parker's example), clockwise for a sun braked as the load of a
    carrier input (a wind-turbine stage). The frequencies test the flanks' consistency: with
    the ring's flank alone reversed (psi_rn = psi - alpha) Lin & Parker's frequencies are missed."""
    import exudyn_gearbox.model.planetary as planetary
    from exudyn_gearbox.parameters.planetary_kinematics import stage_geometry, sun_torque_sense
    from exudyn_gearbox.parameters.train_loading import train_from_toml
    from exudyn_gearbox.parameters.train_overrides import train_document

    lp = load_run("lin_parker_1999").params
    assert sun_torque_sense(lp, lp.stage("stage")) == 1.0
    raw = train_document(lp)
    raw["operating"].update(input_shaft="carrier", load_shaft="sun")
    shafts = {s["name"]: s for s in raw["shafts"]}
    for shaft, old, new in (("sun", "drive", "load"), ("carrier", "load", "drive")):
        for key in ("inertia", "torsional_stiffness", "torsional_damping"):
            shafts[shaft][f"{new}_{key}"] = shafts[shaft].pop(f"{old}_{key}")
    wind = train_from_toml(raw, "wind")
    assert sun_torque_sense(wind, wind.stage("stage")) == -1.0
    geo = stage_geometry(lp, lp.stage("stage"))
    a, c = math.radians(24.6), math.cos(math.radians(24.6))
    assert planetary.mesh_geometry("sun", 0.0, geo, -1.0)["d"] == pytest.approx([math.sin(a), -c], abs=1e-15)
    assert planetary.mesh_geometry("ring", 0.0, geo, -1.0)["d"] == pytest.approx([math.sin(a), c], abs=1e-15)
    # the mirror image: the same frequencies
    mirrored = [m.frequency_hz for m in modes(standstill_system(wind)).modes if m.frequency_hz > ELASTIC_HZ]
    assert mirrored == pytest.approx([m.frequency_hz for m in modes(standstill_system(lp)).modes
                                      if m.frequency_hz > ELASTIC_HZ], rel=1e-9)
    real = planetary.mesh_geometry

    def ring_flank_reversed(kind, psi, geo, sense=1.0):
        return real(kind, psi, geo, -sense if kind == "ring" else sense)

    monkeypatch.setattr(planetary, "mesh_geometry", ring_flank_reversed)
    wrong = [m.frequency_hz for m in modes(standstill_system(lp)).modes if m.frequency_hz > ELASTIC_HZ]
    missed = [f for f in LP_ROTATIONAL + LP_TRANSLATIONAL if not any(abs(w / f - 1) < LP_TOLERANCE for w in wrong)]
    assert len(missed) >= 3


def test_campbell_from_standstill(run_cli, tmp_path):
    """A Campbell diagram may start at standstill: its row 0 has f_m 0 and Lin & Parker's
    doubled 743.2 Hz pair, which the carrier's rotation splits as the speed rises."""
    plot = tmp_path / "campbell.png"
    proc = run_cli("modes", "--params", "lin_parker_1999", "--speed-hz", "0", "10", "20", "--json", "--plot", plot)
    assert proc.returncode == 0, proc.stderr
    rows = json.loads(proc.stdout)["speeds"]
    assert [r["input_speed_hz"] for r in rows] == [0.0, 10.0, 20.0] and rows[0]["mesh_frequency_hz"] == 0.0
    assert rows[1]["mesh_frequency_hz"] == pytest.approx(108 * 10.0 * 30 / 138, rel=1e-14)
    split = [np.diff([m["frequency_hz"] for m in r["modes"] if 700 < m["frequency_hz"] < 800])[0] for r in rows]
    assert split[0] < 1e-6 * 743 and 0 < split[1] < split[2]
    assert plot.stat().st_size > 10000


def test_a_planet_bearing_too_soft_for_the_centrifugal_force_is_refused():
    from exudyn_gearbox.errors import ParameterError

    soft = override_train(load_run("lin_parker_1999").params, {"planetary.stage.planet_bearing.stiffness": 100.0})
    omega = 2 * math.pi * 10.0 * 30 / 138
    with pytest.raises(ParameterError, match=rf"needs > m Omega\^2 = {0.66 * omega ** 2:.4g} N/m"):
        build_system(soft)
    assert standstill_system(soft).n_dof == 20  # at rest it holds


def test_five_planets_have_two_planet_modes_at_each_frequency():
    """N = 5 (z_s 35, z_p 40, z_r 115: (35 + 115) / 5 = 30; R_c 75 mm keeps the tip circles
    apart): Lin & Parker's planet modes come N - 3 = 2 times each, at the four-planet
    frequencies (a planet mode holds the central members still, so it does not see N or z_s;
    the planets' J / r^2 and the meshes are those of the four-planet case)."""
    c = math.cos(math.radians(24.6))
    r_s, r_p, r_r, r_c = 1e-3 * 35 * c, 1e-3 * 40 * c, 1e-3 * 115 * c, 1e-3 * 75
    train = override_train(load_run("lin_parker_1999").params, {
        "planetary.stage.planets": 5, "gears.sun.teeth": 35, "planetary.stage.planet.teeth": 40,
        "gears.ring.teeth": 115,
        "gears.sun.inertia": 0.39 * r_s ** 2, "planetary.stage.planet.inertia": 0.61 * r_p ** 2,
        "gears.ring.inertia": 3.0 * r_r ** 2, "shafts.carrier.inertia": 6.29 * r_c ** 2,
        "shafts.ring.torsional_support_stiffness": 1e9 * r_r ** 2})
    result = modes(standstill_system(train))
    for f in LP_PLANET_MODES_4:
        near = _near(result.modes, f)
        assert len(near) == 2 and all(m.description.startswith("planet mode:") for m in near)
