"""The Exudyn backend: the gearbox as an Exudyn multibody system.

This is the only module of the package that imports :mod:`exudyn`; Exudyn's CamelCase idiom
stays here. Everything is assembled from a :class:`~exudyn_gearbox.model.system.GearboxSystem`
(masses, linear links, loads, packed force data); no physics is recomputed here.

Item mapping (``docs/exudyn_backend.md`` has the full table), from the system's components:

* each model :class:`~exudyn_gearbox.model.components.Node` becomes one Exudyn node and body:
  ``rigid2d`` (the gear bodies) ``NodeRigidBody2D`` + ``ObjectRigidBody2D`` with coordinates
  (x, y, phi) and the reference point at the centre of mass (mass matrix diag(m, m, J), no
  velocity-dependent terms, as in the lumped model); ``point2d`` (bearing rings)
  ``NodePoint2D`` + ``ObjectMassPoint2D``; ``coordinate`` (resonators) ``Node1D`` +
  ``ObjectMass1D``; ``rotation`` (rotor inertias) ``Node1D`` + ``ObjectRotationalMass1D``;
* every :class:`~exudyn_gearbox.model.components.LinearLink`: one
  ``ObjectConnectorCoordinateSpringDamper`` between two ``MarkerNodeCoordinate`` (the ground
  side: a coordinate marker on a ``NodePointGround``); the shaft links are added by
  :func:`_add_shafts` alone;
* every :class:`~exudyn_gearbox.model.components.ElementBlock`: one ``ObjectGenericODE2``
  with its M_e, K_e and C_e + spin G_e over the nodes of its DOFs;
* loads: ``LoadCoordinate`` on the DOF's marker;
* all nonlinear force terms (Hertz ball contact, the mesh force with its Delta a / theta
  feedback): ONE ``ObjectGenericODE2`` with a zero mass matrix whose ``forceUserFunction``
  calls the compiled kernel generated for the system's terms (:mod:`exudyn_gearbox.model.kernel`).
  It spans every node so that its ``Coordinates``, ``Coordinates_t`` and ``Coordinates_tt``
  sensors record the whole state with three sensors. Exudyn adds the user force to the
  right-hand side, ``M q'' + D q' + K q = f + f_user`` (checked by a test).

Solvers: ``"rk4"`` is Exudyn's explicit RK44 with a fixed step; ``"generalized-alpha"`` is
Exudyn's implicit generalized-alpha method with a fixed step. Any other method (scipy's
``"radau"``, ``"bdf"``, the numpy backend's ``"rk4-aligned"``) raises
:class:`~exudyn_gearbox.errors.ParameterError` naming the methods this backend has and the
backend that has the one asked for: nothing is swapped behind the user's back. A state that
becomes non-finite or leaves the physical range (1 mm, 1 rad) stops the run from inside the
user function and raises :class:`~exudyn_gearbox.errors.SimulationUnstable` naming the time,
the DOF and a step to try; a failure of Exudyn's solver itself raises the same error.

Speed (the paper case, 2e5 RK44 steps): the Python callback is the cost, so the user function
does one call of a compiled wrapper with five packed arguments (numba's dispatcher costs about
0.2 us per argument), returns a preallocated array, reads the stage state for RK44 through
no-copy views of Exudyn's current ODE2 vectors instead of converting the two lists Exudyn
passes (0.3 instead of 1 us each; a test checks that both give identical results), and answers
RK44's end-of-step evaluation, which is the next step's first stage, from a one-entry cache.
Measured figures: ``docs/exudyn_backend.md``.
"""

from __future__ import annotations

import math
import signal
import time as _time
from collections import Counter
from dataclasses import dataclass, field

import exudyn as exu
import numpy as np
from exudyn.itemInterface import (
    LoadCoordinate,
    MarkerNodeCoordinate,
    Node1D,
    NodePoint2D,
    NodePointGround,
    NodeRigidBody2D,
    ObjectConnectorCoordinateSpringDamper,
    ObjectGenericODE2,
    ObjectMass1D,
    ObjectMassPoint2D,
    ObjectRigidBody2D,
    ObjectRotationalMass1D,
    SensorBody,
)

from exudyn_gearbox._compiled import compile_seconds
from exudyn_gearbox.backends import REGISTRY, backends_with_method
from exudyn_gearbox.errors import ParameterError, SimulationUnstable
from exudyn_gearbox.model.kernel import force_plan, kernel_kinds
from exudyn_gearbox.model.kernel_templates import (
    EXUDYN_INT_HEADER,
    STATUS_DIVERGED as _STATUS_DIVERGED,
    STATUS_OK as _STATUS_OK,
)
from exudyn_gearbox.layout import PackedLayout

# the numpy backend's divergence bounds, so that both backends call the same run unstable
from exudyn_gearbox.model.divergence import diverged, state_limits
from exudyn_gearbox.model.stability import largest_step_estimate, require_explicit_stable
from exudyn_gearbox.outputs import OutputSpec, make_result, resolve, rows_from_histories
from exudyn_gearbox.results import SimulationResult

NAME = "exudyn"
_STATUS_INTERRUPT = 3
"""Status a SIGINT handler writes into the user functions' integer buffers (non-zero: the
next call hands over to Python, which stops the solver)."""
CONNECTOR_BUILDS = ("fused", "separate")
"""How the force terms become Exudyn objects (:func:`build_gearbox`)."""
METHODS = REGISTRY[NAME].methods
"""Solvers of this backend (``solver.method``)."""

