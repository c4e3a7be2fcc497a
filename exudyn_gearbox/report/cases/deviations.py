"""The deviation list: the sections of ``docs/model.md``, linked into the copy of the docs that
the report folder holds. The docs are package data (``exudyn_gearbox/report/docs`` is a link to
the repository's ``docs/`` that the build copies into the package), so an installed package
reads no file outside itself."""

from __future__ import annotations

import shutil
from importlib import resources

from exudyn_gearbox.report.protocol import CaseResult

ID = "deviations"
TITLE = "Deviations from the printed paper"
PAPER = False


def run(ctx):
    return []


def docs_folder():
    """The packaged docs (a :class:`importlib.resources` traversable), or None if absent."""
    folder = resources.files("exudyn_gearbox.report").joinpath("docs")
    return folder if folder.joinpath("model.md").is_file() else None


def copy_docs(out_dir) -> list:
    """Copy the packaged ``*.md`` into ``out_dir/docs``, render each to HTML; headings of model.md."""
    from exudyn_gearbox.report import html as html_writer

    src = docs_folder()
    if src is None:
        return []
    target = out_dir / "docs"
    target.mkdir()
    headings = []
    for md in sorted((p for p in src.iterdir() if p.name.endswith(".md")), key=lambda p: p.name):
        with resources.as_file(md) as path:
            shutil.copyfile(path, target / md.name)
        h = html_writer.write_markdown_page(target / md.name, target / (md.name[:-3] + ".html"),
                                            back_link="../index.html")
        if md.name == "model.md":
            headings = h
    return headings


def evaluate(ctx, outputs) -> CaseResult:
    from exudyn_gearbox.report.html import Raw, esc, inline_markdown

    headings = copy_docs(ctx.out_dir)
    if not headings:
        return CaseResult(ID, TITLE, summary="docs/model.md is not in the installed package")
    page = "docs/model.html"
    items = "".join(f'<li><a href="{esc(page)}#{esc(anchor)}">{inline_markdown(text)}</a></li>'
                    for level, text, anchor in headings if level == 2)
    return CaseResult(
        ID, TITLE, summary="every place where the code does not do what the paper prints, with the reason and the "
        "switch that restores the printed behaviour (docs/model.md, copied into this folder)",
        html=[Raw(f'<ul>{items}</ul><p>Full page: <a href="{esc(page)}">{esc(page)}</a> '
                  "(the Markdown source is beside it).</p>")],
        metrics={"sections": [text for level, text, _ in headings if level == 2]})


def render(ctx, outputs, result):
    return []
