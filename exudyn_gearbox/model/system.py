"""Backend-neutral description of a model: its components, assembled, with the derived physics.

This is the single hand-over point between the physics and the backends. It is built once
from a parameter set (:func:`build_system`): the physics is derived here (gear geometry,
mesh-stiffness table, Hertz constants, cage speeds), the paper's topology is made of
components (:mod:`exudyn_gearbox.model.gearbox`) and assembled (:func:`~exudyn_gearbox.model.
components.assemble`). A user may also pass a component list of their own
(``build_system(params, components=...)``). The numpy backend assembles matrices from the
links and element blocks, the Exudyn backend creates one Exudyn item per node, link and load;
neither recomputes physics. The nonlinear forces are the system's force terms, called through
one kernel generated for them (:attr:`GearboxSystem.kernel`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from exudyn_gearbox.errors import ParameterError

from exudyn_gearbox.model.components import Assembly, LinearLink, assemble
from exudyn_gearbox.model.kernel import force_plan, kernel_source, load_kernel
from exudyn_gearbox.model.kernel_templates import PLAN_PROFILE
from exudyn_gearbox.model.profile import profile_table
from exudyn_gearbox.model.kinematics import input_shaft_motion, with_nominal_channels
from exudyn_gearbox.model.linear_structure import linear_arguments
from exudyn_gearbox.layout import concatenate_layouts
from exudyn_gearbox.parameters import GearboxParameters
from exudyn_gearbox.physics.bearing import characteristic_frequencies, hertz_constant
from exudyn_gearbox.physics.gear_geometry import GearPairGeometry, centres_angle
from exudyn_gearbox.physics.mesh_table import MeshStiffnessTable
from exudyn_gearbox.physics.mesh_table_build import build_mesh_stiffness_table

__all__ = ["GearboxSystem", "LinearLink", "build_system", "input_torque"]


@dataclass(frozen=True, eq=False)
class GearboxSystem:
    """Everything a backend needs, derived once from the parameters.

    Attributes
    ----------
    params : GearboxParameters
        The parameter set this system was built from.
    assembly : Assembly
        The assembled components: DOF map, nodes, links, element blocks, loads, force terms,
        channels.
    geometry : GearPairGeometry
        Nominal gear-pair geometry.
    mesh_table : MeshStiffnessTable
        Tabulated time-varying mesh stiffness.
    hertz_constants : tuple of float
        k_re of each bearing [N/m^1.5].
    mesh_damping : float
        c_t [N s/m].
    warnings : tuple of str
        What the validity checks of the inputs report without refusing them (one line each;
        :mod:`exudyn_gearbox.physics.validity`).
    """

    params: GearboxParameters
    assembly: Assembly
    geometry: GearPairGeometry
    mesh_table: MeshStiffnessTable
    hertz_constants: tuple[float, ...]
    mesh_damping: float
    warnings: tuple[str, ...] = ()

    # --- topology ---------------------------------------------------------------------------
    @property
    def dofs(self):
        """The :class:`~exudyn_gearbox.model.components.DofMap` (names, order, kinds)."""
        return self.assembly.dofs

    @property
    def dof_names(self) -> tuple[str, ...]:
        return self.assembly.dofs.names

    @property
    def n_dof(self) -> int:
        return len(self.assembly.dofs)

    @property
    def components(self):
        return self.assembly.components

    @property
    def links(self) -> tuple[LinearLink, ...]:
        return self.assembly.links

    @property
    def loads(self) -> dict:
        return self.assembly.loads

    @property
    def terms(self):
        return self.assembly.terms

    @cached_property
    def channels(self):
        """The channel registry (:class:`~exudyn_gearbox.model.components.Channel`, in order): the
        assembly's channels, then the nominal shaft angles and speeds (``angle_input``, ...;
        :data:`~exudyn_gearbox.model.kinematics.NOMINAL_CHANNELS`)."""
        return with_nominal_channels(self.assembly.channels)

    @cached_property
    def channel_index(self) -> dict:
        return {ch.name: ch for ch in self.channels}

    @cached_property
    def aux_names(self) -> tuple[str, ...]:
        """Auxiliary outputs of the force terms, in kernel order."""
        return tuple(ch.key for t in self.terms for ch in t.aux)

    @property
    def bearing_components(self):
        """The components that are bearings (those whose ``info`` holds a ``"bearing"``)."""
        return tuple(c for c in self.components if "bearing" in c.info)

    # --- force terms: packed data and indices ------------------------------------------------
    @cached_property
    def _force_packing(self):
        layout, starts = concatenate_layouts([(t.name, t.layout) for t in self.terms])
        data = np.concatenate([t.data for t in self.terms]) if self.terms else np.zeros(0)
        plan = force_plan(self.terms)
        profile = profile_table(self)
        if profile is not None:  # the profile table after the terms' data (model/profile.py)
            plan[PLAN_PROFILE] = data.size
            for t in self.terms:  # a term that reads the speed ratio: the table's offset from its start
                if "profile_offset" in t.layout.names:
                    start = starts[t.name]
                    data[start + t.layout.offset("profile_offset")] = data.size - start
            data = np.concatenate((data, profile))
        idx = [plan] + [self.dofs.indices(t.dofs) for t in self.terms]
        idx_starts, position = {}, plan.size
        for t, block in zip(self.terms, idx[1:]):
            idx_starts[t.name] = position
            position += block.size
        aux_starts, position = {}, 0
        for t in self.terms:
            aux_starts[t.name] = position
            position += len(t.aux)
        index = np.concatenate(idx)
        return layout, starts, np.ascontiguousarray(data, dtype=np.float64), \
            np.ascontiguousarray(index, dtype=np.int64), idx_starts, aux_starts

    @property
    def force_layout(self):
        """:class:`PackedLayout` of :attr:`force_data`: blocks ``"<term>.<block>"``."""
        return self._force_packing[0]

    @property
    def force_data(self) -> np.ndarray:
        """Packed float64 data of all force terms (a copy: the kernels never write it)."""
        return self._force_packing[2].copy()

    @property
    def force_index(self) -> np.ndarray:
        """The plan of the force terms (:func:`~exudyn_gearbox.model.kernel.force_plan`), then
        the state indices of their DOFs, term after term (int64)."""
        return self._force_packing[3].copy()

    def term_offsets(self, name: str) -> tuple[int, int, int]:
        """(data offset, index offset, aux offset) of force term ``name``."""
        layout, starts, _, _, idx_starts, aux_starts = self._force_packing
        return starts[name], idx_starts[name], aux_starts[name]

    @cached_property
    def kernel(self):
        """The compiled kernel of this system's force terms (:mod:`model.kernel`)."""
        return load_kernel(self.terms)

    @cached_property
    def fingerprint(self) -> str:
        """Hash of everything the equations of motion depend on (the key of the disk cache's
        equilibrium and stability entries): the generated kernel's source (which names the
        package-source hash and hashes a user's kernel modules), the linear structure, the
        force data and indices, and the DOF names and kinds."""
        from exudyn_gearbox.derived_cache import fingerprint

        names = tuple(self.dof_names)
        return fingerprint(kernel_source(self.terms), linear_arguments(self), self.force_data,
                           self.force_index, names, tuple(self.dofs.is_rotation(n) for n in names))

    # --- operating point ------------------------------------------------------------------
    @property
    def coupled(self) -> bool:
        """True when Delta a and theta are fed back into the mesh stiffness."""
        return self.params.options.coupled

    @property
    def coupling(self) -> str:
        """The model option ``solver.coupling`` (``"full"``, ``"none"``)."""
        return self.params.options.coupling

    @property
    def input_speed(self) -> float:
        """f_r1 [Hz]."""
        return self.params.operating.input_speed

    @property
    def output_speed(self) -> float:
        """f_r2 [Hz]."""
        return self.geometry.output_speed(self.input_speed)

    @property
    def mesh_frequency(self) -> float:
        """f_m [Hz]."""
        return self.geometry.mesh_frequency(self.input_speed)

    def shaft_speed_of_bearing(self, j: int) -> float:
        """Rotation frequency [Hz] of the inner ring of the ``j``-th bearing (0-based)."""
        return self.bearing_components[j].info["shaft_speed_hz"]

    def bearing_frequencies(self) -> list[dict]:
        """FTF, BPFO, BPFI, BSF [Hz] of each bearing at the operating speed."""
        out = []
        for c in self.bearing_components:
            f = characteristic_frequencies(c.info["bearing"], c.info["shaft_speed_hz"])
            out.append(f.lines())
        return out

    # --- linear structure -----------------------------------------------------------------
    @cached_property
    def mass_matrix(self) -> np.ndarray:
        """Constant mass matrix M (n x n) from the nodes and the element blocks."""
        m = np.diag(self._node_masses())
        self._add_blocks(m, "mass")
        return m

    @cached_property
    def masses(self) -> np.ndarray:
        """Diagonal of the mass matrix [kg] or [kg m^2] in DOF order."""
        return np.diag(self.mass_matrix).copy()

    @cached_property
    def mass_is_diagonal(self) -> bool:
        m = self.mass_matrix
        return bool(np.count_nonzero(m - np.diag(np.diag(m))) == 0)

    @cached_property
    def stiffness_matrix(self) -> np.ndarray:
        """Stiffness matrix K of the links and element blocks (n x n) [N/m]."""
        k = self._link_matrix("stiffness")
        self._add_blocks(k, "stiffness")
        return k

    @cached_property
    def damping_matrix(self) -> np.ndarray:
        """Damping matrix C of the links and element blocks (with their gyroscopic part at the
        element's spin speed), and nothing else (n x n) [N s/m]."""
        c = self._link_matrix("damping")
        self._add_blocks(c, "damping")
        return c

    @cached_property
    def block_stiffness_matrix(self) -> np.ndarray:
        """K of the element blocks alone (the links are applied link by link by the kernels)."""
        k = np.zeros((self.n_dof, self.n_dof))
        self._add_blocks(k, "stiffness")
        return k

    @cached_property
    def block_damping_matrix(self) -> np.ndarray:
        c = np.zeros((self.n_dof, self.n_dof))
        self._add_blocks(c, "damping")
        return c

    @cached_property
    def load_vector(self) -> np.ndarray:
        """Constant generalised forces (n,) [N] or [N m]."""
        f = np.zeros(self.n_dof)
        for name, value in self.loads.items():
            f[self.dofs.index(name)] += value
        return f

    def _node_masses(self) -> np.ndarray:
        m = np.zeros(self.n_dof)
        for node in self.assembly.nodes:
            for name, value in zip(node.dofs, node.diagonal_masses()):
                m[self.dofs.index(name)] += value
        return m

    def _add_blocks(self, matrix: np.ndarray, attribute: str) -> None:
        for block in self.assembly.blocks:
            value = block.effective_damping() if attribute == "damping" else getattr(block, attribute)
            if value is None:
                continue
            idx = self.dofs.indices(block.dofs)
            matrix[np.ix_(idx, idx)] += value

    def _link_matrix(self, attribute: str) -> np.ndarray:
        matrix = np.zeros((self.n_dof, self.n_dof))
        for link in self.links:
            value = getattr(link, attribute)
            i = self.dofs.index(link.dof_i)
            matrix[i, i] += value
            if link.dof_j is not None:
                j = self.dofs.index(link.dof_j)
                matrix[j, j] += value
                matrix[i, j] -= value
                matrix[j, i] -= value
        return matrix


