"""Cases still written in the legacy dict form, wrapped by :class:`~exudyn_gearbox.report.protocol.
LegacyCase`: flexible shafts (:mod:`exudyn_gearbox.report.shafts_case`, fixed shipped sets) and
gear errors (:mod:`exudyn_gearbox.report.gear_errors`, on the report's set). Migrating one means
writing its module with ``run`` / ``evaluate`` / ``render`` and replacing its entry here
(``docs/validation.md``)."""

from __future__ import annotations

from exudyn_gearbox.report.protocol import LegacyCase, Task


def _gear_error_tasks(ctx):
    from exudyn_gearbox.report import gear_errors

    t_end = ctx.settings.gear_errors_t_end
    return [Task(("gear_errors",), gear_errors.run_gear_errors, (ctx.params, t_end, ctx.settings.dt),
                 5 * (t_end * 1.5 + 0.5))]


def _shafts_time_tasks(ctx):
    from exudyn_gearbox.report.shafts_time import run_rigid_vs_beam

    t_end = ctx.settings.t_end
    # eight runs, four of them with beam shafts (about 2 x the rigid cost), and four static solutions
    return [Task(("shafts_time",), run_rigid_vs_beam, (t_end, ctx.settings.dt), 8 * (t_end * 3.0 + 0.5) + 12.0)]


def _flexible_shafts(time_runs, out_dir):
    from exudyn_gearbox.report.shafts_case import case_flexible_shafts

    return case_flexible_shafts(out_dir, time_runs)


def _gear_errors(res, out_dir):
    from exudyn_gearbox.report.gear_errors import case_gear_errors

    return case_gear_errors(res, out_dir)


FLEXIBLE_SHAFTS = LegacyCase("flexible_shafts",
                             "Flexible shafts: rigid against beam shafts, consistent mesh geometry, ROSS",
                             _flexible_shafts, tasks=_shafts_time_tasks,
                             args=lambda ctx, outputs: (outputs[("shafts_time",)],))
GEAR_ERRORS = LegacyCase("gear_errors", "Gear errors and tooth separation (issue 12)", _gear_errors,
                         tasks=_gear_error_tasks, args=lambda ctx, outputs: (outputs[("gear_errors",)],),
                         generic=True)
