"""Model options: every modelling switch, in one object validated as a whole.

Physical values live in the parameter dataclasses (:mod:`~exudyn_gearbox.parameters.core`);
the switches that choose *which* model runs live here. In parameter files they stay in the
tables where a user looks for them (:data:`SWITCH_KEYS`):

=============================  ===========================  =================================
TOML key                       option                       values
=============================  ===========================  =================================
``solver.coupling``            :attr:`coupling`             ``"full"`` (the paper), ``"none"``
``solver.feedback_gain``       :attr:`feedback_gain`        >= 0 (1: the paper)
``gear.tooth_model``           :attr:`tooth_model`          ``"root"``, ``"base"``
``gear.tooth_torsion``         :attr:`tooth_torsion`        true, false
``gear.contact_loss``          :attr:`contact_loss`         true, false
``shafts.misalignment``        :attr:`misalignment`         ``"full"``, ``"y"``
``shafts.model``               :attr:`shaft_model`          ``"rigid"`` (the paper), ``"beam"``
``gear.mesh_geometry``         :attr:`mesh_geometry`        ``"paper"``, ``"consistent"``
``bearings.N.resonator_direction``  :attr:`resonator_directions` ``"x"``, ``"y"`` per bearing
``bearings.N.model``           :attr:`bearing_models`       ``"hertz"`` (the paper), ``"linear"``
``gear.mesh_model``            :attr:`mesh_model`           ``"potential"`` (the paper), ``"constant"``
=============================  ===========================  =================================

Options that later model extensions add (``shafts.model``, ``bearings.N.model``,
``gear.mesh_model``, ...) are added here, in one place, with their checks.
"""

from __future__ import annotations

from dataclasses import dataclass

from exudyn_gearbox.errors import ParameterError

SWITCH_KEYS: dict[str, tuple[str, ...]] = {
    "solver": ("coupling", "feedback_gain"),
    "gear": ("tooth_model", "tooth_torsion", "contact_loss", "mesh_geometry", "mesh_model"),
    "shafts": ("misalignment", "model"),
    "bearings": ("resonator_direction", "model"),
}
"""TOML table -> the switch keys it holds (``bearings``: every bearing table)."""

_CHOICES = {
    "coupling": ("full", "none"),
    "tooth_model": ("root", "base"),
    "misalignment": ("full", "y"),
    "resonator_direction": ("x", "y"),
    "shaft_model": ("rigid", "beam"),
    "mesh_geometry": ("paper", "consistent"),
    "mesh_model": ("potential", "constant"),
    "bearing_model": ("hertz", "linear"),
}

BEARING_OPTION_NAMES = {"resonator_direction": "resonator_directions", "model": "bearing_models"}
"""Switch key of a bearing table -> the per-bearing ModelOptions attribute."""

OPTION_NAMES = {"model": "shaft_model"}
"""TOML switch key -> ModelOptions attribute, where they differ (``shafts.model``)."""


