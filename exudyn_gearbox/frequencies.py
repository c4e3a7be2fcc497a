"""The named frequencies of a gearbox: one registry, computed from its system or parameters.

:func:`named_frequencies` gives, for the paper's set or any gear train (docs/gear_trains.md),
each shaft's speed, each mesh's mesh frequency f_m and each bearing's FTF, BPFO, BPFI and BSF at
its own shaft's speed (Harris & Kotzalas 2006, Ch. 2; :func:`exudyn_gearbox.physics.bearing.
characteristic_frequencies`), as a :class:`FrequencyRegistry` of :class:`NamedFrequency`
entries [Hz]. Shaft speeds are signed in a train (counterclockwise > 0); frequencies are
their absolute values.

Names (the ``line:`` grammar of the sweep features and the names ``analyze`` prints are made
from them, docs/sweeps.md, docs/analysis.md):

=============  ===========================  ===============================================
kind           part-named (every gearbox)   paper names (one mesh: the paper's set, a
                                            one-stage train)
=============  ===========================  ===============================================
shaft          ``f_r(<shaft>)``             ``f_r1`` (input shaft), ``f_r2`` (load shaft):
                                            every gearbox
mesh           ``f_m(<mesh>)``              ``f_m``
bearing        ``FTF(<label>)``,            ``ftf_<label>``, ``bpfo_<label>``,
               ``BPFO(<label>)``,           ``bpfi_<label>``, ``bsf_<label>``
               ``BPFI(<label>)``,
               ``BSF(<label>)``
=============  ===========================  ===============================================

A planetary stage ``<s>`` (docs/planetary.md) adds, besides its members' ``f_r(<shaft>)``: its
mesh frequency ``f_m(<s>)`` = z_r |f_r - f_c| = z_s |f_s - f_c| (the carrier relative to the
ring), the planets' speed ``f_p(<s>)`` (absolute), the planet-pass frequency ``f_pp(<s>)`` =
N |f_c - f_r|, and the local-fault rates of a tooth fault on the sun ``f_sun(<s>)`` =
N |f_s - f_c|, on a planet ``f_planet(<s>)`` = f_m / z_p (each flank once a planet turn
relative to the carrier; a fault on a tooth that meets sun and ring shows twice that) and on
the ring ``f_ring(<s>)`` = N |f_c - f_r| (Parker & Lin 2004; McFadden & Smith 1985 for the planet
pass), all of kind ``"planetary"``.

The paper's set is the one-stage train of shafts ``input`` and ``output``, mesh ``mesh`` and
bearings 1-4 (:mod:`~exudyn_gearbox.parameters.train_translation`), so it has both forms.

A run's metadata carries the registry as ``metadata["named_frequencies_hz"]`` ({name: Hz},
written by :func:`exudyn_gearbox.outputs.make_result`); :func:`registry_of_metadata` reads it,
and for files of earlier versions, which lack it, builds the paper names from the older keys
``input_speed_hz``, ``output_speed_hz``, ``mesh_frequency_hz`` and ``bearing_frequencies_hz``.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

from exudyn_gearbox.errors import ParameterError

__all__ = [
    "BEARING_LINES", "METADATA_KEY", "PLANETARY_LINES", "FrequencyRegistry", "NamedFrequency", "canonical_name",
    "frequency_registry", "named_frequencies", "planetary_frequencies", "registry_of_metadata",
]

METADATA_KEY = "named_frequencies_hz"
"""The run-metadata entry of the registry: {name: frequency [Hz]}."""

BEARING_LINES = ("ftf", "bpfo", "bpfi", "bsf")
"""A bearing's lines: cage (fundamental train), ball pass outer and inner race, ball spin."""

KINDS = ("shaft", "mesh", "bearing", "planetary")
PLANETARY_LINES = ("f_p", "f_pp", "f_sun", "f_planet", "f_ring")
"""A planetary stage's lines besides its mesh frequency (module docstring)."""

_PART_RE = re.compile(r"^(f_r|f_m|ftf|bpfo|bpfi|bsf|f_pp|f_p|f_sun|f_planet|f_ring)\(([A-Za-z0-9_-]+)\)$",
                      re.IGNORECASE)
_PAPER_BEARING_RE = re.compile(r"^(ftf|bpfo|bpfi|bsf)_([0-9]+)$", re.IGNORECASE)


