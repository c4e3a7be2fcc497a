"""Issue 23: one job per module, one copy per formula, no lazy imports hiding cycles.

Each test fails on the code before the issue: a formula that existed twice (and whose copies
disagreed in the last bits for some inputs), a module pair that imported each other inside
functions, the figure that drew one spectrum over the other.
"""

from __future__ import annotations

import ast
import dataclasses
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

import exudyn_gearbox  # noqa: E402
from exudyn_gearbox import analysis, outputs, plotting  # noqa: E402
from exudyn_gearbox.model.divergence import diverged  # noqa: E402
from exudyn_gearbox.parameters import load_parameters  # noqa: E402
from exudyn_gearbox.parameters.core import nominal_contact_ratio  # noqa: E402
from exudyn_gearbox.physics.gear_geometry import GearPairGeometry, operating_geometry  # noqa: E402

PACKAGE = Path(__file__).resolve().parents[2] / "exudyn_gearbox"


def _gear_sets(n: int = 40):
    """Gear pairs over a range of teeth, modules and pressure angles (valid sets only)."""
    base = load_parameters("default").gear
    rng = np.random.default_rng(23)
    out = [base]
    while len(out) < n:
        try:
            g = dataclasses.replace(base, teeth_pinion=int(rng.integers(17, 40)),
                                    teeth_gear=int(rng.integers(40, 110)),
                                    pressure_angle=math.radians(float(rng.uniform(17.0, 25.0))))
        except Exception:  # a random set the parameters refuse: skip it
            continue
        out.append(g)
    return out


def test_channel_units_by_prefix_come_from_one_table(monkeypatch):
    # plotting.unit_of and analysis.channel_unit read the same table in outputs
    monkeypatch.setitem(outputs.UNIT_BY_PREFIX, "zz_", "kg")
    assert plotting.unit_of("zz_1") == "kg"
    assert analysis.channel_unit({}, "zz_1") == ("kg", "name prefix")
    assert plotting.unit_of("mystery") == "?" and analysis.channel_unit({}, "mystery") == ("", "unknown")


def test_contact_ratio_of_parameters_and_geometry_agree_to_the_bit():
    for gear in _gear_sets():
        assert nominal_contact_ratio(gear) == GearPairGeometry.from_params(gear).contact_ratio()


def test_geometry_methods_are_the_compiled_operating_geometry_to_the_bit():
    for gear in _gear_sets(12):
        geo = GearPairGeometry.from_params(gear)
        rb1, rb2 = geo.base_radius_pinion, geo.base_radius_gear
        for delta_a in (0.0, 1e-5, -3e-5, 2.2e-4):
            compiled = operating_geometry(geo.center_distance, rb1 + rb2, rb1, rb2, geo.tip_roll("gear"), delta_a)
            plain = (geo.line_of_action_length(delta_a), geo.start_roll_pinion(delta_a),
                     geo.operating_pressure_angle(delta_a))
            assert plain == tuple(compiled)
    assert math.isnan(GearPairGeometry.from_params(_gear_sets(1)[0]).operating_pressure_angle(-1.0))


def test_divergence_test_flags_non_finite_and_out_of_range_states():
    limits = np.array([1e-3, 1.0, 1e-3])
    q = np.array([[0.0, 0.5, 1e-4], [np.nan, 0.0, 0.0], [0.0, 0.0, 2e-3]])
    v = np.array([[0.0, 0.0, np.inf], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    assert diverged(q, v, limits).tolist() == [[False, False, True], [True, False, False], [False, False, True]]
    from exudyn_gearbox.backends import exudyn_backend, numpy_backend

    assert numpy_backend.diverged is diverged and exudyn_backend.diverged is diverged


def _imports(path: Path):
    """(module-level, function-level) package modules imported by the module file ``path``."""
    top, lazy = set(), set()

    def visit(node, in_function):
        for child in ast.iter_child_nodes(node):
            inner = in_function or isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef))
            names = []
            if isinstance(child, ast.ImportFrom) and child.module and child.level == 0:
                names = [child.module] + [f"{child.module}.{a.name}" for a in child.names]
            elif isinstance(child, ast.Import):
                names = [a.name for a in child.names]
            for name in names:
                if name.startswith("exudyn_gearbox."):
                    (lazy if in_function else top).add(name)
            visit(child, inner)

    visit(ast.parse(path.read_text()), False)
    return top, lazy


