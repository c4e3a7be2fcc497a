"""The ``analyze`` command: its inputs checked against the result file, the diagnosis of one
channel (or, with ``--orders``, its order spectrum), and either as text for people (the CLI
prints it, or the JSON of :func:`analyze_file`; docs/analysis.md)."""

from __future__ import annotations

from pathlib import Path

from exudyn_gearbox.analysis.diagnose import diagnose, parse_band, plot_diagnosis, public
from exudyn_gearbox.analysis.orders import DEFAULT_REFERENCE, ORDERS_SCHEMA
from exudyn_gearbox.errors import GearboxError, ParameterError

MIN_SAMPLES = 32
"""Samples a channel needs for a diagnosis [-]."""


UNRESOLVED_SHOWN = 5
"""The readable summary lists this many unresolved pairs of named frequencies (those that need
the longest runs), then their count: a planetary stage's registry has 20-odd lines and 80 pairs
of them can lie within 2.5 bins of a short run."""

def analyze_file(run, channel: str, envelope: str | None = None, transient: float | None = None,
                 plot=None, force: bool = False, orders: bool = False, reference: str | None = None,
                 max_order: float | None = None, ordergram=None, ordergram_axis: str | None = None) -> dict:
    """The diagnosis of ``channel`` of the saved result ``run`` (``.npz``), as the JSON of
    ``analyze --json``: ``envelope`` a band ``"LOW-HIGH"`` [Hz] or ``"auto"`` (the fast
    kurtogram's), ``transient`` [s] the start of the analysed part, ``plot`` a figure path
    (``.png``, ``.pdf``, ``.svg``). Every input is checked against the file before any work;
    a problem raises :class:`~exudyn_gearbox.errors.GearboxError` naming the option.

    With ``orders``: the order spectrum instead (:func:`orders_file`, ``reference``,
    ``max_order``, ``ordergram`` and ``ordergram_axis`` belong to it)."""
    from exudyn_gearbox.outputs import nearest_names
    from exudyn_gearbox.results import SimulationResult

    if orders:
        return orders_file(run, channel, reference=reference, max_order=max_order, envelope=envelope,
                           transient=transient, plot=plot, force=force, ordergram=ordergram,
                           ordergram_axis=ordergram_axis)
    for option, value in (("--reference", reference), ("--max-order", max_order), ("--ordergram", ordergram),
                          ("--ordergram-axis", ordergram_axis)):
        if value is not None:
            raise ParameterError(f"{option} belongs to the order spectrum: give --orders too")
    run, band, plot = _file_inputs(run, envelope, plot, force)
    result = SimulationResult.load(run)  # checked there: a file no analysis can use is refused
    if channel not in result.channels:
        near = nearest_names(channel, result.channels, cutoff=0.0)
        hint = f"nearest: {', '.join(near)}" if near else "it holds no channels"
        raise GearboxError(f"no channel {channel!r} in {str(run)!r} (names are case-sensitive); {hint}")
    if result.time.size < MIN_SAMPLES:
        raise GearboxError(f"{str(run)!r} holds only {result.time.size} samples")
    t_end = float(result.time[-1])
    if transient is not None and not transient < t_end:
        raise GearboxError(f"--transient {transient!r}: must be in [0, {t_end:.6g}) s, shorter than the run")
    fs = result.sample_rate
    if isinstance(band, tuple) and not 0.0 < band[0] < band[1] < fs / 2.0:
        raise GearboxError(f"--envelope {envelope!r}: the band must lie inside (0, fs/2 = {fs / 2:.6g}) Hz")
    wanted = band if band is not None else ("auto" if plot is not None else None)
    diag = diagnose(result, channel, envelope=wanted, t_start=transient)
    if band is None and plot is None:
        diag["envelope"] = None
    written = None
    if plot is not None:
        written = str(plot_diagnosis(result, diag, plot, force=force))
    data = public(diag)
    if band is None:
        data["envelope"] = None
    data["file"] = str(run)
    data["plot"] = written
    return data


def _file_inputs(run, envelope: str | None, plot, force: bool):
    """(result path, envelope band or None, checked figure path or None) of an analysis of a
    saved result: the file must be a ``.npz``, the band ``"LOW-HIGH"`` or ``"auto"``, the figure
    a new ``.png``/``.pdf``/``.svg`` (or ``force``). One-line :class:`ParameterError` otherwise."""
    run = Path(run)
    if run.suffix != ".npz":
        raise ParameterError(f"{str(run)!r}: analyze reads .npz results (simulate --out RUN.npz)")
    band = None
    if envelope is not None:
        try:
            band = parse_band(envelope)
        except ValueError as exc:
            raise ParameterError(f"--envelope {exc}") from None
    if plot:
        from exudyn_gearbox.files import check_output_file

        plot = check_output_file(plot, force, (".png", ".pdf", ".svg"), option="--plot")
    return run, band, plot or None


