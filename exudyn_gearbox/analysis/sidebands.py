"""Sideband families and the naming of frequencies: sidebands around a carrier, the named
frequencies of a run (shaft speeds, bearing lines, the step-grid beat) and the pairs a spectrum
cannot separate. Frequencies in Hz.
"""

from __future__ import annotations

import numpy as np

from exudyn_gearbox.analysis.lines import find_lines, line_amplitude, noise_floor
from exudyn_gearbox.signal import LINE_SEPARATION_BINS

# --- sidebands -----------------------------------------------------------------------------


def _explained(offsets: np.ndarray, s: float, max_order: int, tol: float) -> np.ndarray:
    """Integer multiple n (1..max_order, signed) that explains each offset, 0 if none."""
    n = np.rint(offsets / s)
    ok = (np.abs(n) >= 1) & (np.abs(n) <= max_order) & (np.abs(offsets - n * s) <= tol)
    return np.where(ok, n, 0).astype(int)


def _match(spacing: float, candidates: dict, tol: float, harmonics: int = 3) -> tuple[str | None, float | None, list]:
    """Nearest candidate within ``tol``; failing that, the nearest harmonic ``n x name``."""
    if not candidates:
        return None, None, []
    items = sorted(candidates.items(), key=lambda kv: abs(kv[1] - spacing))
    within = [name for name, fc in items if abs(fc - spacing) <= tol]
    name, fc = items[0]
    if abs(fc - spacing) <= tol:
        return name, float(fc), within
    multiples = sorted(
        ((abs(n * fc - spacing), n, name, n * fc) for name, fc in candidates.items() for n in range(2, harmonics + 1))
    )
    if multiples and multiples[0][0] <= tol:
        _, n, name, f = multiples[0]
        return f"{n} x {name}", float(f), [f"{n} x {name}"]
    return None, None, within


