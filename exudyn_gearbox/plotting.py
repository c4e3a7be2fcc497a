"""Matplotlib figures of results and spectra (used by results, examples and the report).

Importing this module does not import pyplot or select a matplotlib backend: pyplot is imported
when a function has to create its own axes, with whatever backend the process has chosen. Code
that writes figures without a display (the report) selects ``Agg`` itself.
"""

from __future__ import annotations

from exudyn_gearbox.outputs import unit_by_prefix


def unit_of(name: str) -> str:
    """SI unit of a channel by its name prefix, for results saved without a channel registry
    (:func:`exudyn_gearbox.outputs.unit_by_prefix`; ``"?"`` for a name this package does not produce)."""
    return unit_by_prefix(name) or "?"


def _label_unit(unit: str) -> str:
    """A unit for an axis label (mathtext exponents)."""
    return unit.replace("^2", "$^2$")


def _new_axes():
    import matplotlib.pyplot as plt

    _, ax = plt.subplots(figsize=(8, 3.5))
    return ax


def plot_time(result, names=("a_r1",), ax=None):
    """Plot channels against time; returns the axes."""
    if ax is None:
        ax = _new_axes()
    for name in names:
        ax.plot(result.time, result[name], lw=0.6, label=f"{name} [{_label_unit(result.unit(name))}]")
    ax.set_xlabel("time [s]")
    ax.legend(loc="upper right", fontsize=8)
    ax.grid(alpha=0.3)
    return ax


def plot_spectrum(spectrum, ax=None, markers=None, axis="hz", f_max=None, label=None, **kw):
    """Plot an amplitude spectrum; ``markers`` maps label -> frequency [Hz] drawn as lines."""
    if ax is None:
        ax = _new_axes()
    x = spectrum.frequency if axis == "hz" else spectrum.order
    ax.plot(x, spectrum.amplitude, lw=0.7, label=label, **kw)
    scale = 1.0 if axis == "hz" else 1.0 / spectrum.input_speed
    for i, (text, f) in enumerate((markers or {}).items()):
        ax.axvline(f * scale, color=f"C{(i % 8) + 1}", ls="--", lw=0.8, alpha=0.8, label=text)
    if f_max is not None:
        ax.set_xlim(0, f_max * scale)
    ax.set_xlabel("frequency [Hz]" if axis == "hz" else "order [-] (F / f$_{r1}$)")
    ax.set_ylabel(f"amplitude of {spectrum.channel} [{_label_unit(spectrum.unit)}]")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper right", fontsize=7)
    return ax
