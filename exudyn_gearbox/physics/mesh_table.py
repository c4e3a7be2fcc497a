"""The packed mesh-stiffness table and its numba kernels.

:class:`MeshStiffnessTable` holds the per-tooth compliance components of
:mod:`exudyn_gearbox.physics.mesh_stiffness` tabulated over the roll angle of each gear
(64-point Gauss-Legendre, :func:`~exudyn_gearbox.physics.mesh_stiffness.gauss_components`),
with the (Delta a, theta) dependence exact: Delta a only moves the contact points (exact
geometry), theta factors out of the integrals. :meth:`MeshStiffnessTable.kernel_data` packs it
into one float array (header :data:`TABLE_HEADER`, then the pinion's and the gear's tables),
which the compiled kernels read: :func:`mesh_stiffness_kernel` (about 0.1 us),
:func:`contact_mask_kernel` and the per-pair pieces the mesh force term calls
(:func:`pair_geometry`, :func:`pair_in_set`, :func:`pair_stiffness` ...). The vectorised
:meth:`MeshStiffnessTable.stiffness` and :meth:`MeshStiffnessTable.contact_pairs` are compiled
loops over the scalar kernels, not a second implementation. The contact geometry is coded
once, :func:`~exudyn_gearbox.physics.gear_geometry.operating_geometry` (compiled here, for the
kernels and the table build; its plain Python function is that of
:class:`~exudyn_gearbox.physics.gear_geometry.GearPairGeometry`, read by the direct integration).

Tables are cached in memory (:func:`build_mesh_stiffness_table`) and on disk
(:mod:`exudyn_gearbox.derived_cache`); :func:`compute_mesh_stiffness_table` builds one without
caching. Units: lengths [m], angles [rad], compliances [m/N], stiffness [N/m].
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

from exudyn_gearbox._compiled import njit
import numpy as np

from exudyn_gearbox.layout import PackedLayout
from exudyn_gearbox.parameters.core import GearParams
from exudyn_gearbox.physics.gear_geometry import GearPairGeometry, operating_geometry
from exudyn_gearbox.physics.mesh_stiffness import COMPONENTS, gauss_components, hertz_stiffness
from exudyn_gearbox.physics.tooth_crack import crack_tip_height, root_half_thickness

__all__ = [
    "MASK_FLAG_FIRST_QUARTER",
    "MASK_FLAG_LAST_QUARTER",
    "TABLE_HEADER",
    "MeshStiffnessTable",
    "build_mesh_stiffness_table",
    "compute_mesh_stiffness_table",
    "contact_mask_kernel",
    "mesh_stiffness_kernel",
    "pair_geometry",
    "pair_in_set",
    "pair_index_range",
    "pair_stiffness",
    "table_covers",
    "unwrapped_phase",
]

#: Flags of a mask from :func:`contact_mask_kernel`: the phase the mask was taken at lies in
#: [0, 1/4) or [3/4, 1). They let the kernel unwrap a stage phase that crossed a period
#: boundary within a frozen sub-step (see :func:`mesh_stiffness_kernel`).
MASK_FLAG_FIRST_QUARTER = 1 << 29
MASK_FLAG_LAST_QUARTER = 1 << 30
_MAX_PAIR_BITS = 28


TABLE_HEADER = PackedLayout(tuple((name, 1) for name in (
    "magic", "n_lo", "n_hi", "center_distance", "base_radius_sum", "pressure_angle",
    "base_radius_pinion", "base_radius_gear", "rho1_max", "rho2_max", "rho1_start",
    "pitch_angle", "hertz_compliance", "delta_a_max",
    "n_pinion", "roll_min_pinion", "inv_step_pinion", "offset_pinion",
    "n_gear", "roll_min_gear", "inv_step_gear", "offset_gear",
)) + (("reserved", 2),))
"""Header of the kernel data (offsets computed; the kernels read these constants)."""
_H = {name: TABLE_HEADER.offset(name) for name in TABLE_HEADER.names}
_H_MAGIC, _H_NLO, _H_NHI, _H_A = _H["magic"], _H["n_lo"], _H["n_hi"], _H["center_distance"]
_H_RBS, _H_ALPHA, _H_RB1, _H_RB2 = (_H["base_radius_sum"], _H["pressure_angle"],
                                    _H["base_radius_pinion"], _H["base_radius_gear"])
_H_RHO1MAX, _H_RHO2MAX, _H_RHO1START = _H["rho1_max"], _H["rho2_max"], _H["rho1_start"]
_H_THETAP, _H_INVKH, _H_DAMAX = _H["pitch_angle"], _H["hertz_compliance"], _H["delta_a_max"]
_H_NP, _H_LOP, _H_IHP, _H_OFFP = (_H["n_pinion"], _H["roll_min_pinion"], _H["inv_step_pinion"],
                                  _H["offset_pinion"])
_H_NG, _H_LOG, _H_IHG, _H_OFFG = (_H["n_gear"], _H["roll_min_gear"], _H["inv_step_gear"],
                                  _H["offset_gear"])
_HEADER_SIZE = TABLE_HEADER.size
_MAGIC = 6336.0


@njit
def _member_compliance(data, off, n, lo, inv_h, x, sigma, cos2):
    t = (x - lo) * inv_h
    i = math.floor(t)
    if i < 1:
        i = 1
    elif i > n - 3:
        i = n - 3
    u = t - i
    w0 = -u * (u - 1.0) * (u - 2.0) / 6.0
    w1 = (u + 1.0) * (u - 1.0) * (u - 2.0) / 2.0
    w2 = -(u + 1.0) * u * (u - 2.0) / 2.0
    w3 = (u + 1.0) * u * (u - 1.0) / 6.0
    j = off + i - 1
    c0 = w0 * data[j] + w1 * data[j + 1] + w2 * data[j + 2] + w3 * data[j + 3]
    j += n
    c1 = w0 * data[j] + w1 * data[j + 1] + w2 * data[j + 2] + w3 * data[j + 3]
    j += n
    c2 = w0 * data[j] + w1 * data[j + 1] + w2 * data[j + 2] + w3 * data[j + 3]
    j += n
    c3 = w0 * data[j] + w1 * data[j + 1] + w2 * data[j + 2] + w3 * data[j + 3]
    return c0 + sigma * (c1 + sigma * c2) + cos2 * c3


@njit
def _operating(data, delta_a):
    """(a' sin alpha', rho_1,min(Delta a), alpha' - alpha) from the table header."""
    loa, lo, alpha_op = operating_geometry(data[_H_A], data[_H_RBS], data[_H_RB1],
                                            data[_H_RB2], data[_H_RHO2MAX], delta_a)
    return loa, lo, alpha_op - data[_H_ALPHA]


@njit
def _pair_roll(data, p, n, shift):
    """Pinion roll angle of pair n at the wrapped phase p: rho_1,min(0) + (p + n) 2 pi/z1 + shift."""
    return data[_H_RHO1START] + (p + n) * data[_H_THETAP] + shift


@njit
def unwrapped_phase(phase, mask):
    """(p, cycle offset): the phase wrapped into [0, 1), unwrapped against a frozen mask.

    A mask that carries the quarter flags of :func:`contact_mask_kernel` was taken before the
    phase crossed a period boundary when it says "last quarter" and p < 1/4 (p += 1, the
    mesh cycle is one less than floor(phase)) or "first quarter" and p >= 3/4 (p -= 1, one
    more). The cycle offset (-1, 0, +1) lets a caller count teeth in the mask's own cycle.
    """
    p = phase - math.floor(phase)
    offset = 0
    if mask >= 0:
        if (mask & MASK_FLAG_LAST_QUARTER) != 0 and p < 0.25:
            p += 1.0
            offset = -1
        elif (mask & MASK_FLAG_FIRST_QUARTER) != 0 and p >= 0.75:
            p -= 1.0
            offset = 1
    return p, offset


@njit
def table_covers(delta_a, data):
    """Whether the table covers |Delta a| (False also for a non-finite Delta a)."""
    return abs(delta_a) <= data[_H_DAMAX]


@njit
def pair_index_range(data):
    """(n_lo, n_hi): the pair indices that can be in contact (bit i of a mask: n_lo + i)."""
    return int(data[_H_NLO]), int(data[_H_NHI])


@njit
def pair_geometry(delta_a, theta, data):
    """(a' sin alpha', rho_1,min(Delta a), alpha' - alpha, sigma, cos^2 theta) of the pairs."""
    loa, lo, shift = _operating(data, delta_a)
    s = math.sin(0.5 * theta)
    sigma = 2.0 * s * s
    ct = math.cos(theta)
    return loa, lo, shift, sigma, ct * ct


@njit
def pair_in_set(data, p, n, shift, lo, mask):
    """Whether pair n is summed: within its contact interval (mask < 0), or its bit is set."""
    if mask < 0:
        rho1 = _pair_roll(data, p, n, shift)
        return rho1 >= lo and rho1 < data[_H_RHO1MAX]
    return (mask >> (n - int(data[_H_NLO]))) & 1 != 0


@njit
def pair_stiffness(data, p, n, shift, loa, sigma, cos2):
    """Stiffness k_pair of pair n at the (unwrapped) phase p [N/m] (from the table):
    1 / (1/k_h + pinion tooth + gear tooth compliances) at the pair's contact roll angles."""
    rho1 = _pair_roll(data, p, n, shift)
    rho2 = (loa - data[_H_RB1] * rho1) / data[_H_RB2]
    comp = (data[_H_INVKH]
            + _member_compliance(data, int(data[_H_OFFP]), int(data[_H_NP]), data[_H_LOP],
                                 data[_H_IHP], rho1, sigma, cos2)
            + _member_compliance(data, int(data[_H_OFFG]), int(data[_H_NG]), data[_H_LOG],
                                 data[_H_IHG], rho2, sigma, cos2))
    return 1.0 / comp


@njit
def contact_mask_kernel(phase: float, delta_a: float, data: np.ndarray) -> int:
    """Bit mask of the tooth pairs in contact at (phase, Delta a) (numba).

    Parameters
    ----------
    phase : float
        Mesh-cycle position [-]; wrapped into [0, 1).
    delta_a : float
        Centre-distance error [m].
    data : numpy.ndarray
        :meth:`MeshStiffnessTable.kernel_data`.

    Returns
    -------
    int
        Bit i set: pair n = n_lo + i in contact at the wrapped phase
        (``MeshStiffnessTable.pair_index_min`` is n_lo). Also sets
        ``MASK_FLAG_FIRST_QUARTER`` or ``MASK_FLAG_LAST_QUARTER`` when the wrapped phase is in
        [0, 1/4) or [3/4, 1). -1 if |Delta a| exceeds the table's range or is not finite.
    """
    if not abs(delta_a) <= data[_H_DAMAX]:
        return -1
    p = phase - math.floor(phase)
    _, lo, shift = _operating(data, delta_a)
    n_lo, n_hi = pair_index_range(data)
    mask = 0
    for n in range(n_lo, n_hi + 1):
        if pair_in_set(data, p, n, shift, lo, -1):
            mask |= 1 << (n - n_lo)
    if p < 0.25:
        mask |= MASK_FLAG_FIRST_QUARTER
    elif p >= 0.75:
        mask |= MASK_FLAG_LAST_QUARTER
    return mask


@njit
def mesh_stiffness_kernel(phase: float, delta_a: float, theta: float, data: np.ndarray,
                          mask: int) -> float:
    """Mesh stiffness from the table (numba) [N/m].

    Parameters
    ----------
    phase : float
        Mesh-cycle position frac(f_m t + mesh_phase) [-] (any real is wrapped into [0, 1)).
    delta_a : float
        Centre-distance error [m].
    theta : float
        Misalignment angle [rad].
    data : numpy.ndarray
        :meth:`MeshStiffnessTable.kernel_data`.
    mask : int
        -1: the pairs in contact follow from the exact geometry at (phase, Delta a).
        >= 0: exactly the pairs whose bit is set are summed (bit i = pair n_lo + i at the
        wrapped phase), in or out of their contact interval (the table extends beyond the
        active flanks for that), to freeze the contact set over an RK4 step. If the mask
        carries the quarter flags of :func:`contact_mask_kernel`, a phase that crossed a
        period boundary since the mask was taken is unwrapped (the step must span less
        than a quarter of a mesh period), so wrapped stage phases may be passed.

    Returns
    -------
    float
        k [N/m]; NaN if |Delta a| > the table's ``delta_a_max`` or is not finite.
    """
    if not table_covers(delta_a, data):
        return np.nan
    p, _ = unwrapped_phase(phase, mask)
    loa, lo, shift, sigma, cos2 = pair_geometry(delta_a, theta, data)
    n_lo, n_hi = pair_index_range(data)
    k = 0.0
    for n in range(n_lo, n_hi + 1):
        if pair_in_set(data, p, n, shift, lo, mask):
            k += pair_stiffness(data, p, n, shift, loa, sigma, cos2)
    return k


@njit
def _stiffness_many(phase, delta_a, theta, data):
    """:func:`mesh_stiffness_kernel` (mask -1) at each point of three equal-length 1-D arrays."""
    out = np.empty(phase.size)
    for i in range(phase.size):
        out[i] = mesh_stiffness_kernel(phase[i], delta_a[i], theta[i], data, -1)
    return out


@njit
def _pairs_many(phase, delta_a, data):
    """Number of set pair bits of :func:`contact_mask_kernel` at each point (-1 stays -1)."""
    out = np.empty(phase.size, dtype=np.int64)
    for i in range(phase.size):
        mask = contact_mask_kernel(phase[i], delta_a[i], data)
        if mask < 0:
            out[i] = -1
            continue
        mask &= (1 << _MAX_PAIR_BITS) - 1
        count = 0
        while mask:
            count += mask & 1
            mask >>= 1
        out[i] = count
    return out


@njit
def _pairs_at(phase, delta_a, theta, data):
    """(pair indices n, k_pair [N/m]) of the pairs in contact at one point (mask -1)."""
    n_lo, n_hi = pair_index_range(data)
    ns = np.zeros(n_hi - n_lo + 1, dtype=np.int64)
    ks = np.zeros(n_hi - n_lo + 1)
    count = 0
    if not table_covers(delta_a, data):
        return ns[:0], ks[:0]
    p, _ = unwrapped_phase(phase, -1)
    loa, lo, shift, sigma, cos2 = pair_geometry(delta_a, theta, data)
    for n in range(n_lo, n_hi + 1):
        if pair_in_set(data, p, n, shift, lo, -1):
            ns[count] = n
            ks[count] = pair_stiffness(data, p, n, shift, loa, sigma, cos2)
            count += 1
    return ns[:count], ks[:count]


def _flat_broadcast(*args):
    """The arguments broadcast against each other, as contiguous 1-D float arrays, and the shape."""
    arrays = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in args))
    return [np.ascontiguousarray(a).ravel() for a in arrays], arrays[0].shape


