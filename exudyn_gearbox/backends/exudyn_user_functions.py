"""The force user functions of the Exudyn build, their packed buffers and the events they raise.

Every force object of a build (:mod:`~exudyn_gearbox.backends.exudyn_builder`) is an
``ObjectGenericODE2`` whose ``forceUserFunction`` makes ONE call of a compiled
``exudyn_force`` of the generated kernel module (:mod:`exudyn_gearbox.model.kernel_templates`)
with five packed arguments (numba's dispatcher costs about 0.2 us per argument): the time, the
stage state, a float buffer (:func:`float_buffer_layout`) and an integer buffer
(``EXUDYN_INT_HEADER``, then the object-local and global coordinate index of each DOF and the
term plan). It returns a preallocated array, the ``out`` block of the float buffer.

Two forms of each user function (:class:`ForceObject`, ``user_functions``): ``"plain"`` reads
the state from the two lists Exudyn passes; ``"views"`` (RK44) from no-copy views of Exudyn's
current ODE2 vectors (0.3 instead of 1 us each; a test checks that both give identical
results). The kernel answers RK44's end-of-step evaluation, which is the next step's first
stage, from a one-entry cache.

A non-zero status in the integer buffer hands over to Python (:meth:`RunEvents.handle`):
progress reports, a diverging state (:class:`Diverged`) or Ctrl-C (:class:`Interrupted`),
both of which stop Exudyn's solver from inside the user function.
"""

from __future__ import annotations

import signal
from dataclasses import dataclass, field

import exudyn as exu
import numpy as np

from exudyn_gearbox.layout import PackedLayout
from exudyn_gearbox.model.kernel_templates import (
    EXUDYN_INT_HEADER,
    STATUS_DIVERGED as _STATUS_DIVERGED,
    STATUS_OK as _STATUS_OK,
)

STATUS_INTERRUPT = 3
"""Status a SIGINT handler writes into the user functions' integer buffers (non-zero: the
next call hands over to Python, which stops the solver)."""

INT_OFFSET = {name: EXUDYN_INT_HEADER.offset(name) for name in EXUDYN_INT_HEADER.names}
"""Offsets in the integer buffer of the force user function (kernel_templates.EXUDYN_INT_HEADER)."""

RUN_COUNTERS = ("status", "dof", "countdown", "interval", "calls", "cached", "hits")
"""Entries of the integer buffer that a run starts from zero."""


def float_buffer_layout(n: int, n_aux: int, n_data: int) -> PackedLayout:
    """Float buffer of the force user function: bounds, DOF-order q, v, forces, object-order
    output, time of the cached result, aux, then the system's force data."""
    return PackedLayout((("limits", n), ("q", n), ("v", n), ("f", n), ("out", n), ("t", 1),
                         ("aux", n_aux), ("data", n_data)))


@dataclass(eq=False)
class ForceObject:
    """One force GenericODE2 of the build: its DOFs, buffers, user functions and number."""

    name: str
    dofs: tuple[str, ...]
    buf: np.ndarray
    ints: np.ndarray
    user_functions: dict = field(default_factory=dict)
    number: int = -1
    active: str = "plain"


class Interrupted(Exception):
    """Raised inside the user function to stop Exudyn's solver after Ctrl-C."""


class Diverged(Exception):
    """Raised inside the user function to stop Exudyn's solver on a diverging state."""


class RunEvents:
    """What the user functions report during a run: progress, divergence, Ctrl-C.

    ``dof_index`` maps a DOF name to its index in the state order (``system.dofs.index``).
    :attr:`diverged_at` is (t [s], DOF index) of the first diverging state, :attr:`interrupted`
    whether Ctrl-C arrived; :attr:`progress` (``progress(fraction)``) and :attr:`t_end` [s] are
    set by the run that reports progress.
    """

    def __init__(self, dof_index):
        self.dof_index = dof_index
        self.progress = None
        self.t_end = 0.0
        self.diverged_at = None
        self.interrupted = False

    def handle(self, t: float, force: ForceObject) -> None:
        """The user function of ``force`` handed over at time ``t`` [s] (non-zero status)."""
        if self.interrupted:
            raise Interrupted(f"interrupted at t = {t:.6g} s")
        status = force.ints[INT_OFFSET["status"]]
        if status == _STATUS_DIVERGED:
            name = force.dofs[int(force.ints[INT_OFFSET["dof"]])]
            self.diverged_at = (t, self.dof_index(name))
            raise Diverged(f"{name} diverged at t = {t:.6g} s")
        force.ints[INT_OFFSET["status"]] = _STATUS_OK
        if self.progress is not None and self.t_end > 0:
            self.progress(min(1.0, t / self.t_end))

    def catch_interrupt(self, forces):
        """Route Ctrl-C during a solve to a flag that the force user functions of ``forces`` see,
        so that the solver stops at the next call instead of printing a traceback from inside
        Exudyn. Returns the previous SIGINT handler, or None if none was installed (no user
        function to see the flag, or not in the main thread)."""
        if not forces:
            return None

        def on_sigint(signum, frame):
            self.interrupted = True
            for force in forces:
                force.ints[INT_OFFSET["status"]] = STATUS_INTERRUPT

        try:
            return signal.signal(signal.SIGINT, on_sigint)
        except ValueError:  # not the main thread: keep Python's default behaviour
            return None


