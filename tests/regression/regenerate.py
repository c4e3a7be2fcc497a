"""Regenerate the stored regression arrays; prints the differences against the stored ones.

Review the printed differences; only then write with ``--write`` and commit the new files
with a message saying why the numbers changed.

    python tests/regression/regenerate.py          # show differences only
    python tests/regression/regenerate.py --write  # and overwrite data/*.npz
    python tests/regression/regenerate.py --write --case rk4_separation_30hz  # one case only

On another CPU (or another numba, numpy or libm build) the printed differences are not zero:
numba compiles for the host CPU and libm may round transcendental functions differently, so
expect relative differences up to about 1e-13 (measured between two machines, and with
``NUMBA_CPU_NAME=generic``: test_regression.py), far below the test's tolerance, 1e-10. Such
differences are no reason to regenerate. Regenerate only after an intended change of the
physics or the integrator, on any machine, and review the differences it prints first.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from cases import CASES, run_case  # noqa: E402

DATA = Path(__file__).resolve().parent / "data"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--write", action="store_true")
    parser.add_argument("--case", action="append", choices=CASES,
                        help="only this case (repeatable); default: all")
    args = parser.parse_args()
    DATA.mkdir(exist_ok=True)
    for case in args.case or CASES:
        new = run_case(case)
        path = DATA / f"{case}.npz"
        if path.exists():
            with np.load(path) as old:
                for key, value in new.items():
                    if key not in old.files:
                        print(f"{case}: {key}: new array")
                        continue
                    ref = old[key]
                    if ref.shape != value.shape:
                        print(f"{case}: {key}: shape {ref.shape} -> {value.shape}")
                        continue
                    scale = max(np.max(np.abs(ref)), 1e-300)
                    print(f"{case}: {key}: max |diff| / max |ref| = {np.max(np.abs(value - ref)) / scale:.3g}")
        else:
            print(f"{case}: no stored arrays yet")
        if args.write:
            tmp = path.with_suffix(".tmp.npz")
            np.savez_compressed(tmp, **new)
            os.replace(tmp, path)
            print(f"{case}: written {path}")


if __name__ == "__main__":
    main()