def _mesh_equivalent_inertia(params: GearboxParameters, geometry: GearPairGeometry) -> float:
    """Equivalent mass of the torsional mesh coordinate R_pin th_pin - R_ge th_ge [kg]."""
    g = params.gear
    return 1.0 / (
        geometry.base_radius_pinion**2 / g.inertia_pinion
        + geometry.base_radius_gear**2 / g.inertia_gear
    )


def input_torque(params: GearboxParameters, geometry: GearPairGeometry) -> float:
    """T_in [N m]: the user's value, or the one that balances T_out (no drift of the angles)."""
    op = params.operating
    if op.input_torque is not None:
        return op.input_torque
    return op.load_torque * geometry.base_radius_pinion / geometry.base_radius_gear


def _mesh_values(params, geometry, mesh_damping: float, errors) -> dict:
    """Header values of the mesh force term (:data:`~exudyn_gearbox.model.forces.MESH_HEADER`);
    ``errors`` is the :class:`~exudyn_gearbox.physics.gear_errors.ResolvedErrors` of the gear.
    The pitch-error blocks themselves are :func:`_mesh_pitch_blocks`."""
    g, o = params.gear, params.options
    separate = o.contact_loss or g.backlash is not None
    return {
        "mesh_frequency": geometry.mesh_frequency(params.operating.input_speed),
        "phase0": g.mesh_phase,
        "base_radius_pinion": geometry.base_radius_pinion,
        "base_radius_gear": geometry.base_radius_gear,
        "te_mean": g.te_mean,
        "te_amplitude": g.te_amplitude,
        "te_phase": g.te_phase,
        "damping": mesh_damping,
        "contact_loss": 1.0 if separate else 0.0,
        "feedback_gain": o.effective_feedback_gain,
        "center_distance": geometry.center_distance,
        "span": params.shafts.length,
        "y_only": 1.0 if o.misalignment == "y" else 0.0,
        "gear_stations": 1.0 if o.shaft_model == "beam" else 0.0,
        "centres_cos": math.cos(centres_angle(params, geometry)),
        "centres_sin": math.sin(centres_angle(params, geometry)),
        "backlash": 0.0 if g.backlash is None else g.backlash,
        "backlash_slope": 2.0 * math.sin(g.pressure_angle),
        "teeth_pinion": float(g.teeth_pinion),
        "teeth_gear": float(g.teeth_gear),
        "runout": 1.0 if errors.has_runout else 0.0,
        "eccentricity_pinion": errors.eccentricity_pinion,
        "eccentricity_gear": errors.eccentricity_gear,
        "runout_phase_pinion": errors.phase_pinion,
        "runout_phase_gear": errors.phase_gear,
        "base_pitch": geometry.base_pitch,
    }