@dataclass(frozen=True, eq=False)
class MeshStiffnessTable:
    """Tabulated per-tooth compliances and the exact contact geometry of a gear pair.

    The compliance of a tooth depends on its own contact roll angle only; a table over the
    roll angle of each gear (cubic Lagrange interpolation on a uniform grid) therefore
    covers every (phase, Delta a): Delta a moves the contact points (exact), theta factors
    out (sigma = 2 sin^2(theta/2) multiplies the bending rows ``bending_sigma1`` and
    ``bending_sigma2``, cos^2(theta) the shear, axial and torsion rows).

    Attributes
    ----------
    gear : GearParams
        The parameters the table was built from.
    geometry : GearPairGeometry
    delta_a_max : float
        Largest |Delta a| covered [m]; beyond it the evaluations return NaN.
    tooth_model : str
        ``"base"`` or ``"root"`` (:func:`tooth_compliances`).
    tooth_torsion : bool
        Whether the tooth-torsion compliance is included.
    hertz_compliance : float
        1 / k_h [m/N].
    roll_pinion, roll_gear : numpy.ndarray
        Uniform grids of the contact roll angle on the pinion and gear flanks [rad]; they
        cover the active flanks for all |Delta a| <= delta_a_max plus ``margin`` mesh
        periods of roll on either side.
    components_pinion, components_gear : numpy.ndarray
        Shape (7, n): the rows of :data:`COMPONENTS` [m/N] on the grids.
    pair_index_min, pair_index_max : int
        Range of the pair index n (bit i of a mask is pair n = pair_index_min + i).
    nominal_jump_phases : numpy.ndarray
        Sorted phases in [0, 1) where the number of pairs in contact changes at Delta a = 0.
    interpolation_error_bound : float
        A-priori bound on the relative interpolation error of k for |theta| <= 0.1 rad,
        from the fourth differences of the tables (``docs/mesh_stiffness.md``) [-].
    """

    gear: GearParams
    geometry: GearPairGeometry
    delta_a_max: float
    tooth_model: str
    tooth_torsion: bool
    hertz_compliance: float
    roll_pinion: np.ndarray
    roll_gear: np.ndarray
    components_pinion: np.ndarray
    components_gear: np.ndarray
    pair_index_min: int
    pair_index_max: int
    nominal_jump_phases: np.ndarray
    interpolation_error_bound: float
    _data: np.ndarray = field(repr=False)
    _nominal: tuple = field(default=(), repr=False)

    # ----------------------------------------------------------------- evaluation
    # Both evaluations loop over the compiled scalar kernels (one implementation of the
    # interpolation and contact geometry); mesh_stiffness_direct is the reference.
    def stiffness(self, phase, delta_a=0.0, theta=0.0) -> np.ndarray:
        """Mesh stiffness k(phase, Delta a, theta) [N/m], vectorised with broadcasting.

        Parameters
        ----------
        phase : float or array_like
            Mesh-cycle position [-] (wrapped into [0, 1)).
        delta_a : float or array_like
            Centre-distance error [m].
        theta : float or array_like
            Misalignment angle [rad].

        Returns
        -------
        numpy.ndarray
            k [N/m], NaN where |Delta a| > ``delta_a_max``: :func:`mesh_stiffness_kernel`
            with mask = -1 at every point.
        """
        (p, da, th), shape = _flat_broadcast(phase, delta_a, theta)
        return _stiffness_many(p, da, th, self._data).reshape(shape)

    def contact_pairs(self, phase, delta_a=0.0) -> np.ndarray:
        """Number of tooth pairs in contact at (phase, Delta a) [-], vectorised.

        Returns
        -------
        numpy.ndarray of int
            The pair bits of :func:`contact_mask_kernel` counted; -1 where
            |Delta a| > ``delta_a_max``.
        """
        (p, da), shape = _flat_broadcast(phase, delta_a)
        return _pairs_many(p, da, self._data).reshape(shape)

    def pairs(self, phase: float, delta_a: float = 0.0, theta: float = 0.0):
        """The tooth pairs in contact at one point and their stiffnesses.

        Returns
        -------
        (numpy.ndarray of int, numpy.ndarray)
            Pair indices n (pair n at phase p rolls at rho_1,min(0) + (p + n) 2 pi / z1) and
            k_pair [N/m]; their sum is :meth:`stiffness`. Empty beyond ``delta_a_max``.
        """
        return _pairs_at(float(phase), float(delta_a), float(theta), self._data)

    def kernel_data(self) -> np.ndarray:
        """Everything :func:`mesh_stiffness_kernel` needs, as one contiguous float64 array.

        Returns
        -------
        numpy.ndarray
            A fresh, writable copy: header (geometry, grids, offsets) followed by the
            combined tables of the pinion and the gear (rows: bending + fillet,
            bending_sigma1, bending_sigma2, shear + axial [+ torsion]).
        """
        return np.array(self._data, dtype=np.float64, copy=True, order="C")

    def nominal_summary_tuple(self) -> tuple[float, float, float]:
        """(mean, min, max) of :meth:`nominal_summary` [N/m]."""
        return self._nominal or _nominal_summary(self._data)

    def nominal_summary(self) -> dict:
        """Mean, minimum and maximum of k over one mesh period at Delta a = theta = 0.

        Returns
        -------
        dict
            ``mean_n_per_m``, ``min_n_per_m``, ``max_n_per_m`` [N/m], from 200000 uniform
            samples of the period (the jumps sit exactly on samples at phase 0).
        """
        mean, low, high = self.nominal_summary_tuple()
        return {"mean_n_per_m": mean, "min_n_per_m": low, "max_n_per_m": high}