@pytest.mark.parametrize("a, b", [("model.equations", "model.system"),
                                  ("physics.mesh_stiffness", "physics.tooth_crack"),
                                  ("model.stability", "model.linearization"),
                                  ("parameters.core", "parameters.loading"),
                                  ("parameters.core", "parameters.document"),
                                  ("parameters.loading", "parameters.document"),
                                  ("parameters.loading", "parameters.overrides")])
def test_no_function_level_import_between_modules_that_import_each_other(a, b):
    def graph(name):
        top, lazy = _imports(PACKAGE.joinpath(*name.split(".")).with_suffix(".py"))
        return top, lazy

    top_a, lazy_a = graph(a)
    top_b, lazy_b = graph(b)
    mod_a, mod_b = f"exudyn_gearbox.{a}", f"exudyn_gearbox.{b}"
    a_imports_b = any(n == mod_b or n.startswith(mod_b + ".") for n in top_a | lazy_a)
    b_imports_a = any(n == mod_a or n.startswith(mod_a + ".") for n in top_b | lazy_b)
    lazy_between = ([n for n in lazy_a if n.startswith(mod_b)] + [n for n in lazy_b if n.startswith(mod_a)])
    assert not (a_imports_b and b_imports_a and lazy_between), lazy_between


def test_tooth_crack_imports_no_private_name():
    top, lazy = _imports(PACKAGE / "physics" / "tooth_crack.py")
    assert not [n for n in top | lazy if n.rpartition(".")[2].startswith("_")]


def test_rigid_and_beam_spectra_are_drawn_on_separate_axes(monkeypatch, tmp_path):
    from exudyn_gearbox.report.cases import flexible_shafts

    f = np.linspace(0.0, 5000.0, 501)
    runs = {}
    for i, label in enumerate(label for pair in flexible_shafts.SPECTRA_PAIRS for label in pair):
        runs[label] = {"spectrum_hz": f, "spectrum_a_r1": np.full_like(f, 10.0 ** -i) + 1e-3,
                       "mesh_frequency_hz": 690.0}
    figures = []
    monkeypatch.setattr(flexible_shafts, "save", lambda fig, out_dir, name: figures.append(fig) or name)
    assert flexible_shafts.plot_spectra(runs, tmp_path) == "spectra_rigid_vs_beam.png"
    axes = figures[0].axes
    labelled = [[line.get_label() for line in ax.get_lines() if not line.get_label().startswith("_")]
                for ax in axes]
    assert all(len(names) == 1 for names in labelled)  # one trace per axes: none hides another
    drawn = [names[0] for names in labelled]
    assert sorted(drawn) == sorted(runs)
    for ax_rigid, ax_beam in zip(axes[0::2], axes[1::2]):  # one scale per row, so the levels compare
        assert ax_rigid.get_ylim() == ax_beam.get_ylim()


def test_no_module_of_the_package_is_over_600_lines():
    """Issue 23: one job per module; a module that grows past 600 lines is split (or listed
    here with the reason)."""
    root = Path(exudyn_gearbox.__file__).resolve().parent
    long = {str(p.relative_to(root)): n for p in root.rglob("*.py")
            if (n := len(p.read_text(encoding="utf-8").splitlines())) > 600}
    assert not long, long


def test_no_module_imports_another_modules_private_name():
    """A name with a leading underscore is private to its module: another module that needs it
    gets it public (a private module of the package, such as ``_compiled``, may be imported)."""
    root = Path(exudyn_gearbox.__file__).resolve().parent
    modules = {p.stem for p in root.rglob("*.py")}
    found = []
    for path in root.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("exudyn_gearbox"):
                found += [f"{path.relative_to(root)}: {node.module}.{a.name}" for a in node.names
                          if a.name.startswith("_") and not a.name.startswith("__") and a.name not in modules]
    assert not found, found
