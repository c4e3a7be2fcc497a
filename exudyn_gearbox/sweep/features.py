"""Scalar features of a run's stored channels: a registry, and the ``line:`` grammar.

Each feature is computed for each channel of the sweep's ``outputs.channels`` from the stored
samples (at the sweep's sample rate) from ``transient`` on, into a column named
``<channel>:<feature>``: ``a_r1:rms``, ``delta_a:rms`` (the RMS of Delta a), ``misalignment:rms``
(of theta), ``a_r1:line:f_m``. A feature that reads only some channels (``teeth_apart``: the
mesh force) gives a column for those only.

Built in (x: the samples after the transient, about zero, not mean-removed unless said):

==================  =====================================================  ===============
name                value                                                  unit
==================  =====================================================  ===============
``rms``             sqrt(mean(x^2))                                        channel's
``peak``            max |x|                                                channel's
``crest_factor``    peak / rms                                             -
``kurtosis``        mean((x - mean x)^4) / var(x)^2 (3 for a Gaussian,     -
                    1.5 for a sinusoid; not the excess kurtosis)
``teeth_apart``     fraction of samples with F_M <= 0 (``mesh_force``      -
                    only): with ``gear.contact_loss`` the force is clipped
                    to 0 there, without it the model's force is tensile,
                    i.e. real teeth would have separated
``line:<f>``        amplitude of the spectral line at frequency <f>        channel's
==================  =====================================================  ===============

A line feature names its frequency as ``line:[k*]name[+-[j*]name ...]``, k and j positive
integers, each ``name`` one of the gearbox's named frequencies (:mod:`exudyn_gearbox.frequencies`):
``f_r(<shaft>)``, ``f_m(<mesh>)``, ``BPFO(<bearing>)``, ``BPFI(...)``, ``BSF(...)``, ``FTF(...)``,
``f_r1``, ``f_r2`` for every gearbox, a planetary stage's ``f_p(<stage>)``, ``f_pp(...)``,
``f_sun(...)``, ``f_planet(...)``, ``f_ring(...)``, and ``f_m``, ``bpfo_N``, ``bpfi_N``, ``bsf_N``, ``ftf_N``
(N: bearing label) for the paper's set and a one-stage train; a bearing line in either case:
``line:f_m``, ``line:2*f_m``, ``line:f_m+f_r1``, ``line:2*f_m-3*f_r2``, ``line:bpfo_1``,
``line:f_m(stage2)``, ``line:2*f_m(stage1)-f_r(input)``, ``line:f_m(stage)+f_pp(stage)``. The
frequencies come from the run's
metadata (its registry, ``named_frequencies_hz``; the older keys in a file without it); the amplitude is
read as the validation report reads line amplitudes: the Hann amplitude spectrum of the channel
from ``transient`` on (:func:`exudyn_gearbox.signal.amplitude_spectrum`), then
:func:`exudyn_gearbox.analysis.line_amplitude` (largest bin within +-2 bins, scalloping
corrected). Kurtosis and crest factor of a constant signal are NaN (0/0).

Your own feature::

    from exudyn_gearbox.sweep import register_feature

    @register_feature("p2p", description="peak to peak", unit="channel")
    def p2p(x, ctx):
        return float(x.max() - x.min())

``ctx`` (:class:`FeatureContext`) gives the channel name, the whole stored result, the time
window and the spectrum. Features run on the client that collects the results, so a feature
registered in the script that starts the sweep works on any cluster.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from exudyn_gearbox.errors import ParameterError
from exudyn_gearbox.frequencies import BEARING_LINES, PLANETARY_LINES

_LINE_NAMES = ("f_r1", "f_r2", "f_m")
_BEARING_KINDS = ("bpfo", "bpfi", "bsf", "ftf")
_NAME = r"[A-Za-z_][A-Za-z0-9_]*(?:\([A-Za-z0-9_-]+\))?"
_TERM_RE = re.compile(rf"([+-])?(?:(\d+)\*)?({_NAME})")
#: A part-named line: a shaft's, a mesh's, a bearing's, or a planetary stage's (``f_pp(stage)``: the
#: registry's lines, :mod:`exudyn_gearbox.frequencies`).
_PART_RE = re.compile(rf"^(f_r|f_m|{'|'.join(BEARING_LINES)}|{'|'.join(PLANETARY_LINES)})\([A-Za-z0-9_-]+\)$",
                      re.IGNORECASE)
#: Fewest samples a spectral (line) feature accepts (as :func:`amplitude_spectrum`).
MIN_SPECTRUM_SAMPLES = 16


@dataclass(frozen=True)
class Feature:
    """A registered feature: ``function(x, ctx) -> float``.

    ``unit``: ``"channel"`` (the channel's unit) or a unit string; ``channels``: the channels
    it applies to (None: every channel).
    """

    name: str
    function: Callable
    description: str
    unit: str = "channel"
    channels: tuple | None = None


FEATURES: dict[str, Feature] = {}


def register_feature(name: str, function: Callable | None = None, *, description: str = "",
                     unit: str = "channel", channels=None):
    """Register ``function(x, ctx) -> float`` under ``name``; usable as a decorator.

    ``name`` must not contain ``:`` (the column separator) and must not start with ``line``.
    Registering a name again replaces the earlier function.
    """
    if not isinstance(name, str) or not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", name) or name.startswith("line"):
        raise ParameterError(f"feature name {name!r}: must be an identifier (letters, digits, _) "
                             "not starting with 'line'")

    def add(fn):
        FEATURES[name] = Feature(name, fn, description, unit, tuple(channels) if channels else None)
        return fn

    return add(function) if function is not None else add


@dataclass
class FeatureContext:
    """What a feature function sees besides the samples.

    Attributes
    ----------
    channel : str
    result : SimulationResult
        The stored run (all its channels, at the sweep's sample rate), with its metadata.
    transient : float
        [s]; ``x`` holds the samples from here on.
    """

    channel: str
    result: object
    transient: float
    _spectrum: object = field(default=None, repr=False)

    @property
    def spectrum(self):
        """Hann amplitude spectrum of the channel after the transient (computed once)."""
        if self._spectrum is None:
            from exudyn_gearbox.signal import amplitude_spectrum

            self._spectrum = amplitude_spectrum(self.result, self.channel, t_start=self.transient)
        return self._spectrum


@dataclass(frozen=True)
class LineFrequency:
    """``k1 * name1 (+-) k2 * name2`` of the ``line:`` grammar."""

    terms: tuple  # ((coefficient, name), ...), the sign in the coefficient

    def value(self, metadata: dict) -> float:
        """The frequency [Hz] from a run's metadata (its registry of named frequencies)."""
        from exudyn_gearbox.frequencies import registry_of_metadata

        registry = registry_of_metadata(metadata)
        return float(sum(k * named_frequency(name, metadata, registry) for k, name in self.terms))


def named_frequency(name: str, metadata: dict, registry=None) -> float:
    """The frequency [Hz] of a registry name (``f_m``, ``f_r1``, ``bpfo_1``, ``f_m(stage2)``,
    ``f_r(middle)``, ``BPFO(3)``: :mod:`exudyn_gearbox.frequencies`) from a run's metadata; a
    one-line ParameterError listing the run's names if it has none of that name."""
    from exudyn_gearbox.frequencies import registry_of_metadata

    return (registry if registry is not None else registry_of_metadata(metadata))[name]


def _check_name(name: str, feature: str, n_bearings: int | None, names=None) -> None:
    """Refuse a name of none of the grammar's forms, a bearing label beyond ``n_bearings``, and
    (``names`` given) a name the gearbox does not have."""
    from exudyn_gearbox.frequencies import canonical_name

    kind, sep, label = name.partition("_")
    if kind.lower() in _BEARING_KINDS and sep and label.isdigit():
        if n_bearings is not None and not 1 <= int(label) <= n_bearings:
            raise ParameterError(f"feature {feature!r}: bearing {label} does not exist (bearings 1-{n_bearings})")
    elif not (name in _LINE_NAMES or _PART_RE.match(name)):
        raise ParameterError(f"feature {feature!r}: unknown frequency {name!r}; names are "
                             f"{', '.join(_LINE_NAMES)}, {', '.join(k + '_N' for k in _BEARING_KINDS)} "
                             "(N: bearing), f_r(<shaft>), f_m(<mesh>), BPFO(<bearing>), f_pp(<stage>) ...")
    if names is not None and canonical_name(name) not in names:
        raise ParameterError(f"feature {feature!r}: unknown frequency {name!r}; the names of this gearbox are "
                             f"{', '.join(names)}")


def parse_line(text: str, feature: str | None = None, n_bearings: int | None = None,
               names=None) -> LineFrequency:
    """Parse the part after ``line:`` (``2*f_m-f_r1``, ``2*f_m(stage1)-f_r(input)``) into a
    :class:`LineFrequency`; ``names``: the registry names the gearbox has (None: any name of
    the grammar's forms)."""
    feature = feature or f"line:{text}"
    text = text.replace(" ", "")
    terms, at = [], 0
    for m in _TERM_RE.finditer(text):
        if m.start() != at or (m.group(1) is None) != (at == 0):
            break
        sign, k, name = m.groups()
        terms.append(((-1 if sign == "-" else 1) * int(k or 1), name))
        at = m.end()
    if not terms or at != len(text):
        raise ParameterError(f"feature {feature!r}: expected line:[k*]name[+-[j*]name ...], e.g. line:2*f_m+f_r1 "
                             "or line:f_m(stage2)-f_r(middle)")
    for k, name in terms:
        if k == 0:
            raise ParameterError(f"feature {feature!r}: coefficients must be >= 1")
        _check_name(name, feature, n_bearings, names)
    return LineFrequency(tuple(terms))


def parse_feature(name: str, n_bearings: int | None = None, names=None):
    """The :class:`Feature` or :class:`LineFrequency` of a feature name; error if unknown
    (``names``: the registry names a line feature may use, :func:`parse_line`)."""
    if not isinstance(name, str):
        raise ParameterError(f"feature {name!r}: must be a string")
    if name.startswith("line:"):
        return parse_line(name[len("line:"):], name, n_bearings, names)
    if name not in FEATURES:
        known = ", ".join(sorted(FEATURES))
        raise ParameterError(f"feature {name!r} is not registered; known: {known}, line:<frequency>")
    return FEATURES[name]


def applies(feature: str, channel: str) -> bool:
    """Whether feature ``feature`` gives a column for ``channel``."""
    parsed = parse_feature(feature)
    return isinstance(parsed, LineFrequency) or parsed.channels is None or channel in parsed.channels


def columns(features, channels) -> list[str]:
    """The ``<channel>:<feature>`` columns, channel by channel, features in spec order."""
    return [f"{ch}:{f}" for ch in channels for f in features if applies(f, ch)]


def check_features(features, channels, n_samples: int, n_bearings: int, names=None) -> None:
    """Refuse features no channel gives, bad bearing labels or frequency names (``names``: the
    gearbox's registry names, :func:`exudyn_gearbox.frequencies.named_frequencies`), and line
    features on too few samples."""
    for name in features:
        parsed = parse_feature(name, n_bearings, names)
        if isinstance(parsed, LineFrequency):
            if n_samples < MIN_SPECTRUM_SAMPLES:
                raise ParameterError(f"feature {name!r}: only {n_samples} samples after outputs.transient; "
                                     f"a spectrum needs at least {MIN_SPECTRUM_SAMPLES} (run longer or shorten "
                                     "the transient)")
        elif parsed.channels is not None and not any(ch in parsed.channels for ch in channels):
            raise ParameterError(f"feature {name!r} reads channel {', '.join(parsed.channels)}: add it to "
                                 "outputs.channels")


def compute_features(result, features, channels, transient: float) -> dict:
    """``{"<channel>:<feature>": value}`` of a stored run (a SimulationResult) after ``transient`` [s]."""
    keep = result.time >= transient - 1e-12  # as SimulationResult.after and amplitude_spectrum
    out = {}
    for ch in channels:
        x = np.asarray(result[ch][keep], dtype=float)
        ctx = FeatureContext(ch, result, transient)
        for name in features:
            if not applies(name, ch):
                continue
            parsed = parse_feature(name)
            if isinstance(parsed, LineFrequency):
                from exudyn_gearbox.analysis.lines import line_amplitude

                value = line_amplitude(ctx.spectrum, parsed.value(result.metadata))["amplitude"]
            else:
                value = parsed.function(x, ctx)
            out[f"{ch}:{name}"] = float(value)
    return out


def _rms(x, ctx):
    return float(np.sqrt(np.mean(x * x)))


def _peak(x, ctx):
    return float(np.max(np.abs(x)))


def _ratio(a: float, b: float) -> float:
    return a / b if b != 0 else float("nan")


def _crest(x, ctx):
    return _ratio(_peak(x, ctx), _rms(x, ctx))


def _kurtosis(x, ctx):
    d = x - x.mean()
    d2 = d * d
    m2 = float(np.mean(d2))
    return _ratio(float(np.mean(d2 * d2)), m2 * m2)


def _teeth_apart(x, ctx):
    return float(np.mean(x <= 0.0))


register_feature("rms", _rms, description="root mean square about zero")
register_feature("peak", _peak, description="largest absolute value")
register_feature("crest_factor", _crest, description="peak / rms", unit="-")
register_feature("kurtosis", _kurtosis, description="fourth standardised moment (3 for a Gaussian)", unit="-")
register_feature("teeth_apart", _teeth_apart, description="fraction of time with the mesh force <= 0",
                 unit="-", channels=("mesh_force",))
