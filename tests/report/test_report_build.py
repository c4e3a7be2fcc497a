"""The validation report: a --quick build (about 2 min on 2 cores), its structure, and physical
facts it must show. Marked ``report``: run with ``python -m pytest -m report``.

The physical checks are not snapshots of the code's output: the f_m line must sit at
z1 f_r1 = 23 f_r1 (within one bin) at every speed, which puts it at order 23 on the order
axis; the decoupled mesh stiffness is a function of the mesh phase only, so its time average
must equal the table's phase average within the sampling error of a finite average; Delta a
cannot vanish in a model where the shafts move; observed convergence orders are finite.
"""

import json
import math
import re

import pytest

from exudyn_gearbox.report import build_report

pytestmark = pytest.mark.report

SPEEDS = ("30", "40", "50", "60")


def _no_nan(text: str) -> dict:
    def refuse(name):
        raise ValueError(f"non-finite number {name} in metrics.json")

    return json.loads(text, parse_constant=refuse)


@pytest.fixture(scope="module")
def quick_report(tmp_path_factory):
    out = tmp_path_factory.mktemp("report") / "report"
    fractions = []
    metrics = build_report("default", out_dir=out, jobs=2, quick=True, progress=fractions.append)
    return out, metrics, fractions


def test_folder_structure(quick_report):
    out, metrics, fractions = quick_report
    index = out / "index.html"
    assert index.is_file()
    html = index.read_text(encoding="utf-8")
    assert "http://" not in html and "https://" not in html  # no network assets
    images = re.findall(r'<img src="([^"]+)"', html)
    assert len(images) >= 10
    for src in images:
        path = out / src
        assert path.is_file() and path.stat().st_size > 1000, src
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", src
    # the deviation list links into the copied docs
    assert (out / "docs" / "model.md").is_file()
    assert (out / "docs" / "model.html").is_file()
    assert 'href="docs/model.html#' in html
    # nothing left over beside the report from the temporary build folder
    assert not [p for p in out.parent.iterdir() if p.name.startswith(".report.")]
    assert fractions and fractions[-1] == 1.0 and fractions == sorted(fractions)


def test_metrics_keys(quick_report):
    out, metrics, _ = quick_report
    on_disk = _no_nan((out / "metrics.json").read_text(encoding="utf-8"))
    assert on_disk == metrics
    for key in ("table3", "table4", "fig6", "sidebands", "convergence", "cross_model", "verdicts"):
        assert key in metrics, key
    for s in SPEEDS:
        assert set(metrics["table3"][s]) >= {"delta_a_rms", "misalignment_rms"}
        assert set(metrics["table4"][s]) >= {"fm", "2fm", "bearing", "2bearing"}
    assert set(metrics["fig6"]) >= {
        "delta_a_peaks_per_rev",
        "misalignment_peaks_per_rev",
        "mean_stiffness_coupled_n_per_m",
        "mean_stiffness_decoupled_n_per_m",
    }
    for mode in ("coupled", "decoupled"):
        for s in SPEEDS:
            assert set(metrics["sidebands"][mode][s]) >= {"spacing_hz", "summed_amplitude"}
    allowed = {"reproduced", "partly", "not reproduced", "not available"}
    ids = {v["id"] for v in metrics["verdicts"]}
    assert {"fig6", "fig8", "tables", "fig11", "convergence", "cross_model", "mesh_stiffness", "printed",
            "gear_errors", "two_stage"} <= ids
    for v in metrics["verdicts"]:
        assert set(v) >= {"case", "verdict", "summary"}
        assert v["verdict"] in allowed
        # only the cross-model check may be missing (if the Exudyn backend is absent)
        if v["id"] != "cross_model":
            assert v["verdict"] != "not available", v


def _check_mesh_line_at_order_z1(metrics, z1):
    lines = metrics["spectra"]["fm_line"]
    assert len(lines) == 8
    for run, line in lines.items():
        assert line["teeth_pinion"] == z1
        assert abs(line["peak_bin_hz"] - z1 * line["f_r1_hz"]) <= line["resolution_hz"] + 1e-9, run
        assert abs(line["order"] - z1) <= line["resolution_hz"] / line["f_r1_hz"], run


def test_mesh_line_at_order_23(quick_report):
    """f_m = z1 f_r1: the largest bin near f_m is within one bin of 23 f_r1 at every speed,
    coupled and decoupled, i.e. at order 23 on the order axis."""
    _check_mesh_line_at_order_z1(quick_report[1], 23)


