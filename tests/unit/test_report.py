"""The validation report's fast parts: refusing a non-empty folder, replacing a folder whole,
the markdown renderer, refusing --force into a folder the report did not write or the current
folder, the folder's mode. The quick report build itself is in ``tests/report`` (marker ``report``)."""

import os

import pytest

from exudyn_gearbox.errors import GearboxError
from exudyn_gearbox.report import _replace_dir, build_report


def test_refuses_a_non_empty_folder(tmp_path):
    out = tmp_path / "r"
    out.mkdir()
    (out / "keep.txt").write_text("x")
    with pytest.raises(GearboxError, match="not empty"):
        build_report("default", out_dir=out, quick=True)
    assert (out / "keep.txt").read_text() == "x"


def test_replace_dir_replaces_whole(tmp_path):
    old = tmp_path / "report"
    old.mkdir()
    (old / "stale.png").write_bytes(b"old")
    new = tmp_path / ".report.new"
    new.mkdir()
    (new / "index.html").write_text("new")
    _replace_dir(new, old)
    assert sorted(p.name for p in old.iterdir()) == ["index.html"]
    assert not new.exists()
    assert [p.name for p in tmp_path.iterdir()] == ["report"]


def test_markdown_renderer():
    from exudyn_gearbox.report.html import inline_markdown, markdown_to_html

    assert inline_markdown("**bold `code`** and [doc](model.md#x)") == (
        '<b>bold <code>code</code></b> and <a href="model.html#x">doc</a>'
    )
    body, headings = markdown_to_html("# Title\n\n## 1. Part `a`\n\n| a | b |\n|---|---|\n| 1 | x | y |\n")
    assert headings == [(1, "Title", "title"), (2, "1. Part `a`", "1-part-a")]
    assert '<h2 id="1-part-a">1. Part <code>a</code></h2>' in body
    assert '<td class="text">x | y</td>' in body


def _fake_case(case_id, paper=False, fn=None, fail=False):
    """A case module of the protocol (report/protocol.py) without simulations."""
    from types import SimpleNamespace

    from exudyn_gearbox.report.protocol import CaseResult, Figure, Task

    def evaluate(ctx, outputs):
        if fail:
            raise RuntimeError("broken")
        return CaseResult(case_id, case_id.upper(), verdict="reproduced", summary=str(sorted(outputs.values())))

    return SimpleNamespace(ID=case_id, TITLE=case_id.upper(), PAPER=paper,
                           run=lambda ctx: [Task((case_id,), fn or pow, (2, 3))],
                           evaluate=evaluate, render=lambda ctx, outputs, result: [Figure("f.png", "c")])


def _boom(*_):
    raise ValueError("no run")


def test_run_cases_protocol(tmp_path):
    """A paper case on a set that is not the paper's case is "not run" with the reason; a
    failed task or a raising case is "not available" with the error; the others are built
    from their own outputs, with their times."""
    from exudyn_gearbox.parameters import load_run
    from exudyn_gearbox.report.context import ReportContext, ReportSettings, is_paper_case, set_label
    from exudyn_gearbox.report.runner import run_cases
    from exudyn_gearbox.simulation import with_overrides

    setup = with_overrides(load_run("default"), {"gear.teeth_pinion": 25})
    assert not is_paper_case(setup) and is_paper_case(load_run("default"))
    assert not is_paper_case(with_overrides(load_run("default"), t_end=1.0))  # a changed solver setting too
    assert set_label(setup) == "default (over default: gear.teeth_pinion)"
    ctx = ReportContext(setup, ReportSettings.quick_settings(), tmp_path, False, set_label(setup))
    assert ctx.params is setup.params
    cases = [_fake_case("a"), _fake_case("p", paper=True), _fake_case("b", fn=_boom), _fake_case("c", fail=True)]
    results, outputs = run_cases(ctx, cases, workers=1)
    by = {r.id: r for r in results}
    assert by["a"].verdict == "reproduced" and by["a"].summary == "[8]" and by["a"].figures[0].file == "f.png"
    assert set(by["a"].time_s) == {"simulations", "evaluate_render"}
    assert by["p"].verdict == "not run" and "not the paper's case" in by["p"].summary
    assert by["b"].verdict == "not available" and "ValueError: no run" in by["b"].summary
    assert by["c"].verdict == "not available" and "RuntimeError: broken" in by["c"].summary
    assert ("p",) not in outputs