@dataclass(frozen=True)
class NamedFrequency:
    """One named frequency.

    Attributes
    ----------
    name : str
        ``"f_m(stage2)"``, ``"f_r1"``, ``"BPFO(3)"``, ``"bpfo_3"`` (module docstring).
    hz : float
        The frequency [Hz], >= 0.
    kind : str
        ``"shaft"``, ``"mesh"`` or ``"bearing"``.
    part : str
        The shaft's or mesh's name, or the bearing's label.
    line : str
        ``"f_r"``, ``"f_m"`` or a bearing line of :data:`BEARING_LINES`.
    paper : bool
        True for the paper names (``f_r1``, ``f_r2``, ``f_m``, ``bpfo_1`` ...).
    """

    name: str
    hz: float
    kind: str
    part: str
    line: str
    paper: bool = False


def _part_name(line: str, part: str) -> str:
    return f"{line.upper() if line in BEARING_LINES else line}({part})"


def canonical_name(name: str) -> str:
    """``name`` with a bearing line in its registry case (``bpfo_1``, ``BPFO(1)``), so that the
    ``line:`` grammar may write either case; other names are returned as given."""
    m = _PART_RE.match(name)
    if m and m.group(1).lower() in BEARING_LINES:
        return _part_name(m.group(1).lower(), m.group(2))
    m = _PAPER_BEARING_RE.match(name)
    if m:
        return f"{m.group(1).lower()}_{m.group(2)}"
    return name


def _parse(name: str, hz: float) -> NamedFrequency:
    """The entry of a registry name (the metadata stores names and values only)."""
    m = _PART_RE.match(name)
    if m and m.group(1) in ("f_r", "f_m") + PLANETARY_LINES + tuple(x.upper() for x in BEARING_LINES):
        line = m.group(1).lower()
        kind = {"f_r": "shaft", "f_m": "mesh", **dict.fromkeys(PLANETARY_LINES, "planetary")}.get(line, "bearing")
        return NamedFrequency(name, hz, kind, m.group(2), line)
    if name in ("f_r1", "f_r2"):
        return NamedFrequency(name, hz, "shaft", "input" if name == "f_r1" else "load", "f_r", True)
    if name == "f_m":
        return NamedFrequency(name, hz, "mesh", "", "f_m", True)
    m = _PAPER_BEARING_RE.match(name)
    if m and m.group(1) in BEARING_LINES:
        return NamedFrequency(name, hz, "bearing", m.group(2), m.group(1), True)
    raise ParameterError(f"metadata {METADATA_KEY!r}: {name!r} is no frequency name (f_r(<shaft>), f_m(<mesh>), "
                         "BPFO(<bearing>) ..., f_r1, f_r2, f_m, bpfo_<N> ...)")


@dataclass(frozen=True)
class FrequencyRegistry:
    """The named frequencies of one gearbox (:func:`named_frequencies`), in the order: shafts,
    meshes, bearings (each bearing's FTF, BPFO, BPFI, BSF); the paper names after the
    part-named ones."""

    entries: tuple[NamedFrequency, ...] = ()

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(e.name for e in self.entries)

    def as_dict(self) -> dict[str, float]:
        """{name: Hz}: the metadata entry :data:`METADATA_KEY`."""
        return {e.name: e.hz for e in self.entries}

    def __contains__(self, name: str) -> bool:
        return canonical_name(name) in self.as_dict()

    def __len__(self) -> int:
        return len(self.entries)

    def __getitem__(self, name: str) -> float:
        """The frequency [Hz] of ``name`` (either case of a bearing line); a one-line
        :class:`ParameterError` listing the valid names if there is none."""
        table = self.as_dict()
        key = canonical_name(name)
        if key not in table:
            listed = ", ".join(table) if table else "none (the run's metadata names no frequencies)"
            raise ParameterError(f"unknown frequency {name!r}; the names of this gearbox are {listed}")
        return table[key]

    def select(self, kind: str | None = None, paper: bool | None = None) -> tuple[NamedFrequency, ...]:
        """The entries of ``kind`` (None: all), paper names only (True), part-named only (False)."""
        return tuple(e for e in self.entries
                     if (kind is None or e.kind == kind) and (paper is None or e.paper == paper))

    @property
    def paper_style(self) -> bool:
        """True unless the gearbox has named meshes and no paper ``f_m`` (a train of several
        meshes): the paper's set, a one-stage train and an earlier version's file read as today.
        False for planetary stages: their lines have part names only (``f_pp(<s>)``), so the
        stage's names are shown whole (``f_m(<s>) + 2 f_pp(<s>)``, docs/planetary.md)."""
        if self.select("planetary"):
            return False
        return not self.select("mesh", paper=False) or bool(self.select("mesh", paper=True))

    def display(self) -> list[NamedFrequency]:
        """The entries ``analyze`` names lines with: the paper names where the gearbox has them
        (so a one-stage train reads as today), otherwise the part-named ones."""
        return list(self.select(paper=self.paper_style))

    def get(self, name: str, default=None):
        """The frequency [Hz] of ``name``, or ``default``."""
        return self[name] if name in self else default