def bearing_hertz_constants(bearings) -> tuple[float, ...]:
    """k_re of each bearing [N/m^1.5] (:func:`hertz_constant`, through the disk cache: its
    elliptic integrals need scipy)."""
    from exudyn_gearbox import derived_cache

    stored = derived_cache.cached("hertz", tuple(bearings), lambda: {
        "k_re": np.array([hertz_constant(b) for b in bearings], dtype=float)}, code=derived_cache.PHYSICS_CODE)
    return tuple(float(k) for k in stored["k_re"])


SHAFT_MOTION_RANGE = 1e-4
"""[m] |Delta a| the mesh-stiffness table covers for the shafts' own motion (bearing and shaft
deflections), beyond the centre-distance change of the gear errors (:func:`mesh_table_range`)."""


def mesh_table_range(params) -> float:
    """|Delta a| [m] the mesh-stiffness table covers: :data:`SHAFT_MOTION_RANGE` plus
    g (e1 + e2), the largest centre-distance change of the runouts (eccentricities e = F_r / 2)
    as the mesh sees it with the feedback gain g. Without runout exactly SHAFT_MOTION_RANGE
    (the table of the sets without gear errors, bit for bit). Beyond the range the mesh
    stiffness is NaN, which the static equilibrium names
    (:func:`~exudyn_gearbox.model.linearization.solve_static_equilibrium`)."""
    from exudyn_gearbox.physics.gear_errors import resolve_gear_errors

    errors = resolve_gear_errors(params.gear)
    reach = params.options.effective_feedback_gain * (errors.eccentricity_pinion + errors.eccentricity_gear)
    return SHAFT_MOTION_RANGE + reach if reach > 0.0 else SHAFT_MOTION_RANGE