def orders_file(run, channel: str, reference: str | None = None, max_order: float | None = None,
                envelope: str | None = None, transient: float | None = None, plot=None, force: bool = False,
                ordergram=None, ordergram_axis: str | None = None) -> dict:
    """The order spectrum of ``channel`` of the saved result ``run`` (``.npz``) against the angle
    channel ``reference`` (default ``angle_input``), as the JSON of ``analyze --orders --json``
    (:meth:`~exudyn_gearbox.analysis.orders.OrderAnalysis.to_json` with ``file`` and ``plot``):
    ``max_order`` the highest order looked at (default: the record's Nyquist order),
    ``transient`` [s] the start of the analysed part, ``plot`` a figure path, ``ordergram`` the
    path of the ordergram's figure (:mod:`~exudyn_gearbox.analysis.ordergram`; ``ordergram_axis``
    ``"order"``, the default, or ``"frequency"``; the JSON's ``ordergram`` gives its shape and
    axes). Inputs are checked before any work; a problem raises a one-line
    :class:`~exudyn_gearbox.errors.ParameterError`."""
    from exudyn_gearbox.analysis.order_plot import plot_orders, plot_ordergram, shown_max_order
    from exudyn_gearbox.analysis.ordergram import AXES, ordergram_of
    from exudyn_gearbox.analysis.orders import track_orders
    from exudyn_gearbox.results import SimulationResult

    run, band, plot = _file_inputs(run, envelope, plot, force)
    if ordergram_axis is not None and ordergram is None:
        raise ParameterError("--ordergram-axis belongs to the ordergram: give --ordergram FILE too")
    axis = ordergram_axis or "order"
    if axis not in AXES:
        raise ParameterError(f"--ordergram-axis {axis!r}: must be one of {', '.join(AXES)}")
    if ordergram:
        from exudyn_gearbox.files import check_output_file

        ordergram = check_output_file(ordergram, force, (".png", ".pdf", ".svg"), option="--ordergram")
        if plot is not None and Path(ordergram).resolve() == Path(plot).resolve():
            raise ParameterError("--ordergram and --plot name the same file: give two")
    if band == "auto":
        raise ParameterError("--envelope auto with --orders: give the band as LOW-HIGH [Hz] (e.g. the one "
                             "analyze --envelope auto chose)")
    result = SimulationResult.load(run)
    if result.time.size < MIN_SAMPLES:
        raise ParameterError(f"{str(run)!r} holds only {result.time.size} samples")
    analysis = track_orders(result, channel, reference=reference or DEFAULT_REFERENCE, max_order=max_order,
                            t_start=transient, envelope=band)
    data = analysis.to_json()
    data["file"] = str(run)
    data["plot"] = str(plot_orders(result, analysis, plot, force=force)) if plot else None
    data["ordergram"] = None
    if ordergram:
        shown = max_order if max_order is not None else shown_max_order(analysis)
        gram = ordergram_of(result, analysis, max_order=shown, axis=axis)
        written = plot_ordergram(gram, ordergram, axis=axis, max_order=shown,
                                 mesh_order=analysis.named["carriers"].get("f_m"), force=force)
        data["ordergram"] = gram.to_json(axis, written)
    return data


def order_lines(data: dict) -> list[str]:
    """The order spectrum of :func:`orders_file` as the lines ``analyze --orders`` prints."""
    unit = data["unit"] or "unit unknown"
    lo, hi = data["reference_speed_hz"]
    env = data["envelope"]
    what = f"squared envelope of {env['band_hz'][0]:.6g}-{env['band_hz'][1]:.6g} Hz, " if env else ""
    out = [f"{data['file']}: {what}channel {data['channel']} [{unit}] against {data['reference']}, analysed "
           f"{data['t_start_s']:.4g} ... {data['t_end_s']:.4g} s: {data['revolutions']:.5g} revolutions at "
           f"{lo:.5g} ... {hi:.5g} rev/s",
           f"order resolution {data['order_resolution']:.4g} (1 / revolutions); {data['samples_per_revolution']} "
           f"samples per revolution; Nyquist order {data['nyquist_order']:.5g}; lines looked for up to order "
           f"{data['max_order']:.5g}, standing {data['detection']['factor']:.2f} x above the local median floor"]
    named = data["named_orders"]
    if named:
        out.append("named orders: " + ", ".join(f"{k} {v:.5g}" for k, v in named.items()))
    else:
        out.append("named orders: none (only the references angle_input and angle_output get names, from the "
                   "run's speeds in the file)")
    if data["orders"]:
        out.append(f"order lines ({len(data['orders'])} largest):")
        out.append(f"  {'order':>10}  {'amplitude [' + unit + ']':>22}  cause")
        for ln in data["orders"]:
            cause = ln["cause"] or "unidentified"
            if ln["alternatives"]:
                cause += f" (or {', '.join(ln['alternatives'][:2])})"
            out.append(f"  {ln['order']:10.4f}  {ln['amplitude']:22.4g}  {cause}")
    else:
        out.append("order lines: none detected")
    if data["plot"]:
        out.append(f"written: {data['plot']}")
    gram = data.get("ordergram")
    if gram:
        out.append(f"ordergram ({gram['axis']} against reference speed): {gram['shape'][1]} Hann windows of "
                   f"{gram['window_revolutions']:.4g} revolutions, hop {gram['hop_revolutions']:.3g}, order "
                   f"resolution {gram['order_resolution']:.3g}; written: {gram['file']}")
    return out


