"""Components: what a model is assembled from, as data.

A :class:`Component` declares

* its named DOFs (:class:`Dof`, with their kind and so their unit), in state order;
* the inertial items that carry them (:class:`Node`: how a backend maps them onto its bodies);
* its linear structure: :class:`LinearLink` spring-dampers (the simplest element) and general
  :class:`ElementBlock` s (a DOF index vector with ``M_e``, ``K_e``, ``C_e`` and a
  speed-dependent gyroscopic ``G_e``);
* constant generalised loads;
* its nonlinear force terms (:class:`ForceTerm`: a compiled kernel, the DOFs it acts on, its
  packed data block and the auxiliary outputs it writes);
* extra output channels (e.g. the acceleration of a resonator).

A component may refer to DOFs that another component declares (a shaft links its bearings'
inner rings to its gear body; the mesh acts on both gear bodies and reads the shaft supports).
:func:`assemble` derives the DOF map, the matrices, the force-term list and the channel
registry from a list of components; nothing else in the package fixes a DOF count, a bearing
count or a DOF index.

Sign convention of a linear link between DOFs i and j (j may be the ground): the force on i is
``-k (q_i - q_j) - c (v_i - v_j)`` and the opposite force acts on j.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from exudyn_gearbox.layout import PackedLayout

DOF_KINDS = {"translation": "m", "rotation": "rad"}
"""DOF kind -> unit of its displacement (velocity: unit/s, acceleration: unit/s^2)."""

NODE_KINDS = {
    "rigid2d": 3,     # planar rigid body: coordinates (x, y, phi); mass for x, y, inertia for phi
    "point2d": 2,     # planar point mass: coordinates (x, y)
    "coordinate": 1,  # one translational coordinate with a mass
    "rotation": 1,    # one rotational coordinate with a moment of inertia
}


@dataclass(frozen=True)
class Dof:
    """One degree of freedom: a name used by every backend and output, and its kind."""

    name: str
    kind: str = "translation"
    description: str = ""

    def __post_init__(self) -> None:
        if self.kind not in DOF_KINDS:
            raise ValueError(f"DOF {self.name!r}: kind {self.kind!r} must be one of {', '.join(DOF_KINDS)}")

    @property
    def unit(self) -> str:
        return DOF_KINDS[self.kind]


@dataclass(frozen=True)
class Node:
    """An inertial item that carries some DOFs (a backend maps it onto one of its bodies).

    Attributes
    ----------
    name : str
        Item name, e.g. ``"pinion"``, ``"ring_s1"`` (the Exudyn object name).
    kind : str
        One of :data:`NODE_KINDS`.
    dofs : tuple of str
        DOF names in the node's coordinate order (``rigid2d``: x, y, phi).
    mass : float
        [kg] (``rotation``: the moment of inertia [kg m^2]).
    inertia : float
        [kg m^2], ``rigid2d`` only.
    """

    name: str
    kind: str
    dofs: tuple[str, ...]
    mass: float
    inertia: float = 0.0

    def __post_init__(self) -> None:
        if NODE_KINDS.get(self.kind) != len(self.dofs):
            raise ValueError(f"node {self.name!r}: kind {self.kind!r} needs "
                             f"{NODE_KINDS.get(self.kind)} DOFs, got {self.dofs}")

    def diagonal_masses(self) -> tuple[float, ...]:
        """Mass-matrix diagonal entries of the node's DOFs, in its coordinate order."""
        if self.kind == "rigid2d":
            return (self.mass, self.mass, self.inertia)
        return (self.mass,) * len(self.dofs)


@dataclass(frozen=True)
class LinearLink:
    """A linear spring-damper between two DOFs, or between a DOF and the ground.

    Attributes
    ----------
    name : str
        Label, e.g. ``"k_sx1"`` (the paper's symbol).
    dof_i : str
        First DOF name.
    dof_j : str or None
        Second DOF name, or None for the ground.
    stiffness : float
        [N/m] or [N m/rad].
    damping : float
        [N s/m] or [N m s/rad].
    group : str
        ``"shaft"`` (what a flexible-shaft model replaces) or ``"housing"``.
    """

    name: str
    dof_i: str
    dof_j: str | None
    stiffness: float
    damping: float
    group: str = "housing"


@dataclass(frozen=True, eq=False)
class ElementBlock:
    """A linear element over some DOFs: M_e, K_e, C_e and a gyroscopic G_e (each n x n or None).

    The element contributes ``M_e a + (C_e + spin_speed G_e) v + K_e q`` on its DOFs, in the
    order of ``dofs``. ``spin_speed`` [rad/s] is the element's constant rotation speed, by
    which its gyroscopic matrix is scaled.
    """

    name: str
    dofs: tuple[str, ...]
    mass: np.ndarray | None = None
    stiffness: np.ndarray | None = None
    damping: np.ndarray | None = None
    gyroscopic: np.ndarray | None = None
    spin_speed: float = 0.0
    group: str = "housing"

    def __post_init__(self) -> None:
        n = len(self.dofs)
        for label in ("mass", "stiffness", "damping", "gyroscopic"):
            m = getattr(self, label)
            if m is not None and np.shape(m) != (n, n):
                raise ValueError(f"element {self.name!r}: {label} matrix has shape {np.shape(m)}, "
                                 f"expected ({n}, {n}) for DOFs {self.dofs}")

    def effective_damping(self) -> np.ndarray | None:
        """C_e + spin_speed G_e, or None if the element has neither."""
        if self.damping is None and self.gyroscopic is None:
            return None
        c = np.zeros((len(self.dofs),) * 2) if self.damping is None else np.asarray(self.damping, float)
        if self.gyroscopic is not None:
            c = c + self.spin_speed * np.asarray(self.gyroscopic, float)
        return c