def _mesh_pitch_blocks(params, errors) -> dict:
    """The pitch-error blocks of the mesh data (empty without pitch errors): per tooth, the
    cumulative pitch deviation along the line of action, F_p,i cos(alpha) [m]."""
    from exudyn_gearbox.physics.gear_errors import cumulative_pitch

    if not errors.has_pitch:
        return {}
    g = params.gear
    c = math.cos(g.pressure_angle)
    out = {}
    for member, z, f_pt in (("pinion", g.teeth_pinion, errors.pitch_pinion),
                            ("gear", g.teeth_gear, errors.pitch_gear)):
        out[f"pitch_{member}"] = c * cumulative_pitch(f_pt) if len(f_pt) else np.zeros(z)
    return out


def _mesh_crack_block(params) -> dict:
    """The cracked-tooth blocks of the mesh data (empty without a crack or with depth 0, so
    that those runs are the healthy model to the bit): the kernel data of the table whose
    ``crack.member`` rows are the cracked tooth's, its tooth count and the tooth index."""
    from exudyn_gearbox.physics.tooth_crack import check_crack, teeth_of

    crack = params.gear.crack
    if crack is None:
        return {}
    check_crack(params.gear, crack, params.options.tooth_model)
    if crack.depth == 0.0:
        return {}
    table = build_mesh_stiffness_table(params.gear, mesh_table_range(params), tooth_model=params.options.tooth_model,
                                       tooth_torsion=params.options.tooth_torsion, crack=crack)
    return {"crack_table": table.kernel_data(), "crack_teeth": float(teeth_of(params.gear, crack.member)),
            "crack_tooth": float(crack.tooth)}


