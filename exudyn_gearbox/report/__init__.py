"""The validation report: run the cases, write ``index.html``, PNG figures and ``metrics.json``.

:func:`build_report` is what ``exudyn-gearbox report`` and ``validation/report.py`` call. The
cases are modules of :mod:`exudyn_gearbox.report.cases` (protocol:
:mod:`exudyn_gearbox.report.protocol`); their independent simulations run once each on a
process pool (:mod:`exudyn_gearbox.report.runner`), reduced inside the workers. The report is
built in a temporary folder beside ``out_dir`` and renamed into place, so ``out_dir`` holds
either a complete report or nothing new; the folder gets the mode the user's umask gives.

A report folder holds :data:`REPORT_MARKER`, the list of everything the build wrote. With
``force`` an existing, non-empty ``out_dir`` is replaced whole only if it is such a folder and
holds nothing else: a folder without the marker (a user's folder, or a report of a version
before the marker, which its owner removes by hand) or with files the report did not write is
refused before any work, and so is the current folder or a folder that holds it (a folder a
process works in cannot be replaced).
"""

from __future__ import annotations

import json
import math
import os
import platform
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np

from exudyn_gearbox.errors import GearboxError
from exudyn_gearbox.report.context import ReportContext, ReportSettings, is_paper_case, set_label

__all__ = ["REPORT_MARKER", "ReportSettings", "build_report", "check_report_folder"]

REPORT_MARKER = ".exudyn-gearbox-report"
"""File in every report folder: JSON ``{"written_by", "entries"}``, the folder's files and
subfolders (paths relative to it) that the build wrote; ``--force`` replaces only such a folder."""


