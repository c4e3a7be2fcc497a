"""The ``exudyn-gearbox`` command: info, simulate, compare, report, modes, analyze, sweep.

Each command prints a readable summary, or with ``--json`` one JSON object on stdout.
Progress of long runs goes to stderr. Errors a user can fix print one line on stderr
(``error: ...``) and exit with status 2, never a traceback.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time

from exudyn_gearbox.backends import ALL_METHODS, BACKENDS, REGISTRY
from exudyn_gearbox.cli_setup import load_setup, print_json
from exudyn_gearbox.errors import GearboxError
from exudyn_gearbox.parameters.overrides import overridden_paths
from exudyn_gearbox.progress import Progress
from exudyn_gearbox.info_command import cmd_info
from exudyn_gearbox.info_text import overridden_line
from exudyn_gearbox.profile_summary import operating_line
from exudyn_gearbox.summary import channel_lines

EXIT_USAGE = 2
EXIT_BROKEN_PIPE = 141  # 128 + SIGPIPE, what a shell reports for a writer whose reader left
OUT_SUFFIXES = (".npz", ".csv")


# --- simulate ----------------------------------------------------------------------------
def _print_simulation_text(summary: dict, channels) -> None:
    parts = [f"{summary[key]:.3g} s {label}" for key, label in
             (("loop_time_s", "integrating"), ("compile_time_s", "compiling or loading compiled code"))
             if summary.get(key)]
    of_which = f", of which {' and '.join(parts)}" if parts else ""
    print(f"simulated {summary['parameter_set']!r} on {summary['backend']} ({summary['solver']}, "
          f"coupling {summary['coupling']}): {summary['t_end_s']:.4g} s at dt {summary['dt_s']:.3g} s, "
          f"{summary['steps']} steps; {summary['wall_time_s']:.3g} s wall time{of_which}")
    print(f"parameters: {overridden_line(summary['overridden'])}")
    print(operating_line(summary))  # the speed, f_m and load ranges of a profile run
    for key, values, unit in (("speed_profile", "speeds", "Hz"), ("load_profile", "torques", "N m")):
        profile = summary.get(key)
        if profile:
            points = ", ".join(f"{t:.4g} s {v:.4g}" for t, v in zip(profile["times"], profile[values]))
            print(f"{key.replace('_', ' ')} [{unit}]: {points}; held after the last point")
    for line in channel_lines(summary, channels):  # from the channel registry's summary roles
        print(line)
    if summary.get("teeth_apart_fraction") is not None:
        print(f"tooth contact after the transient: teeth apart {100 * summary['teeth_apart_fraction']:.3g} % "
              f"of the steps, back flanks {100 * summary['back_flank_fraction']:.3g} %, minimum mesh "
              f"force {summary['min_mesh_force_n']:.4g} N")
    for text in summary.get("warnings", ()):
        print(f"warning: {text}", file=sys.stderr)
    if summary["note"]:
        print(f"note: {summary['note']}")
    if summary["output"]:
        print(f"written: {summary['output']}")


def cmd_simulate(args) -> int:
    from exudyn_gearbox.files import check_output_file
    from exudyn_gearbox.simulate_command import run_simulate

    if args.out is not None:
        check_output_file(args.out, args.force, OUT_SUFFIXES)
    summary, system = run_simulate(load_setup(args), args.backend, out=args.out, force=args.force,
                                   channels=args.channels, sample_rate=args.sample_rate,
                                   transient=args.transient, quiet=args.quiet, components=args.components)
    if args.json:
        print_json(summary)
    else:
        _print_simulation_text(summary, system.channels)
    return 0


# --- compare -----------------------------------------------------------------------------
def cmd_compare(args) -> int:
    from exudyn_gearbox.compare import run_comparison

    setup = load_setup(args)
    if args.t_end is None:  # --t-end, else solver.t_end if the file or --set changed it, else 0.2 s
        args.t_end = setup.solver.t_end if "solver.t_end" in overridden_paths(setup) else 0.2
    with Progress("compare", enabled=not args.quiet) as progress:
        data = run_comparison(setup, t_end=args.t_end, dt=args.dt or setup.solver.dt, progress=progress)
    if args.json:
        print_json(data)
    else:
        print(f"Exudyn against numpy ({setup.name}, {args.t_end:.3g} s):")
        for key in ("matrix_max_rel_diff", "eigenfrequency_max_rel_diff"):
            print(f"  {key}: {data[key]:.3g} (tolerance {data['tolerances'].get(key, float('nan')):.3g})")
        for ch, value in data["time_response_max_rel_diff"].items():
            print(f"  time response {ch}: {value:.3g}")
        print(f"  pass: {data['pass']}")
    return 0 if data["pass"] else 1


# --- report ------------------------------------------------------------------------------
def cmd_report(args) -> int:
    """Build the validation report (also what ``validation/report.py`` runs)."""
    from exudyn_gearbox.report import build_report, check_report_folder  # no matplotlib until the build

    out = check_report_folder(args.out, args.force, "--out")  # before any work: not '.', not a user's folder

    start = time.perf_counter()
    with Progress("report", enabled=not args.quiet, delay=0.0) as progress:
        metrics = build_report(args.params, out_dir=out, jobs=args.jobs, quick=args.quick,
                               progress=progress, force=args.force)
    if args.json:
        print_json(metrics)
    else:
        print(f"report written to {out / 'index.html'} in {time.perf_counter() - start:.1f} s")
        for case in metrics.get("verdicts", []):
            print(f"  {case['case']}: {case['verdict']} -- {case['summary']}")
    return 0


# --- modes -------------------------------------------------------------------------------
def cmd_modes(args) -> int:
    """Natural frequencies and damping ratios at the static equilibrium; a Campbell diagram
    for several speeds (:mod:`exudyn_gearbox.modal`)."""
    from exudyn_gearbox import modal
    from exudyn_gearbox.model.system import build_system

    plot = None
    if args.plot is not None:
        from exudyn_gearbox.files import check_output_file

        plot = check_output_file(args.plot, args.force, (".png", ".pdf", ".svg"), option="--plot")
    speeds = args.speed_hz or [None]
    args.speed_hz = None
    params = load_setup(args).params
    if speeds == [None]:
        speeds = [params.operating.input_speed]
    if len(speeds) == 1 and plot is None:
        system = (modal.standstill_system(params) if speeds[0] == 0.0  # --speed-hz 0: standstill
                  else build_system(params.with_speed(speeds[0])))
        result = modal.modes(system, args.backend, args.mesh_phase)
        rows = [(speeds[0], result)]
    else:
        result = modal.campbell(params, speeds, args.backend, args.mesh_phase)
        rows = [(row.input_speed_hz, row) for row in result.speeds]
        if plot is not None:
            modal.plot_campbell(result, plot, force=args.force)
    if args.json:
        print_json(result.to_json())
        return 0
    what = "mean mesh stiffness" if args.mesh_phase is None else f"mesh phase {args.mesh_phase:g}"
    for speed, row in rows:
        options = getattr(params, "options", None)  # a train: its shafts' models
        shaft_model = options.shaft_model if options is not None else "/".join(sorted({s.model for s in params.shafts}))
        where = "standstill" if speed == 0.0 else f"{speed:g} Hz input speed"
        linear = getattr(params, "planetary", ()) and params.planetary[0].mesh_model == "constant" and not any(
            b.model == "hertz" for b in params.bearings) and params.planetary[0].planet_bearing.model == "spring"
        how = ("the linear model (constant mesh stiffness, spring bearings; docs/planetary.md)" if linear
               else f"linearised at the static equilibrium ({what})")
        print(f"modes of {params.name} ({shaft_model} shafts, {args.backend}) at {where}, {how}:")
        print(f"  {'f [Hz]':>10} {'f_d [Hz]':>10} {'zeta':>8}  description")
        for m in row.modes:
            print(f"  {m.frequency_hz:10.2f} {m.damped_frequency_hz:10.2f} {m.damping_ratio:8.4f}  {m.description}")
        for m in row.overdamped:
            print(f"  overdamped: rate {m.rate_1_per_s:.4g} 1/s  {m.description}")
    if plot is not None:
        print(f"Campbell diagram written to {plot}")
    return 0


# --- analyze -----------------------------------------------------------------------------
def cmd_analyze(args) -> int:
    """Lines, sidebands and envelope lines of one channel of a saved result (docs/analysis.md)."""
    from exudyn_gearbox.analysis.command import analyze_file, diagnosis_lines

    data = analyze_file(args.run, args.channel, envelope=args.envelope, transient=args.transient,
                        plot=args.plot, force=args.force, orders=args.orders, reference=args.reference,
                        max_order=args.max_order, ordergram=args.ordergram, ordergram_axis=args.ordergram_axis)
    if args.json:
        print_json(data)
        return 0
    for line in diagnosis_lines(data):
        print(line)
    return 0


# --- parser ------------------------------------------------------------------------------
def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"{text!r}: must be a finite number > 0")
    return value


def _non_negative_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not (math.isfinite(value) and value >= 0):
        raise argparse.ArgumentTypeError(f"{text!r}: must be a finite number >= 0")
    return value


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"{text!r}: must be an integer >= 1")
    return value


def _sample_count(text: str) -> int:
    value = _positive_int(text)
    if value < 2:
        raise argparse.ArgumentTypeError(f"{text!r}: must be an integer >= 2")
    return value


class _Parser(argparse.ArgumentParser):
    """argparse with a one-line error (``error: ...``, status 2) instead of usage + message."""

    def error(self, message: str):
        self.exit(EXIT_USAGE, f"error: {self.prog}: {message} (see {self.prog} --help)\n")


def _version() -> str:
    from exudyn_gearbox import __version__

    return __version__


METHOD_HELP = ("integrator (default from the parameter set): " + "; ".join(
    f"{', '.join(info.methods)} on --backend {name}" for name, info in REGISTRY.items()))


def _common(p, backend=True):
    p.add_argument("--params", default="default",
                   help="shipped set (default, printed, flexible), a .toml file merged over default, or "
                        "a result file (.npz, .csv of simulate --out) to run with its complete parameters "
                        "again (default: default)")
    p.add_argument("--speed-hz", type=_positive_float, help="input shaft speed f_r1 [Hz] (> 0)")
    p.add_argument("--set", action="append", metavar="PATH=VALUE",
                   help="set one parameter by its TOML path, e.g. bearings.1.radial_clearance=2e-5 "
                        "or gear.pressure_angle_deg=25 (value in TOML syntax, a bare word is a "
                        "string; angles in degrees under their _deg key); repeatable")
    if backend:
        p.add_argument("--backend", choices=BACKENDS, default="numpy",
                       help="; ".join(f"{name}: {info.help} (methods {', '.join(info.methods)})"
                                      for name, info in REGISTRY.items()) + " (default: numpy)")
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")


def _add_info(sub) -> None:
    p = sub.add_parser("info", help="derived quantities of a parameter set")
    _common(p)
    p.add_argument("--mesh-stiffness", metavar="FILE.csv",
                   help="also write the nominal mesh-stiffness curve over one mesh period (phase, pinion angle, "
                        "k, pairs in contact, zone) to this .csv file")
    p.add_argument("--mesh-samples", type=_sample_count, default=1000,
                   help="samples of the mesh period in --mesh-stiffness (2 ... 1e6, default 1000)")
    p.add_argument("--force", action="store_true", help="overwrite the --mesh-stiffness file if it exists")
    p.add_argument("--channels", action="store_true",
                   help="also list the output channels of the model with their units")
    p.set_defaults(func=cmd_info)


def _add_simulate(sub) -> None:
    p = sub.add_parser("simulate", help="simulate the gearbox and summarise a_r1")
    _common(p)
    p.add_argument("--load-nm", type=_non_negative_float, help="load torque T_out [N m] (>= 0)")
    p.add_argument("--t-end", type=_positive_float, help="end time [s] (> 0; default from the set, 2)")
    p.add_argument("--dt", type=_positive_float, help="time step [s] (> 0; default from the set, 1e-5)")
    p.add_argument("--coupling", choices=("full", "none"),
                   help="full: Delta a, theta fed back; none: decoupled (Sawalhi) baseline")
    p.add_argument("--method", choices=ALL_METHODS, help=METHOD_HELP)
    p.add_argument("--transient", type=_non_negative_float,
                   help="discard before this time for RMS and spectra [s] (default 25%% of t-end, max 0.5)")
    p.add_argument("--out", help="write the result to this .npz or .csv file")
    p.add_argument("--force", action="store_true", help="overwrite --out if it exists")
    p.add_argument("--channels", metavar="NAME,NAME",
                   help="channels written to --out, comma-separated (default: all; 'exudyn-gearbox info "
                        "--channels' lists them); the printed summary uses every step whatever is kept")
    p.add_argument("--sample-rate", type=_positive_float,
                   help="keep every n-th step in --out, n = (1/dt) / rate, which must be an integer "
                        "(no filter; default: every step) [Hz]")
    p.add_argument("--quiet", action="store_true", help="no run-time estimate, no progress bar")
    p.add_argument("--components", metavar="MODULE:FUNCTION",
                   help="a topology of your own: FUNCTION(params, derived) -> list of components, MODULE "
                        "imported from the current folder or PYTHONPATH (docs/architecture.md, worked example)")
    p.set_defaults(func=cmd_simulate)


def _add_compare(sub) -> None:
    p = sub.add_parser("compare", help="cross-validate Exudyn against numpy")
    _common(p, backend=False)
    p.add_argument("--t-end", type=_positive_float,
                   help="simulated time of the time-response comparison [s] (> 0; default: solver.t_end if "
                        "--params or --set changes it, else 0.2)")
    p.add_argument("--dt", type=_positive_float, help="step of both integrators [s] (> 0; default from the set)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_compare)


def _add_report(sub) -> None:
    p = sub.add_parser("report", help="build the validation report (HTML + metrics.json)")
    p.add_argument("--params", default="default",
                   help="parameter set the cases run with: default, printed or a .toml file (default: default); "
                        "the paper's cases run only on a set marked paper_case (default, printed)")
    p.add_argument("--out", default="report", help="output folder (default: report)")
    p.add_argument("--jobs", type=_positive_int, default=None,
                   help="parallel worker processes (>= 1, default: all cores)")
    p.add_argument("--quick", action="store_true", help="short runs (0.2 s) for tests; not the paper's settings")
    p.add_argument("--force", action="store_true", help="replace an existing, non-empty report folder")
    p.add_argument("--json", action="store_true", help="print metrics.json on stdout")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_report)


def _add_analyze(sub) -> None:
    p = sub.add_parser("analyze", help="spectral lines, sidebands and envelope spectrum of a saved result")
    p.add_argument("run", help="result file written by simulate --out (.npz)")
    p.add_argument("--channel", default="a_r1", help="channel to analyse (default a_r1)")
    p.add_argument("--envelope", metavar="auto|LOW-HIGH",
                      help="squared envelope spectrum of a band [Hz]; auto: chosen by the fast kurtogram")
    p.add_argument("--transient", type=_non_negative_float,
                      help="analyse from this time on [s] (default 25%% of the run, max 0.5)")
    p.add_argument("--json", action="store_true", help="print one JSON object (schema: docs/analysis.md)")
    p.add_argument("--plot", help="write a figure (.png, .pdf or .svg): time signal, spectrum, envelope spectrum")
    p.add_argument("--force", action="store_true", help="overwrite --plot if it exists")
    p.add_argument("--orders", action="store_true",
                   help="order spectrum instead: computed order tracking against --reference (docs/analysis.md)")
    p.add_argument("--reference", metavar="CHANNEL",
                   help="with --orders: the angle channel [rad] orders count revolutions of (default angle_input)")
    p.add_argument("--max-order", type=_positive_float, metavar="N",
                   help="with --orders: look for lines up to this order (default and limit: the Nyquist order)")
    p.add_argument("--ordergram", metavar="FILE",
                   help="with --orders: write the ordergram (short-time order spectra against reference speed), "
                        ".png/.pdf/.svg")
    p.add_argument("--ordergram-axis", choices=("order", "frequency"),
                   help="the ordergram's vertical axis (default order; frequency: resonances stand still)")
    p.set_defaults(func=cmd_analyze)


def cmd_sweep(args) -> int:
    from exudyn_gearbox.sweep.command import run_command

    return run_command(args)


def _add_sweep(sub) -> None:
    p = sub.add_parser("sweep", help="run a sweep spec (TOML) on Dask into a dataset folder (docs/sweeps.md)")
    p.add_argument("spec", help="sweep specification, a .toml file (docs/sweeps.md)")
    p.add_argument("--out", required=True, help="output folder (must not exist, unless --resume)")
    p.add_argument("--workers", type=_positive_int, default=None,
                   help="local worker processes (>= 1, default: all cores); ignored with --scheduler")
    p.add_argument("--scheduler", metavar="ADDRESS", help="use a running Dask scheduler, e.g. tcp://host:8786")
    p.add_argument("--resume", action="store_true",
                   help="continue the sweep in --out (same spec): complete cases are skipped")
    p.add_argument("--json", action="store_true", help="print one JSON summary on stdout")
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")
    p.set_defaults(func=cmd_sweep)


def _add_modes(sub) -> None:
    p = sub.add_parser("modes", help="natural frequencies and damping ratios at the static equilibrium")
    _common(p)
    p.set_defaults(speed_hz=None)
    for action in p._actions:  # several --speed-hz values: a Campbell diagram
        if action.dest == "speed_hz":
            action.nargs = "+"
            action.type = _non_negative_float
            action.help = ("input shaft speed(s) f_r1 [Hz] (>= 0; 0: standstill, no gyroscopic or carrier-frame "
                           "terms); several give a Campbell diagram")
    p.add_argument("--mesh-phase", type=_non_negative_float, default=None,
                   help="linearise at this instant of the mesh cycle, in [0, 1) (default: the mean "
                        "over one mesh period)")
    p.add_argument("--plot", help="write the Campbell diagram (.png, .pdf or .svg)")
    p.add_argument("--force", action="store_true", help="overwrite --plot if it exists")
    p.set_defaults(func=cmd_modes)


def cmd_warmup(args) -> int:
    from exudyn_gearbox.warmup import warmup_lines, warmup_report

    def say(label, k, count):
        if not args.quiet:
            print(f"warmup [{k + 1}/{count}] {label}", file=sys.stderr, flush=True)

    data = warmup_report(prune_after=args.prune, progress=say)
    if args.json:
        print_json(data)
    else:
        print("\n".join(warmup_lines(data)))
    return 0


def _add_warmup(sub) -> None:
    p = sub.add_parser("warmup", help="compile the model's kernels into the cache ahead of use")
    p.add_argument("--json", action="store_true", help="print the times as JSON")
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")
    p.add_argument("--prune", action="store_true",
                   help="then remove every compiled-cache file these kernels do not use (older versions, "
                        "moved functions, your own force terms' modules: they recompile when next used)")
    p.set_defaults(func=cmd_warmup)


COMPILE_NOTICE = ("note: compiling the model's numba kernels, once per installation (and once for each new kind of "
                  "force term of your own): about 20 s on a 2-core machine; later runs load them from the cache "
                  "and start in seconds")


def _notice_compiling() -> None:
    print(COMPILE_NOTICE, file=sys.stderr, flush=True)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="exudyn-gearbox",
        description="Coupled gear-pair / ball-bearing gearbox model on numpy and Exudyn.",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {_version()}")
    sub = parser.add_subparsers(dest="command", required=True)
    for add in (_add_info, _add_simulate, _add_compare, _add_report, _add_modes, _add_analyze, _add_sweep,
                _add_warmup):
        add(sub)
    return parser


def _quiet_broken_pipe() -> int:
    """stdout's reader has gone (``... | head``): point stdout at devnull so that the
    interpreter's final flush does not fail, and exit without a message."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, sys.stdout.fileno())
    return EXIT_BROKEN_PIPE