def nominal_duration(operating, duration: float) -> float:
    """The length [s] of the nominal time (``model/profile.py``) that a run of ``duration`` [s]
    covers: ``duration`` at constant speed, int_0^duration f dt / f(0) with a speed profile (the
    terms' phases, the cage-slip tables among them, are counted in it)."""
    profile = getattr(operating, "speed_profile", None)
    if profile is None:
        return duration
    angle, _ = input_shaft_motion([duration], profile.times, profile.speeds)
    return float(angle[0] / (2.0 * math.pi * profile.speeds[0]))


def pair_physics(params, load_torque: float, driver_torque: float | None = None) -> dict:
    """The derived physics of one gear pair, computed once (:func:`build_system`; a gear train's
    builder calls it per mesh, :mod:`~exudyn_gearbox.model.train_components`).

    ``params`` needs ``gear`` (the pair's :class:`~exudyn_gearbox.parameters.core.GearParams`),
    ``options`` (:class:`~exudyn_gearbox.parameters.options.ModelOptions`), ``shafts.length``
    (the bearing span L [m]) and ``operating.input_speed`` (the speed of the pinion's shaft
    [Hz]); ``load_torque`` [N m] is the torque on the gear's shaft, ``driver_torque`` that on
    the pinion's (default :func:`input_torque`), for the load check.

    Returns a dict: ``geometry``, ``table`` (the mesh-stiffness table), ``k_mean`` [N/m] (the
    constant mesh's own value for ``mesh_model = "constant"``), ``mesh_damping`` c_t [N s/m],
    ``values`` (the mesh term's header values), ``pitch_blocks``, ``crack``, ``warnings`` (of
    the pair and the load) and ``stiffness_warnings`` (of the mean mesh stiffness). Refuses a
    pair outside the models' range with a one-line :class:`ParameterError`.
    """
    from exudyn_gearbox.physics.gear_errors import resolve_gear_errors
    from exudyn_gearbox.physics.iso6336 import iso6336_stiffness
    from exudyn_gearbox.physics.validity import check_gear_pair, check_load, check_mesh_stiffness, check_runout

    geometry = GearPairGeometry.from_params(params.gear)
    warnings = check_gear_pair(params.gear, geometry)  # refuses before the table is built
    if params.options.mesh_model == "constant" and (params.gear.backlash is not None
                                                     or params.gear.errors is not None):
        raise ParameterError("gear.mesh_model = \"constant\" has no tooth pairs: it takes neither "
                             "gear.backlash nor a [gear.errors] table")
    if params.options.mesh_model == "constant" and params.gear.crack is not None:
        raise ParameterError("gear.mesh_model = \"constant\" has no tooth pairs: it takes no [gear.crack] table")
    errors = resolve_gear_errors(params.gear)
    table_range = mesh_table_range(params)
    check_runout(params.gear, errors, params.options.effective_feedback_gain, table_range, geometry)
    if driver_torque is None:
        driver_torque = input_torque(params, geometry)
    warnings += check_load(params.gear, load_torque, driver_torque)
    table = build_mesh_stiffness_table(params.gear, table_range, tooth_model=params.options.tooth_model,
                                       tooth_torsion=params.options.tooth_torsion)
    k_mean = table.nominal_summary()["mean_n_per_m"]
    stiffness_warnings = check_mesh_stiffness(k_mean, iso6336_stiffness(params.gear)["mesh_stiffness_n_per_m"])
    if params.options.mesh_model == "constant":  # the constant mesh: its k is the mean and the damping's
        k_mean = float(params.gear.constant_mesh_stiffness)
    mesh_damping = 2.0 * params.gear.mesh_damping_ratio * math.sqrt(
        k_mean * _mesh_equivalent_inertia(params, geometry)
    )
    return {"geometry": geometry, "table": table, "k_mean": k_mean, "mesh_damping": mesh_damping,
            "values": _mesh_values(params, geometry, mesh_damping, errors),
            "pitch_blocks": _mesh_pitch_blocks(params, errors), "crack": _mesh_crack_block(params),
            "warnings": list(warnings), "stiffness_warnings": list(stiffness_warnings)}


