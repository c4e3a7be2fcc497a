"""The report's cases, one module each (protocol: :mod:`exudyn_gearbox.report.protocol`).

:data:`CASES` is the order of the report. Paper cases (``PAPER = True``) run only on a set
marked ``paper_case``; the others run on any set.
"""

from __future__ import annotations

from exudyn_gearbox.report.cases import (convergence, cross_model, deviations, fig6, flexible_shafts, gear_errors,
                                         localized_faults, mesh_stiffness, orbits, planetary, printed, runup, spectra,
                                         tables, two_stage)

CASES = (fig6, spectra, tables, orbits, convergence, cross_model, mesh_stiffness, printed, flexible_shafts,
         two_stage, runup, planetary, gear_errors, localized_faults, deviations)
