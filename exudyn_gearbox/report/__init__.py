"""The validation report: run the cases, write ``index.html``, PNG figures and ``metrics.json``.

:func:`build_report` is what ``exudyn-gearbox report`` and ``validation/report.py`` call. The
independent simulations (four speeds, coupled and decoupled, the convergence levels, the
cross-model check, the printed set's stiff run) are farmed out to a
:class:`~concurrent.futures.ProcessPoolExecutor`; every job is a pure function of its inputs
(:mod:`exudyn_gearbox.report.cases`) that reduces its run inside the worker. The report is
built in a temporary folder beside ``out_dir`` and renamed into place, so ``out_dir`` holds
either a complete report or nothing new.
"""

from __future__ import annotations

import json
import math
import multiprocessing
import os
import platform
import shutil
import tempfile
import time
import traceback
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from exudyn_gearbox.errors import GearboxError
from exudyn_gearbox.report import cases, gear_errors
from exudyn_gearbox.report import html as html_writer
from exudyn_gearbox.report.shafts_case import case_flexible_shafts
from exudyn_gearbox.report.shafts_time import run_rigid_vs_beam
from exudyn_gearbox.report import faults_case

REPO_ROOT = Path(__file__).resolve().parents[2]
SPEEDS_HZ = (30.0, 40.0, 50.0, 60.0)


@dataclass(frozen=True)
class ReportSettings:
    """Run lengths of one report build (``full()`` for the paper's settings, ``quick()`` for tests)."""

    t_end: float
    dt: float
    speeds: tuple[float, ...]
    conv_t_end: float
    conv_dts: tuple[float, ...]
    conv_ref_factor: int
    cross_t_end: float
    printed_t_end: float
    gear_errors_t_end: float = 1.0
    quick: bool = False
    conv_methods: tuple[str, ...] = ("rk4", "rk4-aligned")
    conv_couplings: tuple[str, ...] = ("none", "full")
    extra: dict = field(default_factory=dict)

    @classmethod
    def full(cls) -> ReportSettings:
        return cls(
            t_end=2.0,
            dt=1e-5,
            speeds=SPEEDS_HZ,
            conv_t_end=0.05,
            conv_dts=(2e-5, 1e-5, 5e-6, 2.5e-6, 1.25e-6),
            conv_ref_factor=8,
            cross_t_end=0.2,
            printed_t_end=0.02,
        )

    @classmethod
    def quick_settings(cls) -> ReportSettings:
        return cls(
            t_end=0.2,
            dt=1e-5,
            speeds=SPEEDS_HZ,
            conv_t_end=0.01,
            conv_dts=(2e-5, 1e-5, 5e-6),
            conv_ref_factor=8,
            cross_t_end=0.05,
            printed_t_end=0.002,
            gear_errors_t_end=0.2,
            quick=True,
        )


def _load_paper_values():
    """The paper's printed numbers (:mod:`exudyn_gearbox.report.paper_values`)."""
    from exudyn_gearbox.report import paper_values

    return paper_values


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


def _check_out_dir(out_dir: Path, force: bool) -> None:
    """Refuse a report folder that cannot be written (:func:`exudyn_gearbox.files.check_output_folder`)."""
    from exudyn_gearbox.files import check_output_folder

    check_output_folder(out_dir, force, "report folder")