@dataclass(frozen=True)
class Channel:
    """One output signal: name, unit, description, and where a backend takes it from.

    ``source`` is ``"q"``, ``"v"`` or ``"a"`` (displacement, velocity, acceleration of DOF
    ``key``), ``"aux"`` (auxiliary output ``key`` of a force term, by name) or ``"nominal"``
    (nominal shaft angle or speed ``key``, computed from the time axis and the operating data,
    not from the state: :mod:`exudyn_gearbox.model.kinematics`, whose channels every system
    adds to its registry).

    ``summary`` says what a run's summary (:func:`exudyn_gearbox.summary.simulation_summary`)
    reports of the channel, in the registry's order: ``"rms"`` (its RMS after the transient),
    ``"mean"`` (its mean) and ``"spectrum"`` (its largest spectral lines; the first such channel
    of the registry). Empty: not in the summary.
    """

    name: str
    unit: str
    description: str
    source: str
    key: str
    summary: tuple[str, ...] = ()


@dataclass(frozen=True, eq=False)
class ForceTerm:
    """One nonlinear force term: a compiled kernel over some DOFs with its packed data.

    Attributes
    ----------
    name : str
        ``"bearing_1"``, ``"mesh"``, ... (also the name of its Exudyn object in a separate build).
    kernel : str
        ``"module:function"`` of its compiled kernel (signature in :mod:`model.forces`).
    dofs : tuple of str
        The DOFs the kernel reads and acts on, in the order it indexes them.
    layout : PackedLayout
        Its data block.
    data : numpy.ndarray
        The packed values (``layout.size``).
    aux : tuple of Channel
        The auxiliary outputs it writes, in order (source ``"aux"``).
    mask_kernel : str or None
        ``"module:function"`` giving the tooth-contact set (a mesh term; the aligned RK4 splits
        steps where it changes). At most one term of a system has one.
    zone_kernel : str or None
        ``"module:function"``, ``f(t, q, data, d0, idx, i0) -> int`` in [0, 63]: a set that
        switches with time alone (which ball is over a spall); the aligned RK4 splits steps
        where it changes too and passes the term its value frozen per sub-step (0: none).
    switch_kernel : str or None
        ``"module:function"``, ``f(t, q, v, data, d0, idx, i0, mask) -> int``: the state-
        dependent switches of the term that has the ``mask_kernel`` (flanks of separating
        teeth), which the aligned RK4 locates as state events (0: none).
    reference : str or None
        ``"module:function"`` of its readable plain-numpy reference,
        ``f(system, term, t, q, v) -> (forces on term.dofs, {aux name: value})``.
    gap_pairs : tuple of (str, str)
        DOF pairs across a contact gap (a bearing's rings): the static-equilibrium solver
        bridges them with a relaxed spring while the contact may be open.
    linear_standin : ((g_1, ..., g_k), k, e) or None
        A linear spring that stands in for the term in the first iterate of the static
        equilibrium: force k (g . q_first_k - e) along g on the first k DOFs (the mesh).
    """

    name: str
    kernel: str
    dofs: tuple[str, ...]
    layout: PackedLayout
    data: np.ndarray
    aux: tuple[Channel, ...] = ()
    mask_kernel: str | None = None
    reference: str | None = None
    zone_kernel: str | None = None
    switch_kernel: str | None = None
    gap_pairs: tuple[tuple[str, str], ...] = ()
    linear_standin: tuple[tuple[float, ...], float, float] | None = None

    def __post_init__(self) -> None:
        if np.shape(self.data) != (self.layout.size,):
            raise ValueError(f"force term {self.name!r}: data has shape {np.shape(self.data)}, "
                             f"its layout needs ({self.layout.size},)")


@dataclass(frozen=True)
class Component:
    """A piece of the model; see the module docstring. ``info`` holds what reports need."""

    name: str
    dofs: tuple[Dof, ...] = ()
    nodes: tuple[Node, ...] = ()
    links: tuple[LinearLink, ...] = ()
    blocks: tuple[ElementBlock, ...] = ()
    loads: tuple[tuple[str, float], ...] = ()
    terms: tuple[ForceTerm, ...] = ()
    channels: tuple[Channel, ...] = ()
    info: dict = field(default_factory=dict, compare=False)


