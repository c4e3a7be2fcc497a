"""Spectral-line and waveform analysis used by the validation report, and the ``analyze`` diagnostics.

A package of one module per job; this module re-exports their public names, so that
``from exudyn_gearbox import analysis; analysis.find_lines(...)`` keeps working:

* :mod:`.lines`: single spectral lines, noise floors, line detection;
* :mod:`.sidebands`: sideband families, named frequencies and their naming;
* :mod:`.waveform`: waveforms, trends, orbits, convergence order;
* :mod:`.envelope`: envelope spectra, spectral kurtosis, the fast kurtogram;
* :mod:`.diagnose`: the ``analyze`` command's diagnosis (JSON) and figure;
* :mod:`.orders`: computed order tracking (``analyze --orders``), :mod:`.order_plot` its figure.

Everything here is a pure function of arrays (or of a :class:`~exudyn_gearbox.signal.Spectrum`)
and returns plain numbers, lists and dicts, so that the report can store the results in JSON.

* :func:`line_amplitude`: frequency and amplitude of one spectral line, corrected for the
  Hann window's scalloping (exact for a single tone between bins).
* :func:`find_lines`: the spectral lines in a frequency band that stand out of the noise floor
  and out of a strong carrier's window leakage.
* :func:`identify_sidebands`: sideband families around a carrier (f_m, 2 f_m): their spacing is
  estimated from the spectrum itself, then matched against named candidate frequencies
  (f_r1, f_r2, each bearing's FTF, BPFO, BPFI, BSF ...).
* :func:`local_peaks_per_revolution`, :func:`dominant_order`: how many local peaks a waveform
  has per shaft revolution, and which order dominates it.
* :func:`classify_trend`: rising / falling / flat / mixed for a short sequence (Table 3, 4).
* :func:`orbit_axes`: principal axes of an orbit (Fig. 11).
* :func:`synchronous_residual`: how much of a signal is not periodic with a given period.
* :func:`observed_order`: convergence order from (step, error) pairs.

Diagnostics (issue 14; see ``docs/analysis.md``):

* :func:`candidate_frequencies`, :func:`characteristic_frequencies`, :func:`named_candidates`:
  the named frequencies of a run (shaft speeds, each bearing's FTF, BPFO, BPFI, BSF, 2 BSF, the
  step-grid beat) from its registry (:mod:`exudyn_gearbox.frequencies`, in its metadata);
  :func:`unresolved_pairs`: which of them a spectrum cannot separate.
* :func:`detection_factor`, :func:`local_floor`: the false-alarm threshold of a line detector
  (:func:`find_lines` with ``p_fa``).
* :func:`analytic_band`, :func:`envelope_spectrum`: Hilbert envelope of a band and its
  (squared) envelope spectrum.
* :func:`spectral_kurtosis` (STFT estimator, Antoni 2006) and :func:`fast_kurtogram` (1/3-binary
  filter-bank tree, Antoni 2007): which band is impulsive.
* :func:`diagnose`: all of the above on one channel of a saved result (the ``analyze`` command),
  :func:`plot_diagnosis`: its figure.

Order tracking (issue 25; ``docs/analysis.md``, "Order spectra"):

* :func:`resample_at_angle`, :func:`order_spectrum`: a channel resampled at constant increments
  of a reference angle and transformed, an :class:`OrderSpectrum` over cycles per revolution;
* :func:`track_orders`: its lines, named from the run's metadata, an :class:`OrderAnalysis`
  (``to_json()`` is the ``analyze --orders --json`` object).

References
----------
J. Antoni, "The spectral kurtosis: a useful tool for characterising non-stationary signals",
Mech. Syst. Signal Process. 20 (2006) 282-307.
J. Antoni, "Fast computation of the kurtogram for the detection of transient faults",
Mech. Syst. Signal Process. 21 (2007) 108-124.
R.B. Randall, J. Antoni, "Rolling element bearing diagnostics - a tutorial", Mech. Syst.
Signal Process. 25 (2011) 485-520 (squared envelope spectrum).
"""


from exudyn_gearbox.analysis.diagnose import (
    DIAGNOSIS_SCHEMA,
    channel_unit,
    diagnose,
    parse_band,
    plot_diagnosis,
    public,
)
from exudyn_gearbox.analysis.envelope import analytic_band, envelope_spectrum, fast_kurtogram, spectral_kurtosis
from exudyn_gearbox.analysis.lines import detection_factor, find_lines, line_amplitude, local_floor, noise_floor
from exudyn_gearbox.analysis.orders import (
    OrderAnalysis,
    OrderLine,
    OrderSpectrum,
    order_spectrum,
    resample_at_angle,
    track_orders,
)
from exudyn_gearbox.analysis.sidebands import (
    VARIABLE_STEP_SOLVERS,
    candidate_frequencies,
    characteristic_frequencies,
    identify_sidebands,
    name_frequency,
    named_candidates,
    sideband_amplitude_at,
    step_grid_beat,
    unresolved_pairs,
)
from exudyn_gearbox.analysis.waveform import (
    classify_trend,
    dominant_order,
    local_peaks_per_revolution,
    observed_order,
    orbit_axes,
    star_discrepancy,
    synchronous_residual,
)

__all__ = [
    "DIAGNOSIS_SCHEMA", "OrderAnalysis", "OrderLine", "OrderSpectrum", "VARIABLE_STEP_SOLVERS", "analytic_band",
    "candidate_frequencies", "channel_unit", "characteristic_frequencies", "classify_trend", "detection_factor",
    "diagnose", "dominant_order", "envelope_spectrum", "fast_kurtogram", "find_lines", "identify_sidebands",
    "line_amplitude", "local_floor", "local_peaks_per_revolution", "name_frequency", "named_candidates",
    "noise_floor", "observed_order", "orbit_axes", "order_spectrum", "parse_band", "plot_diagnosis", "public",
    "resample_at_angle",
    "sideband_amplitude_at", "spectral_kurtosis", "star_discrepancy", "step_grid_beat", "synchronous_residual",
    "track_orders", "unresolved_pairs",
]