def _jobs_list(params, printed, default, st: ReportSettings) -> list[tuple[str, float, object, tuple]]:
    """All independent jobs as (key, estimated cost [s], function, args), costliest first."""
    jobs = []
    for speed in st.speeds:
        for coupling in ("full", "none"):
            jobs.append(
                (
                    f"speed:{speed:g}:{coupling}",
                    st.t_end * (3.0 if coupling == "full" else 1.5) + 0.5,
                    cases.run_speed,
                    (params, speed, coupling, st.t_end, st.dt),
                )
            )
        jobs.append(
            (
                f"aligned:{speed:g}",
                st.t_end * 4.0 + 0.5,
                cases.run_speed,
                (params, speed, "full", st.t_end, st.dt, "rk4-aligned"),
            )
        )
    finest = st.conv_dts[-1]
    ref_dt = finest / st.conv_ref_factor
    sample_dt = st.conv_dts[0]
    conv_params = params
    for coupling in st.conv_couplings:
        jobs.append(
            (
                f"conv:{coupling}:ref",
                st.conv_t_end / ref_dt * 8e-6 + 0.3,
                cases.run_convergence,
                (conv_params, coupling, "rk4-aligned", ref_dt, st.conv_t_end, sample_dt),
            )
        )
        for method in st.conv_methods:
            for dt in st.conv_dts:
                jobs.append(
                    (
                        f"conv:{coupling}:{method}:{dt:g}",
                        st.conv_t_end / dt * 8e-6 + 0.3,
                        cases.run_convergence,
                        (conv_params, coupling, method, dt, st.conv_t_end, sample_dt),
                    )
                )
    jobs.append(("cross_model", 8.0 + st.cross_t_end * 60.0, cases.run_cross_model, (params, st.cross_t_end, st.dt)))
    jobs.append(
        ("printed", 2.0 + st.printed_t_end * 700.0, cases.run_printed, (printed, default, st.printed_t_end, st.dt))
    )
    jobs.append(("gear_errors", 5 * (st.gear_errors_t_end * 1.5 + 0.5), gear_errors.run_gear_errors,
                 (params, st.gear_errors_t_end, st.dt)))
    # eight runs, four of them with beam shafts (about 2 x the rigid cost), and four static solutions
    jobs.append(("shafts_time", 8 * (st.t_end * 3.0 + 0.5) + 12.0, run_rigid_vs_beam, (st.t_end, st.dt)))
    jobs.append(("localized_faults", 6 * (faults_case.t_end_for(st) * 1.5 + 0.5), faults_case.run_localized_faults,
                 (params, faults_case.t_end_for(st), st.dt)))
    jobs.sort(key=lambda j: -j[1])
    return jobs


def _guarded(fn, *args):
    """Run a worker; an exception becomes ``{"error": ...}`` so one failed run does not stop the report."""
    try:
        return fn(*args)
    except Exception as exc:
        return {"error": f"{type(exc).__name__}: {exc}", "traceback": traceback.format_exc(limit=6)}


def _not_available(case_id: str, title: str, reason: str) -> dict:
    return {
        "id": case_id,
        "title": title,
        "claim": "",
        "verdict": "not available",
        "summary": reason,
        "findings": [],
        "tables": [],
        "figures": [],
        "metrics": {"available": False, "error": reason},
    }


def _case(case_id: str, title: str, results: dict, needs, fn, *args) -> dict:
    """Build one case; failed inputs or an exception give a "not available" case with the reason."""
    failed = [
        f"{k}: {results[k]['error']}" for k in needs if isinstance(results.get(k), dict) and "error" in results[k]
    ]
    if failed:
        return _not_available(case_id, title, "a run this case needs failed: " + "; ".join(failed))
    try:
        return fn(*args)
    except Exception as exc:
        return _not_available(case_id, title, f"case failed: {type(exc).__name__}: {exc}")


def _safe_modes(params) -> list:
    try:
        return cases.natural_frequencies(params)
    except Exception:
        return []


def _run_jobs(jobs, n_workers: int, progress, share: float) -> dict:
    """Run the jobs, in a process pool when n_workers > 1; progress goes from 0 to ``share``."""
    total = sum(j[1] for j in jobs)
    done = 0.0
    results = {}
    if n_workers <= 1:
        for key, cost, fn, args in jobs:
            results[key] = _guarded(fn, *args)
            done += cost
            if progress:
                progress(share * done / total)
        return results
    ctx = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=n_workers, mp_context=ctx) as pool:
        futures = {pool.submit(_guarded, fn, *args): (key, cost) for key, cost, fn, args in jobs}
        pending = set(futures)
        try:
            while pending:
                finished, pending = wait(pending, return_when=FIRST_COMPLETED)
                for fut in finished:
                    key, cost = futures[fut]
                    results[key] = fut.result()
                    done += cost
                    if progress:
                        progress(share * done / total)
        except BaseException:
            for fut in pending:
                fut.cancel()
            raise
    return results


