"""Benchmark: variants of the generated kernel module, timed alternately in one process.

The paper case (default set, 30 Hz, numpy backend's compiled RK4 loop, every step stored) is run
with the generated module as shipped and with variants of its ``nonlinear_forces`` (how the force
terms are dispatched), each compiled from its own copy of the source in a temporary folder. The
variants run in rotation, ``--repeat`` times, each for ``--steps`` steps; printed and written:
the median time of each and its ratio to the shipped module. Every variant's trajectory is
checked bit for bit against the shipped one first. Used for docs/architecture.md, "Force terms
and the generated kernel" (issue 22). Each variant compiles for 20-60 s on a 2-core machine.

Variants:

* ``shipped``: the loop over the plan's terms, kinds and offsets read at run time;
* ``literal``: straight-line calls with this topology's kinds and literal offsets (the
  per-topology design the plan replaced);
* ``straight_runtime``: straight-line calls with this topology's kinds, offsets read from the plan;
* ``views``: the loop, each term's kernel called on views ``data[d0:]``, ``idx[i0:]``, ``aux[a0:]``;
* ``calls``: the loop, each kind compiled as a function of its own and called.

Usage::

    python validation/benchmark_kernel_variants.py [--repeat 15] [--steps 20000] [--variants literal,views]
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import re
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from exudyn_gearbox.files import write_text_atomically

_BODY = re.compile(r'(def nonlinear_forces\(t, q, v, data, idx, out, aux, mask\):\n    """[^\n]*"""\n)'
                   r"(.*?)(\n\n\n)", re.S)
_CALL = "t, q, v, data, d0, idx, i0, out, aux, a0, term_mask"


def _straight(source: str, plan, terms, kt, literal: bool) -> str:
    lines = []
    for k in range(len(terms)):
        row = kt.PLAN_HEADER + kt.PLAN_WIDTH * k
        code, d0, i0, a0, _, shift = (int(x) for x in plan[row:row + 6])
        mask = "mask" if shift < 0 else f"zone_bits(mask, {shift})"
        if literal:
            offsets = (d0, i0, a0)
        else:
            offsets = tuple(f"idx[{row + j}] & OFFSET_MASK" for j in (1, 2, 3))
        d0, i0, a0 = offsets
        lines.append(f"    force_{code}(t, q, v, data, {d0}, idx, {i0}, out, aux, {a0}, {mask})")
    return _BODY.sub(lambda m: m.group(1) + "\n".join(lines) + m.group(3), source, count=1)


def _calls(source: str, n_kinds: int) -> str:
    wrappers = []
    for code in range(n_kinds):
        wrappers += ["", "", "@njit", f"def force_call_{code}(t, q, v, data, d0, idx, i0, out, aux, a0, mask):",
                     f"    force_{code}(t, q, v, data, d0, idx, i0, out, aux, a0, mask)"]
    head = "\n\n\n@njit\ndef nonlinear_forces("
    source = source.replace(head, "\n".join(wrappers) + head, 1)
    i = source.index("def nonlinear_forces(")
    j = source.index("\n\n\n", i)
    body = source[i:j]
    for code in range(n_kinds):
        body = body.replace(f"    force_{code}(", f"    force_call_{code}(")
    return source[:i] + body + source[j:]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repeat", type=int, default=15)
    parser.add_argument("--steps", type=int, default=20000)
    parser.add_argument("--variants", default="literal,straight_runtime,views,calls")
    parser.add_argument("--out", default=str(Path(__file__).with_name("benchmark_kernel_variants.json")))
    args = parser.parse_args()

    from exudyn_gearbox._compiled import activate
    from exudyn_gearbox.backends.numpy_backend import state_limits
    from exudyn_gearbox.model import kernel as km
    from exudyn_gearbox.model import kernel_templates as kt
    from exudyn_gearbox.model.linear_structure import linear_arguments
    from exudyn_gearbox.model.system import build_system
    from exudyn_gearbox.parameters import load_run

    setup = load_run("default")
    system = build_system(setup.params)
    terms = system.terms
    base = km.kernel_source(terms)
    plan = system.force_index
    n_kinds = len(km.kernel_kinds(terms)["kernel"])
    makers = {
        "shipped": lambda s: s,
        "literal": lambda s: _straight(s, plan, terms, kt, True),
        "straight_runtime": lambda s: _straight(s, plan, terms, kt, False),
        "views": lambda s: s.replace(_CALL, "t, q, v, data[d0:], 0, idx[i0:], 0, out, aux[a0:], 0, term_mask"),
        "calls": lambda s: _calls(s, n_kinds),
    }
    names = ["shipped"] + [v for v in args.variants.split(",") if v and v != "shipped"]
    unknown = [v for v in names if v not in makers]
    if unknown:
        raise SystemExit(f"--variants: unknown {unknown}; choose from {', '.join(makers)}")
    activate()
    lin = linear_arguments(system)
    data, idx = system.force_data, system.force_index
    n, dt, limits = system.n_dof, setup.solver.dt, state_limits(system)
    sel = np.arange(n, dtype=np.int64)
    asel = np.arange(system.kernel.N_AUX, dtype=np.int64)

    def run(module, steps):
        q, v = np.zeros(n), np.zeros(n)
        out = [np.empty((n, steps)), np.empty((n, steps)), np.empty((n, steps)), np.empty((asel.size, steps))]
        start = time.perf_counter()
        status = module.rk4_chunk(0.0, dt, 0, steps, q, v, lin, data, idx, limits, 1, sel, sel, sel, asel, *out, 0)
        elapsed = time.perf_counter() - start
        if status[0] != 0:
            raise SystemExit("the run diverged")
        return elapsed, out[0]

    modules, compile_s = {}, {}
    with tempfile.TemporaryDirectory() as tmp:
        for name in names:
            path = Path(tmp) / f"kernel_variant_{name}.py"
            path.write_text(makers[name](base))
            spec = importlib.util.spec_from_file_location(path.stem, path)
            module = importlib.util.module_from_spec(spec)
            sys.modules[spec.name] = module
            spec.loader.exec_module(module)
            start = time.perf_counter()
            run(module, 10)
            compile_s[name] = time.perf_counter() - start
            modules[name] = module
            print(f"{name:<18} compiled in {compile_s[name]:5.1f} s", flush=True)
        reference = run(modules["shipped"], 2000)[1]
        for name, module in modules.items():
            if not np.array_equal(run(module, 2000)[1], reference):
                raise SystemExit(f"{name}: its trajectory differs from the shipped module's")
        times = {name: [] for name in names}
        order = list(names)
        for _ in range(args.repeat):
            for name in order:
                times[name].append(run(modules[name], args.steps)[0])
            order = order[1:] + order[:1]
    med = {name: statistics.median(ts) for name, ts in times.items()}
    for name in names:
        print(f"{name:<18} median {med[name] * 1e3:7.2f} ms for {args.steps} steps, "
              f"{med[name] / med['shipped']:.3f} x shipped")
    result = {"steps": args.steps, "repeat": args.repeat, "median_s": med,
              "ratio_to_shipped": {k: v / med["shipped"] for k, v in med.items()},
              "compile_s": compile_s, "runs_s": times}
    write_text_atomically(args.out, json.dumps(result, indent=2) + "\n", force=True)
    print(f"written: {args.out}")


if __name__ == "__main__":
    main()