def test_legacy_case_adapter(tmp_path):
    """A case function in the old dict form becomes a CaseResult with typed tables and figures."""
    from types import SimpleNamespace

    from exudyn_gearbox.report.protocol import LegacyCase

    def old(value, out_dir):
        return {"id": "old", "title": "Old", "claim": "c", "verdict": "partly", "summary": f"v = {value}",
                "findings": ["f"], "tables": [{"caption": "t", "header": ("a",), "rows": [(1,)]}],
                "figures": [{"file": "x.png", "caption": "x"}], "metrics": {"v": value}}

    case = LegacyCase("old", "Old", old, args=lambda ctx, outputs: (outputs[("k",)],))
    ctx = SimpleNamespace(out_dir=tmp_path)
    result = case.evaluate(ctx, {("k",): 7})
    assert (result.id, result.verdict, result.summary, result.metrics) == ("old", "partly", "v = 7", {"v": 7})
    assert result.tables[0].header == ("a",) and result.tables[0].text_columns == (0,)
    assert case.render(ctx, {}, result)[0].file == "x.png"


# --- the report folder (bad-input audit, issue 21): --force replaces only a report's folder ---
def _fake_report(folder):
    """A folder as a build leaves it: files, a subfolder, the marker listing them."""
    from exudyn_gearbox.report import _write_marker

    (folder / "docs").mkdir(parents=True)
    (folder / "index.html").write_text("report")
    (folder / "docs" / "model.html").write_text("doc")
    _write_marker(folder)
    return folder


def test_force_refuses_a_folder_the_report_did_not_write(tmp_path):
    out = tmp_path / "nonempty"
    out.mkdir()
    (out / "important.txt").write_text("keep")
    with pytest.raises(GearboxError, match="is not a report folder"):
        build_report("default", out_dir=out, quick=True, force=True)
    assert [p.name for p in out.iterdir()] == ["important.txt"]


def test_force_refuses_a_report_folder_with_files_of_the_user(tmp_path):
    from exudyn_gearbox.report import check_report_folder

    out = _fake_report(tmp_path / "report")
    assert check_report_folder(out, force=True) == out  # only what the build wrote: replaced
    (out / "docs" / "notes.txt").write_text("mine")
    with pytest.raises(GearboxError, match=r"holds 1 entry the report did not write \(docs/notes.txt\)"):
        check_report_folder(out, force=True)


@pytest.mark.parametrize("given", [".", "..", "{cwd}"])
def test_the_current_folder_is_refused_before_any_work(tmp_path, monkeypatch, capsys, given):
    from exudyn_gearbox.cli import main

    scratch = tmp_path / "scratch"
    scratch.mkdir()
    (scratch / "a.txt").write_text("x")
    monkeypatch.chdir(scratch)
    assert main(["report", "--quick", "--out", given.format(cwd=scratch), "--force"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "is the current folder or holds it" in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["scratch"]
    assert [p.name for p in scratch.iterdir()] == ["a.txt"]


@pytest.mark.parametrize("umask, mode", [(0o077, 0o700), (0o022, 0o755)])
def test_the_report_folder_follows_the_umask(tmp_path, umask, mode):
    new = tmp_path / ".report.new"
    new.mkdir()
    old = os.umask(umask)
    try:
        _replace_dir(new, tmp_path / "report")
    finally:
        os.umask(old)
    assert (tmp_path / "report").stat().st_mode & 0o777 == mode