def _copy_docs(tmp: Path) -> tuple[list, str | None]:
    """Copy ``docs/*.md`` into the report, render each to HTML; headings of model.md."""
    docs = REPO_ROOT / "docs"
    if not (docs / "model.md").is_file():
        return [], None
    target = tmp / "docs"
    target.mkdir()
    headings = []
    for md in sorted(docs.glob("*.md")):
        shutil.copy2(md, target / md.name)
        h = html_writer.write_markdown_page(target / md.name, target / (md.stem + ".html"), back_link="../index.html")
        if md.name == "model.md":
            headings = h
    return headings, "docs/model.html"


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
    params_spec : str, Path or GearboxParameters
        Parameter set (name or TOML path) the cases run with; the printed-set case always
        compares the shipped ``printed`` set with this one.
    out_dir : path
        Report folder; it receives ``index.html``, the PNG figures, ``metrics.json`` and a
        copy of ``docs/*.md`` (rendered to HTML).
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
        The content of ``metrics.json`` (``verdicts`` lists ``{"case", "verdict", "summary"}``).
    """
    from exudyn_gearbox.parameters import GearboxParameters, load_parameters

    out_dir = Path(out_dir)
    _check_out_dir(out_dir, force)
    if jobs is not None and jobs < 1:
        raise GearboxError(f"jobs = {jobs!r}: must be an integer >= 1")
    n_workers = jobs or os.cpu_count() or 1
    start = time.perf_counter()
    params = params_spec if isinstance(params_spec, GearboxParameters) else load_parameters(params_spec)
    printed = load_parameters("printed")
    st = ReportSettings.quick_settings() if quick else ReportSettings.full()
    paper = _load_paper_values()

    job_list = _jobs_list(params, printed, params, st)
    results = _run_jobs(job_list, n_workers, progress, 0.9)
    sim_time = time.perf_counter() - start

    tmp = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.", suffix=".tmp", dir=out_dir.parent))
    try:
        runs = {(float(k.split(":")[1]), k.split(":")[2]): v for k, v in results.items() if k.startswith("speed:")}
        speed_keys = [k for k in results if k.startswith("speed:")]
        aligned = {
            float(k.split(":")[1]): v for k, v in results.items() if k.startswith("aligned:") and "error" not in v
        }
        conv_keys = [k for k in results if k.startswith("conv:")]
        conv = [dict(results[k], reference=k.endswith(":ref")) for k in conv_keys]
        base = min(st.speeds)
        b30 = [f"speed:{base:g}:full", f"speed:{base:g}:none"]
        pv = (
            (lambda name, default=None: getattr(paper, name, default))
            if paper
            else (lambda name, default=None: default)
        )
        titles = {
            "fig6": "Fig. 6: internal excitation over one revolution",
            "fig8": "Fig. 8 / 10: spectrum, sidebands, order axis",
            "tables": "Tables 3 and 4: RMS and line amplitudes over speed",
            "fig11": "Fig. 11: orbit of the bearing-1 outer ring",
            "convergence": "Convergence of the time integration",
            "cross_model": "Cross-model check: Exudyn against numpy",
            "mesh_stiffness": "Mesh stiffness against ISO 6336-1 and a published potential-energy result",
            "printed": "Printed against default parameters",
            "flexible_shafts": "Flexible shafts: rigid against beam shafts, consistent mesh geometry, ROSS",
            "gear_errors": "Gear errors and tooth separation (issue 12)",
            "localized_faults": faults_case.TITLE,
        }
        specs = [
            ("fig6", b30, cases.case_fig6, runs.get((base, "full")), runs.get((base, "none")), tmp, pv("FIG6", {})),
            (
                "fig8",
                speed_keys,
                cases.case_spectra,
                runs,
                tmp,
                pv("FIG8", {}),
                pv("FIG10", {}),
                aligned,
                _safe_modes(params),
            ),
            (
                "tables",
                speed_keys,
                cases.case_tables,
                runs,
                tmp,
                pv("TABLE3", {}),
                pv("TABLE4", {}),
                pv("CLAIMED_TRENDS", {}),
            ),
            ("fig11", speed_keys, cases.case_orbits, runs, tmp, pv("FIG11", {})),
            ("convergence", conv_keys, cases.case_convergence, conv, tmp),
            ("cross_model", ["cross_model"], cases.case_cross_model, results["cross_model"], tmp),
            ("mesh_stiffness", [], cases.case_mesh_stiffness, params, tmp),
            ("printed", ["printed"], cases.case_printed, results["printed"], tmp, pv("NUMERICS", {})),
            ("flexible_shafts", ["shafts_time"], case_flexible_shafts, tmp, results["shafts_time"]),
            ("gear_errors", ["gear_errors"], gear_errors.case_gear_errors, results["gear_errors"], tmp),
            ("localized_faults", ["localized_faults"], faults_case.case_localized_faults,
             results["localized_faults"], tmp),
        ]
        case_list = [_case(cid, titles[cid], results, needs, fn, *args) for cid, needs, fn, *args in specs]
        headings, model_page = _copy_docs(tmp)
        case_list.append(cases.case_deviations(headings, model_page))
        if progress:
            progress(0.97)
        by_id = {c["id"]: c["metrics"] for c in case_list}
        verdicts = [
            {"case": c["title"], "id": c["id"], "verdict": c["verdict"], "summary": c["summary"]}
            for c in case_list
            if c["verdict"] is not None
        ]
        build_time = time.perf_counter() - start
        wall = {k: v.get("wall_time_s") for k, v in results.items() if isinstance(v, dict)}
        metrics = {
            "parameter_set": params.name,
            "quick": quick,
            "settings": {
                "t_end_s": st.t_end,
                "dt_s": st.dt,
                "speeds_hz": list(st.speeds),
                "convergence_t_end_s": st.conv_t_end,
                "convergence_dts_s": list(st.conv_dts),
                "convergence_reference_dt_s": st.conv_dts[-1] / st.conv_ref_factor,
                "cross_model_t_end_s": st.cross_t_end,
                "printed_radau_t_end_s": st.printed_t_end,
                "jobs": n_workers,
            },
            "table3": by_id["tables"].get("table3"),
            "table4": by_id["tables"].get("table4"),
            "fig6": by_id["fig6"],
            "sidebands": by_id["fig8"].get("sidebands"),
            "spectra": {k: v for k, v in by_id["fig8"].items() if k != "sidebands"},
            "tables": {k: v for k, v in by_id["tables"].items() if k not in ("table3", "table4")},
            "fig11": by_id["fig11"],
            "convergence": by_id["convergence"],
            "cross_model": by_id["cross_model"],
            "mesh_stiffness": by_id["mesh_stiffness"],
            "flexible_shafts": by_id["flexible_shafts"],
            "printed": by_id["printed"],
            "gear_errors": by_id["gear_errors"],
            "localized_faults": by_id["localized_faults"],
            "deviations": by_id["deviations"],
            "job_errors": {k: v["error"] for k, v in results.items() if isinstance(v, dict) and "error" in v},
            "verdicts": verdicts,
            "timing": {"simulations_s": sim_time, "build_s": build_time, "job_wall_times_s": wall},
            "versions": _versions(),
        }
        metrics = _json_clean(metrics)
        (tmp / "metrics.json").write_text(json.dumps(metrics, indent=2, allow_nan=False), encoding="utf-8")
        intro = [
            "Validation report of exudyn_gearbox: the gear-pair / ball-bearing model of 'Dynamic Model Used for "
            "Describing the Coupled Vibration of Gear Pair and Bearing in the Gearbox' (28 DOFs, docs/model.md). "
            "Each case states what the paper claims, what this implementation finds, and a verdict "
            "(reproduced, partly, not reproduced) with the criterion and the numbers.",
            (
                "QUICK BUILD: short runs for tests; the numbers are not the paper's settings."
                if quick
                else f"Paper settings: {st.t_end:g} s at dt = {st.dt:g} s, fixed-step RK4, zero initial state, "
                "signal a_r1 (bearing-1 resonator acceleration), four speeds, coupled and decoupled "
                "(Sawalhi-type) model."
            ),
            f"Start-up transient discarded before RMS, spectra and orbits: {cases.default_transient(st.t_end):g} s "
            "(exudyn_gearbox.signal.default_transient). All numbers are also in metrics.json.",
        ]
        meta_rows = [
            ("parameter set", params.name),
            ("mode", "quick" if quick else "full"),
            ("simulated", f"{st.t_end:g} s at dt = {st.dt:g} s; speeds {', '.join(f'{s:g}' for s in st.speeds)} Hz"),
            ("worker processes", str(n_workers)),
            ("build time", f"{build_time:.1f} s"),
            ("versions", ", ".join(f"{k} {v}" for k, v in metrics["versions"].items() if v)),
            ("machine", f"{platform.machine()}, {os.cpu_count()} CPUs, {platform.system()}"),
            ("metrics", "metrics.json"),
        ]
        html_writer.write_index(tmp / "index.html", "exudyn_gearbox validation report", intro, case_list, meta_rows)
        _replace_dir(tmp, out_dir)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    if progress:
        progress(1.0)
    return metrics


def _replace_dir(tmp: Path, out_dir: Path) -> None:
    """Move the finished ``tmp`` folder to ``out_dir``, replacing an existing one whole."""
    os.chmod(tmp, 0o755)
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