def identify_sidebands(
    spectrum,
    carrier: float,
    candidates: dict | None = None,
    max_order: int = 5,
    band: float | None = None,
    snr: float = 10.0,
    max_families: int = 3,
    min_spacing: float | None = None,
    match_tolerance: float | None = None,
    rel_floor: float = 1e-6,
) -> dict:
    """Sideband families around ``carrier`` [Hz], spacing estimated from the spectrum.

    Method
    ------
    1. Lines in ``carrier +- band`` (default 0.45 carrier; for a harmonic h f pass 0.45 f)
       that stand ``snr`` times above the band's median, at least ``rel_floor`` times the
       carrier, and above the carrier's window leakage (:func:`find_lines`).
    2. Every offset |f - carrier| / k (k = 1..max_order) is a trial spacing s. A line is
       explained by s when its offset is within ``tol`` of n s, 1 <= |n| <= max_order, with
       ``tol`` = 0.75 bin. The spacing explaining the largest summed amplitude wins; among
       spacings explaining at least 95 % of that, the largest (so s / 2 never wins over s).
    3. The spacing is refined by weighted least squares over its lines,
       ``s = sum(a n offset) / sum(a n^2)``, and matched against ``candidates`` (name ->
       frequency [Hz]): the nearest within ``match_tolerance`` (default max(0.5 bin, 0.2 % of
       s)); failing that, the nearest second or third harmonic, reported as ``"2 x name"``.
    4. The explained lines are removed and steps 2-3 repeat for up to ``max_families``.
    5. For a matched family the amplitudes are also read at the named lines themselves,
       ``carrier + n match_hz`` for n = +-1..max_order (:func:`line_amplitude`, +-1 bin), so a
       weak line of the family below the detection threshold still gets its value.

    Returns
    -------
    dict
        ``carrier_hz``, ``carrier_amplitude``, ``threshold``, ``resolution_hz``, ``families``
        (each ``spacing_hz``, ``match``, ``match_hz``, ``candidates_within_tolerance``,
        ``lines`` [{``n``, ``freq_hz``, ``amplitude``}], ``summed_amplitude``,
        ``both_sides``, ``named_lines`` [{``n``, ``nominal_hz``, ``freq_hz``, ``amplitude``}]
        when matched, else []), ``spacing_hz`` / ``match`` / ``summed_amplitude`` of the first
        (strongest) family (None / None / 0 when there is none), and ``total_amplitude`` of
        all lines found in the band.
    """
    candidates = dict(candidates or {})
    res = spectrum.resolution
    band = 0.45 * carrier if band is None else band
    min_spacing = 2.5 * res if min_spacing is None else min_spacing
    c = line_amplitude(spectrum, carrier)
    fc, ac = c["freq_hz"], c["amplitude"]
    threshold = max(snr * noise_floor(spectrum, carrier - band, carrier + band), rel_floor * ac)
    lines = find_lines(spectrum, carrier - band, carrier + band, threshold=threshold, exclude=((fc, ac),))
    freqs = np.array([ln["freq_hz"] for ln in lines])
    amps = np.array([ln["amplitude"] for ln in lines])
    offsets = freqs - fc
    tol = 0.75 * res
    remaining = np.ones(len(lines), dtype=bool)
    families = []
    for _ in range(max_families):
        if not remaining.any():
            break
        off, a = offsets[remaining], amps[remaining]
        trials = np.unique(np.concatenate([np.abs(off) / k for k in range(1, max_order + 1)]))
        trials = trials[trials >= min_spacing]
        if trials.size == 0:
            break
        scores = np.array([a[_explained(off, s, max_order, tol) != 0].sum() for s in trials])
        best = scores.max()
        if best <= 0:
            break
        s = float(trials[scores >= 0.95 * best].max())
        n = _explained(off, s, max_order, tol)
        used = n != 0
        s = float(np.sum(a[used] * n[used] * off[used]) / np.sum(a[used] * n[used] ** 2))
        mtol = max(0.5 * res, 0.002 * s) if match_tolerance is None else match_tolerance
        name, fmatch, within = _match(s, candidates, mtol)
        where = np.flatnonzero(remaining)[used]
        named_lines = []
        if fmatch is not None:
            for k in [k for k in range(-max_order, max_order + 1) if k != 0]:
                at = line_amplitude(spectrum, fc + k * fmatch, search_bins=1)
                named_lines.append(
                    {"n": k, "nominal_hz": float(fc + k * fmatch), "freq_hz": at["freq_hz"],
                     "amplitude": at["amplitude"]}
                )
        fam_lines = [
            {"n": int(k), "freq_hz": float(freqs[i]), "amplitude": float(amps[i])}
            for k, i in sorted(zip(n[used], where))
        ]
        families.append(
            {
                "spacing_hz": s,
                "match": name,
                "match_hz": fmatch,
                "candidates_within_tolerance": within,
                "lines": fam_lines,
                "summed_amplitude": float(sum(ln["amplitude"] for ln in fam_lines)),
                "both_sides": bool(any(ln["n"] < 0 for ln in fam_lines) and any(ln["n"] > 0 for ln in fam_lines)),
                "match_tolerance_hz": float(mtol),
                "named_lines": named_lines,
            }
        )
        remaining[where] = False
    first = families[0] if families else None
    return {
        "carrier_hz": float(fc),
        "carrier_amplitude": float(ac),
        "threshold": float(threshold),
        "resolution_hz": float(res),
        "band_hz": float(band),
        "max_order": int(max_order),
        "families": families,
        "spacing_hz": first["spacing_hz"] if first else None,
        "match": first["match"] if first else None,
        "summed_amplitude": first["summed_amplitude"] if first else 0.0,
        "total_amplitude": float(amps.sum()) if amps.size else 0.0,
        "lines": [{"freq_hz": float(f), "amplitude": float(x)} for f, x in zip(freqs, amps)],
    }


def sideband_amplitude_at(
    spectrum, carrier: float, spacing: float, max_order: int = 5, threshold: float = 0.0
) -> float:
    """Summed line amplitude at carrier +- n spacing, n = 1..max_order (lines above threshold)."""
    total = 0.0
    for n in range(1, max_order + 1):
        for sign in (-1, 1):
            line = line_amplitude(spectrum, carrier + sign * n * spacing, search_bins=1)
            if line["amplitude"] > threshold:
                total += line["amplitude"]
    return total