def frequency_registry(shaft_speeds: dict, mesh_frequencies: dict, bearings, input_shaft: str,
                       load_shaft: str) -> FrequencyRegistry:
    """The registry of shaft speeds [Hz] (signed; shaft name -> speed), mesh frequencies [Hz]
    (mesh name -> f_m) and ``bearings`` (``[(label, {"ftf", "bpfo", "bpfi", "bsf"} [Hz])]``,
    each at its own shaft's speed). ``f_r1`` (the ``input_shaft``'s speed) and ``f_r2`` (the
    ``load_shaft``'s) are added to every gearbox; with one mesh, ``f_m`` and the bearings'
    paper names too."""
    entries = [NamedFrequency(_part_name("f_r", s), abs(float(f)), "shaft", s, "f_r")
               for s, f in shaft_speeds.items()]
    entries += [NamedFrequency(_part_name("f_m", m), abs(float(f)), "mesh", m, "f_m")
                for m, f in mesh_frequencies.items()]
    entries += [NamedFrequency(_part_name(line, label), float(freqs[line]), "bearing", label, line)
                for label, freqs in bearings for line in BEARING_LINES]
    entries.append(NamedFrequency("f_r1", abs(float(shaft_speeds[input_shaft])), "shaft", input_shaft, "f_r", True))
    entries.append(NamedFrequency("f_r2", abs(float(shaft_speeds[load_shaft])), "shaft", load_shaft, "f_r", True))
    if len(mesh_frequencies) == 1:
        (mesh, f_m), = mesh_frequencies.items()
        entries.append(NamedFrequency("f_m", abs(float(f_m)), "mesh", mesh, "f_m", True))
        entries += [NamedFrequency(f"{line}_{label}", float(freqs[line]), "bearing", label, line, True)
                    for label, freqs in bearings for line in BEARING_LINES
                    if label.isdigit()]  # paper names of numbered bearings (not a planet's, "stage_p1")
    return FrequencyRegistry(tuple(entries))


def _bearing_label(component, index: int) -> str:
    name = getattr(component, "name", "")
    return name[len("bearing_"):] if name.startswith("bearing_") else str(index + 1)


def named_frequencies(source) -> FrequencyRegistry:
    """The named frequencies of ``source`` [Hz] (module docstring).

    ``source`` is a built system (:func:`~exudyn_gearbox.model.system.build_system`: its
    operating speeds and its bearing components, so a user's own components are named as
    built), a :class:`~exudyn_gearbox.parameters.train.GearTrain`, or a
    :class:`~exudyn_gearbox.parameters.core.GearboxParameters` (the paper's format: its one-stage
    train). The system of the paper's set gives today's ``input_speed_hz``,
    ``output_speed_hz``, ``mesh_frequency_hz`` and ``bearing_frequencies_hz`` bit for bit.
    """
    if getattr(getattr(source, "params", source), "planetary", ()):  # a train of planetary stages
        return planetary_frequencies(getattr(source, "params", source))
    if hasattr(source, "bearing_components"):  # a GearboxSystem or a TrainSystem
        bearings = [(_bearing_label(c, i), f) for i, (c, f) in
                    enumerate(zip(source.bearing_components, source.bearing_frequencies()))]
        meshes = getattr(source, "mesh_frequencies", None)
        if meshes is not None:  # a gear train
            op = source.params.operating
            return frequency_registry(source.shaft_speeds, meshes, bearings, op.input_shaft, op.load_shaft)
        return frequency_registry({"input": source.input_speed, "output": source.output_speed},
                                  {"mesh": source.mesh_frequency}, bearings, "input", "output")
    from exudyn_gearbox.parameters.train_run import is_train

    train = source
    if not is_train(source):
        from exudyn_gearbox.parameters.train_translation import train_from_parameters

        train = train_from_parameters(source)
    from exudyn_gearbox.parameters.train_kinematics import mesh_kinematics, shaft_layout
    from exudyn_gearbox.physics.bearing import characteristic_frequencies

    speeds = shaft_layout(train).speeds
    meshes = {name: kin.mesh_frequency for name, kin in mesh_kinematics(train).items()}
    bearings = []
    for b in train.bearings:
        f = characteristic_frequencies(b.params, abs(speeds[b.shaft]))
        bearings.append((b.label, f.lines()))
    op = train.operating
    return frequency_registry(speeds, meshes, bearings, op.input_shaft, op.load_shaft)