DEFAULT_SPECTRAL_RADIUS = 0.9
"""Spectral radius at infinite frequency of the generalized-alpha method (Exudyn's default)."""

LINEARIZATION_EPSILON = 2e-11
"""[m] Step of Exudyn's forward-difference Jacobian in :meth:`ExudynGearbox.linearize`.

Exudyn differentiates with ``eps = relativeEpsilon * max(minimumCoordinateSize, |q_i|)``, the
same eps for the derivatives by q_i and by its velocity. With ``minimumCoordinateSize = 1e-4``
every translation (all below 0.1 mm) gets eps = 2e-11 m. Two errors compete:

* truncation, about eps f''/2: for Hertz contact (F ~ delta^1.5, ball deflections of some
  1e-6 m) eps / (4 delta) of a ball's tangent; it grows with eps: 1.2e-6 of the stiffness
  matrix norm at eps = 1e-10, 2.3e-7 at 2e-11;
* round-off in the velocity derivatives (the mesh damping force is linear in v, so only
  round-off is left): ulp(F_M) / (R eps) ~ 6e-14 N / (R eps) against a damping norm of
  ~4e3 N s/m; it grows as eps shrinks: 6e-8 of the damping matrix norm at eps = 1e-10,
  4.5e-7 at 2e-11, 1.3e-6 at 1e-11.

2e-11 balances the two (both below 1e-6 of the respective norm, eigenfrequencies within
4.4e-7; the sweep is in ``docs/exudyn_backend.md``). Steps above ~1e-9 m let a perturbation of
an inner ring move the contact-ratio jump of the mesh stiffness across the static equilibrium
at t = 0 (phase 0 is a jump phase), and the tangent becomes meaningless.
"""
_LIN_MIN_COORDINATE = 1e-4


_I = {name: EXUDYN_INT_HEADER.offset(name) for name in EXUDYN_INT_HEADER.names}
"""Offsets in the integer buffer of the force user function (kernel_templates.EXUDYN_INT_HEADER)."""


def _float_buffer_layout(n: int, n_aux: int, n_data: int) -> PackedLayout:
    """Float buffer of the force user function: bounds, DOF-order q, v, forces, object-order
    output, time of the cached result, aux, then the system's force data."""
    return PackedLayout((("limits", n), ("q", n), ("v", n), ("f", n), ("out", n), ("t", 1),
                         ("aux", n_aux), ("data", n_data)))


@dataclass(eq=False)
class _ForceObject:
    """One force GenericODE2 of the build: its DOFs, buffers, user functions and number."""

    name: str
    dofs: tuple[str, ...]
    buf: np.ndarray
    ints: np.ndarray
    user_functions: dict = field(default_factory=dict)
    number: int = -1
    active: str = "plain"


class _Interrupted(Exception):
    """Raised inside the user function to stop Exudyn's solver after Ctrl-C."""


class _Diverged(Exception):
    """Raised inside the user function to stop Exudyn's solver on a diverging state."""


