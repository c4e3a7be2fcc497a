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

The tables are built, and cached in memory and on disk, by
:mod:`exudyn_gearbox.physics.mesh_table_build`. Units: lengths [m], angles [rad], compliances [m/N], stiffness [N/m].
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from exudyn_gearbox._compiled import njit
import numpy as np

from exudyn_gearbox.layout import PackedLayout
from exudyn_gearbox.parameters.core import GearParams
from exudyn_gearbox.physics.gear_geometry import GearPairGeometry, operating_geometry

__all__ = [
    "MASK_FLAG_FIRST_QUARTER",
    "MASK_FLAG_LAST_QUARTER",
    "TABLE_HEADER",
    "MeshStiffnessTable",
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
MAX_PAIR_BITS = 28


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
HEADER_SIZE = TABLE_HEADER.size
TABLE_MAGIC = 6336.0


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
        mask &= (1 << MAX_PAIR_BITS) - 1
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
    # interpolation and contact geometry); mesh_stiffness_direct is the reference. They pass a
    # writable copy of the (read-only, cached) data: numba compiles every kernel once more for
    # a read-only array type, and the force terms read writable ones (about 2 s of a first run).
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
        return _stiffness_many(p, da, th, self.kernel_data()).reshape(shape)

    def contact_pairs(self, phase, delta_a=0.0) -> np.ndarray:
        """Number of tooth pairs in contact at (phase, Delta a) [-], vectorised.

        Returns
        -------
        numpy.ndarray of int
            The pair bits of :func:`contact_mask_kernel` counted; -1 where
            |Delta a| > ``delta_a_max``.
        """
        (p, da), shape = _flat_broadcast(phase, delta_a)
        return _pairs_many(p, da, self.kernel_data()).reshape(shape)

    def pairs(self, phase: float, delta_a: float = 0.0, theta: float = 0.0):
        """The tooth pairs in contact at one point and their stiffnesses.

        Returns
        -------
        (numpy.ndarray of int, numpy.ndarray)
            Pair indices n (pair n at phase p rolls at rho_1,min(0) + (p + n) 2 pi / z1) and
            k_pair [N/m]; their sum is :meth:`stiffness`. Empty beyond ``delta_a_max``.
        """
        return _pairs_at(float(phase), float(delta_a), float(theta), self.kernel_data())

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
        return self._nominal or _nominal_summary(self.kernel_data())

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