@dataclass(frozen=True, kw_only=True)
class ModelOptions:
    """The modelling switches of a run (see the module docstring for their TOML keys).

    Attributes
    ----------
    coupling : str
        ``"full"``: Delta a and theta fed back into the mesh stiffness (the paper's coupled
        model); ``"none"``: the decoupled (Sawalhi-type) baseline, stiffness a function of the
        mesh phase only.
    feedback_gain : float
        Factor on Delta a and theta where they enter the mesh stiffness in the coupled mode
        [-]; 1 is the paper's model, 0 gives the decoupled baseline through the coupled path.
    tooth_model : str
        ``"root"``: each tooth is a cantilever clamped at its root circle (Wan et al. 2014);
        ``"base"``: clamped at the base circle, as Eq. 17-20 integrate. See
        ``docs/mesh_stiffness.md``.
    tooth_torsion : bool
        Include the paper's tooth-torsion compliance k_tau (Eq. 20).
    contact_loss : bool
        Clip the mesh force at zero when the teeth separate (not in the paper).
    misalignment : str
        ``"full"``: the 3-D angle between the shaft axes; ``"y"``: its part in the y-z plane
        (the paper keeps only the misalignment in y, Section 2.5).
    resonator_directions : tuple of str
        Per bearing, the outer-ring direction its resonator sits on (``"y"``: paper Eq. 1).
    shaft_model : str
        ``"rigid"``: each gear hangs on its two inner rings by the springs k_s (the paper);
        ``"beam"``: Timoshenko beam shafts (``docs/shafts.md``).
    mesh_model : str
        ``"potential"``: the potential-energy time-varying mesh stiffness with the Delta a and
        theta feedback (the paper); ``"constant"``: ``gear.constant_mesh_stiffness``, no
        dependence on phase, Delta a or theta (for validation against linear codes).
    bearing_models : tuple of str
        Per bearing, ``"hertz"`` (ball contact, the paper) or ``"linear"`` (isotropic spring
        ``linear_stiffness`` and damper ``linear_damping`` between the rings); empty: all Hertz.
    mesh_geometry : str
        ``"paper"``: line of centres along x, perpendicular to the line of action y (a pressure
        angle of zero in the coupling geometry, as the paper's equations); ``"consistent"``:
        the line of centres inclined by the operating pressure angle to x (``docs/shafts.md``).
    """

    coupling: str
    feedback_gain: float
    tooth_model: str
    tooth_torsion: bool
    contact_loss: bool
    misalignment: str
    resonator_directions: tuple[str, ...]
    shaft_model: str = "rigid"
    mesh_geometry: str = "paper"
    mesh_model: str = "potential"
    bearing_models: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        for name, key in (("coupling", "solver.coupling"), ("tooth_model", "gear.tooth_model"),
                          ("misalignment", "shafts.misalignment"), ("shaft_model", "shafts.model"),
                          ("mesh_geometry", "gear.mesh_geometry"), ("mesh_model", "gear.mesh_model")):
            _choice(key, getattr(self, name), _CHOICES[name])
        for name in ("tooth_torsion", "contact_loss"):
            if not isinstance(getattr(self, name), bool):
                raise ParameterError(f"gear.{name} = {getattr(self, name)!r}: must be true or false")
        gain = self.feedback_gain
        if isinstance(gain, bool) or not isinstance(gain, (int, float)) or not gain >= 0 \
                or gain == float("inf"):
            raise ParameterError(f"solver.feedback_gain = {gain!r}: must be a finite number >= 0")
        for j, direction in enumerate(self.resonator_directions, start=1):
            _choice(f"bearings.{j}.resonator_direction", direction, _CHOICES["resonator_direction"])
        for j, model in enumerate(self.bearing_models, start=1):
            _choice(f"bearings.{j}.model", model, _CHOICES["bearing_model"])

    def bearing_model(self, j: int) -> str:
        """Model of the ``j``-th bearing (0-based): ``"hertz"`` unless set."""
        return self.bearing_models[j] if self.bearing_models else "hertz"

    @property
    def coupled(self) -> bool:
        """True when Delta a and theta are fed back into the mesh stiffness."""
        return self.coupling == "full"

    @property
    def effective_feedback_gain(self) -> float:
        """The gain that multiplies Delta a and theta in the mesh stiffness (0 when decoupled)."""
        return float(self.feedback_gain) if self.coupled else 0.0

    def table_entries(self) -> dict[str, dict[str, object]]:
        """The switches as TOML table entries: ``{"solver": {...}, "gear": {...}, ...,
        "bearings": {"1": {...}, ...}}``."""
        out = {table: {key: getattr(self, OPTION_NAMES.get(key, key)) for key in keys}
               for table, keys in SWITCH_KEYS.items() if table != "bearings"}
        out["bearings"] = {str(j): {"resonator_direction": d, "model": self.bearing_model(j - 1)}
                           for j, d in enumerate(self.resonator_directions, start=1)}
        return out


def _choice(key: str, value, allowed) -> None:
    if value not in allowed:
        raise ParameterError(f"{key} = {value!r}: must be {' or '.join(repr(a) for a in allowed)}")