def planetary_frequencies(train) -> FrequencyRegistry:
    """The registry of a train of planetary stages (module docstring): each member's
    ``f_r(<shaft>)``, ``f_r1``, ``f_r2``, and per stage ``f_m(<s>)`` and the
    :data:`PLANETARY_LINES` (``f_m`` too for a train of one stage)."""
    from exudyn_gearbox.parameters.planetary_kinematics import stage_mesh_frequency, stage_speeds

    shafts, meshes, lines = {}, {}, []
    for stage in train.planetary:
        f = stage_speeds(train, stage)
        shafts.update({getattr(stage, m): f[m] for m in ("sun", "ring", "carrier")})
        z_p = stage.planet.teeth
        f_m = stage_mesh_frequency(train, stage, f)
        meshes[stage.name] = f_m
        n = stage.planets
        values = {"f_p": abs(f["planet"]), "f_pp": n * abs(f["carrier"] - f["ring"]),
                  "f_sun": n * abs(f["sun"] - f["carrier"]), "f_planet": f_m / z_p,
                  "f_ring": n * abs(f["carrier"] - f["ring"])}
        lines += [NamedFrequency(_part_name(k, stage.name), float(v), "planetary", stage.name, k)
                  for k, v in values.items()]
    shafts = {s.name: shafts[s.name] for s in train.shafts}
    op = train.operating
    base = frequency_registry(shafts, meshes, planetary_bearing_lines(train), op.input_shaft, op.load_shaft)
    paper = [e for e in base.entries if e.paper]
    return FrequencyRegistry(tuple([e for e in base.entries if not e.paper] + lines + paper))


def planetary_bearing_lines(train) -> list[tuple[str, dict]]:
    """(label, FTF / BPFO / BPFI / BSF [Hz]) of each Hertz bearing of a planetary train: a
    member's at its member's |speed| (the housing at rest), each planet's at the relative speed
    of its races, |f_p - f_c| (the lines depend on that alone; FTF is then the cage's speed
    relative to the planet; docs/planetary.md, "Hertz bearings")."""
    from exudyn_gearbox.parameters.planetary_kinematics import stage_speeds
    from exudyn_gearbox.physics.bearing import characteristic_frequencies

    stage = train.planetary[0]
    f = stage_speeds(train, stage)
    role = stage.roles
    out = [(b.label, b.params, abs(f[role[b.shaft]])) for b in train.bearings if b.model == "hertz"]
    if stage.planet_bearing.model == "hertz":
        out += [(f"{stage.name}_p{n}", stage.planet_bearing.params, abs(f["planet"] - f["carrier"]))
                for n in range(1, stage.planets + 1)]
    return [(label, characteristic_frequencies(params, speed).lines()) for label, params, speed in out]


def registry_of_metadata(metadata: dict | None) -> FrequencyRegistry:
    """The registry of a saved run: its ``named_frequencies_hz`` entry, or, for a file of an
    earlier version without it, the paper names from the older keys (``f_r1`` from
    ``input_speed_hz``, ``f_r2`` from ``output_speed_hz``, ``f_m`` from ``mesh_frequency_hz``,
    each bearing's lines from ``bearing_frequencies_hz``, labelled 1, 2, ... in list order);
    whatever the metadata lacks is left out (a hand-made result: an empty registry)."""
    meta = metadata or {}
    table = meta.get(METADATA_KEY)
    if table is not None:
        if not (isinstance(table, dict) and all(
                isinstance(hz, (int, float)) and not isinstance(hz, bool) and math.isfinite(hz) and hz >= 0
                for hz in table.values())):
            raise ParameterError(f"metadata {METADATA_KEY!r} must map names to finite frequencies >= 0 [Hz]")
        entries = [_parse(str(name), float(hz)) for name, hz in table.items()]
        parts = {(e.kind, e.line, e.hz): e.part for e in reversed(entries) if not e.paper}
        return FrequencyRegistry(tuple(
            NamedFrequency(e.name, e.hz, e.kind, parts.get((e.kind, e.line, e.hz), e.part), e.line, e.paper)
            if e.paper and e.kind != "bearing" else e for e in entries))
    entries = []
    for name, key, kind, part in (("f_r1", "input_speed_hz", "shaft", "input"),
                                  ("f_r2", "output_speed_hz", "shaft", "load"),
                                  ("f_m", "mesh_frequency_hz", "mesh", "")):
        if meta.get(key):
            entries.append(NamedFrequency(name, float(meta[key]), kind, part, name[:3], True))
    for j, freqs in enumerate(meta.get("bearing_frequencies_hz") or []):
        entries += [NamedFrequency(f"{line}_{j + 1}", float(freqs[line]), "bearing", str(j + 1), line, True)
                    for line in BEARING_LINES if line in freqs]
    return FrequencyRegistry(tuple(entries))