def build_system(params: GearboxParameters, components=None, duration: float = 0.0) -> GearboxSystem:
    """Derive the physics from a parameter set and assemble the model (pure function).

    Parameters
    ----------
    params : GearboxParameters
        The physics alone: no solver setting enters the system or its cache keys.
    components : callable or list, optional
        The topology: a list of components, or a function ``(params, derived) -> list``
        (default :func:`~exudyn_gearbox.model.gearbox.paper_components`); ``derived`` is the
        dict of derived physics documented there.
    duration : float
        Length of the runs the system is built for [s], >= 0: a slipping cage tabulates its
        revolutions for max(2 duration, 10 s)
        (:func:`~exudyn_gearbox.model.defect_forces.slip_horizon`), the default 0 for runs of
        up to 5 s. It sets the cost of a longer run, not its result (the kernel computes the
        revolutions beyond the table with the same numbers).
    """
    from exudyn_gearbox.parameters.train_run import is_train

    if is_train(params):  # a gear train (docs/gear_trains.md)
        from exudyn_gearbox.model.train_components import build_train_system

        return build_train_system(params, components, duration)
    if not (isinstance(duration, (int, float)) and math.isfinite(duration) and duration >= 0):
        raise ParameterError(f"duration = {duration!r} s: must be a finite number >= 0")
    from exudyn_gearbox.model.gearbox import paper_components
    from exudyn_gearbox.physics.bearing_defects import check_defect
    from exudyn_gearbox.physics.validity import angle_unit_warnings

    if params.options.shaft_model == "beam":
        from exudyn_gearbox.model.shafts import check_element_count

        check_element_count(params.shafts)
    load = params.operating.load_profile
    pair = pair_physics(params, max(load.torques) if load is not None else params.operating.load_torque)
    geometry, table, k_mean, mesh_damping = pair["geometry"], pair["table"], pair["k_mean"], pair["mesh_damping"]
    warnings = pair["warnings"]
    warnings += angle_unit_warnings(params)
    for j, bearing in enumerate(params.bearings, start=1):
        if bearing.defect is not None:
            check_defect(bearing, bearing.defect, f"bearings.{j}.defect")
    k_re = bearing_hertz_constants(params.bearings)
    warnings += pair["stiffness_warnings"]
    derived = {
        "geometry": geometry,
        "hertz_constants": k_re,
        "input_speed_hz": params.operating.input_speed,
        "output_speed_hz": geometry.output_speed(params.operating.input_speed),
        "input_torque": input_torque(params, geometry),
        "mesh_values": pair["values"],
        "mesh_pitch_blocks": pair["pitch_blocks"],
        "mesh_table_data": table.kernel_data(),
        "mesh_mean_stiffness": k_mean,
        "mesh_crack": pair["crack"],
        "duration_s": nominal_duration(params.operating, float(duration)),
    }
    if components is None:
        components = paper_components
    if callable(components):
        components = components(params, derived)
    return GearboxSystem(
        params=params,
        assembly=assemble(components),
        geometry=geometry,
        mesh_table=table,
        hertz_constants=k_re,
        mesh_damping=mesh_damping,
        warnings=tuple(warnings),
    )
