"""A gear train as a component list, and its system (issue 24, ``docs/gear_trains.md``).

:func:`build_train_system` is :func:`~exudyn_gearbox.model.system.build_system` for a
:class:`~exudyn_gearbox.parameters.train.GearTrain`: the derived physics of each mesh
(:func:`~exudyn_gearbox.model.system.pair_physics` of the mesh's pair, ``train.pair(mesh)``,
at its driver's shaft speed) and of each bearing (Hertz constant, cage speed at its shaft's
|speed|) computed once, then the components of :func:`train_components`, assembled:

* per shaft, in file order: the drive rotor (input shaft), its first bearing, its gear
  bodies (a rigid shaft: one rigid body carrying all its gears, masses and polar inertias
  summed; a beam shaft: one body per gear), its other bearings, the load rotor (load shaft);
  then per shaft the torsional link rotor -> body and the links of its bearings' inner rings
  to the body (:func:`~exudyn_gearbox.model.gearbox.rigid_shaft`), or the beam shaft
  (:func:`~exudyn_gearbox.model.shafts.train_beam_shaft`: its gears and bearings on their
  stations, the torsion between them);
* one mesh force term per mesh (:func:`~exudyn_gearbox.model.gearbox.gear_mesh`), on the
  bodies of its two gears, reading Delta a and the misalignment from each shaft's supports
  (:func:`_supports`: the rings of a rigid shaft's first and last bearing, one ring twice for
  one bearing; a beam shaft's gear station and its slopes).

The model's frame is today's (``docs/gear_trains.md``, "Today's format as a one-stage
train"): the train's plane mirrored about y, x_model = -x_train, y_model = y_train; each
shaft's rotation DOF ``theta_<label>`` counts positive in the shaft's own sense of rotation
(as today's ``theta_pin``, ``theta_ge``), so that every mesh's deflection is today's
R_driver theta_driver - R_driven theta_driven plus n . (u_driver - u_driven) - e_t, with the
line of action n of :func:`~exudyn_gearbox.parameters.train_kinematics.mesh_kinematics`
mirrored. In this frame the translated paper set (``default_train``) is today's model, DOF by
DOF and operation by operation: a one-mesh train with two shafts keeps today's labels (``pin``,
``ge``, ``f1``, ``f2``), component names and unsuffixed channel names.

Labels of a larger train: the body of shaft ``s`` has the DOFs ``theta_s``, ``x_s``, ``y_s``;
the drive and load rotors ``theta_<input>_drive``, ``theta_<load>_load``; the mesh ``m`` is
the term ``mesh_m`` with the channels ``<channel>_m`` (``mesh_force_stage2``).

A mesh between a beam and a rigid shaft, and between rigid shafts of different spans, reads
each shaft's supports its own way (:func:`_mesh_span`). Refused with one line: shafts of one
mesh with different ``misalignment``, ``misalignment = "y"`` on a mesh whose line of action is
not y; with several meshes the tooth-contact set of rk4-aligned (one
per system today): such trains run with plain ``rk4`` (and the implicit solvers). Decisions
and measurements: ``docs/gear_trains.md``, "Beam shafts" and "Shafts on one, two or more
bearings".
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from types import SimpleNamespace

from exudyn_gearbox.errors import ParameterError
from exudyn_gearbox.model.components import assemble
from exudyn_gearbox.model.gearbox import (
    RESONATOR_SUMMARY,
    bearing_component,
    gear_body,
    gear_mesh,
    rigid_shaft,
    rotor_inertia,
)
from exudyn_gearbox.model.shafts import MAX_BEAM_ELEMENTS, model_frame_spin, station_nodes, train_beam_shaft
from exudyn_gearbox.model.kinematics import NOMINAL_CHANNELS, shaft_channels, train_shaft_ratios, with_nominal_channels
from exudyn_gearbox.model.system import GearboxSystem, bearing_hertz_constants, nominal_duration, pair_physics
from exudyn_gearbox.parameters.options import ModelOptions
from exudyn_gearbox.parameters.train_kinematics import (
    input_torque,
    mesh_kinematics,
    shaft_layout,
    shaft_torques,
)
from exudyn_gearbox.physics.bearing import cage_angular_speed

__all__ = ["TrainSystem", "build_train_system", "train_components"]

AXIS_SNAP = 1e-12
"""A line-of-action component below this magnitude [-] is exactly 0 (and the other +-1): the
rounding of cos and sin of centre angles given in degrees (a few 1e-16) leaves a component of
an axis-parallel line of action, which would otherwise take the general branch of the mesh
kernel and change the paper's numbers in their last bits. 1e-12 rad of direction moves the
force by 1e-12 of its value, far below every tolerance of the model."""


class TrainSwitches:
    """What the systems of gear trains (parallel and planetary) read from the train's switches:
    the coupling, and why rk4-aligned cannot run several meshes."""

    @property
    def coupled(self) -> bool:
        return self.params.coupling == "full"

    @property
    def coupling(self) -> str:
        return self.params.coupling

    @property
    def aligned_refusal(self) -> str | None:
        """Why rk4-aligned cannot run this train (None: it can)."""
        if sum(t.kernel.endswith(":mesh_term") and t.data[t.layout.offset("constant")] == 0.0
               for t in self.terms) > 1:  # meshes with a tooth-contact set (the constant one has none)
            return ("solver.method = 'rk4-aligned': a train with several meshes has no single tooth-contact "
                    "set to freeze (one per system today): use method 'rk4' (or 'radau', 'bdf')")
        return None


@dataclass(frozen=True, eq=False)
class TrainSystem(TrainSwitches, GearboxSystem):
    """The :class:`GearboxSystem` of a gear train (:func:`build_train_system`).

    ``params`` is the :class:`~exudyn_gearbox.parameters.train.GearTrain`; ``geometry``,
    ``mesh_table`` and ``mesh_damping`` are those of its first mesh (what the paper's
    single-mesh code paths read: the static equilibrium's reference time, messages), and
    ``meshes`` holds every mesh's derived physics by name (``geometry``, ``table``,
    ``k_mean``, ``mesh_damping``, ``kinematics``, ``term``).
    """

    meshes: dict | None = None
    shaft_speeds: dict | None = None

    @property
    def input_speed(self) -> float:
        """f_r of the input shaft [Hz]."""
        return float(self.params.operating.input_speed)

    @property
    def output_speed(self) -> float:
        """|f_r| of the load shaft [Hz]."""
        return abs(self.shaft_speeds[self.params.operating.load_shaft])

    @property
    def mesh_frequency(self) -> float:
        """f_m of the first mesh [Hz] (every mesh's: :attr:`mesh_frequencies`)."""
        return next(iter(self.mesh_frequencies.values()))

    @property
    def mesh_frequencies(self) -> dict:
        """Mesh name -> f_m [Hz]."""
        return {name: m["kinematics"].mesh_frequency for name, m in self.meshes.items()}

    @cached_property
    def _paper_labels(self) -> bool:
        """Whether the train keeps today's labels (one mesh, two shafts: :func:`_labels`)."""
        return _labels(self.params)["drive"] == "f1"

    @cached_property
    def nominal_shaft_ratios(self) -> dict:
        """Label of each shaft's nominal channels -> speed over the input speed [-]
        (:func:`~exudyn_gearbox.model.kinematics.train_shaft_ratios`; today's ``input`` and
        ``output`` for a train with today's labels)."""
        return train_shaft_ratios(self.params, paper_labels=self._paper_labels)

    @cached_property
    def channels(self):
        """The assembly's channels, then the nominal shaft channels: today's ``angle_input``,
        ``angle_output``, ``speed_input``, ``speed_output`` for a train with today's labels, else
        ``angle_<shaft>``, ``speed_<shaft>`` per shaft, signed (:mod:`~exudyn_gearbox.model.
        kinematics`)."""
        ratios = self.nominal_shaft_ratios
        nominal = NOMINAL_CHANNELS if self._paper_labels else shaft_channels(ratios)
        return with_nominal_channels(self.assembly.channels, nominal)

    @cached_property
    def rotation_frame(self) -> tuple[dict, str, str, float]:
        """The nominal rotation as a speed or load profile needs it
        (:func:`~exudyn_gearbox.model.profile.rotation_frame`): each shaft's rotation DOFs (its
        body, and the drive or load rotor on it) -> |its speed ratio| to the input shaft (the
        DOFs count positive in their shaft's own sense of rotation), the drive and load rotors'
        DOFs, and the drive torque that balances 1 N m of load through the torque path
        (:func:`~exudyn_gearbox.parameters.train_kinematics.shaft_torques`)."""
        train, labels = self.params, _labels(self.params)
        op = train.operating
        ratios = shaft_layout(train).ratios
        drive, load = f"theta_{labels['drive']}", f"theta_{labels['load']}"
        u = {drive: 1.0}
        for s in train.shafts:
            u[f"theta_{labels['body'][s.name]}"] = abs(float(ratios[s.name]))
        u[load] = abs(float(ratios[op.load_shaft]))
        return u, drive, load, shaft_torques(train, 1.0)[op.input_shaft]


def _mesh_view(train, mesh, kin, speeds):
    """The parameters of one mesh as :func:`pair_physics` reads them (today's names): its
    shafts' misalignment and span; ``supports`` the coding of its shafts' support points
    (:func:`_mesh_span`), which the caller writes into the term's values."""
    gears = {g.name: g for g in train.gears}
    driver_shaft = train.shaft(gears[mesh.driver].shaft)
    driven_shaft = train.shaft(gears[mesh.driven].shaft)
    where = f"meshes.{mesh.name}"
    if driver_shaft.misalignment != driven_shaft.misalignment:
        raise ParameterError(f"{where}: shafts {driver_shaft.name!r} and {driven_shaft.name!r} differ in "
                             f"misalignment ({driver_shaft.misalignment!r}, {driven_shaft.misalignment!r}): the "
                             "misalignment is the angle between the two shafts' axes, one quantity of the mesh; "
                             "give both shafts the same one")
    supports = _mesh_span(train, where, driver_shaft, driven_shaft)
    options = ModelOptions(coupling=train.coupling, feedback_gain=train.feedback_gain,
                           tooth_model=mesh.tooth_model, tooth_torsion=mesh.tooth_torsion,
                           contact_loss=mesh.contact_loss, misalignment=driver_shaft.misalignment,
                           resonator_directions=(), shaft_model=driver_shaft.model,
                           mesh_geometry=mesh.mesh_geometry, mesh_model=mesh.mesh_model)
    return SimpleNamespace(gear=train.pair(mesh.name), options=options,
                           shafts=SimpleNamespace(length=supports["span"]), supports=supports,
                           operating=SimpleNamespace(input_speed=abs(speeds[driver_shaft.name]), input_torque=None))


def _mesh_span(train, where: str, driver, driven) -> dict:
    """The support coding of a mesh's term: its span L [m] (header ``span``), ``gear_stations``
    and ``span_scale_driven`` (:func:`~exudyn_gearbox.model.forces.mesh_shaft_geometry`); the
    two support points of each shaft are :func:`_supports`.

    * A beam shaft's points are its gear station's centre -+ L/2 times the slope, whatever L:
      ``gear_stations`` 1 for two beam shafts (L: the driver's ``length``, today's value, bit
      for bit for the translated ``flexible`` set), 2 or 3 for a beam driver or driven shaft
      meshing with a rigid one.
    * A rigid shaft's points are the rings of its first and last bearing, whose difference over
      its own span ``length`` is its tilt; a one-bearing shaft has no tilt (its two points are
      its one ring). L is the span of a rigid shaft that tilts (the driver's when both do), and
      a driven rigid shaft of another span has its ring difference scaled by L / its span.
    """
    beam = {s.name: s.model == "beam" for s in (driver, driven)}
    tilting = [s for s in (driver, driven) if not beam[s.name] and len(train.bearings_on(s.name)) > 1]
    span = (tilting[0] if tilting else driver).length
    scale = 1.0
    if len(tilting) == 2 and driven.length != driver.length:
        scale = driver.length / driven.length
    stations = {(True, True): 1.0, (True, False): 2.0, (False, True): 3.0, (False, False): 0.0}
    return {"span": span, "gear_stations": stations[beam[driver.name], beam[driven.name]],
            "span_scale_driven": scale}


def _supports(train, shaft, body: str) -> list[tuple[str, str]]:
    """The two (x, y) support DOF pairs a mesh term reads of ``shaft`` (its gear body ``body``):

    * a beam shaft: the gear station (``x_<body>``, ``y_<body>``) and its slopes (``sx_<body>``,
      ``sy_<body>``), as today's beam model;
    * a rigid shaft: the inner rings of its first and its last bearing (file order; the
      paper's two rings for two bearings): their mean is the shaft centre, their difference
      over the span ``length`` its tilt. One bearing: that ring twice (the shaft translates
      but does not tilt). Bearings between the first and the last carry the shaft but do not
      enter Delta a and the misalignment (docs/gear_trains.md, "Shafts on one, two or more
      bearings")."""
    if shaft.model == "beam":
        return [(f"x_{body}", f"y_{body}"), (f"sx_{body}", f"sy_{body}")]
    on = train.bearings_on(shaft.name)
    return [(f"x_s{b.label}", f"y_s{b.label}") for b in (on[0], on[-1])]


def _line_of_action(kin) -> tuple[float, float]:
    """The mesh term's d = (loa_x, loa_y) in the model's frame: d = -n mirrored, that is
    (n_x, -n_y) of the train's n (:data:`AXIS_SNAP`)."""
    nx, ny = kin.line_of_action
    d = [nx, -ny]
    for i in (0, 1):
        if abs(d[i]) < AXIS_SNAP:
            d[i] = 0.0
            d[1 - i] = math.copysign(1.0, d[1 - i])
    return d[0], d[1]


def _axis_centres_angle(angle: float, pressure_angle: float) -> float:
    """The centres angle [rad] of a consistent mesh whose line of action is an axis (snapped,
    :data:`AXIS_SNAP`): the line of centres is then at the pair's operating pressure angle
    alpha' from the axis normal to it, k pi/2 -+ alpha', taken from the pair's geometry (today's
    coding, :func:`~exudyn_gearbox.physics.gear_geometry.centres_angle`) rather than from the
    degrees of ``centre_angle_deg``, which round differently (8e-15 of Delta a): the translated
    ``flexible`` set is today's to the bit. ``angle`` is the one of the degrees; the two agree to
    rounding (checked to 1e-9 rad, else ``angle`` is kept)."""
    base = round(angle / (0.5 * math.pi)) * (0.5 * math.pi)
    for candidate in (base + pressure_angle, base - pressure_angle):
        if abs(candidate - angle) < 1e-9:
            return candidate
    return angle


def _labels(train) -> dict:
    """DOF labels and component names: today's for a one-mesh train of two shafts. ``gear``:
    gear name -> the label of its body (its shaft's body; on a beam shaft with several gears,
    each gear is a body of its own, labelled by the gear's name); ``tag``: the beam shafts'
    free-node tags (``x_<tag><k>``: today's ``in``, ``out``, else the shaft's name)."""
    gears = {g.name: g for g in train.gears}
    op = train.operating
    labels = None
    if len(train.meshes) == 1 and len(train.shafts) == 2:
        m = train.meshes[0]
        a, b = gears[m.driver].shaft, gears[m.driven].shaft
        if op.input_shaft == a and op.load_shaft == b:
            labels = {"body": {a: "pin", b: "ge"}, "body_name": {a: "pinion", b: "gear"},
                      "shaft_name": {a: "input_shaft", b: "output_shaft"}, "drive": "f1", "load": "f2",
                      "mesh_name": {m.name: "mesh"}, "suffix": {m.name: ""}, "tag": {a: "in", b: "out"}}
    if labels is None:
        labels = {"body": {s.name: s.name for s in train.shafts},
                  "body_name": {s.name: f"body_{s.name}" for s in train.shafts},
                  "shaft_name": {s.name: f"shaft_{s.name}" for s in train.shafts},
                  "drive": f"{op.input_shaft}_drive", "load": f"{op.load_shaft}_load",
                  "mesh_name": {m.name: f"mesh_{m.name}" for m in train.meshes},
                  "suffix": {m.name: f"_{m.name}" for m in train.meshes},
                  "tag": {s.name: s.name for s in train.shafts}}
    labels["gear"], labels["gear_name"] = {}, {}
    for s in train.shafts:
        on = train.gears_on(s.name)
        for g in on:
            several = s.model == "beam" and len(on) > 1
            labels["gear"][g.name] = g.name if several else labels["body"][s.name]
            labels["gear_name"][g.name] = f"gear_{g.name}" if several else labels["body_name"][s.name]
    return labels


def _check_buildable(train) -> None:
    """Refuse, in one line, what a train's model does not build: a beam shaft on fewer than
    two bearings, more Timoshenko elements than :data:`~exudyn_gearbox.model.shafts.
    MAX_BEAM_ELEMENTS` on the beam shafts together."""
    elements, spans = 0, 0
    for s in train.shafts:
        if s.model != "beam":
            continue
        on = train.bearings_on(s.name)
        if len(on) < 2:
            raise ParameterError(f"shafts.{s.name}: a beam shaft on {len(on)} bearing needs at least 2 (a ball "
                                 "bearing carries no moment: on one the shaft would tilt freely)")
        positions = [b.position for b in on] + [g.position for g in train.gears_on(s.name)]
        stations, nodes = station_nodes(s.segments, positions, s.elements_per_segment)
        elements += len(nodes) - 1
        spans += len(stations) - 1
    if elements > MAX_BEAM_ELEMENTS:
        raise ParameterError(f"shafts: the beam shafts have {elements} Timoshenko elements on {spans} spans; at "
                             f"most {MAX_BEAM_ELEMENTS} (lower shafts.<name>.elements_per_segment): the static "
                             "equilibrium and the eigenvalues cost the cube of the DOF count")


def _beam_shaft(train, s, labels, rotor, speed_hz: float):
    """The :func:`~exudyn_gearbox.model.shafts.train_beam_shaft` of the train's beam shaft
    ``s``: its bearings and gears at their positions, each gear a rigid disk on its station
    (mass and polar inertia on its body, the diametral inertia on the slopes), the rotor
    (``rotor``: (label, z, k_f, c_f) or None), spinning at the shaft's signed speed
    ``speed_hz`` (:func:`~exudyn_gearbox.model.shafts.model_frame_spin`: the model's frame is
    the train's mirrored, so -2 pi f_r1 and +2 pi f_r2 for the translated paper set)."""
    gears = [(labels["gear"][g.name], g.position, g.inertia, g.diametral_inertia) for g in train.gears_on(s.name)]
    return train_beam_shaft(labels["shaft_name"][s.name], labels["tag"][s.name], s.segments, s,
                            s.elements_per_segment, s.gyroscopic,
                            [(b.label, b.position) for b in train.bearings_on(s.name)], gears, rotor,
                            model_frame_spin(speed_hz))


def train_components(train, derived) -> list:
    """The component list of ``train`` (module docstring); ``derived`` as
    :func:`build_train_system` computes it (``meshes``, ``hertz_constants``,
    ``shaft_speeds_hz``, ``input_torque``, ``duration_s``)."""
    _check_buildable(train)
    labels = _labels(train)
    op = train.operating
    speeds = derived["shaft_speeds_hz"]
    k_re = dict(zip((b.label for b in train.bearings), derived["hertz_constants"]))
    bearings = {}
    for i, b in enumerate(train.bearings):
        f = abs(speeds[b.shaft])
        bearings[b.label] = bearing_component(b.label, b.params, k_re[b.label], cage_angular_speed(b.params, f), f,
                                              b.resonator_direction, b.model, derived["duration_s"],
                                              RESONATOR_SUMMARY if i == 0 else ())
    parts, links = [], []
    for s in train.shafts:
        body = labels["body"][s.name]
        on = train.bearings_on(s.name)
        gears = train.gears_on(s.name)
        rotor = None
        if s.name == op.input_shaft:
            rotor = (labels["drive"], s.drive_position, s.drive_torsional_stiffness, s.drive_torsional_damping)
            parts.append(rotor_inertia(labels["drive"], s.drive_inertia, derived["input_torque"],
                                       f"shaft {s.name}: drive rotation"))
        if s.model == "beam":
            bodies = [gear_body(labels["gear"][g.name], labels["gear_name"][g.name], g.mass, g.inertia)
                      for g in gears]
        else:
            mass, inertia = gears[0].mass, gears[0].inertia
            for g in gears[1:]:
                mass, inertia = mass + g.mass, inertia + g.inertia
            bodies = [gear_body(body, labels["body_name"][s.name], mass, inertia)]
        parts += [bearings[on[0].label], *bodies]
        parts += [bearings[b.label] for b in on[1:]]
        if s.name == op.load_shaft:
            rotor = (labels["load"], s.load_position, s.load_torsional_stiffness, s.load_torsional_damping)
            parts.append(rotor_inertia(labels["load"], s.load_inertia, -op.load_torque,
                                       f"shaft {s.name}: load (brake) rotation"))
        if s.model == "beam":
            if rotor is not None:
                rotor = (rotor[0], 0.0 if rotor[1] is None else rotor[1], *rotor[2:])
            links.append(_beam_shaft(train, s, labels, rotor, speeds[s.name]))
        else:
            links.append(rigid_shaft(labels["shaft_name"][s.name], None if rotor is None else rotor[0], body,
                                     [(b.label, b.params) for b in on], *(rotor[2:] if rotor else (0.0, 0.0))))
    several = len(train.meshes) > 1
    meshes = []
    gears = {g.name: g for g in train.gears}
    for m in train.meshes:
        phys = derived["meshes"][m.name]
        a, b = labels["gear"][m.driver], labels["gear"][m.driven]
        meshes.append(gear_mesh(a, b, _supports(train, train.shaft(gears[m.driver].shaft), a),
                                _supports(train, train.shaft(gears[m.driven].shaft), b), phys["values"],
                                phys["table"].kernel_data(), phys["k_mean"], m.mesh_model == "constant",
                                phys["pitch_blocks"], phys["crack"], labels["mesh_name"][m.name],
                                labels["suffix"][m.name], contact_set=not several))
    return parts + links + meshes


def build_train_system(train, components=None, duration: float = 0.0) -> TrainSystem:
    """Derive the physics of a gear train and assemble its model (pure function): the
    :func:`~exudyn_gearbox.model.system.build_system` of a
    :class:`~exudyn_gearbox.parameters.train.GearTrain` (module docstring).

    ``components``: a list, or a function ``(train, derived) -> list`` (default
    :func:`train_components`); ``duration`` [s] as for ``build_system``.
    """
    from exudyn_gearbox.physics.bearing_defects import check_defect

    if not (isinstance(duration, (int, float)) and math.isfinite(duration) and duration >= 0):
        raise ParameterError(f"duration = {duration!r} s: must be a finite number >= 0")
    if train.planetary:  # planetary stages: their own linear model (docs/planetary.md)
        from exudyn_gearbox.model.planetary import build_planetary_system

        return build_planetary_system(train, components, duration)
    for b in train.bearings:
        if b.model == "spring":
            raise ParameterError(f"bearings.{b.label}.model = 'spring': built for the members of planetary stages "
                                 "only yet (a parallel train's mesh reads its bearings' inner rings)")
    _check_buildable(train)
    speeds = shaft_layout(train).speeds
    load = train.operating.load_profile  # the load check takes a load profile's highest torque
    torques = shaft_torques(train, max(load.torques) if load is not None else None)
    kinematics = mesh_kinematics(train)
    gears = {g.name: g for g in train.gears}
    meshes, warnings, late = {}, [], []
    for m in train.meshes:
        kin = kinematics[m.name]
        view = _mesh_view(train, m, kin, speeds)
        phys = pair_physics(view, torques[gears[m.driven].shaft], torques[gears[m.driver].shaft])
        loa_x, loa_y = _line_of_action(kin)
        if view.options.misalignment == "y" and loa_x != 0.0:
            raise ParameterError(f"meshes.{m.name}: shafts.misalignment = 'y' takes the misalignment in the y plane, "
                                 "which is the line of action of this mesh only when it is along y: use 'full'")
        angle = m.centre_angle - math.pi  # the kernel turns the supports by this angle: the line of centres on +x
        if m.mesh_geometry == "consistent" and 0.0 in (loa_x, loa_y):
            angle = _axis_centres_angle(angle, phys["geometry"].operating_pressure_angle(0.0))
        values = dict(phys["values"], loa_x=loa_x, loa_y=loa_y, gear_stations=view.supports["gear_stations"],
                      span_scale_driven=view.supports["span_scale_driven"])
        if abs(angle) >= AXIS_SNAP:
            values.update(centres_cos=math.cos(angle), centres_sin=math.sin(angle))
        else:
            values.update(centres_cos=1.0, centres_sin=0.0)
        meshes[m.name] = dict(phys, values=values, kinematics=kin)
        warnings += phys["warnings"]
        late += phys["stiffness_warnings"]
    for b in train.bearings:
        if b.params.defect is not None:
            check_defect(b.params, b.params.defect, f"bearings.{b.label}.defect")
    k_re = bearing_hertz_constants(tuple(b.params for b in train.bearings))
    derived = {"meshes": meshes, "hertz_constants": k_re, "shaft_speeds_hz": speeds,
               "input_torque": input_torque(train), "duration_s": nominal_duration(train.operating, float(duration))}
    if components is None:
        components = train_components
    if callable(components):
        components = components(train, derived)
    first = meshes[train.meshes[0].name]
    return TrainSystem(params=train, assembly=assemble(components), geometry=first["geometry"],
                       mesh_table=first["table"], hertz_constants=k_re, mesh_damping=first["mesh_damping"],
                       warnings=tuple(warnings + late), meshes=meshes, shaft_speeds=dict(speeds))

