"""Sweeps and labelled datasets: a spec of axes over dotted parameter paths, run on Dask.

* :mod:`~exudyn_gearbox.sweep.spec`: the TOML sweep specification and its cases, validated;
* :mod:`~exudyn_gearbox.sweep.axes`: the spec's ``[axes]``: values, case count, combinations;
* :mod:`~exudyn_gearbox.sweep.features`: the feature registry and the ``line:`` grammar;
* :mod:`~exudyn_gearbox.sweep.engine`: the run on dask.distributed (local or a cluster);
* :mod:`~exudyn_gearbox.sweep.dataset`: the output folder (Zarr, CSV, manifest) and
  :class:`SweepResult`;
* :mod:`~exudyn_gearbox.sweep.command`: the ``exudyn-gearbox sweep`` command.

See ``docs/sweeps.md``.
"""

from exudyn_gearbox.sweep.dataset import SweepResult
from exudyn_gearbox.sweep.features import FEATURES, compute_features, register_feature
from exudyn_gearbox.sweep.spec import SweepSpec, load_spec, spec_from_dict


def run_sweep(*args, **kwargs):
    """:func:`exudyn_gearbox.sweep.engine.run_sweep` (imports dask.distributed when called)."""
    from exudyn_gearbox.sweep.engine import run_sweep as run

    return run(*args, **kwargs)


__all__ = ["FEATURES", "SweepResult", "SweepSpec", "compute_features", "load_spec", "register_feature",
           "run_sweep", "spec_from_dict"]