def name_frequency(
    freq: float,
    carriers: dict,
    candidates: dict,
    tol: float,
    max_carrier: int = 3,
    max_n: int = 3,
    all_names: bool = False,
    slack=None,
):
    """Name ``freq`` as ``k carrier + n candidate`` (|k| <= max_carrier, |n| <= max_n).

    ``carriers`` and ``candidates`` map names to frequencies [Hz] (``carriers`` may be empty:
    then only harmonics ``n candidate`` are tried, as in an envelope spectrum). The combination
    nearest to ``freq`` within ``tol`` [Hz] wins, the simplest (smallest k + |n|) on near-ties.
    Returns e.g. ``"f_m + 2 BPFO 1"``, ``"2 f_m"``, ``"3 FTF 1"`` or None; with ``all_names``
    the list of every distinct name within ``tol``, best first, each as ``(name, error_hz)``
    (empty if none), so that a caller can say when a line has more than one explanation.

    ``slack``, a function of a combination's frequency [Hz -> Hz], widens the tolerance of that
    combination: its error counts only beyond ``slack(f)`` (the phase-drift allowance of an
    order line under a run-up, :mod:`exudyn_gearbox.analysis.order_naming`); the ranking then
    uses that excess, so that names within their allowance tie and the simplest wins.
    """
    best = None
    found: dict[str, tuple] = {}
    options = [(name, f) for name, f in carriers.items()] or [("", 0.0)]
    for cname, fc in options:
        for k in range(0, max_carrier + 1):
            for dname, fd in list(candidates.items()) + [("", 0.0)]:
                for n in range(-max_n, max_n + 1):
                    if (dname == "") != (n == 0):
                        continue
                    if k == 0 and n <= 0:
                        continue
                    f = k * fc + n * fd
                    raw = err = abs(f - freq)
                    if slack is not None:
                        err = max(raw - slack(f), 0.0)
                    if err > tol:
                        continue
                    if k and not cname:
                        continue
                    key = (round(err / max(tol, 1e-300), 1), k + abs(n))
                    parts = []
                    if k:
                        parts.append(f"{k} {cname}" if k > 1 else cname)
                    if n:
                        term = f"{abs(n)} {dname}" if abs(n) > 1 else dname
                        parts.append(("- " if n < 0 else ("+ " if parts else "")) + term)
                    text = " ".join(parts)
                    if text not in found or key < found[text][0]:
                        found[text] = (key, raw)
                    if best is None or key < best[0]:
                        best = (key, text)
    if all_names:
        return [(text, float(v[1])) for text, v in sorted(found.items(), key=lambda kv: kv[1][0])]
    return best[1] if best else None


def step_grid_beat(mesh_frequency: float, dt: float, max_denominator: int = 10**7) -> float | None:
    """Frequency [Hz] at which the position of the mesh-stiffness jumps on a fixed step grid repeats.

    With f_m dt = p / q in lowest terms, the jump times (k + phi) / f_m fall at the same place
    within a step every p mesh periods, so the error of a step that straddles a jump is
    modulated at f_m / p: fixed-step RK4 puts numerical sidebands at f_m +- n f_m / p.
    None if f_m dt is not a ratio with denominator <= ``max_denominator``.
    """
    from fractions import Fraction

    x = Fraction(mesh_frequency * dt).limit_denominator(max_denominator)
    if x.numerator == 0 or abs(float(x) - mesh_frequency * dt) > 1e-12 * mesh_frequency * dt:
        return None
    return mesh_frequency / x.numerator


# --- the named frequencies of a run ---------------------------------------------------------

#: Solvers with a variable step: no step-grid beat.
VARIABLE_STEP_SOLVERS = ("radau", "bdf")


def named_candidates(entries, two_bsf: bool = False) -> dict:
    """Named frequencies [Hz] a line or a sideband spacing may match, from registry entries
    (:class:`~exudyn_gearbox.frequencies.NamedFrequency`): the shafts' and the planetary stages'
    by their names, the bearings' merged where equal.

    A planetary stage's lines (``f_p``, ``f_pp``, ``f_sun``, ``f_planet``, ``f_ring`` of
    ``<s>``) follow its shafts' speeds in registry order, so that the planet pass ``f_pp(<s>)``
    names a spacing or a line before the ring-fault rate ``f_ring(<s>)`` of the same value
    (N |f_c - f_r| both; the ring's name is then an alternative), and ``f_m(<s>) + f_pp(<s>)``
    wins over the same line as ``f_m(<s>) + 3 f_r(<carrier>)`` (the simpler name, N = 3).
    Sidebands at f_m +- n f_pp are the planets passing a fixed sensor (McFadden & Smith 1985,
    Proc. IMechE 199(C1):65-70), those at multiples of the carrier speed f_r(<carrier>)
    (Inalpolat & Kahraman 2009, J. Sound Vib. 323:677-696) unequal planets or phasing.

    Bearings with identical frequencies (1 and 2, 3 and 4 in the shipped sets) are merged into
    one name: ``"BPFO 1,2"`` of paper names, ``"BPFO(1,2)"`` of part-named entries. With
    ``two_bsf`` each bearing also gets ``"2 BSF j"`` (``"2 BSF(j)"``): a ball defect strikes both
    races once per ball revolution, so its repetition rate is 2 BSF.
    """
    out = {e.name: float(e.hz) for e in entries if e.kind == "shaft"}
    out.update({e.name: float(e.hz) for e in entries if e.kind == "planetary"})
    merged: dict[tuple[str, float], list[str]] = {}
    paper = True
    by_label: dict[str, dict] = {}
    for e in entries:
        if e.kind == "bearing":
            by_label.setdefault(e.part, {})[e.line] = e.hz
            paper = e.paper
    keys = ("ftf", "bpfo", "bpfi", "bsf") + (("2bsf",) if two_bsf else ())
    for label, freqs in by_label.items():
        for key in keys:
            if (key if key != "2bsf" else "bsf") not in freqs:
                continue
            f = 2.0 * freqs["bsf"] if key == "2bsf" else freqs[key]
            merged.setdefault((key, round(f, 9)), []).append(label)
    for (key, f), labels in merged.items():
        line = "2 BSF" if key == "2bsf" else key.upper()
        out[f"{line} {','.join(labels)}" if paper else f"{line}({','.join(labels)})"] = float(f)
    return out


