"""Localized bearing faults: expected signatures checked on simulated signals (prints, writes
JSON and a figure).

Runs :func:`exudyn_gearbox.report.fault_signatures.run_fault_cases` on the default set (bearing 1,
1 mm x 5 um spalls, e_m = 1 um, 1.2 s at 1e-5 s, the first 0.2 s dropped) and draws the
squared envelope spectra of the resonator acceleration with the expected lines marked.

Usage::

    python validation/fault_signatures.py [--t-end 1.2] [--te-amplitude 1e-6]
        [--out validation/fault_signatures.json] [--figure validation/fault_signatures.png]
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--t-end", type=float, default=1.2)
    parser.add_argument("--te-amplitude", type=float, default=1e-6, help="e_m [m] (the set's: 20e-6)")
    parser.add_argument("--out", default=str(Path(__file__).with_name("fault_signatures.json")))
    parser.add_argument("--figure", default=str(Path(__file__).with_name("fault_signatures.png")))
    args = parser.parse_args(argv)

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from exudyn_gearbox.report.fault_signatures import run_fault_cases
    from exudyn_gearbox.files import write_text_atomically
    from exudyn_gearbox.parameters import load_run

    res = run_fault_cases(load_run("default"), t_end=args.t_end, te_amplitude=args.te_amplitude,
                          progress=lambda f: print(f"  {100 * f:.0f} %", file=sys.stderr))
    freqs = res.pop("frequencies")
    fig, axes = plt.subplots(len(res), 1, figsize=(9, 2.6 * len(res)), sharex=True)
    summary = {"frequencies_hz": freqs, "t_end_s": args.t_end, "te_amplitude_m": args.te_amplitude, "cases": {}}
    for ax, (location, ev) in zip(axes, res.items()):
        ses, healthy = ev.pop("ses"), ev["healthy"].pop("ses")
        keep = ses.frequency <= 400.0
        ax.semilogy(healthy.frequency[keep], healthy.amplitude[keep], color="0.6", lw=0.8, label="healthy")
        ax.semilogy(ses.frequency[keep], ses.amplitude[keep], lw=0.8, label=f"{location} spall")
        for k, ln in enumerate(ev["lines"]):
            ax.axvline(ln["nominal_hz"], color="r", ls=":", lw=0.8)
            ax.annotate(ln["name"], (ln["nominal_hz"], ln["amplitude"] * 4.0 ** (k % 2)), fontsize=7, color="r")
        ax.set_ylabel(f"SES of a_r1 [{ev['unit']}]", fontsize=8)
        ax.set_title(f"{location}: expected {ev['expected']} -> {'found' if ev['pass'] else 'NOT found'}", fontsize=9)
        ax.legend(fontsize=7, loc="upper right")
        summary["cases"][location] = {k: v for k, v in ev.items() if k != "healthy"}
        print(f"{location:5s} pass={ev['pass']}  impulse spacing {ev['impulses']['spacing_s'] * 1e3:.2f} ms "
              f"(expected {ev['impulses']['expected_spacing_s'] * 1e3:.2f} ms)")
        for ln in ev["lines"]:
            print(f"    {ln['name']:10s} {ln['nominal_hz']:8.2f} Hz  SNR {ln['snr']:8.1f} "
                  f"(threshold {ev['threshold']:.1f})  x{ln['rise_over_healthy']:.3g} over healthy")
    axes[-1].set_xlabel("frequency [Hz]")
    fig.tight_layout()
    fig.savefig(args.figure, dpi=110)
    write_text_atomically(args.out, json.dumps(summary, indent=2) + "\n", True, "--out")
    return summary


if __name__ == "__main__":
    main()
