"""The paper's case: simulate the gearbox and plot the resonator signal a_r1 and its spectrum.

Marks the mesh frequency f_m and its harmonics, and bearing 1's cage frequency (FTF, what the
paper's Eq. 7 computes) and outer-race ball-pass frequency (BPFO).

    python examples/paper_case_spectrum.py [--t-end 2] [--speed-hz 30] [--coupling full] [--out .]
"""

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from exudyn_gearbox.parameters import load_run  # noqa: E402
from exudyn_gearbox.plotting import plot_spectrum, plot_time  # noqa: E402
from exudyn_gearbox.simulation import simulate, with_overrides  # noqa: E402


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--t-end", type=float, default=2.0, help="end time [s]")
    parser.add_argument("--speed-hz", type=float, default=30.0, help="input speed [Hz]")
    parser.add_argument("--coupling", choices=("full", "none"), default="full")
    parser.add_argument("--out", default=".", help="folder for paper_case_spectrum.png")
    args = parser.parse_args(argv)

    setup = with_overrides(load_run("default"), speed_hz=args.speed_hz,
                           t_end=args.t_end, coupling=args.coupling)
    result = simulate(setup)
    spectrum = result.spectrum("a_r1")
    f_m = result.metadata["mesh_frequency_hz"]
    bearing1 = result.metadata["bearing_frequencies_hz"][0]
    markers = {"f_m": f_m, "2 f_m": 2 * f_m, "3 f_m": 3 * f_m,
               "FTF bearing 1 (Eq. 7)": bearing1["ftf"], "BPFO bearing 1": bearing1["bpfo"]}

    fig, (ax_t, ax_f) = plt.subplots(2, 1, figsize=(10, 7))
    window = result.after(max(0.0, args.t_end - 0.05))
    plot_time(window, ["a_r1"], ax=ax_t)
    ax_t.set_ylabel("a_r1 [m/s$^2$]")
    ax_t.set_title(f"bearing-1 resonator acceleration, last 50 ms ({args.speed_hz:g} Hz, coupling {args.coupling})")
    plot_spectrum(spectrum, ax=ax_f, markers=markers, f_max=4.5 * f_m)
    ax_f.set_title(f"amplitude spectrum after t = {spectrum.t_start:.3g} s (Hann window)")
    fig.tight_layout()
    out = Path(args.out) / "paper_case_spectrum.png"
    fig.savefig(out, dpi=120)
    print(f"f_m = {f_m:.1f} Hz; largest lines:")
    for p in spectrum.peaks(6):
        print(f"  {p['freq_hz']:8.1f} Hz  {p['amplitude']:.4g} m/s^2")
    print(f"written {out}")
    return out


if __name__ == "__main__":
    main()