def _nominal_summary(data) -> tuple[float, float, float]:
    """(mean, min, max) of k [N/m] over 200000 uniform samples of a period at Delta a = theta = 0."""
    phase = np.arange(200_000) / 200_000.0
    k = _stiffness_many(phase, np.zeros_like(phase), np.zeros_like(phase), data)
    return float(k.mean()), float(k.min()), float(k.max())


_TABLE_ARRAYS = ("roll_pinion", "roll_gear", "components_pinion", "components_gear",
                 "nominal_jump_phases", "_data")
_TABLE_SCALARS = ("delta_a_max", "hertz_compliance", "pair_index_min", "pair_index_max",
                  "interpolation_error_bound")


@functools.lru_cache(maxsize=16)
def build_mesh_stiffness_table(gear: GearParams, delta_a_max: float = 1e-4,
                               n_grid: int = 257, margin: float = 0.1, *,
                               tooth_model: str, tooth_torsion: bool,
                               crack=None) -> MeshStiffnessTable:
    """Tabulate the per-tooth compliances of the pair (cached on the frozen ``gear``, and on
    disk by :mod:`exudyn_gearbox.derived_cache`; arguments and result as
    :func:`compute_mesh_stiffness_table`, bit for bit)."""
    from exudyn_gearbox import derived_cache

    def compute():
        table = compute_mesh_stiffness_table(gear, delta_a_max, n_grid, margin,
                                             tooth_model=tooth_model, tooth_torsion=tooth_torsion,
                                             crack=crack)
        arrays = {name: getattr(table, name) for name in _TABLE_ARRAYS + _TABLE_SCALARS}
        arrays["nominal"] = np.array(table.nominal_summary_tuple())
        return arrays

    key = (gear, float(delta_a_max), int(n_grid), float(margin), str(tooth_model), bool(tooth_torsion))
    stored = derived_cache.cached("mesh-table", key if crack is None else key + (crack,), compute,
                                   code=derived_cache.PHYSICS_CODE)
    arrays = {name: stored[name] for name in _TABLE_ARRAYS}
    for arr in arrays.values():
        arr.setflags(write=False)
    return MeshStiffnessTable(
        gear=gear, geometry=GearPairGeometry.from_params(gear), tooth_model=tooth_model,
        tooth_torsion=bool(tooth_torsion),
        delta_a_max=float(stored["delta_a_max"]), hertz_compliance=float(stored["hertz_compliance"]),
        pair_index_min=int(stored["pair_index_min"]), pair_index_max=int(stored["pair_index_max"]),
        interpolation_error_bound=float(stored["interpolation_error_bound"]),
        _nominal=tuple(float(x) for x in stored["nominal"]), **arrays)


