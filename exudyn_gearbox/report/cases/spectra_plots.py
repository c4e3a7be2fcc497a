"""Figures of the spectra case: time signal, spectrum (bearing and mesh ranges), sideband zooms,
order axis at every speed. The bearings marked are the signal's (bearing 1) and the first one on
the other shaft; the mesh orders are z1, 2 z1, 3 z1 of the set."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from exudyn_gearbox.report.cases._common import SIGNAL_BEARING, bearing_label, other_shaft_bearing, save


def _bearing_marks(run):
    """(label, frequency [Hz], colour, line style) of the bearing lines drawn in the bearing range."""
    bf = run["bearing_frequencies"]
    b1, lab1 = bf[SIGNAL_BEARING], bearing_label(SIGNAL_BEARING)
    marks = [("f$_{r1}$", run["f_r1"], "0.4", ":"), (f"FTF {lab1} (Eq. 7)", b1["ftf"], "C2", "--"),
             (f"BPFO {lab1}", b1["bpfo"], "C3", "--"), (f"2 BPFO {lab1}", 2 * b1["bpfo"], "C3", ":")]
    j = other_shaft_bearing(run)
    if j is not None:
        marks.append((f"BPFO {bearing_label(j)}", bf[j]["bpfo"], "C4", "--"))
    marks.append((f"BPFI {lab1}", b1["bpfi"], "C5", "--"))
    return marks


def _time_figure(out_dir, rc, rd):
    fig, ax = plt.subplots(2, 1, figsize=(9, 5.2), sharex=True, sharey=True)
    for a, run, text in ((ax[0], rc, "coupled"), (ax[1], rd, "decoupled (Sawalhi-type)")):
        a.plot(run["segment"]["time"] * 1e3, run["segment"]["a_r1"], lw=0.6, color="C0" if text == "coupled" else "C1")
        a.set_ylabel("a$_{r1}$ [m/s$^2$]")
        a.set_title(f"{text}, f$_{{r1}}$ = {rc['f_r1']:g} Hz", fontsize=10)
        a.grid(alpha=0.3)
    ax[1].set_xlabel(f"time after the transient ({rc['transient_s']:.3g} s) [ms]; one input-shaft revolution = "
                     f"{rc['teeth_pinion']} mesh periods")
    fig.tight_layout()
    return {"file": save(fig, out_dir, "fig8_time.png"),
            "caption": "Resonator acceleration a_r1 (the paper's signal) over one input-shaft revolution."}


def _spectrum_figure(out_dir, rc, rd):
    f_m = rc["f_m"]
    fig, axes = plt.subplots(2, 2, figsize=(10, 6.6), sharey=True, gridspec_kw={"width_ratios": (1, 2.2)})
    low = _bearing_marks(rc)
    f_low = 2.2 * rc["bearing_frequencies"][SIGNAL_BEARING]["bpfo"] + 10
    for row, (run, text, color) in enumerate(((rc, "coupled", "C0"), (rd, "decoupled (Sawalhi-type)", "C1"))):
        s = run["spectrum"]
        for col, (lo, hi) in enumerate(((0.0, f_low), (0.0, 3.3 * f_m))):
            a = axes[row, col]
            m = (s.frequency >= lo) & (s.frequency <= hi)
            a.semilogy(s.frequency[m], np.maximum(s.amplitude[m], 1e-12), lw=0.6, color=color)
            a.set_xlim(lo, hi)
            a.grid(alpha=0.3)
            if col == 0:
                for label, f, c, ls in low:
                    a.axvline(f, color=c, ls=ls, lw=0.9, alpha=0.8, label=label)
                a.set_ylabel(f"{text}\namplitude of a$_{{r1}}$ [m/s$^2$]")
            else:
                for mult in (1, 2, 3):
                    a.axvline(mult * f_m, color="k", ls="--", lw=0.7, alpha=0.6)
                    a.text(mult * f_m, 0.98, f" {mult if mult > 1 else ''} f$_m$", transform=a.get_xaxis_transform(),
                           va="top", ha="left", fontsize=8)
        floor = max(1e-7, np.percentile(s.amplitude[s.frequency <= 3.3 * f_m], 2) / 3)
        axes[row, 0].set_ylim(bottom=floor)
    axes[0, 0].legend(fontsize=7, loc="upper right", ncol=1, framealpha=0.9)
    axes[1, 0].set_xlabel("frequency [Hz] (bearing range)")
    axes[1, 1].set_xlabel("frequency [Hz] (mesh range)")
    fig.suptitle(f"Amplitude spectrum of a$_{{r1}}$ at f$_{{r1}}$ = {rc['f_r1']:g} Hz "
                 f"(Hann, {rc['spectrum'].t_end - rc['spectrum'].t_start:.3g} s after the transient, "
                 f"resolution {rc['spectrum'].resolution:.3g} Hz)", fontsize=10)
    fig.tight_layout()
    names = ", ".join(label for label, *_ in low[1:])
    return {"file": save(fig, out_dir, "fig8_spectrum.png"),
            "caption": f"Spectra of a_r1, coupled (top) and decoupled (bottom). Left: the bearing range with f_r1, "
            f"{names} (FTF is the paper's Eq. 7 'f_o'); right: the mesh range with f_m, 2 f_m, 3 f_m."}


def _sideband_figure(out_dir, rc, rd, sb_base):
    f_m, f_r1 = rc["f_m"], rc["f_r1"]
    fig, axes = plt.subplots(2, 1, figsize=(9, 7))
    for a, (label, mult) in zip(axes, (("fm", 1), ("2fm", 2))):
        fc = mult * f_m
        for run, color, text in ((rd, "C1", "decoupled"), (rc, "C0", "coupled")):
            s = run["spectrum"]
            m = (s.frequency >= fc - 0.45 * f_m) & (s.frequency <= fc + 0.45 * f_m)
            a.semilogy(s.frequency[m], np.maximum(s.amplitude[m], 1e-12), lw=0.6, color=color, label=text,
                       alpha=0.9 if text == "coupled" else 0.7)
        for i, fam in enumerate(sb_base[label]["families"][:3]):
            for ln in fam["lines"]:
                a.plot(ln["freq_hz"], ln["amplitude"], marker="v^s"[i], ls="none", color=f"C{i + 2}", ms=5,
                       label=(f"family {i + 1}: spacing {fam['spacing_hz']:.2f} Hz = {fam['match'] or '?'}"
                              if ln is fam["lines"][0] else None))
        for n in range(-5, 6):
            if n:
                a.axvline(fc + n * f_r1, color="0.6", ls=":", lw=0.7)
        a.axvline(fc, color="k", ls="--", lw=0.7)
        a.set_xlim(fc - 0.45 * f_m, fc + 0.45 * f_m)
        a.set_ylabel("amplitude of a$_{r1}$ [m/s$^2$]")
        carrier = "f$_m$" if mult == 1 else "2 f$_m$"
        a.set_title(f"around {carrier} = {fc:g} Hz; dotted: the paper's {carrier} ± k f$_{{r1}}$", fontsize=10)
        a.grid(alpha=0.3)
        a.legend(loc="upper right", fontsize=7)
    axes[1].set_xlabel("frequency [Hz]")
    fig.tight_layout()
    return {"file": save(fig, out_dir, "fig8_sidebands.png"),
            "caption": "Sidebands around f_m and 2 f_m; markers: the sideband families identified in the coupled "
            "spectrum, with the spacing estimated from the spectrum and the candidate it matches."}


def _order_figure(out_dir, runs, speeds):
    z1 = runs[(speeds[0], "full")]["teeth_pinion"]
    order_max = 3.26 * z1
    fig, axes = plt.subplots(len(speeds), 1, figsize=(9, 2.1 * len(speeds) + 1), sharex=True, sharey=True)
    axes = np.atleast_1d(axes)
    lab1 = bearing_label(SIGNAL_BEARING)
    for a, s_hz in zip(axes, speeds):
        for coupling, color, text in (("none", "C1", "decoupled"), ("full", "C0", "coupled")):
            sp = runs[(s_hz, coupling)]["spectrum"]
            m = sp.order <= order_max
            a.semilogy(sp.order[m], np.maximum(sp.amplitude[m], 1e-12), lw=0.45, color=color, label=text,
                       alpha=0.9 if coupling == "full" else 0.6)
        bf = runs[(s_hz, "full")]["bearing_frequencies"][SIGNAL_BEARING]
        f_r1 = runs[(s_hz, "full")]["f_r1"]
        for o in (z1, 2 * z1, 3 * z1):
            a.axvline(o, color="k", ls="--", lw=0.6, alpha=0.6)
        a.axvline(bf["bpfo"] / f_r1, color="C3", ls="--", lw=0.6, alpha=0.7)
        a.axvline(bf["ftf"] / f_r1, color="C2", ls="--", lw=0.6, alpha=0.7)
        a.set_ylabel("a$_{r1}$ [m/s$^2$]")
        a.text(0.005, 0.92, f"f$_{{r1}}$ = {s_hz:g} Hz", transform=a.transAxes, fontsize=9, va="top",
               bbox=dict(fc="white", ec="0.8"))
        a.grid(alpha=0.3)
        a.set_ylim(bottom=1e-5)
    axes[0].legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel(f"order F / f$_{{r1}}$ [-]   (dashed: orders {z1}, {2 * z1}, {3 * z1} = f$_m$, 2 f$_m$, "
                        f"3 f$_m$; red: BPFO {lab1}; green: FTF {lab1})")
    axes[-1].set_xlim(0, order_max)
    fig.tight_layout()
    return {"file": save(fig, out_dir, "fig10_orders.png"),
            "caption": f"Spectra of a_r1 on the order axis at {', '.join(f'{s:g}' for s in speeds)} Hz; f_m sits "
            f"at order {z1} at every speed."}


def figures(out_dir, runs: dict, sb_base: dict) -> list:
    """The four figures (:class:`~exudyn_gearbox.report.protocol.Figure`) of the spectra case."""
    from exudyn_gearbox.report.protocol import Figure

    speeds = sorted({s for s, _ in runs})
    rc, rd = runs[(speeds[0], "full")], runs[(speeds[0], "none")]
    made = [_time_figure(out_dir, rc, rd), _spectrum_figure(out_dir, rc, rd),
            _sideband_figure(out_dir, rc, rd, sb_base), _order_figure(out_dir, runs, speeds)]
    return [Figure(f["file"], f["caption"]) for f in made]