def _os_error_line(exc: OSError) -> str:
    """``'path': reason`` of an ``OSError`` (both paths of a failed rename), or the reason alone."""
    from exudyn_gearbox.files import os_error_text

    paths = [repr(str(p)) for p in (exc.filename, exc.filename2) if p is not None]
    return f"{' -> '.join(paths)}: {os_error_text(exc)}" if paths else os_error_text(exc)


def _run(argv: list[str] | None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    finally:
        sys.stdout.flush()  # --help, --version: meet a closed pipe here, not at interpreter exit
    if not getattr(args, "quiet", False):
        from exudyn_gearbox._compiled import set_compile_notice

        set_compile_notice(_notice_compiling)
    try:
        status = args.func(args)
        sys.stdout.flush()
        return status
    except GearboxError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except BrokenPipeError:
        raise  # stdout's reader has gone: main() exits quietly
    except OSError as exc:  # a user's file the checks and writers did not name: one line, no traceback
        print(f"error: {_os_error_line(exc)}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except Exception as exc:
        if not isinstance(exc.__cause__, KeyboardInterrupt):
            raise
        print("interrupted", file=sys.stderr)  # Ctrl-C inside an Exudyn user function (e.g. compiling)
        return 130


def main(argv: list[str] | None = None) -> int:
    """The ``exudyn-gearbox`` command; returns the exit status."""
    try:
        return _run(argv)
    except BrokenPipeError:
        return _quiet_broken_pipe()


if __name__ == "__main__":
    sys.exit(main())
