"""Golden arrays: the code against its own reviewed past output (see cases.py).

Tolerance, relative to each array's largest magnitude, from measured cross-machine
differences. Identical code reproduces the arrays to the last bit on the machine that stored
them, but not on another: numba compiles for the host CPU (fused multiply-adds, vectorised
reductions), and numpy and libm builds round some functions differently in the last bit.
Measured on 2026-12-23, the same code on the previous development machine (the stored arrays)
and on this one: at most 3.5e-14 (the separating case 1.6e-14); numba's code for a generic
x86-64 target (``NUMBA_CPU_NAME=generic``) gave the same figures. A run's own sensitivity to
round-off is of that order: a change of e_o by 1 to 3 ulps moves the channels by 3e-14 to
1.2e-13 over 0.03 s, with and without tooth separation. :data:`RTOL` = 1e-10 is about 1000
times that.

Any change of the physics or the integrator moves the arrays by far more (a one-term change of
the mesh force: 1e-3 and more).

No float is compared bit for bit with a stored file. The bit-for-bit checks run within one
process: the same case twice (here), the derived physics with and without the disk cache
(tests/unit/test_derived_cache.py), size-zero faults against the healthy model
(test_bearing_defects.py, test_tooth_crack.py).
"""

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
from cases import CASES, run_case  # noqa: E402

DATA = Path(__file__).resolve().parent / "data"
RTOL = 1e-10


@pytest.mark.parametrize("case", CASES)
def test_matches_stored_arrays(case):
    path = DATA / f"{case}.npz"
    assert path.exists(), f"missing {path}; run tests/regression/regenerate.py --write"
    new = run_case(case)
    with np.load(path) as old:
        assert set(old.files) == set(new)
        for key in old.files:
            ref = old[key]
            scale = max(np.max(np.abs(ref)), 1e-300)
            diff = np.max(np.abs(new[key] - ref)) / scale
            assert diff <= RTOL, f"{case}/{key}: relative difference {diff:.3g} > {RTOL:.0e}"


@pytest.mark.parametrize("case", [c for c in CASES if c.startswith("rk4")])
def test_two_runs_in_one_process_are_equal_to_the_bit(case):
    """The compiled loop is deterministic: the same case twice gives the same bits."""
    first, second = run_case(case), run_case(case)
    for key in first:
        assert np.array_equal(first[key], second[key]), f"{case}/{key} differs between two runs"