def test_decoupled_mean_stiffness_is_the_table_mean(quick_report):
    _, metrics, _ = quick_report
    f6 = metrics["fig6"]
    err = f6["mean_stiffness_sampling_error_n_per_m"]
    assert 0 < err < 0.05 * f6["mean_stiffness_nominal_table_n_per_m"]
    assert abs(f6["mean_stiffness_decoupled_n_per_m"] - f6["mean_stiffness_nominal_table_n_per_m"]) <= err


def test_delta_a_moves_and_orders_are_finite(quick_report):
    _, metrics, _ = quick_report
    for s in SPEEDS:
        assert metrics["table3"][s]["delta_a_rms"] > 0
        assert metrics["table4"][s]["fm"] > 0
    orders = metrics["convergence"]["orders"]
    assert set(orders) == {"decoupled_rk4", "decoupled_rk4-aligned", "coupled_rk4", "coupled_rk4-aligned"}
    for name, o in orders.items():
        for ch in ("y_pin", "a_r1"):
            assert o[ch] is not None and math.isfinite(o[ch]) and o[ch] > 0, (name, ch)


USER_SET = """
name = "my_gearbox"
[gear]
teeth_pinion = 27
teeth_gear = 77
[operating]
input_speed = 25.0
"""
GENERIC = ("fig8", "convergence", "cross_model", "mesh_stiffness", "flexible_shafts", "gear_errors")
PAPER = ("fig6", "tables", "fig11", "printed")


def test_user_set_builds_every_generic_case(tmp_path):
    """A user's file with other tooth counts and speed: the generic cases are built on it (f_m
    at order z1 = 27 at the speeds 25, 33.3, 41.7, 50 Hz), the paper's cases are not run and say
    why, and the report is labelled with the file's name and what it overrides."""
    toml = tmp_path / "my.toml"
    toml.write_text(USER_SET, encoding="utf-8")
    out = tmp_path / "report"
    metrics = build_report(str(toml), out_dir=out, jobs=2, quick=True)
    verdicts = {v["id"]: v for v in metrics["verdicts"]}
    for cid in GENERIC:
        assert verdicts[cid]["verdict"] in ("reproduced", "partly", "not reproduced"), verdicts[cid]
    for cid in PAPER:
        assert verdicts[cid]["verdict"] == "not run"
        assert "not the paper's case" in verdicts[cid]["summary"]
    assert metrics["paper_case"] is False
    assert metrics["settings"]["speeds_hz"] == pytest.approx([25.0, 100 / 3, 125 / 3, 50.0])
    _check_mesh_line_at_order_z1(metrics, 27)
    label = metrics["parameter_set_label"]
    assert label.startswith("my_gearbox (over default:") and "gear.teeth_pinion" in label
    html = (out / "index.html").read_text(encoding="utf-8")
    assert "my_gearbox" in html and "default (all corrections)" not in html


def test_two_stage_case_meets_its_stated_expectations(quick_report):
    """Issue 24: the two-stage case's four expectations (both mesh lines, sidebands at the middle
    shaft's speed from errors that turn with it, the torque balance to 1 %, the modes on both
    backends), each with its margin as measured (docs: report/cases/two_stage.py)."""
    _, metrics, _ = quick_report
    verdicts = {v["id"]: v for v in metrics["verdicts"]}
    assert verdicts["two_stage"]["verdict"] == "reproduced", verdicts["two_stage"]
    case = metrics["two_stage"]
    assert all(case["checks"].values()), case["checks"]
    for mesh, force in case["mean_forces"].items():
        assert abs(force["relative_difference"]) <= 0.01, (mesh, force)
    assert case["modes"]["worst_relative"] <= 1e-4


