"""The mesh-stiffness table against a third-party potential-energy result for another pair.

No paper's tabulated numbers for a potential-energy mesh stiffness were reachable for this
project (``docs/mesh_stiffness.md``, section 9). The comparison is therefore made with
ROSS (Timbo et al. 2020, doi:10.21105/joss.02120), a published, independently written
potential-energy implementation, on the 62/62 pair of ROSS's own test suite. The curve was
produced by running ROSS 2.3.0 (``validation/ross_mesh_stiffness_reference.py``, which
first checks that the run reproduces the values ROSS's test asserts) and is stored in
``report/data/ross_mesh_stiffness_62x62.json``; ROSS is not needed to run the comparison.

What the two implementations share: the involute geometry, Hertz k_h, and the Sainsot et al.
(2004) foundation. What differs: ROSS integrates the tooth over the involute and the
trochoidal root fillet of a rack-cut tooth; this project either clamps the involute at the
root circle (``tooth_model="root"``, which keeps the full involute thickness down to the
root, i.e. more material than the fillet: stiffer) or at the base circle (``"base"``, which
adds a tooth segment below the root circle that is not there: softer). The two models
therefore bracket a tooth with a real fillet, which is the first check. The others are the
contact ratio, the phase where single contact begins, and the shape of k over the cycle:
the fillet adds compliance at the tooth root for every load position alike, so the ratio of
the two curves must stay nearly constant; an error in the contact geometry or in the
load sharing (pairs in parallel) would change it by the order of the stiffness jump
(about 40 % here).
"""

from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from exudyn_gearbox.parameters import load_parameters
from exudyn_gearbox.parameters.core import GearParams
from exudyn_gearbox.physics.gear_geometry import GearPairGeometry
from exudyn_gearbox.physics.mesh_stiffness import hertz_stiffness
from exudyn_gearbox.physics.mesh_table_build import build_mesh_stiffness_table

__all__ = [
    "ROSS_REFERENCE_FILE",
    "SHAPE_TOLERANCE",
    "MeshStiffnessReference",
    "compare_with_reference",
    "load_ross_reference",
    "reference_gear_params",
]

ROSS_REFERENCE_FILE = Path(__file__).with_name("data") / "ross_mesh_stiffness_62x62.json"

#: Allowed spread of the pointwise ratio k_model / k_reference over the mesh cycle, as a
#: fraction of its mean [-]: 1 %, against about 40 % for a misplaced contact change.
SHAPE_TOLERANCE = 0.01


@dataclass(frozen=True)
class MeshStiffnessReference:
    """A published mesh-stiffness curve of another pair over one mesh period.

    Attributes
    ----------
    pair : dict
        Geometry and material of the pair, SI units (``pressure_angle_deg`` in degrees).
    phase : numpy.ndarray
        Mesh phase in [0, 1) [-]; phase 0 is where a new pair enters contact.
    stiffness : numpy.ndarray
        k [N/m] at ``phase``.
    contact_ratio, hertz_stiffness : float
        As the reference computes them [-], [N/m].
    source, citation, model : str
        Provenance: program and version, how to cite it, what it models.
    """

    pair: dict
    phase: np.ndarray
    stiffness: np.ndarray
    contact_ratio: float
    hertz_stiffness: float
    source: str
    citation: str
    model: str

    @property
    def grid_step(self) -> float:
        """Phase step of the reference samples [-]."""
        return float(np.min(np.diff(self.phase)))


def load_ross_reference(path: Path | str = ROSS_REFERENCE_FILE) -> MeshStiffnessReference:
    """Read the stored ROSS curve (the sample at phase 1, a repeat of phase 0, is dropped)."""
    record = json.loads(Path(path).read_text())
    phase = np.asarray(record["phase"], dtype=float)
    k = np.asarray(record["stiffness_n_per_m"], dtype=float)
    keep = phase < 1.0
    return MeshStiffnessReference(
        pair=dict(record["pair"]), phase=phase[keep], stiffness=k[keep],
        contact_ratio=float(record["contact_ratio"]),
        hertz_stiffness=float(record["hertz_stiffness_n_per_m"]),
        source=record["source"], citation=record["citation"], model=record["ross_model"])


def reference_gear_params(reference: MeshStiffnessReference) -> GearParams:
    """GearParams of the reference pair (build its table with tooth torsion off, as the
    reference has none)."""
    p = reference.pair
    return dataclasses.replace(
        load_parameters("default").gear, module=p["module"], teeth_pinion=int(p["teeth_pinion"]),
        teeth_gear=int(p["teeth_gear"]), pressure_angle=math.radians(p["pressure_angle_deg"]),
        face_width=p["face_width"], young_modulus=p["young_modulus"],
        poisson_ratio=p["poisson_ratio"], addendum_coefficient=p["addendum_coefficient"],
        dedendum_coefficient=p["dedendum_coefficient"],
        bore_radius_pinion=p["bore_radius_pinion"], bore_radius_gear=p["bore_radius_gear"])


