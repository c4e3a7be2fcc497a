"""The figure of ``analyze --orders --plot``: the reference speed over the record, and the order
spectrum with the named orders and the detected lines marked."""

from __future__ import annotations

import numpy as np

from exudyn_gearbox.analysis.diagnose import tex_unit


def plot_orders(result, analysis, path, force: bool = False, dpi: int = 120):
    """Figure of an :class:`~exudyn_gearbox.analysis.orders.OrderAnalysis` of ``result``.

    Top: the reference's speed [rev/s] against time, the analysed part unshaded. Bottom: the
    order spectrum (log amplitude) up to the largest line or ``max_order``, the harmonics of
    the mesh order dotted, the detected lines marked. Drawn on a
    :class:`matplotlib.figure.Figure` and written atomically (:func:`exudyn_gearbox.files.
    write_atomically`); returns the path.
    """
    from pathlib import Path

    from matplotlib.figure import Figure

    from exudyn_gearbox.errors import GearboxError
    from exudyn_gearbox.files import write_atomically

    path = Path(path)
    if not path.parent.is_dir():
        raise GearboxError(f"plot folder {str(path.parent)!r} does not exist")
    if path.exists() and not force:
        raise GearboxError(f"plot file {str(path)!r} exists; use --force to overwrite it")
    sp = analysis.spectrum
    ref, ch, unit = sp.reference, sp.channel, sp.unit
    fig = Figure(figsize=(12, 7.5))
    fig.subplots_adjust(left=0.08, right=0.78, top=0.95, bottom=0.08, hspace=0.75)
    grid = fig.add_gridspec(3, 1)
    ax = fig.add_subplot(grid[0, 0])
    t = result.time
    angle = np.asarray(result[ref], float)
    speed = np.abs(np.gradient(angle, t)) / (2.0 * np.pi)
    ax.plot(t, speed, lw=1.0, color="C0", label=f"speed of {ref}")
    if sp.t_start > float(t[0]):
        ax.axvspan(float(t[0]), sp.t_start, color="0.85", label="start-up transient\n(not analysed)")
    ax.set_xlim(float(t[0]), float(t[-1]))
    lo, hi = float(speed.min()), float(speed.max())
    pad = max(0.05 * (hi - lo), 0.05 * hi, 1e-9)
    ax.set_ylim(max(0.0, lo - pad), hi + pad)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("reference speed [rev/s]")
    ax.set_title(f"reference {ref}: {sp.revolutions:.4g} revolutions analysed, {sp.speed_range[0]:.4g} ... "
                 f"{sp.speed_range[1]:.4g} rev/s", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)

    ax = fig.add_subplot(grid[1:, 0])
    lines = analysis.lines
    top = max([ln.order for ln in lines] + [0.0])
    o_max = min(analysis.max_order, max(1.1 * top, 10.0 * sp.resolution))
    shown = (sp.order <= o_max) & (sp.order > 0.0)
    amp = np.maximum(sp.amplitude, 1e-300)
    ax.semilogy(sp.order[shown], amp[shown], lw=0.6, color="C0", label="order spectrum")
    mesh = analysis.named["carriers"].get("f_m")
    if mesh:
        for k in range(1, int(o_max // mesh) + 1):
            ax.axvline(k * mesh, color="0.4", ls=":", lw=0.8,
                       label=f"k x mesh order {mesh:.5g}" if k == 1 else None)
    if lines:
        ax.plot([ln.order for ln in lines], [ln.amplitude for ln in lines], "v", color="C3", ms=4,
                label=f"{len(lines)} largest lines")
        labelled: list[float] = []
        for ln in lines[:5]:  # the largest, where their labels do not overlap (8 % of the axis apart)
            if any(abs(ln.order - o) < 0.08 * o_max for o in labelled):
                continue
            labelled.append(ln.order)
            text = f"{ln.order:.4g}" + (f"\n{ln.cause}" if ln.cause else "")
            ax.annotate(text, (ln.order, ln.amplitude), textcoords="offset points", xytext=(4, 4), fontsize=7)
    ax.set_xlim(0.0, o_max)
    if shown.any():
        floor = float(np.median(amp[shown]))
        ax.set_ylim(max(floor / 10.0, float(amp[shown].max()) * 1e-7), float(amp[shown].max()) * 10.0)
    ax.set_xlabel(f"order [cycles per revolution of {ref}]")
    ax.set_ylabel(f"{ch} amplitude [{tex_unit(unit)}]")
    ax.set_title(f"order spectrum of {ch} (computed order tracking, Hann window)\norder resolution "
                 f"{sp.resolution:.4g} = 1 / {sp.revolutions:.4g} revolutions; {sp.samples_per_revolution} samples "
                 f"per revolution; Nyquist order {sp.nyquist_order:.4g}", fontsize=10)
    ax.grid(alpha=0.3, which="both", lw=0.4)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    return write_atomically(path, lambda fh: fig.savefig(fh, format=path.suffix.lstrip(".").lower(), dpi=dpi),
                            force=True, option="--plot")