# --- the DOF map ---------------------------------------------------------------------------
@dataclass(frozen=True)
class DofMap:
    """Names, order and kinds of the DOFs of an assembled model."""

    dofs: tuple[Dof, ...]

    def __post_init__(self) -> None:
        object.__setattr__(self, "_index", {d.name: i for i, d in enumerate(self.dofs)})

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(d.name for d in self.dofs)

    def __len__(self) -> int:
        return len(self.dofs)

    def __contains__(self, name: str) -> bool:
        return name in self._index

    def index(self, name: str) -> int:
        """Position of DOF ``name`` in the state vector; raises ``KeyError`` naming the valid ones."""
        try:
            return self._index[name]
        except KeyError:
            raise KeyError(f"unknown DOF {name!r}; valid: {', '.join(self.names)}") from None

    def indices(self, names) -> np.ndarray:
        return np.array([self.index(n) for n in names], dtype=np.int64)

    def kind(self, name: str) -> str:
        return self.dofs[self.index(name)].kind

    def is_rotation(self, name: str) -> bool:
        return self.kind(name) == "rotation"


def velocity_name(dof: str) -> str:
    """Channel name of a DOF's velocity (``v_`` prefix)."""
    return f"v_{dof}"


# --- assembly ----------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class Assembly:
    """Everything derived from a component list: DOF map, matrices, terms, channels."""

    components: tuple[Component, ...]
    dofs: DofMap
    nodes: tuple[Node, ...]
    links: tuple[LinearLink, ...]
    blocks: tuple[ElementBlock, ...]
    loads: dict
    terms: tuple[ForceTerm, ...]
    channels: tuple[Channel, ...]

    def component(self, name: str) -> Component:
        for c in self.components:
            if c.name == name:
                return c
        raise KeyError(f"no component {name!r}; components: {', '.join(c.name for c in self.components)}")


def _check_refs(where: str, names, dof_map: DofMap) -> None:
    for n in names:
        if n is not None and n not in dof_map:
            raise ValueError(f"{where}: DOF {n!r} is declared by no component")


def assemble(components) -> Assembly:
    """Derive the DOF map (names in order of declaration), the node list, links, blocks, loads,
    force terms and channels of a model from its components, checking every cross-reference."""
    components = tuple(components)
    names = [c.name for c in components]
    if len(set(names)) != len(names):
        raise ValueError(f"component names must be unique: {names}")
    dofs = [d for c in components for d in c.dofs]
    dof_names = [d.name for d in dofs]
    duplicates = sorted({n for n in dof_names if dof_names.count(n) > 1})
    if duplicates:
        raise ValueError(f"DOFs declared twice: {duplicates}")
    dof_map = DofMap(tuple(dofs))
    nodes = tuple(n for c in components for n in c.nodes)
    carried = [d for n in nodes for d in n.dofs]
    if sorted(carried) != sorted(dof_names):
        missing = sorted(set(dof_names) - set(carried))
        extra = sorted(set(carried) - set(dof_names)) or sorted({d for d in carried if carried.count(d) > 1})
        raise ValueError(f"every DOF needs exactly one node: without one {missing}, unknown or "
                         f"carried twice {extra}")
    links = tuple(link for c in components for link in c.links)
    for link in links:
        _check_refs(f"link {link.name!r}", (link.dof_i, link.dof_j), dof_map)
    blocks = tuple(b for c in components for b in c.blocks)
    for b in blocks:
        _check_refs(f"element {b.name!r}", b.dofs, dof_map)
    loads: dict[str, float] = {}
    for c in components:
        for dof, value in c.loads:
            _check_refs(f"load of {c.name!r}", (dof,), dof_map)
            loads[dof] = loads.get(dof, 0.0) + float(value)
    terms = tuple(t for c in components for t in c.terms)
    for t in terms:
        _check_refs(f"force term {t.name!r}", t.dofs, dof_map)
    if len({t.name for t in terms}) != len(terms):
        raise ValueError(f"force-term names must be unique: {[t.name for t in terms]}")
    if sum(t.mask_kernel is not None for t in terms) > 1:
        raise ValueError("at most one force term may define the tooth-contact set (mask_kernel)")
    if any(t.switch_kernel is not None and t.mask_kernel is None for t in terms):
        raise ValueError("a switch_kernel belongs to the term with the tooth-contact set (mask_kernel)")
    channels = _channels(dof_map, components, terms)
    return Assembly(components, dof_map, nodes, links, blocks, loads, terms, channels)


def _channels(dof_map: DofMap, components, terms) -> tuple[Channel, ...]:
    """The channel registry: DOF displacements, velocities, declared extras, force-term outputs."""
    out = [Channel(d.name, d.unit, d.description or f"displacement {d.name}", "q", d.name)
           for d in dof_map.dofs]
    out += [Channel(velocity_name(d.name), f"{d.unit}/s", f"velocity of {d.name}", "v", d.name)
            for d in dof_map.dofs]
    for c in components:
        for ch in c.channels:
            if ch.source in ("q", "v", "a"):
                _check_refs(f"channel {ch.name!r}", (ch.key,), dof_map)
            out.append(ch)
    for t in terms:
        out.extend(t.aux)
    seen = [ch.name for ch in out]
    dup = sorted({n for n in seen if seen.count(n) > 1})
    if dup:
        raise ValueError(f"channel names declared twice: {dup}")
    return tuple(out)