def _reference_drop_phase(reference: MeshStiffnessReference) -> float:
    """Phase of the largest drop of the reference curve (double to single contact) [-]."""
    i = int(np.argmin(np.diff(reference.stiffness)))
    return float(0.5 * (reference.phase[i] + reference.phase[i + 1]))


def _stats(k: np.ndarray) -> dict:
    return {"mean_n_per_m": float(k.mean()), "min_n_per_m": float(k.min()),
            "max_n_per_m": float(k.max())}


def compare_with_reference(reference: MeshStiffnessReference | None = None,
                           tooth_models: tuple[str, ...] = ("root", "base")) -> dict:
    """Evaluate this project's mesh stiffness on the reference pair and compare.

    Parameters
    ----------
    reference : MeshStiffnessReference, optional
        Default: the stored ROSS curve (:func:`load_ross_reference`).
    tooth_models : tuple of str
        Tooth models to evaluate; the bracketing check needs ``"root"`` and ``"base"``.

    Returns
    -------
    dict
        ``reference`` (provenance and mean/min/max), ``models`` (per tooth model:
        mean/min/max and their ratios to the reference, the spread of the pointwise ratio
        away from the contact changes), ``geometry`` (contact ratios, the phase where single
        contact begins in both, Hertz stiffnesses), ``checks`` (name -> bool), ``pass``, and
        ``curves`` (``phase``, ``reference`` and one array per tooth model, k [N/m]); all but
        ``curves`` are plain numbers, strings and bools.
    """
    reference = load_ross_reference() if reference is None else reference
    k_ref = reference.stiffness
    ref_stats = _stats(k_ref)
    curves = {"phase": reference.phase, "reference": k_ref}
    models = {}
    for tm in tooth_models:
        table = build_mesh_stiffness_table(reference_gear_params(reference), tooth_model=tm,
                                           tooth_torsion=False)
        k = np.asarray(table.stiffness(reference.phase), dtype=float)
        curves[tm] = k
        # a sampled step: points within one reference step of a contact change compare a
        # step edge at two slightly different phases and are left out of the ratio
        jumps = np.asarray(table.nominal_jump_phases, dtype=float)
        dist = np.min(np.abs(((reference.phase[:, None] - jumps[None, :]) + 0.5) % 1.0 - 0.5),
                      axis=1)
        away = dist > 1.5 * reference.grid_step
        ratio = k[away] / k_ref[away]
        st = _stats(k)
        models[tm] = {
            **st,
            "ratio_mean": st["mean_n_per_m"] / ref_stats["mean_n_per_m"],
            "ratio_min": st["min_n_per_m"] / ref_stats["min_n_per_m"],
            "ratio_max": st["max_n_per_m"] / ref_stats["max_n_per_m"],
            "pointwise_ratio_min": float(ratio.min()),
            "pointwise_ratio_max": float(ratio.max()),
            "pointwise_ratio_spread": float((ratio.max() - ratio.min()) / ratio.mean()),
        }
    gear = reference_gear_params(reference)
    eps = GearPairGeometry.from_params(gear).contact_ratio()
    single_from_model = eps - math.floor(eps)
    single_from_ref = _reference_drop_phase(reference)
    geometry = {
        "contact_ratio_model": eps,
        "contact_ratio_reference": reference.contact_ratio,
        "single_contact_start_model": single_from_model,
        "single_contact_start_reference": single_from_ref,
        "hertz_stiffness_model_n_per_m": hertz_stiffness(gear),
        "hertz_stiffness_reference_n_per_m": reference.hertz_stiffness,
    }
    checks = {
        "contact ratio equal (rel. 1e-9)":
            abs(eps / reference.contact_ratio - 1.0) < 1e-9,
        "single contact starts at the same phase (within one reference step)":
            abs(single_from_model - single_from_ref) <= reference.grid_step,
        f"shape: k_root / k_reference constant within {SHAPE_TOLERANCE:.0%} over the cycle":
            "root" in models and models["root"]["pointwise_ratio_spread"] < SHAPE_TOLERANCE,
    }
    if "root" in models and "base" in models:
        checks["tooth models bracket the filleted tooth (base < reference < root: mean, min, max)"] = all(
            models["base"][q] < ref_stats[q] < models["root"][q]
            for q in ("mean_n_per_m", "min_n_per_m", "max_n_per_m"))
    return {
        "reference": {"source": reference.source, "citation": reference.citation,
                      "model": reference.model, "pair": reference.pair, **ref_stats},
        "models": models,
        "geometry": geometry,
        "checks": checks,
        "pass": all(checks.values()),
        "curves": curves,
    }