def _json_clean(obj):
    """Make ``obj`` JSON-serialisable with ``allow_nan=False``: numpy to Python, NaN/inf to None."""
    if isinstance(obj, dict):
        return {str(k): _json_clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_json_clean(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _json_clean(obj.tolist())
    if isinstance(obj, (np.bool_, bool)):
        return bool(obj)
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (np.floating, float)):
        v = float(obj)
        return v if math.isfinite(v) else None
    if isinstance(obj, complex):
        return [_json_clean(obj.real), _json_clean(obj.imag)]
    if obj is None or isinstance(obj, (int, str)):
        return obj
    return str(obj)


def check_report_folder(out_dir, force: bool, option: str = "report folder") -> Path:
    """Refuse, before any work, a report folder the build cannot write or must not replace;
    returns it as a :class:`Path`.

    Refused (one :class:`GearboxError` line naming ``option``): what
    :func:`exudyn_gearbox.files.check_output_folder` refuses, the current folder or one that
    holds it, and with ``force`` a non-empty folder that is not a report folder
    (:data:`REPORT_MARKER`) or holds entries the report did not write.
    """
    from exudyn_gearbox.files import check_output_folder

    out_dir = check_output_folder(out_dir, force, option)
    here = Path.cwd().resolve()
    target = out_dir.resolve()
    if target == here or target in here.parents:
        raise GearboxError(f"{option} {str(out_dir)!r} is the current folder or holds it: a report replaces its "
                           "folder whole, which cannot be done to the folder this command runs in; give a new "
                           "folder, e.g. --out report")
    if out_dir.is_dir() and any(out_dir.iterdir()):  # only with force (check_output_folder)
        foreign = _entries_not_written(out_dir)
        if foreign is None:
            raise GearboxError(f"{option} {str(out_dir)!r} is not a report folder (it has no {REPORT_MARKER} file, "
                               "which every report writes): --force replaces only a report's folder; choose "
                               "another folder or empty this one yourself")
        if foreign:
            listed = ", ".join(foreign[:5]) + (", ..." if len(foreign) > 5 else "")
            count = f"{len(foreign)} entr{'y' if len(foreign) == 1 else 'ies'}"
            raise GearboxError(f"{option} {str(out_dir)!r} holds {count} the report did not write ({listed}): "
                               "--force would delete them; move them out or choose another folder")
    return out_dir


def _folder_entries(folder: Path) -> set[str]:
    """Files and subfolders below ``folder``, as paths relative to it (symbolic links not followed)."""
    return {p.relative_to(folder).as_posix() for p in folder.rglob("*")}


def _entries_not_written(out_dir: Path) -> list[str] | None:
    """Entries of ``out_dir`` that its :data:`REPORT_MARKER` does not list; None without a
    readable marker (not a report folder)."""
    try:
        written = json.loads((out_dir / REPORT_MARKER).read_text(encoding="utf-8"))["entries"]
    except (OSError, ValueError, KeyError, TypeError):
        return None
    if not isinstance(written, list):
        return None
    return sorted(_folder_entries(out_dir) - set(written) - {REPORT_MARKER})


def _write_marker(folder: Path) -> None:
    """Write :data:`REPORT_MARKER` into the finished report ``folder``, listing what it holds."""
    entries = sorted(_folder_entries(folder))
    (folder / REPORT_MARKER).write_text(json.dumps({"written_by": "exudyn-gearbox report", "entries": entries},
                                                   indent=1), encoding="utf-8")


def build_report(
    params_spec="default",
    out_dir: Path | str = "report",
    jobs: int | None = None,
    quick: bool = False,
    progress=None,
    force: bool = False,
) -> dict:
    """Run every validation case and write the report folder.

    Parameters
    ----------
    params_spec : str, Path or RunSetup
        Parameter set (name or TOML path, or its run setup) the cases run with. The paper's cases (Fig. 6, 8, 10,
        11, Tables 3, 4, printed set) run only when it is marked ``paper_case`` (the shipped
        ``default`` and ``printed`` sets); the generic cases run on any set.
    out_dir : path
        Report folder; it receives ``index.html``, the PNG figures, ``metrics.json`` and a
        copy of the packaged docs (rendered to HTML).
    jobs : int, optional
        Worker processes (default ``os.cpu_count()``); 1 runs everything in this process.
    quick : bool
        Short runs (0.2 s, three convergence levels, 0.05 s cross-model check) for tests.
    progress : callable, optional
        ``progress(fraction)`` with fraction in [0, 1].
    force : bool
        Replace ``out_dir`` if it exists and is not empty.

    Returns
    -------
    dict
        The content of ``metrics.json`` (``verdicts`` lists ``{"case", "id", "verdict",
        "summary", "time_s"}``).
    """
    from exudyn_gearbox.parameters import RunSetup, load_run, overridden_paths
    from exudyn_gearbox.report import html as html_writer
    from exudyn_gearbox.report.cases import CASES
    from exudyn_gearbox.report.runner import run_cases
    from exudyn_gearbox.signal import default_transient

    out_dir = check_report_folder(out_dir, force)
    if jobs is not None and jobs < 1:
        raise GearboxError(f"jobs = {jobs!r}: must be an integer >= 1")
    n_workers = jobs or os.cpu_count() or 1
    start = time.perf_counter()
    setup = params_spec if isinstance(params_spec, RunSetup) else load_run(params_spec)
    params = setup.params
    st = ReportSettings.quick_settings() if quick else ReportSettings.full()
    tmp = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.", suffix=".tmp", dir=out_dir.parent))
    try:
        ctx = ReportContext(setup, st, tmp, is_paper_case(setup), set_label(setup))
        case_list, outputs = run_cases(ctx, CASES, n_workers, progress, 0.9)
        if progress:
            progress(0.97)
        by_id = {c.id: c.metrics for c in case_list}
        verdicts = [{"case": c.title, "id": c.id, "verdict": c.verdict, "summary": c.summary, "time_s": c.time_s}
                    for c in case_list if c.verdict is not None]
        build_time = time.perf_counter() - start
        sim_time = sum(c.time_s.get("simulations", 0.0) for c in case_list)
        wall = {"/".join(str(k) for k in key): v.get("wall_time_s") for key, v in outputs.items()
                if isinstance(v, dict)}
        fig8, tables = by_id["fig8"], by_id["tables"]
        metrics = {
            "parameter_set": params.name,
            "parameter_set_label": ctx.label,
            "overridden": list(overridden_paths(setup)),
            "paper_case": ctx.paper_case,
            "quick": quick,
            "settings": {
                "t_end_s": st.t_end,
                "dt_s": st.dt,
                "speeds_hz": list(ctx.speeds),
                "convergence_t_end_s": st.conv_t_end,
                "convergence_dts_s": list(st.conv_dts),
                "convergence_reference_dt_s": st.conv_dts[-1] / st.conv_ref_factor,
                "cross_model_t_end_s": st.cross_t_end,
                "printed_radau_t_end_s": st.printed_t_end,
                "jobs": n_workers,
            },
            "table3": tables.get("table3"),
            "table4": tables.get("table4"),
            "fig6": by_id["fig6"],
            "sidebands": fig8.get("sidebands"),
            "spectra": {k: v for k, v in fig8.items() if k != "sidebands"},
            "tables": {k: v for k, v in tables.items() if k not in ("table3", "table4")},
            **{cid: by_id[cid] for cid in ("fig11", "convergence", "cross_model", "mesh_stiffness",
                                           "flexible_shafts", "printed", "gear_errors", "localized_faults",
                                           "deviations")},
            "job_errors": {"/".join(str(k) for k in key): v["error"] for key, v in outputs.items()
                           if isinstance(v, dict) and "error" in v},
            "verdicts": verdicts,
            "timing": {"simulations_s": sim_time, "build_s": build_time, "job_wall_times_s": wall,
                       "cases_s": {c.id: c.time_s for c in case_list}},
            "versions": _versions(),
        }
        metrics.update({c.id: c.metrics for c in case_list if c.id not in metrics and c.id not in ("fig8", "tables")})
        metrics = _json_clean(metrics)
        (tmp / "metrics.json").write_text(json.dumps(metrics, indent=2, allow_nan=False), encoding="utf-8")
        intro = [
            "Validation report of exudyn_gearbox: the gear-pair / ball-bearing model of 'Dynamic Model Used for "
            "Describing the Coupled Vibration of Gear Pair and Bearing in the Gearbox' (docs/model.md). "
            "Each case states what the paper (or the project) claims, what this implementation finds, and a verdict "
            "(reproduced, partly, not reproduced) with the criterion and the numbers.",
            f"Parameter set: {ctx.label}. "
            + ("It is the paper's case: the paper's cases compare with its printed values." if ctx.paper_case else
               "It is not the paper's case: the cases that compare with the paper's printed values are not run "
               "(each says so); the generic cases run on this set."),
            (
                "QUICK BUILD: short runs for tests; the numbers are not the paper's settings."
                if quick
                else f"Settings: {st.t_end:g} s at dt = {st.dt:g} s, fixed-step RK4, zero initial state, "
                "signal a_r1 (bearing-1 resonator acceleration), speeds "
                f"{', '.join(f'{s:g}' for s in ctx.speeds)} Hz, coupled and decoupled (Sawalhi-type) model."
            ),
            f"Start-up transient discarded before RMS, spectra and orbits: {default_transient(st.t_end):g} s "
            "(exudyn_gearbox.signal.default_transient). All numbers are also in metrics.json.",
        ]
        meta_rows = [
            ("parameter set", ctx.label),
            ("paper's case", "yes" if ctx.paper_case else "no"),
            ("mode", "quick" if quick else "full"),
            ("simulated", f"{st.t_end:g} s at dt = {st.dt:g} s; speeds {', '.join(f'{s:g}' for s in ctx.speeds)} Hz"),
            ("worker processes", str(n_workers)),
            ("build time", f"{build_time:.1f} s"),
            ("versions", ", ".join(f"{k} {v}" for k, v in metrics["versions"].items() if v)),
            ("machine", f"{platform.machine()}, {os.cpu_count()} CPUs, {platform.system()}"),
            ("metrics", "metrics.json"),
        ]
        html_writer.write_index(tmp / "index.html", "exudyn_gearbox validation report", intro, case_list, meta_rows)
        _write_marker(tmp)
        _replace_dir(tmp, out_dir)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    if progress:
        progress(1.0)
    return metrics


def _replace_dir(tmp: Path, out_dir: Path) -> None:
    """Move the finished ``tmp`` folder to ``out_dir``, replacing an existing one whole; it gets
    the mode of a new folder under the user's umask (``mkdtemp`` made it 0700)."""
    from exudyn_gearbox.files import default_folder_mode

    os.chmod(tmp, default_folder_mode())
    if out_dir.exists():
        trash = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.", suffix=".old", dir=out_dir.parent))
        trash.rmdir()
        os.replace(out_dir, trash)
        try:
            os.replace(tmp, out_dir)
        except BaseException:
            os.replace(trash, out_dir)
            raise
        shutil.rmtree(trash, ignore_errors=True)
    else:
        os.replace(tmp, out_dir)


def _versions() -> dict:
    from exudyn_gearbox.results import package_versions

    return package_versions()