def _line_table(lines, unit_text: str) -> list[str]:
    out = [f"  {'frequency [Hz]':>14}  {'order':>8}  {'amplitude [' + unit_text + ']':>22}  cause"]
    for ln in lines:
        order = f"{ln['order']:8.3f}" if ln["order"] is not None else f"{'-':>8}"
        cause = ln["cause"] or "unidentified"
        if ln["alternatives"]:
            cause += f" (or {', '.join(ln['alternatives'][:2])})"
        out.append(f"  {ln['frequency_hz']:14.3f}  {order}  {ln['amplitude']:22.4g}  {cause}")
    return out


def diagnosis_lines(data: dict) -> list[str]:
    """The diagnosis of :func:`analyze_file` as the lines ``analyze`` prints (an order spectrum:
    :func:`order_lines`)."""
    if data.get("schema") == ORDERS_SCHEMA:
        return order_lines(data)
    out = []
    unit = data["unit"] or "unit unknown"
    out.append(f"{data['file']}: channel {data['channel']} [{unit}] (unit from {data['unit_source']}), "
               f"{data['sample_rate_hz']:.6g} Hz, analysed {data['t_start_s']:.4g} ... {data['t_end_s']:.4g} s "
               f"({data['window'].capitalize()} window)")
    det = data["detection"]
    out.append(f"frequency resolution {data['frequency_resolution_hz']:.4g} Hz; a line stands {det['factor']:.2f} x "
               f"above the local median floor (false-alarm probability {det['p_fa']:g} per spectrum)")
    named = data["characteristic_frequencies_hz"]
    if named:
        out.append("named frequencies: " + ", ".join(f"{k} {v:.5g} Hz" for k, v in named.items()))
    else:
        out.append("named frequencies: none (the file's metadata has no speeds or bearing frequencies)")
    unresolved = sorted(data["unresolved"], key=lambda p: -p["needed_duration_s"])
    for pair in unresolved[:UNRESOLVED_SHOWN]:
        out.append(f"resolution too coarse: {pair['a']} ({pair['a_hz']:.5g} Hz) and {pair['b']} "
                   f"({pair['b_hz']:.5g} Hz) are {pair['separation_hz']:.3g} Hz apart, less than 2.5 bins; "
                   f"separating them needs >= {pair['needed_duration_s']:.3g} s after the transient")
    if len(unresolved) > UNRESOLVED_SHOWN:
        out.append(f"resolution too coarse: {len(unresolved) - UNRESOLVED_SHOWN} more pairs of named frequencies "
                   f"(--json lists them all); the {UNRESOLVED_SHOWN} above need the longest runs")
    out.append(f"spectral lines ({len(data['lines'])} largest):" if data["lines"] else "spectral lines: none detected")
    if data["lines"]:
        out += _line_table(data["lines"], unit)
    for sb in data["sidebands"]:
        fams = sb["families"]
        head = f"sidebands around {sb['carrier']} ({sb['carrier_hz']:.5g} Hz, {sb['carrier_amplitude']:.4g} {unit}):"
        if not fams:
            out.append(head + " none")
            continue
        out.append(head)
        for fam in fams:
            cause = fam["cause"] or "no named frequency"
            sides = "on both sides" if fam["both_sides"] else "on one side"
            out.append(f"  spacing {fam['spacing_hz']:.4g} Hz = {cause}: {len(fam['lines'])} lines {sides}, "
                       f"summed {fam['summed_amplitude']:.4g} {unit}")
    env = data["envelope"]
    if env is not None:
        lo, hi = env["band_hz"]
        how = "given"
        if env["kurtogram"]:
            k = env["kurtogram"]
            how = (f"fast kurtogram: level {k['level']:.3g}, kurtosis {k['kurtosis']:.3g}, "
                   f"{'above' if k['significant'] else 'below'} its noise threshold {k['threshold']:.3g}")
        s_lo, s_hi = env["search_hz"]
        out.append(f"squared envelope spectrum of {lo:.6g}-{hi:.6g} Hz ({how}); the band holds "
                   f"{env['band_power_fraction']:.3g} of the signal's power; resolution "
                   f"{env['frequency_resolution_hz']:.4g} Hz, searched {s_lo:.4g}-{s_hi:.4g} Hz:")
        if env["kurtogram"] and env["band_power_fraction"] < 1e-3:
            out.append("  note: the most impulsive band holds < 0.1 % of the signal's power; a resonance band may "
                       "show the bearing lines better: give it as --envelope LOW-HIGH")
        if env["lines"]:
            out += _line_table(env["lines"], env["unit"] or "unit unknown")
        else:
            out.append("  no envelope line detected")
    if data["plot"]:
        out.append(f"written: {data['plot']}")
    return out
