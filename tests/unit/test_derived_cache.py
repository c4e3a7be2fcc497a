"""The disk cache of derived physics: keys, atomic entries, and results bit-identical with and
without it; what the start-up paths import."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from exudyn_gearbox import derived_cache
from exudyn_gearbox.model.system import build_system
from exudyn_gearbox.parameters import load_parameters, load_run, override_parameters
from exudyn_gearbox.physics.mesh_table_build import build_mesh_stiffness_table
from exudyn_gearbox.backends import numpy_backend
from exudyn_gearbox.simulation import with_overrides


@pytest.fixture
def cache_dir(tmp_path, monkeypatch):
    """An empty cache folder for this test, cache on."""
    monkeypatch.setattr(derived_cache, "folder", lambda: tmp_path / "derived")
    monkeypatch.setenv("EXUDYN_GEARBOX_CACHE", "on")
    build_mesh_stiffness_table.cache_clear()
    yield tmp_path / "derived"
    build_mesh_stiffness_table.cache_clear()


def test_fingerprint_sees_every_input():
    params = load_parameters("default")
    g = params.gear
    base = derived_cache.fingerprint(g, 1e-4)
    assert derived_cache.fingerprint(g, 1e-4) == base
    assert derived_cache.fingerprint(g, math.nextafter(1e-4, 1.0)) != base  # one ulp
    bumped = override_parameters(params, {"gear.face_width": math.nextafter(g.face_width, 1.0)}).gear
    assert derived_cache.fingerprint(bumped, 1e-4) != base
    assert derived_cache.fingerprint(np.zeros(3)) != derived_cache.fingerprint(np.zeros(3, dtype=np.float32))
    assert derived_cache.fingerprint((1, 2)) != derived_cache.fingerprint([1, 2])
    assert derived_cache.fingerprint(1) != derived_cache.fingerprint(1.0)
    with pytest.raises(TypeError, match="cannot key a object"):
        derived_cache.fingerprint(object())


def test_entries_are_whole_or_recomputed(cache_dir):
    calls = []

    def compute():
        calls.append(1)
        return {"x": np.arange(4.0), "s": np.array("static equilibrium")}

    code = derived_cache.PHYSICS_CODE
    first = derived_cache.cached("demo", (1.5,), compute, code=code)
    second = derived_cache.cached("demo", (1.5,), compute, code=code)
    assert len(calls) == 1
    assert np.array_equal(first["x"], second["x"]) and str(second["s"]) == "static equilibrium"
    files = list(cache_dir.iterdir())
    assert [f.suffix for f in files] == [".npz"]  # no temporary file left behind
    files[0].write_bytes(b"torn")                  # an unreadable entry is recomputed and replaced
    third = derived_cache.cached("demo", (1.5,), compute, code=code)
    assert len(calls) == 2 and np.array_equal(third["x"], first["x"])
    key = derived_cache.fingerprint("demo", derived_cache.code_digest(code), 1.5)
    assert derived_cache.load("demo", key) is not None


def test_entries_are_keyed_by_the_code_that_computes_them(cache_dir):
    """The same inputs computed by other code are another entry; an entry's code digest
    covers every source file of the subpackages it names, and only those."""
    calls = []

    def compute():
        calls.append(1)
        return {"x": np.ones(1)}

    derived_cache.cached("demo", (3,), compute, code=derived_cache.PHYSICS_CODE)
    derived_cache.cached("demo", (3,), compute, code=derived_cache.SYSTEM_CODE)
    assert len(calls) == 2
    assert derived_cache.code_digest(("physics",)) != derived_cache.code_digest(("physics", "layout.py"))
    assert derived_cache.code_digest(("physics",)) == derived_cache.code_digest(("physics",))
    with pytest.raises(ValueError, match="no such module"):
        derived_cache.code_digest(("no_such_module.py",))


def test_cache_off(cache_dir, monkeypatch):
    monkeypatch.setenv("EXUDYN_GEARBOX_CACHE", "off")
    derived_cache.cached("demo", (2,), lambda: {"x": np.ones(2)}, code=derived_cache.PHYSICS_CODE)
    assert not cache_dir.exists()


def test_results_bit_identical_with_and_without_cache(cache_dir, monkeypatch):
    """Table, Hertz constants, equilibrium, stability verdict and a simulated response: the
    values read from the cache are those computed without it, bit for bit."""
    from exudyn_gearbox.model.linearization import static_equilibrium
    from exudyn_gearbox.model.stability import stability_check

    setup = with_overrides(load_run("default"), t_end=0.002)

    def derive():
        build_mesh_stiffness_table.cache_clear()
        system = build_system(setup.params)
        return (system, system.mesh_table.kernel_data(), system.mesh_table.nominal_summary(),
                system.hertz_constants, static_equilibrium(system)[1],
                stability_check(system, setup.solver.dt),
                numpy_backend.simulate(system, setup.solver).channels)

    monkeypatch.setenv("EXUDYN_GEARBOX_CACHE", "off")
    computed = derive()
    assert not cache_dir.exists()
    monkeypatch.setenv("EXUDYN_GEARBOX_CACHE", "on")
    stored = derive()                         # computes and stores
    kinds = sorted(p.name.split("-")[0] for p in cache_dir.iterdir())
    assert kinds == ["equilibrium", "hertz", "mesh", "stability"], kinds
    loaded = derive()                         # reads every entry back
    for run in (stored, loaded):
        assert np.array_equal(run[1], computed[1])
        assert run[2] == computed[2]
        assert run[3] == computed[3]
        assert np.array_equal(run[4], computed[4])
        assert run[5] == computed[5]
        assert run[6].keys() == computed[6].keys()
        for name in computed[6]:
            assert np.array_equal(run[6][name], computed[6][name]), name


@pytest.mark.parametrize("physics", [{}, {"bearings.2.cage_slip": 0.015, "bearings.2.cage_slip_variation": 0.5}],
                         ids=["default", "cage_slip"])
def test_solver_settings_enter_no_physics_cache_key(cache_dir, monkeypatch, physics):
    """Run setups that differ in their solver settings and outputs only (end time, method, step,
    tolerances, sample rate) derive their physics under the same cache keys (issue 23, item 4):
    mesh table, Hertz constants, equilibrium, stability entry, and the system fingerprint.
    The stability verdict's step check uses dt after its entry is read: no entry is keyed on it.
    (A slipping cage's revolution table covers the runs a system is built for, 10 s or twice
    the run: a run over 5 s builds a longer table, and with it another fingerprint.)"""
    from exudyn_gearbox.model.linearization import static_equilibrium
    from exudyn_gearbox.model.stability import RK4_STABILITY_LIMIT, stability_check

    keys = []
    real = derived_cache.cached

    def recording(kind, key_parts, compute, *, code):
        keys.append((kind, derived_cache.fingerprint(*key_parts)))
        return real(kind, key_parts, compute, code=code)

    monkeypatch.setattr(derived_cache, "cached", recording)
    base = with_overrides(load_run("default"), physics)

    def derive(setup):
        keys.clear()
        build_mesh_stiffness_table.cache_clear()
        system = build_system(setup.params, duration=setup.solver.t_end)
        static_equilibrium(system)
        verdict = stability_check(system, setup.solver.dt)
        return sorted(set(keys)), system.fingerprint, verdict  # a computed entry may derive another

    first = derive(with_overrides(base, t_end=0.5))
    assert {kind for kind, _ in first[0]} == {"mesh-table", "hertz", "equilibrium", "stability"}
    for other in (with_overrides(base, {"solver.rtol": 1e-8, "outputs.sample_rate": 1e4}, method="radau"),
                  with_overrides(base, dt=2e-5, t_end=4.0, method="rk4-aligned")):
        again = derive(other)
        assert again[:2] == first[:2]
        assert again[2]["max_abs_eigenvalue"] == first[2]["max_abs_eigenvalue"]
        assert again[2]["stable"] == (first[2]["max_abs_eigenvalue"] * other.solver.dt <= RK4_STABILITY_LIMIT)


def _modules_after(args, tmp_path):
    code = ("import sys, io, contextlib; from exudyn_gearbox.cli import main;\n"
            f"sys.argv = ['exudyn-gearbox'] + {args!r}\n"
            "with contextlib.redirect_stdout(io.StringIO()): main()\n"
            "print(' '.join(sorted(m for m in sys.modules if m.split('.')[0] in "
            "('numba', 'scipy', 'matplotlib', 'exudyn'))))")
    runs = []
    env = dict(os.environ, EXUDYN_GEARBOX_CACHE="on")  # what is measured is the cached path
    for _ in range(2):  # the first run may fill the cache
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                             check=True, cwd=tmp_path, env=env)
        runs.append(set(out.stdout.split()))
    return runs[1]


def test_info_needs_neither_numba_nor_scipy(tmp_path):
    loaded = _modules_after(["info"], tmp_path)
    assert not {m.split(".")[0] for m in loaded} & {"numba", "scipy", "matplotlib", "exudyn"}, loaded


def test_simulate_path_imports_no_scipy_solvers(tmp_path):
    """numba itself imports scipy.linalg (BLAS for its linalg support); the run needs none of
    scipy's optimisers, special functions, integrators or signal tools."""
    loaded = _modules_after(["simulate", "--t-end", "0.01", "--json"], tmp_path)
    assert "numba" in loaded
    for heavy in ("scipy.signal", "scipy.optimize", "scipy.special", "scipy.integrate", "matplotlib"):
        assert heavy not in loaded, heavy


@pytest.mark.slow  # over 4 s: run with -m slow (keeps the default run near 2 min)
def test_json_of_simulate_unchanged_by_the_cache(tmp_path):
    """The whole CLI summary from a cold and from a warm derived cache is identical."""
    env_off = dict(os.environ, EXUDYN_GEARBOX_CACHE="off")
    cmd = [sys.executable, "-m", "exudyn_gearbox.cli", "simulate", "--t-end", "0.02", "--json"]
    outs = []
    for env in (env_off, dict(os.environ), dict(os.environ)):
        out = subprocess.run(cmd, capture_output=True, text=True, check=True, cwd=tmp_path, env=env)
        summary = json.loads(out.stdout)
        for volatile in ("wall_time_s", "compile_time_s", "loop_time_s", "total_time_s"):
            summary.pop(volatile, None)
        outs.append(summary)
    assert outs[0] == outs[1] == outs[2]