def compute_mesh_stiffness_table(gear: GearParams, delta_a_max: float = 1e-4,
                                 n_grid: int = 257, margin: float = 0.1, *,
                                 tooth_model: str, tooth_torsion: bool,
                                 crack=None) -> MeshStiffnessTable:
    """Tabulate the per-tooth compliances of the pair (no caching).

    Parameters
    ----------
    gear : GearParams
    delta_a_max : float
        Largest |Delta a| the table must cover [m].
    n_grid : int
        Grid points per gear over its roll-angle range (uniform; cubic interpolation).
    margin : float
        Extra roll range on both ends, in mesh periods of pinion roll (2 pi / z1), for
        contact sets frozen beyond the end of a contact interval [-].
    tooth_model, tooth_torsion
        The model options ``gear.tooth_model`` and ``gear.tooth_torsion``
        (:func:`pair_stiffness_direct`).
    crack : ToothCrack or None
        If given, the rows of ``crack.member`` are those of a tooth with this crack
        (:mod:`exudyn_gearbox.physics.tooth_crack`; ``crack.tooth`` is not used): the table
        then gives the stiffness of every pair as if it held the cracked tooth, and the
        mesh term uses it for the one pair that does. Grids and header are the healthy
        table's, bit for bit.

    Returns
    -------
    MeshStiffnessTable

    Notes
    -----
    The components are integrated with 64-point Gauss-Legendre quadrature (agrees with
    ``scipy.integrate.quad`` to about 1e-14). The table's ``interpolation_error_bound`` is
    derived from the grid (fourth differences); with the default 257 points it is about
    1e-8 and the measured error against direct integration is about 3e-9
    (``docs/mesh_stiffness.md``). Takes about 5 ms.
    """
    if not (delta_a_max > 0 and math.isfinite(delta_a_max)):
        raise ValueError(f"delta_a_max = {delta_a_max!r}: must be a finite number > 0")
    if n_grid < 8:
        raise ValueError(f"n_grid = {n_grid!r}: must be at least 8")
    geom = GearPairGeometry.from_params(gear)
    # header constants, and the operating geometry at +-delta_a_max, from the compiled coding
    a, rb1, rb2 = geom.center_distance, geom.base_radius_pinion, geom.base_radius_gear
    rbs = rb1 + rb2
    rho1_max, rho2_max = geom.tip_roll("pinion"), geom.tip_roll("gear")
    theta_p = geom.angular_pitch_pinion
    _, rho1_start0, alpha_ref = operating_geometry(a, rbs, rb1, rb2, rho2_max, 0.0)
    if not delta_a_max < 0.5 * (a - rbs):
        raise ValueError(f"delta_a_max = {delta_a_max!r} m: too large for this geometry")
    operating = {}
    for da in (-delta_a_max, 0.0, delta_a_max):
        loa, lo, alpha_op = operating_geometry(a, rbs, rb1, rb2, rho2_max, da)
        operating[da] = (loa, lo, alpha_op - alpha_ref)

    # pair indices n that can be in contact for phase in [-0.5, 1.5]
    s_lo = min((lo - rho1_start0 - shift) / theta_p for _, lo, shift in operating.values())
    s_hi = max((rho1_max - rho1_start0 - shift) / theta_p for _, _, shift in operating.values())
    n_lo, n_hi = math.floor(s_lo - 1.5), math.ceil(s_hi + 0.5)
    if n_hi - n_lo + 1 > _MAX_PAIR_BITS:
        raise ValueError("contact ratio too large for the pair bit mask")

    # roll ranges of the pinion and gear flanks over |delta_a| <= delta_a_max
    d_roll = margin * theta_p
    rho1_lo, rho1_hi = math.inf, -math.inf
    rho2_lo, rho2_hi = math.inf, -math.inf
    for loa, lo, _ in operating.values():
        a_lo, a_hi = lo - d_roll, rho1_max + d_roll
        rho1_lo, rho1_hi = min(rho1_lo, a_lo), max(rho1_hi, a_hi)
        rho2_lo = min(rho2_lo, (loa - rb1 * a_hi) / rb2)
        rho2_hi = max(rho2_hi, (loa - rb1 * a_lo) / rb2)
    rho1_lo, rho2_lo = max(rho1_lo, 1e-6), max(rho2_lo, 1e-6)
    grid_p = np.linspace(rho1_lo, rho1_hi, n_grid)
    grid_g = np.linspace(rho2_lo, rho2_hi, n_grid)
    h_q = None if crack is None else (crack_tip_height(gear, crack, tooth_model),
                                      root_half_thickness(gear, crack.member, tooth_model))
    comp_p = gauss_components(gear, geom, "pinion", grid_p, tooth_model,
                               crack_heights=h_q if crack is not None and crack.member == "pinion" else None)
    comp_g = gauss_components(gear, geom, "gear", grid_g, tooth_model,
                               crack_heights=h_q if crack is not None and crack.member == "gear" else None)

    def combined(comp):
        idx = {name: i for i, name in enumerate(COMPONENTS)}
        cos2_row = comp[idx["shear"]] + comp[idx["axial"]]
        if tooth_torsion:
            cos2_row = cos2_row + comp[idx["torsion"]]
        return np.array([comp[idx["bending"]] + comp[idx["fillet"]],
                         comp[idx["bending_sigma1"]], comp[idx["bending_sigma2"]], cos2_row])

    header = TABLE_HEADER.pack(
        magic=_MAGIC, n_lo=n_lo, n_hi=n_hi, center_distance=a, base_radius_sum=rbs,
        pressure_angle=alpha_ref, base_radius_pinion=rb1, base_radius_gear=rb2,
        rho1_max=rho1_max, rho2_max=rho2_max, rho1_start=rho1_start0,
        pitch_angle=theta_p, hertz_compliance=1.0 / hertz_stiffness(gear),
        delta_a_max=delta_a_max,
        n_pinion=n_grid, roll_min_pinion=grid_p[0],
        inv_step_pinion=(n_grid - 1) / (grid_p[-1] - grid_p[0]), offset_pinion=_HEADER_SIZE,
        n_gear=n_grid, roll_min_gear=grid_g[0],
        inv_step_gear=(n_grid - 1) / (grid_g[-1] - grid_g[0]),
        offset_gear=_HEADER_SIZE + 4 * n_grid, reserved=(0.0, 0.0),
    )
    data = np.concatenate([header, combined(comp_p).ravel(), combined(comp_g).ravel()])

    eps = (rho1_max - rho1_start0) / theta_p
    jumps = np.unique(np.array([0.0, eps - math.floor(eps)]))
    for arr in (grid_p, grid_g, comp_p, comp_g, jumps, data):
        arr.setflags(write=False)
    return MeshStiffnessTable(
        gear=gear, geometry=geom, delta_a_max=float(delta_a_max), tooth_model=tooth_model,
        tooth_torsion=bool(tooth_torsion),
        hertz_compliance=float(header[_H_INVKH]), roll_pinion=grid_p, roll_gear=grid_g,
        components_pinion=comp_p, components_gear=comp_g, pair_index_min=n_lo,
        pair_index_max=n_hi, nominal_jump_phases=jumps,
        interpolation_error_bound=_interpolation_error_bound(
            combined(comp_p), combined(comp_g), float(header[_H_INVKH])),
        _data=data)