def test_runup_case_meets_its_stated_expectations(quick_report):
    """Issue 25: the run-up case's expectations (report/cases/runup.py): the mesh order is z1 =
    23; lines named k f_m at k x 23 within their tolerance, the largest a mesh harmonic (the
    issue's done-means); the frequency spectrum smeared to the chirp estimate; the ordergram's
    off-order content standing in the resonator band of bearing 1."""
    out, metrics, _ = quick_report
    verdicts = {v["id"]: v for v in metrics["verdicts"]}
    assert verdicts["runup"]["verdict"] == "reproduced", verdicts["runup"]
    case = metrics["runup"]
    assert all(case["checks"].values()), case["checks"]
    assert case["mesh_order"] == 23 and case["z1"] == 23
    top = case["largest_line"]
    k = round(top["order"] / 23.0)
    # the done-means: the largest line of a_r1 at a multiple of order 23, named that mesh harmonic
    assert k >= 1 and top["cause"] == ("f_m" if k == 1 else f"{k} f_m")
    assert abs(top["order"] - 23.0 * k) <= case["lines"][str(k)]["tolerance"]
    smear = case["smear"]
    # no line in the swept f_m band: its largest bin is a fraction of the order-23 line (the
    # chirp estimate 2 / (T sqrt(r)) of the ridge's top, 0.062 of it, is 1/6 of the order line)
    assert smear["largest_bin"] < 0.3 * smear["order_23_amplitude"]
    gram = case["ordergram"]
    assert gram["share_in_band"] >= 0.75 and gram["windows"] >= 40  # 52.5 revolutions, windows of 4, hop 1
    for name in ("runup_spectra.png", "runup_ordergram.png"):
        assert (out / name).stat().st_size > 10_000


def test_planetary_case_meets_its_stated_expectations(quick_report):
    """Issue 26: the planetary case's expectations (report/cases/planetary.py): Lin & Parker's
    Table 1 within 0.1 % on both backends (the done-means); Parker's mesh phasing on the sun for
    3, 4 and 5 planets; the ring sensor's lines at f_m + (k0 + j N) f_c and at 2 f_m, f_m itself
    not among them; the mean mesh forces T_sun / (N r_b,sun) within 1 % for every planet count."""
    out, metrics, _ = quick_report
    verdicts = {v["id"]: v for v in metrics["verdicts"]}
    assert verdicts["planetary"]["verdict"] == "reproduced", verdicts["planetary"]
    case = metrics["planetary"]
    assert all(case["checks"].values()), case["checks"]
    assert case["modes"]["worst_relative"] <= 1e-3
    # Parker's rule with z_s = 28: for 4 planets (z_s / N = 7, in phase) the torque carries every
    # harmonic and the force none; the allowed at least 10 x the forbidden for each N
    assert [p["planets"] for p in case["phasing"]] == [3, 4, 5]
    assert all(p["ratio"] >= 10.0 for p in case["phasing"])
    # z_r = 92, N = 3: at f_m the family k = 1 - 3 j (first pair +1, -2), at 2 f_m k = 2 - 3 j (-1, +2):
    # the two largest lines within +-3 f_c are that pair, f_pp = 21 Hz apart, f_m itself far below
    for harmonic, pair in (("1", [1, -2]), ("2", [-1, 2])):
        side = case["sidebands"][harmonic]
        assert sorted(side["two_largest_k"]) == sorted(pair) and side["spacing_hz"] == pytest.approx(21.0)
        assert side["carrier_line_n"] < 0.1 * min(side["measured"][str(k)] for k in pair)
    for f in case["mean_forces"]:
        assert abs(f["worst_relative"]) <= 0.01, f
    assert [round(f["torque_balance_n"], 1) for f in case["mean_forces"]] == [283.8, 212.8, 170.3]
    for name in ("planetary_phasing.png", "planetary_sidebands.png"):
        assert (out / name).stat().st_size > 10_000


#: The generic cases that run on a gear train of several meshes, and those that say why not.
TRAIN_RUNS = ("cross_model", "mesh_stiffness", "two_stage")
TRAIN_SKIPS = ("fig8", "convergence", "flexible_shafts", "gear_errors", "localized_faults")


def test_a_gear_train_as_the_reports_set(tmp_path):
    """``report --params two_stage``: the generic cases that read a train run (the cross-model
    check passes on it, the mesh-stiffness case takes its first mesh), the others and the
    paper's cases are "not run", each saying why in one sentence naming the train."""
    metrics = build_report("two_stage", out_dir=tmp_path / "report", jobs=2, quick=True)
    verdicts = {v["id"]: v for v in metrics["verdicts"]}
    assert metrics["paper_case"] is False and metrics["parameter_set_label"] == "two_stage"
    for cid in TRAIN_RUNS:
        assert verdicts[cid]["verdict"] == "reproduced", verdicts[cid]
    for cid in TRAIN_SKIPS:
        assert verdicts[cid]["verdict"] == "not run", verdicts[cid]
        assert verdicts[cid]["summary"].startswith("not run on the gear train two_stage: ")
    for cid in PAPER:
        assert verdicts[cid]["verdict"] == "not run" and "is a gear train" in verdicts[cid]["summary"]
    assert metrics["job_errors"] == {}