# --- the builder -------------------------------------------------------------------------------
class ExudynGearbox:
    """The gearbox built into an Exudyn ``MainSystem``; create it with :func:`build_gearbox`.

    Attributes
    ----------
    system : GearboxSystem
        The backend-neutral description it was built from.
    mbs : exudyn.MainSystem
        The Exudyn system (add your own items to it, then call :meth:`simulate`).
    system_container : exudyn.SystemContainer or None
        The container created for ``mbs`` (None when ``mbs`` was given).
    prefix : str
        Prepended to the Exudyn names of all items (``mbs.GetObjectNumber(prefix + "pinion")``).
    node : dict
        DOF name -> Exudyn node number.
    coordinate : dict
        DOF name -> (node number, coordinate index in the node).
    objects : dict
        Named object numbers: ``"ring_s1"``, ``"ring_p1"``, ``"resonator_r1"``, ``"pinion"``,
        ``"gear"``, ``"shaft_f1"``, ``"shaft_f2"``, ``"nonlinear_forces"`` and one per link
        under the link's name (``"k_sx1"``, ``"k_py3"``, ...).
    markers : dict
        DOF name -> ``MarkerNodeCoordinate`` number, and ``"ground"``.
    loads : dict
        DOF name -> ``LoadCoordinate`` number.
    sensors : dict
        ``"q"``, ``"v"``, ``"a"`` -> sensor numbers (Coordinates, Coordinates_t, Coordinates_tt of
        the nonlinear-force object, i.e. the whole gearbox state).
    """

    def __init__(self, system, mbs, system_container=None, nonlinear: bool = True,
                 prefix: str = "", connectors: str = "fused"):
        if connectors not in CONNECTOR_BUILDS:
            raise ParameterError(f"connectors = {connectors!r}: must be one of {', '.join(CONNECTOR_BUILDS)}")
        self.connectors = connectors
        self.system = system
        self.prefix = prefix
        self.mbs = mbs
        self.system_container = system_container
        self.nonlinear = nonlinear
        self.node: dict[str, int] = {}
        self.coordinate: dict[str, tuple[int, int]] = {}
        self.objects: dict[str, int] = {}
        self.markers: dict[str, int] = {}
        self.loads: dict[str, int] = {}
        self.sensors: dict[str, int] = {}
        self._own = {"nodes": [], "objects": [], "markers": [], "loads": [], "sensors": []}
        n = system.n_dof
        index = system.dofs.index
        # nodes in the order of first appearance of their DOFs in the state order
        self._layout = sorted(system.assembly.nodes, key=lambda nd: min(index(d) for d in nd.dofs))
        self._local = np.empty(n, dtype=np.int64)
        self._limits = state_limits(system)
        self._views: list = [None, None]
        self._force_objects: list[_ForceObject] = []
        self._initial_q = np.zeros(n)
        self._initial_v = np.zeros(n)
        self._build()

    # --- assembly ---------------------------------------------------------------------------
    def _add(self, kind: str, item) -> int:
        adder = {"nodes": self.mbs.AddNode, "objects": self.mbs.AddObject,
                 "markers": self.mbs.AddMarker, "loads": self.mbs.AddLoad,
                 "sensors": self.mbs.AddSensor}[kind]
        if self.prefix and getattr(item, "name", ""):
            item.name = self.prefix + item.name
        number = adder(item)
        self._own[kind].append(number)
        return number

    def _build(self) -> None:
        offset = 0
        index = self.system.dofs.index
        for node in self._layout:
            names = node.dofs
            zeros = [0.0] * len(names)
            n = self._add("nodes", _node_item(node, zeros))
            self.objects[node.name] = self._add("objects", _body_item(node, n))
            for c, name in enumerate(names):
                self.node[name] = n
                self.coordinate[name] = (n, c)
                self._local[index(name)] = offset + c
            offset += len(names)

        ground = self._add("nodes", NodePointGround(name="ground", referenceCoordinates=[0.0, 0.0, 0.0]))
        self.node["ground"] = ground
        self.markers["ground"] = self._add("markers", MarkerNodeCoordinate(
            name="marker_ground", nodeNumber=ground, coordinate=0))
        for name in self.system.dof_names:
            n, c = self.coordinate[name]
            self.markers[name] = self._add("markers", MarkerNodeCoordinate(
                name=f"marker_{name}", nodeNumber=n, coordinate=c))

        shaft = [link for link in self.system.links if link.group == "shaft"]
        other = [link for link in self.system.links if link.group != "shaft"]
        _add_shafts(self, shaft)
        for link in other:
            self._add_link(link)
        for block in self.system.assembly.blocks:
            self._add_block(block)

        for name, value in self.system.loads.items():
            self.loads[name] = self._add("loads", LoadCoordinate(
                name=f"load_{name}", markerNumber=self.markers[name], load=float(value)))

        self._add_nonlinear_forces()
        self.mbs.Assemble()

    def _add_link(self, link) -> int:
        """One LinearLink as a CoordinateSpringDamper (marker 0: dof_j or ground, marker 1: dof_i).

        Exudyn's force on marker 1 is -k (q_1 - q_0) - d (v_1 - v_0), the opposite on marker 0:
        the sign convention of :class:`~exudyn_gearbox.model.system.LinearLink`.
        """
        m0 = self.markers["ground" if link.dof_j is None else link.dof_j]
        number = self._add("objects", ObjectConnectorCoordinateSpringDamper(
            name=link.name, markerNumbers=[m0, self.markers[link.dof_i]],
            stiffness=float(link.stiffness), damping=float(link.damping), offset=0.0))
        self.objects[link.name] = number
        return number

    def _add_block(self, block) -> int:
        """An element block as an ObjectGenericODE2 (M_e, K_e, C_e + spin G_e) over the nodes of
        its DOFs, the matrices expanded to all coordinates of those nodes."""
        nodes = list(dict.fromkeys(self.node[d] for d in block.dofs))
        coords = [(nd, c) for nd in nodes for c in range(len(self._node_dofs(nd)))]
        position = {nc: k for k, nc in enumerate(coords)}
        rows = [position[self.coordinate[d]] for d in block.dofs]
        size = len(coords)
        matrices = {}
        for key, value in (("massMatrix", block.mass), ("stiffnessMatrix", block.stiffness),
                           ("dampingMatrix", block.effective_damping())):
            full = np.zeros((size, size))
            if value is not None:
                full[np.ix_(rows, rows)] = value
            matrices[key] = full
        number = self._add("objects", ObjectGenericODE2(name=block.name, nodeNumbers=nodes, **matrices))
        self.objects[block.name] = number
        return number

    def _node_dofs(self, node_number: int) -> list[str]:
        return [d for d, (nd, _) in sorted(self.coordinate.items(), key=lambda kv: kv[1][1])
                if nd == node_number]

    def _add_nonlinear_forces(self) -> None:
        """The force objects: one fused GenericODE2 carrying every term and the state sensors,
        or (``connectors="separate"``) one per term plus a force-free ``state`` object that
        carries the sensors."""
        system = self.system
        kernel_module = system.kernel
        all_dofs = list(system.dof_names)
        if self.connectors == "fused":
            force = self._force_object("nonlinear_forces", all_dofs, system.force_index,
                                       system.force_data, kernel_module.N_AUX,
                                       kernel_module.exudyn_force)
            self._force_objects = [force]
            sensor_object = force.number
        else:
            self._force_objects = []
            index = system.dofs.index
            for term in system.terms:
                nodes = {self.node[d] for d in term.dofs}
                dof_list = sorted((d for d in all_dofs if self.node[d] in nodes), key=index)
                position = {d: p for p, d in enumerate(dof_list)}
                local_idx = np.array([position[d] for d in term.dofs], dtype=np.int64)
                plan = force_plan((term,), kernel_kinds(system.terms))  # its own one-term plan
                term_index = np.concatenate([plan, local_idx])
                self._force_objects.append(self._force_object(
                    term.name, dof_list, term_index, term.data, len(term.aux), kernel_module.exudyn_force))
            sensor_object = self._add_object_over(all_dofs, "state")
        for key, variable in (("q", exu.OutputVariableType.Coordinates),
                              ("v", exu.OutputVariableType.Coordinates_t),
                              ("a", exu.OutputVariableType.Coordinates_tt)):
            self.sensors[key] = self._add("sensors", SensorBody(
                name=f"sensor_{key}", bodyNumber=sensor_object, outputVariableType=variable,
                storeInternal=True, writeToFile=False))

    def _nodes_of(self, dof_list) -> list[int]:
        """Exudyn nodes carrying ``dof_list``, in the builder's node order."""
        wanted = {self.node[d] for d in dof_list}
        return [self.node[nd.dofs[0]] for nd in self._layout if self.node[nd.dofs[0]] in wanted]

    def _add_object_over(self, dof_list, name: str, **kwargs) -> int:
        """A zero-mass ObjectGenericODE2 over the nodes of ``dof_list`` (all their coordinates)."""
        nodes = self._nodes_of(dof_list)
        size = sum(len(self._node_dofs(nd)) for nd in nodes)
        number = self._add("objects", ObjectGenericODE2(
            name=name, nodeNumbers=nodes, massMatrix=np.zeros((size, size)), **kwargs))
        self.objects[name] = number
        return number

    def _force_object(self, name, dof_list, idx, data, n_aux, kernel) -> _ForceObject:
        """One force GenericODE2 over ``dof_list`` whose user function runs ``kernel`` (an
        ``exudyn_force*`` of the generated module) on the term data ``data`` with DOF
        indices ``idx`` into ``dof_list``."""
        n = len(dof_list)
        index = self.system.dofs.index
        # object-local coordinate index of each DOF of dof_list (nodes in builder order)
        local, offset = {}, 0
        for nd in self._nodes_of(dof_list):
            for c, d in enumerate(self._node_dofs(nd)):
                local[d] = offset + c
            offset += len(self._node_dofs(nd))
        layout = _float_buffer_layout(n, n_aux, data.size)
        buf = np.zeros(layout.size)
        layout.view(buf, "limits")[:] = self._limits[[index(d) for d in dof_list]]
        layout.view(buf, "data")[:] = data
        header = EXUDYN_INT_HEADER.size
        ints = np.zeros(header + 2 * n + idx.size, dtype=np.int64)
        for block in ("limits", "q", "v", "f", "out", "t", "aux", "data"):
            ints[_I[f"f_{block}"]] = layout.offset(block)
        ints[_I["n"]] = n
        ints[_I["local"]] = header
        ints[_I["global"]] = header + n
        ints[_I["idx"]] = header + 2 * n
        ints[_I["n_idx"]] = idx.size
        ints[header:header + n] = [local[d] for d in dof_list]
        ints[header + 2 * n:] = idx
        force = _ForceObject(name, tuple(dof_list), buf, ints)
        handle = self._user_function_event
        asarray = np.asarray
        out = layout.view(buf, "out")  # numpy view of the kernel's output block

        def force_user_function(mbs, t, item_number, q, q_t):
            """Plain form: Exudyn passes the object's q, q_t as lists."""
            kernel(t, asarray(q), asarray(q_t), buf, ints)
            if ints[0]:
                handle(t, force)
            return out

        system_data = self.mbs.systemData
        get_q, get_v = system_data.GetODE2Coordinates, system_data.GetODE2Coordinates_t
        current = exu.ConfigurationType.Current
        views = self._views  # [q, v] views of Exudyn's current ODE2 vectors, taken per run

        def force_user_function_views(mbs, t, item_number, q, q_t):
            """Fast form for RK44: the same stage state read through no-copy views of Exudyn's
            current ODE2 coordinates and velocities, taken at the first call of each run (the
            solver does not reallocate them during a run); saves two list conversions. It is
            installed by :meth:`simulate` for its own run only."""
            if views[0] is None:
                views[0] = get_q(current, False)
                views[1] = get_v(current, False)
            kernel(t, views[0], views[1], buf, ints)
            if ints[0]:
                handle(t, force)
            return out

        force.user_functions = {"plain": force_user_function, "views": force_user_function_views}
        kwargs = {"forceUserFunction": force_user_function} if self.nonlinear else {}
        force.number = self._add_object_over(dof_list, name, **kwargs)
        return force

    def _select_user_function(self, form: str) -> None:
        """Use the ``"plain"`` (list arguments) or ``"views"`` form of the force user functions."""
        if not self.nonlinear:
            return
        if not self.mbs.systemIsConsistent:
            self.mbs.Assemble()
        global_index = dict(zip(self.system.dof_names, self.ode2_index_of_dof()))
        for force in self._force_objects:
            ints = force.ints
            start = ints[_I["global"]]
            ints[start:start + len(force.dofs)] = [global_index[d] for d in force.dofs]
            ints[_I["source"]] = ints[_I["global"]] if form == "views" else ints[_I["local"]]
            if form != force.active:
                self.mbs.SetObjectParameter(force.number, "forceUserFunction", force.user_functions[form])
                force.active = form
        if not self.mbs.systemIsConsistent:
            self.mbs.Assemble()

    # --- events from the user function -----------------------------------------------------
    def _catch_interrupt(self):
        """Route Ctrl-C during a solve to a flag that the force user functions see, so that the
        solver stops at the next call instead of printing a traceback from inside Exudyn.
        Returns the previous SIGINT handler, or None if none was installed (no user function
        to see the flag, or not in the main thread)."""
        if not (self.nonlinear and self._force_objects):
            return None
        forces = self._force_objects

        def on_sigint(signum, frame):
            self._interrupted = True
            for force in forces:
                force.ints[_I["status"]] = _STATUS_INTERRUPT

        try:
            return signal.signal(signal.SIGINT, on_sigint)
        except ValueError:  # not the main thread: keep Python's default behaviour
            return None

    def _user_function_event(self, t: float, force: _ForceObject) -> None:
        if self._interrupted:
            raise _Interrupted(f"interrupted at t = {t:.6g} s")
        status = force.ints[_I["status"]]
        if status == _STATUS_DIVERGED:
            name = force.dofs[int(force.ints[_I["dof"]])]
            self._diverged_at = (t, self.system.dofs.index(name))
            raise _Diverged(f"{name} diverged at t = {t:.6g} s")
        force.ints[_I["status"]] = _STATUS_OK
        if self._progress is not None and self._t_end > 0:
            self._progress(min(1.0, t / self._t_end))

    _progress = None
    _t_end = 0.0
    _diverged_at = None
    _interrupted = False

    # --- inspection ---------------------------------------------------------------------------
    def item_counts(self) -> dict:
        """Items this builder created, by kind and Exudyn type name.

        Returns
        -------
        dict
            ``{"nodes": {"RigidBody2D": 2, ...}, "objects": {...}, "markers": {...},
            "loads": {...}, "sensors": {...}}``; items a user added to ``mbs`` are not counted.
        """
        getters = {"nodes": (self.mbs.GetNode, "nodeType"),
                   "objects": (self.mbs.GetObject, "objectType"),
                   "markers": (self.mbs.GetMarker, "markerType"),
                   "loads": (self.mbs.GetLoad, "loadType"),
                   "sensors": (self.mbs.GetSensor, "sensorType")}
        counts = {}
        for kind, (get, key) in getters.items():
            counts[kind] = dict(Counter(str(get(i)[key]) for i in self._own[kind]))
        return counts

    def ode2_index_of_dof(self) -> np.ndarray:
        """Exudyn's global ODE2 coordinate index of each DOF, in DOF order (n,) int.

        ``M_dof = M_exudyn[np.ix_(idx, idx)]`` permutes an Exudyn matrix into DOF order.
        """
        if not self.mbs.systemIsConsistent:
            self.mbs.Assemble()
        return np.array([self.mbs.GetNodeODE2Index(self.coordinate[n][0]) + self.coordinate[n][1]
                         for n in self.system.dof_names], dtype=np.int64)

    def set_initial_state(self, q=None, v=None) -> None:
        """Initial displacements and velocities (n,) in DOF order [m, rad], [m/s, rad/s].

        None keeps the zero state (the paper's). Re-assembles ``mbs``.
        """
        n_dof = self.system.n_dof
        self._initial_q = np.zeros(n_dof) if q is None else np.array(q, dtype=float)
        self._initial_v = np.zeros(n_dof) if v is None else np.array(v, dtype=float)
        for arr, label in ((self._initial_q, "q"), (self._initial_v, "v")):
            if arr.shape != (n_dof,):
                raise ParameterError(f"initial {label}: shape {arr.shape}, expected ({n_dof},)")
        for node in self._layout:
            n = self.node[node.dofs[0]]
            idx = [self.system.dofs.index(name) for name in node.dofs]
            self.mbs.SetNodeParameter(n, "initialCoordinates", [float(x) for x in self._initial_q[idx]])
            self.mbs.SetNodeParameter(n, "initialVelocities", [float(x) for x in self._initial_v[idx]])
        self.mbs.Assemble()

    def linearize(self, q=None, v=None, t: float = 0.0, epsilon: float | None = None
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Exudyn's ``ComputeLinearizedSystem`` at (t, q, v), permuted into DOF order.

        Parameters
        ----------
        q, v : array_like, optional
            State (n,) in DOF order; zero if None.
        t : float
            Time [s] seen by the force user function (the static solver's ``loadStepStart``).
        epsilon : float, optional
            Differentiation step [m] or [rad] for coordinates below 1e-4 (larger ones get
            ``epsilon * |q_i| / 1e-4``); default :data:`LINEARIZATION_EPSILON`.

        Returns
        -------
        (M, K, D)
            Mass, tangent stiffness and tangent damping (n x n each) in DOF order, the
            tangents of the nonlinear forces by Exudyn's forward differences with step
            :data:`LINEARIZATION_EPSILON`.
        """
        saved = (self._initial_q.copy(), self._initial_v.copy())
        self.set_initial_state(q, v)
        self._select_user_function("plain")
        try:
            ss = exu.SimulationSettings()
            ss.staticSolver.loadStepStart = float(t)
            nd = ss.staticSolver.newton.numericalDifferentiation
            nd.minimumCoordinateSize = _LIN_MIN_COORDINATE
            nd.relativeEpsilon = (LINEARIZATION_EPSILON if epsilon is None else epsilon) / _LIN_MIN_COORDINATE
            nd.addReferenceCoordinatesToEpsilon = False
            m, k, d = self.mbs.ComputeLinearizedSystem(ss)
        finally:
            self.set_initial_state(*saved)
        idx = self.ode2_index_of_dof()
        sel = np.ix_(idx, idx)
        return np.asarray(m)[sel].copy(), np.asarray(k)[sel].copy(), np.asarray(d)[sel].copy()

    # --- simulation ---------------------------------------------------------------------------
    def simulate(self, settings=None, progress=None, outputs: OutputSpec | None = None,
                 spectral_radius: float = DEFAULT_SPECTRAL_RADIUS,
                 state_access: str = "auto", check_stability: bool = True) -> SimulationResult:
        """Integrate with Exudyn's solver from the initial state (zero unless set).

        Parameters
        ----------
        settings : SolverSettings, optional
            Defaults to ``system.params.solver``. ``method``: ``"rk4"`` (RK44, fixed step) or
            ``"generalized-alpha"`` (also for ``"radau"`` / ``"bdf"``); ``"rk4-aligned"``
            raises :class:`ParameterError`.
        progress : callable, optional
            Called as ``progress(fraction)`` during the run.
        spectral_radius : float
            rho_inf of the generalized-alpha method, in [0, 1].
        state_access : {"auto", "views", "plain"}
            How the force user function reads the state: ``"plain"`` from its list arguments,
            ``"views"`` through no-copy views of Exudyn's current ODE2 vectors (faster, the same
            numbers); ``"auto"``: views for RK44, plain for generalized-alpha.
        check_stability : bool
            For RK44, refuse at once a step that the gearbox's linearisation says cannot be
            stable (:func:`~exudyn_gearbox.model.stability.require_explicit_stable`; items a
            user added to ``mbs`` are not part of that check).

        Returns
        -------
        SimulationResult
            q, v, a in DOF order from the sensors of the nonlinear-force object, sampled at
            every step; ``a`` at t = 0 from Exudyn's right-hand side and mass matrix.
        """
        system = self.system
        settings = settings or system.params.solver
        solver_type = _solver_type(settings.method)
        resolved = resolve(outputs, system, settings.dt)
        if not 0.0 <= spectral_radius <= 1.0:
            raise ParameterError(f"spectral_radius = {spectral_radius!r}: must be in [0, 1]")
        n_steps = round(settings.t_end / settings.dt)
        dt = settings.dt
        t_end = n_steps * dt
        ss = _simulation_settings(solver_type, n_steps, t_end, dt, spectral_radius)

        if state_access not in ("auto", "views", "plain"):
            raise ParameterError(f"state_access = {state_access!r}: must be auto, views or plain")
        explicit = solver_type == exu.DynamicSolverType.RK44
        if explicit and check_stability:
            require_explicit_stable(system, dt)
        if state_access == "auto":
            state_access = "views" if explicit else "plain"
        # Exudyn's explicit solvers store zero accelerations with the initial values
        a0 = self.accelerations(t=0.0) if explicit else None
        self._select_user_function(state_access)
        for force in self._force_objects:
            for key in ("status", "dof", "countdown", "interval", "calls", "cached", "hits"):
                force.ints[_I[key]] = 0
        self._views[0] = self._views[1] = None
        self._diverged_at = None
        self._progress = progress
        self._t_end = t_end
        if progress is not None:
            calls = 5 if solver_type == exu.DynamicSolverType.RK44 else 3
            interval = max(1, (n_steps * calls) // 100)
            first = self._force_objects[0].ints  # one object reports progress
            first[_I["countdown"]] = first[_I["interval"]] = interval
        start = _time.perf_counter()
        compiled_before = compile_seconds()
        failure = None
        printing = exu.config.printToConsole
        exu.config.printToConsole = False  # the solver's "DYNAMIC SOLVER FAILED" banner
        self._interrupted = False
        previous_handler = self._catch_interrupt()
        try:
            ok = self.mbs.SolveDynamic(ss, solverType=solver_type, storeSolver=False)
            if not ok:
                failure = "Exudyn's solver reported failure"
        except exu.ExudynError as err:
            cause = err.__cause__
            if cause is not None and not isinstance(cause, (_Diverged, _Interrupted)):
                raise  # an error in some Python user function: a bug, not an instability
            failure = str(err).splitlines()[0]
        finally:
            exu.config.printToConsole = printing
            self._progress = None
            if previous_handler is not None:
                signal.signal(signal.SIGINT, previous_handler)
        if self._interrupted:
            self._select_user_function("plain")
            raise KeyboardInterrupt("Exudyn run interrupted")
        wall = _time.perf_counter() - start
        compiled = compile_seconds() - compiled_before
        # back to the plain form: the views are valid for this run only, and a later solve
        # of this mbs (by the user, or by another gearbox built into it) must not read them
        self._select_user_function("plain")
        calls = sum(int(f.ints[_I["calls"]]) for f in self._force_objects)

        if self._diverged_at is not None:
            t_bad, i_bad = self._diverged_at
            raise SimulationUnstable(self._unstable_message(settings, t_bad, i_bad, "diverged"))
        q, v, a, time = self._stored_states()
        if failure is not None:
            t_fail = float(time[-1]) if time.size else 0.0
            i_bad = _worst_dof(q[-1], self._limits) if time.size else 0
            raise SimulationUnstable(self._unstable_message(settings, t_fail, i_bad, failure))
        bad = _first_bad(q, v, self._limits)
        if bad is not None:
            row, i_bad = bad
            raise SimulationUnstable(self._unstable_message(settings, float(time[row]), i_bad,
                                                            "diverged"))
        if time.size != n_steps + 1:
            raise SimulationUnstable(
                f"Exudyn stored {time.size} samples for {n_steps} steps of dt = {dt:.3g} s; "
                "the solver stopped early"
            )
        if a0 is not None:
            a[0] = a0
        if progress is not None:
            progress(1.0)
        meta = {
            "backend": "exudyn",
            "solver": "rk4" if explicit else "generalized-alpha",
            "exudyn_solver": str(solver_type).split(".")[-1],
            "dt_s": dt,
            "t_end_s": t_end,
            "coupling": system.params.options.coupling,
            "steps": n_steps,
            "wall_time_s": wall,
            "compile_time_s": compiled,
            "loop_time_s": wall - compiled,
            "us_per_step": 1e6 * wall / max(n_steps, 1),
            "user_function_calls": calls,
            "user_function_cache_hits": sum(int(f.ints[_I["hits"]]) for f in self._force_objects),
            "connectors": self.connectors,
            "exudyn_version": exu.__version__,
        }
        if solver_type == exu.DynamicSolverType.GeneralizedAlpha:
            meta["spectral_radius"] = spectral_radius
        every = resolved.store_every
        q, v, a, time = q[::every], v[::every], a[::every], time[::every]
        rows = rows_from_histories(system, resolved, time, q, v, a)
        return make_result(system, time, rows, resolved, meta)

    def _stored_states(self):
        """(q, v, a, time) in DOF order from the three sensors of the nonlinear-force object."""
        cols = 1 + self._local
        data = [self.mbs.GetSensorStoredData(self.sensors[key]) for key in ("q", "v", "a")]
        rows = min(d.shape[0] if np.ndim(d) == 2 else 0 for d in data)
        if rows == 0:
            empty = np.zeros((0, self.system.n_dof))
            return empty, empty, empty, np.zeros(0)
        time = np.array(data[0][:rows, 0])
        q, v, a = (np.take(d[:rows], cols, axis=1) for d in data)
        return q, v, a, time

    def accelerations(self, q=None, v=None, t: float = 0.0) -> np.ndarray:
        """Exudyn's accelerations (n,) in DOF order at (t, q, v): M^-1 times its ODE2 right-hand side.

        Mass matrix and right-hand side come from Exudyn's own explicit solver (all items of
        ``mbs`` included). q, v in DOF order; None: the initial state set for the runs.
        """
        saved = None
        if q is not None or v is not None:
            saved = (self._initial_q.copy(), self._initial_v.copy())
            self.set_initial_state(q, v)
        try:
            self._select_user_function("plain")
            return self._rhs_accelerations(t)
        finally:
            if saved is not None:
                self.set_initial_state(*saved)

    def _rhs_accelerations(self, t: float) -> np.ndarray:
        if not self.mbs.systemIsConsistent:
            self.mbs.Assemble()
        solver = exu.MainSolverExplicit()
        ss = exu.SimulationSettings()
        ss.solution.file.write = False
        ss.solution.sensors.active = False
        ss.timeIntegration.verboseMode = 0
        ss.timeIntegration.startTime = float(t)
        ss.timeIntegration.endTime = float(t) + 1.0
        ss.timeIntegration.solverType = exu.DynamicSolverType.RK44
        solver.InitializeSolver(self.mbs, ss)
        solver.ComputeMassMatrix(self.mbs)
        solver.ComputeODE2RHS(self.mbs)
        n2 = solver.GetODE2size()
        mass = np.asarray(solver.GetSystemMassMatrix())[:n2, :n2]
        rhs = np.asarray(solver.GetSystemResidual())[:n2]
        solver.FinalizeSolver(self.mbs, ss)
        acc = np.linalg.solve(mass, rhs)
        return acc[self.ode2_index_of_dof()]

    def _unstable_message(self, settings, t: float, dof: int, what: str) -> str:
        name = self.system.dof_names[dof]
        dt = settings.dt
        suggestion = dt / 4
        if settings.method == "rk4":
            try:  # the largest stable RK4 step of the linearised system, if it can be had
                limit = largest_step_estimate(self.system)
            except Exception:  # noqa: BLE001 - only a hint; dt / 4 then
                limit = math.inf
            suggestion = min(suggestion, 0.5 * limit)
            alternative = "or use the implicit solver (--method generalized-alpha)"
        else:
            alternative = "or check the parameter set"
        if what == "diverged":
            what = "became non-finite or left the physical range"
        return (
            f"simulation unstable (Exudyn {settings.method}): {name} {what} at t = {t:.6g} s "
            f"with dt = {dt:.3g} s; reduce the step (try --dt {_round_down(suggestion):.3g}) "
            f"{alternative}"
        )


def _add_shafts(gearbox: ExudynGearbox, links) -> None:
    """The shafts: torsion links (k_f1, k_f2) and inner-ring-to-gear supports (k_sx*, k_sy*).

    Rigid shafts are coordinate spring-dampers between the shaft-rotation, gear and inner-ring
    coordinates. This is the one place to replace when flexible shafts on Exudyn beam elements
    (e.g. ``ObjectBeamGeometricallyExact2D`` between the inner rings and the gear body) come in.
    """
    for link in links:
        gearbox._add_link(link)


def build_gearbox(system, mbs=None, nonlinear: bool = True, prefix: str = "",
                  connectors: str = "fused") -> ExudynGearbox:
    """Build the gearbox into an Exudyn ``MainSystem``.

    Parameters
    ----------
    system : GearboxSystem
        From :func:`~exudyn_gearbox.model.system.build_system`.
    mbs : exudyn.MainSystem, optional
        Build into this system (its existing items are kept); None creates a new
        ``SystemContainer`` and ``MainSystem``.
    nonlinear : bool
        False leaves the nonlinear-force object without its user function: only the linear
        structure (used to compare the linear parts of the matrices).
    prefix : str
        Prepended to every Exudyn item name (names must be unique in a ``MainSystem``: use
        it to build two gearboxes into one system).
    connectors : {"fused", "separate"}
        ``"fused"``: all force terms in one ``ObjectGenericODE2`` (``objects["nonlinear_forces"]``,
        the fastest). ``"separate"``: each force term its own ``ObjectGenericODE2`` with its own
        user function, named after the term (``objects["bearing_1"]`` ... ``objects["mesh"]``),
        so that a script can remove or replace one; the state sensors then sit on a force-free
        object ``objects["state"]`` over every node. Both give the same result to round-off.

    Returns
    -------
    ExudynGearbox
        Assembled; add items to ``gearbox.mbs`` and call ``gearbox.simulate()``.
    """
    container = None
    if mbs is None:
        container = exu.SystemContainer()
        mbs = container.AddSystem()
    return ExudynGearbox(system, mbs, container, nonlinear=nonlinear, prefix=prefix,
                         connectors=connectors)


def simulate(system, settings=None, progress=None, outputs: OutputSpec | None = None,
             spectral_radius: float = DEFAULT_SPECTRAL_RADIUS, state_access: str = "auto",
             check_stability: bool = True, connectors: str = "fused") -> SimulationResult:
    """Build the gearbox in a new Exudyn system and integrate it (the backend contract).

    The options are those of :meth:`ExudynGearbox.simulate` and ``connectors`` of
    :func:`build_gearbox`.
    """
    _solver_type((settings or system.params.solver).method)  # reject before building
    gearbox = build_gearbox(system, connectors=connectors)
    return gearbox.simulate(settings, progress, outputs, spectral_radius=spectral_radius,
                            state_access=state_access, check_stability=check_stability)


# --- helpers ---------------------------------------------------------------------------------
def _solver_type(method: str):
    """Exudyn solver for a SolverSettings.method; other methods are refused, naming who has them."""
    if method == "rk4":
        return exu.DynamicSolverType.RK44
    if method == "generalized-alpha":
        return exu.DynamicSolverType.GeneralizedAlpha
    message = backends_with_method(method, NAME)
    if method == "rk4-aligned":
        message += (" (Exudyn's fixed-step solvers cannot split steps at the mesh-stiffness jumps)")
    raise ParameterError(message)


def _node_item(node, zeros):
    """The Exudyn node of a model node (see :data:`~exudyn_gearbox.model.components.NODE_KINDS`)."""
    name = f"node_{node.name}"
    if node.kind == "point2d":
        return NodePoint2D(name=name, referenceCoordinates=[0.0, 0.0], initialCoordinates=zeros,
                           initialVelocities=zeros)
    if node.kind == "rigid2d":
        return NodeRigidBody2D(name=name, referenceCoordinates=[0.0, 0.0, 0.0],
                               initialCoordinates=zeros, initialVelocities=zeros)
    return Node1D(name=name, referenceCoordinates=[0.0], initialCoordinates=zeros,
                  initialVelocities=zeros)


def _body_item(node, node_number: int):
    """The Exudyn object carrying a model node's mass.

    Rigid bodies have their reference point at the centre of mass (``centerOfMass = [0, 0]``):
    the 2-D rigid body's mass matrix is then diag(m, m, J), with no velocity-dependent terms,
    as in the lumped model.
    """
    if node.kind == "point2d":
        return ObjectMassPoint2D(name=node.name, nodeNumber=node_number, mass=node.mass)
    if node.kind == "rigid2d":
        return ObjectRigidBody2D(name=node.name, nodeNumber=node_number, mass=node.mass,
                                 inertia=node.inertia, centerOfMass=[0.0, 0.0])
    if node.kind == "rotation":
        return ObjectRotationalMass1D(name=node.name, nodeNumber=node_number, inertia=node.mass)
    return ObjectMass1D(name=node.name, nodeNumber=node_number, mass=node.mass)


def _simulation_settings(solver_type, n_steps: int, t_end: float, dt: float,
                         spectral_radius: float):
    ss = exu.SimulationSettings()
    ti = ss.timeIntegration
    ti.numberOfSteps = n_steps
    ti.startTime = 0.0
    ti.endTime = t_end
    ti.verboseMode = 0
    ti.stepInformation = 0
    ti.automaticStepSize = False
    ti.adaptiveStep = False  # fixed steps: samples on the dt grid, failures reported, not hidden
    ti.explicit.computeEndOfStepAccelerations = True  # a at the stored states (5 calls per step)
    ti.explicit.useLieGroupIntegration = False
    ti.generalizedAlpha.spectralRadius = spectral_radius
    ti.generalizedAlpha.computeInitialAccelerations = True
    ss.solution.file.write = False
    ss.solution.sensors.writePeriod = dt
    ss.parallel.numberOfThreads = 1
    ss.show.computationTime = False
    return ss


def _first_bad(q: np.ndarray, v: np.ndarray, limits: np.ndarray):
    """(row, dof) of the first stored state that is non-finite or out of range, or None."""
    bad = diverged(q, v, limits)
    if not bad.any():
        return None
    row = int(np.argmax(bad.any(axis=1)))
    return row, int(np.argmax(bad[row]))


def _worst_dof(q: np.ndarray, limits: np.ndarray) -> int:
    ratio = np.where(np.isfinite(q), np.abs(q) / limits, np.inf)
    return int(np.argmax(ratio))


def _round_down(x: float) -> float:
    """x rounded down to 1, 2 or 5 times a power of ten (a readable step suggestion)."""
    if not (x > 0 and math.isfinite(x)):
        return x
    e = math.floor(math.log10(x))
    for m in (5.0, 2.0, 1.0):
        if m * 10**e <= x:
            return m * 10**e
    return 10**e