def _interpolation_error_bound(tab_p, tab_g, inv_kh, theta_max=0.1):
    """A-priori bound on the relative interpolation error of k from the grid [-].

    The error of 4-point Lagrange interpolation on a uniform grid is
    |f^(4)| h^4 |(u+1) u (u-1) (u-2)| / 24 <= |f^(4)| h^4 / 24 on every interval (including
    the off-centre end intervals), and h^4 f^(4) is estimated by the fourth differences of
    the tabulated rows. The rows are weighted as in the kernel for |theta| <= theta_max
    (sigma <= 2 sin^2(theta_max / 2)); the compliance errors of both teeth are added and
    divided by the smallest pair compliance, which bounds the relative error of every
    k_pair and hence of their sum k.
    """
    sigma = 2.0 * math.sin(0.5 * theta_max) ** 2
    weights = np.array([1.0, sigma, sigma * sigma, 1.0])

    def member_error(tab):
        d4 = np.abs(np.diff(tab, n=4, axis=1)).max(axis=1)
        return float(np.dot(weights, d4)) / 24.0

    smallest = (inv_kh + float(np.min(tab_p[0] + (1.0 - sigma) ** 2 * tab_p[3]))
                + float(np.min(tab_g[0] + (1.0 - sigma) ** 2 * tab_g[3])))
    return (member_error(tab_p) + member_error(tab_g)) / smallest


# Closing note (issue 23): over 600 lines, one job: the table's packed format is read by the
# kernels above and written by the build here (header offsets, grids, pair range), so format,
# kernels and build stay together; the physics they tabulate is physics/mesh_stiffness.py.