def force_object(name: str, dof_list, local: dict, limits: np.ndarray, idx: np.ndarray, data: np.ndarray,
                 n_aux: int, kernel, mbs, views: list, handle) -> ForceObject:
    """The buffers and the two user-function forms of one force object over ``dof_list``.

    ``local`` maps each DOF of ``dof_list`` to its object-local coordinate index, ``limits`` are
    its divergence bounds (in ``dof_list`` order), ``idx`` the DOF indices into ``dof_list``
    of ``kernel`` (an ``exudyn_force*`` of the generated module) on the term data ``data``,
    ``views`` the run's [q, v] views of Exudyn's current ODE2 vectors (shared by all objects of
    a build, reset per run) and ``handle(t, force)`` what a non-zero status calls
    (:meth:`RunEvents.handle`). The object number is set by the builder that adds it.
    """
    n = len(dof_list)
    layout = float_buffer_layout(n, n_aux, data.size)
    buf = np.zeros(layout.size)
    layout.view(buf, "limits")[:] = limits
    layout.view(buf, "data")[:] = data
    header = EXUDYN_INT_HEADER.size
    ints = np.zeros(header + 2 * n + idx.size, dtype=np.int64)
    for block in ("limits", "q", "v", "f", "out", "t", "aux", "data"):
        ints[INT_OFFSET[f"f_{block}"]] = layout.offset(block)
    ints[INT_OFFSET["n"]] = n
    ints[INT_OFFSET["local"]] = header
    ints[INT_OFFSET["global"]] = header + n
    ints[INT_OFFSET["idx"]] = header + 2 * n
    ints[INT_OFFSET["n_idx"]] = idx.size
    ints[header:header + n] = [local[d] for d in dof_list]
    ints[header + 2 * n:] = idx
    force = ForceObject(name, tuple(dof_list), buf, ints)
    asarray = np.asarray
    out = layout.view(buf, "out")  # numpy view of the kernel's output block

    def force_user_function(mbs, t, item_number, q, q_t):
        """Plain form: Exudyn passes the object's q, q_t as lists."""
        kernel(t, asarray(q), asarray(q_t), buf, ints)
        if ints[0]:
            handle(t, force)
        return out

    system_data = mbs.systemData
    get_q, get_v = system_data.GetODE2Coordinates, system_data.GetODE2Coordinates_t
    current = exu.ConfigurationType.Current

    def force_user_function_views(mbs, t, item_number, q, q_t):
        """Fast form for RK44: the same stage state read through no-copy views of Exudyn's
        current ODE2 coordinates and velocities, taken at the first call of each run (the
        solver does not reallocate them during a run); saves two list conversions. It is
        installed by the run for its own run only."""
        if views[0] is None:
            views[0] = get_q(current, False)
            views[1] = get_v(current, False)
        kernel(t, views[0], views[1], buf, ints)
        if ints[0]:
            handle(t, force)
        return out

    force.user_functions = {"plain": force_user_function, "views": force_user_function_views}
    return force


def select_user_function(mbs, forces, global_index: dict, form: str) -> None:
    """Make ``forces`` read the state in ``form``: ``"plain"`` (list arguments, object-local
    indices) or ``"views"`` (Exudyn's global ODE2 vectors, ``global_index``: DOF name -> global
    ODE2 index), swapping the objects' user functions where the form changes."""
    for force in forces:
        ints = force.ints
        start = ints[INT_OFFSET["global"]]
        ints[start:start + len(force.dofs)] = [global_index[d] for d in force.dofs]
        ints[INT_OFFSET["source"]] = ints[INT_OFFSET["global"]] if form == "views" else ints[INT_OFFSET["local"]]
        if form != force.active:
            mbs.SetObjectParameter(force.number, "forceUserFunction", force.user_functions[form])
            force.active = form