def candidate_frequencies(f_r1: float, f_r2: float, bearing_freqs: list[dict], two_bsf: bool = False) -> dict:
    """Named frequencies [Hz] a line or a sideband spacing may match: shaft speeds and bearing lines.

    ``bearing_freqs`` is one ``{ftf, bpfo, bpfi, bsf}`` dict [Hz] per bearing (the run's
    ``metadata["bearing_frequencies_hz"]``), labelled 1, 2, ...; the names as
    :func:`named_candidates` gives them for the paper names (``"BPFO 1,2"``, ``"2 BSF 3"``).
    """
    from exudyn_gearbox.frequencies import registry_of_metadata

    registry = registry_of_metadata({"input_speed_hz": f_r1, "output_speed_hz": f_r2,
                                     "bearing_frequencies_hz": bearing_freqs})
    return named_candidates(registry.entries, two_bsf)


def characteristic_frequencies(metadata: dict) -> dict:
    """The named frequencies of a saved run, from its metadata [Hz].

    Read from the run's registry (:func:`exudyn_gearbox.frequencies.registry_of_metadata`, the
    older metadata keys for a file without it), as the paper names where the gearbox has them
    (the paper's set, a one-stage train), otherwise part-named (a train of several meshes).
    Returns ``{"carriers": {...}, "candidates": {...}, "step_grid_beat_hz": ...}``:
    ``carriers`` the mesh frequencies (``"f_m"``, or ``"f_m(stage1)"``, ``"f_m(stage2)"`` ...),
    ``candidates`` the shaft speeds (f_r1, f_r2, or ``f_r(<shaft>)``), a planetary stage's
    lines (``f_pp(<s>)`` ...; its gearbox part-named: carrier ``f_m(<s>)``), every bearing's FTF,
    BPFO, BPFI, BSF and 2 BSF (:func:`named_candidates`) and, for a fixed-step solver, the
    step-grid beat of each mesh (:func:`step_grid_beat` of its f_m and ``dt_s``: ``"step-grid
    beat"``, or ``"step-grid beat(<mesh>)"`` for several meshes; ``step_grid_beat_hz`` is the
    first mesh's). Whatever the metadata lacks is left out, so a hand-made result with no
    metadata gives empty dicts.
    """
    from exudyn_gearbox.frequencies import registry_of_metadata

    meta = metadata or {}
    shown = registry_of_metadata(meta).display()
    meshes = [e for e in shown if e.kind == "mesh" and e.hz]
    carriers = {e.name: float(e.hz) for e in meshes}
    cands = named_candidates([e for e in shown if e.kind != "mesh" and (e.hz or e.kind == "bearing")],
                             two_bsf=True)
    beat = None
    dt = meta.get("dt_s")
    if dt and str(meta.get("solver", "rk4")) not in VARIABLE_STEP_SOLVERS:
        for i, e in enumerate(meshes):
            b = step_grid_beat(float(e.hz), float(dt))
            if b is not None:
                cands["step-grid beat" if len(meshes) == 1 else f"step-grid beat({e.part})"] = float(b)
            if i == 0:
                beat = b
    return {"carriers": carriers, "candidates": cands, "step_grid_beat_hz": beat}


def unresolved_pairs(named: dict, resolution: float, min_bins: float = LINE_SEPARATION_BINS) -> list[dict]:
    """Pairs of named frequencies closer than ``min_bins`` bins of ``resolution`` [Hz].

    Two Hann-windowed lines closer than about 2.5 bins merge into one maximum (the main lobe is
    +-2 bins wide), so a spectrum of that resolution cannot tell them apart; the pair needs a
    record of at least ``min_bins / separation`` seconds. Equal frequencies are skipped (they
    are one line with two names, merged by :func:`candidate_frequencies`).

    Returns ``[{"a", "a_hz", "b", "b_hz", "separation_hz", "needed_duration_s"}]``.
    """
    items = sorted(named.items(), key=lambda kv: kv[1])
    out = []
    for i, (na, fa) in enumerate(items):
        for nb, fb in items[i + 1 :]:
            d = abs(fb - fa)
            if d > 1e-9 * max(abs(fa), abs(fb), 1.0) and d < min_bins * resolution:
                out.append(
                    {"a": na, "a_hz": float(fa), "b": nb, "b_hz": float(fb), "separation_hz": float(d),
                     "needed_duration_s": float(min_bins / d)}
                )
    return out
