"""A planetary stage with the paper's physics: the sun's net mesh loads and Parker's mesh-phasing rule.

Runs the shipped `planetary` set (3 planets, teeth 28 / 32 / 92, potential-energy meshes, Hertz
bearings; docs/planetary.md), prints each mesh's mean force against the torque balance and, for
the harmonics l f_m, the sun's net mesh torque and force next to what Parker's rule says (l z_s / N
an integer: torque; an integer +- 1: force), and plots the two spectra and the spectrum of the
ring sensor `sensor_stage` near the mesh frequency, where the planet-pass sidebands stand.

    python examples/planetary_stage.py [--t-end 0.4] [--planets 3] [--out .]
"""

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from exudyn_gearbox.analysis.planet_pass import in_sideband_family  # noqa: E402
from exudyn_gearbox.analysis.planetary_loads import member_mesh_loads, phasing_rule  # noqa: E402
from exudyn_gearbox.parameters import load_run  # noqa: E402
from exudyn_gearbox.parameters.planetary_kinematics import stage_geometry, stage_torques  # noqa: E402
from exudyn_gearbox.simulation import simulate, system_for, with_overrides  # noqa: E402

TRANSIENT = 0.1  # [s] left out of every mean and spectrum


def spectrum(x: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """(frequencies [Hz], amplitudes) of ``x`` with its mean removed (Hann window)."""
    x = x - x.mean()
    w = np.hanning(x.size)
    return np.fft.rfftfreq(x.size, dt), 2.0 * np.abs(np.fft.rfft(x * w)) / w.sum()


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--t-end", type=float, default=0.4, help="end time [s] (> 0.2)")
    parser.add_argument("--planets", type=int, default=3, help="3, 4 or 5 (the same teeth assemble)")
    parser.add_argument("--out", default=".", help="folder for planetary_stage.png")
    args = parser.parse_args(argv)

    setup = with_overrides(load_run("planetary"), {"planetary.stage.planets": args.planets}, t_end=args.t_end)
    result = simulate(setup)
    system = system_for(setup.params, setup.solver.t_end)
    train, stage = setup.params, setup.params.planetary[0]
    z_s, n = 28, stage.planets
    r_b = stage_geometry(train, stage).sun_base_radius
    t_sun = abs(stage_torques(train)[stage.sun])
    keep = result.time > TRANSIENT
    dt = result.time[1] - result.time[0]
    f_m, f_c = system.mesh_frequency, system.carrier_speed_hz

    print(f"mean mesh forces after {TRANSIENT} s (torque balance T_sun / (N r_b,sun) = {t_sun / (n * r_b):.1f} N):")
    for kind in ("sun", "ring"):
        means = [result.channels[f"mesh_force_stage_{kind}{k}"][keep].mean() for k in range(1, n + 1)]
        print(f"  {kind}-planet: " + ", ".join(f"{m:.1f} N" for m in means))

    loads = member_mesh_loads(system, result, "sun")
    f, torque = spectrum(loads["torque"][keep] / r_b, dt)
    _, force = spectrum(loads["force_x"][keep], dt)
    print(f"sun net mesh loads at l f_m (torque / r_b,sun and force x, N; z_s / N = {z_s}/{n}):")
    rows = []
    for harmonic in range(1, 7):
        i = int(np.argmin(np.abs(f - harmonic * f_m)))
        rule = phasing_rule(z_s, n, harmonic)
        rows.append((harmonic, torque[i - 2:i + 3].max(), force[i - 2:i + 3].max(), rule))
        print(f"  l = {harmonic}: torque {rows[-1][1]:8.3g} ({'present' if rule['torque'] else 'suppressed'}), "
              f"force {rows[-1][2]:8.3g} ({'present' if rule['force'] else 'suppressed'})")

    fig, axes = plt.subplots(3, 1, figsize=(10, 10))
    for ax, amplitude, key, title in ((axes[0], torque, "torque", "sun net mesh torque / r_b,sun"),
                                      (axes[1], force, "force", "sun net mesh force, x (carrier frame)")):
        ax.semilogy(f, amplitude, lw=0.8)
        for harmonic, *_, rule in rows:
            ax.axvline(harmonic * f_m, color="tab:green" if rule[key] else "tab:red", ls="--", lw=0.8)
        ax.set_xlim(0, 6.5 * f_m)
        ax.set_ylim(1e-4, None)
        ax.set_title(f"{title}: green = Parker's rule says present, red = suppressed")
        ax.set_ylabel("amplitude [N]")
    fs, sensor = spectrum(result.channels["sensor_stage"][keep], dt)
    band = (fs > f_m - 10 * f_c) & (fs < f_m + 10 * f_c)
    axes[2].semilogy(fs[band], sensor[band], lw=0.8)
    axes[2].set_ylim(1e-3, 3 * sensor[band].max())
    z_r = z_s + 2 * stage.planet.teeth
    for k in range(-9, 10):
        if in_sideband_family(z_r, n, 1, k):
            axes[2].axvline(f_m + k * f_c, color="tab:green", ls=":", lw=0.8)
    axes[2].set_xlim(f_m - 10 * f_c, f_m + 10 * f_c)
    axes[2].set_title("ring sensor near f_m: green = f_m + k f_c with (z_r + k) mod N = 0 (planet-pass sidebands)")
    axes[2].set_xlabel("frequency [Hz]")
    axes[2].set_ylabel("amplitude [N]")
    fig.tight_layout()
    out = Path(args.out) / "planetary_stage.png"
    fig.savefig(out, dpi=110)
    print(f"figure written: {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
