"""Static HTML for the validation report: one self-contained page, no network assets.

The page is plain HTML with an inline style sheet; figures are PNG files beside it, linked
with relative paths, so the folder can be copied and read offline. A small Markdown
converter renders the project's ``docs/*.md`` pages (headings, paragraphs, lists, tables,
code) so that the deviation list links work offline too.
"""

from __future__ import annotations

import html
import re
from pathlib import Path

VERDICT_CLASSES = {
    "reproduced": "ok",
    "partly": "partly",
    "not reproduced": "no",
    "not available": "na",
    "not run": "na",
}

STYLE = """
body { font-family: -apple-system, "Segoe UI", Helvetica, Arial, sans-serif; margin: 0 auto;
       max-width: 1100px; padding: 0 1.5em 3em; color: #222; line-height: 1.45; }
h1 { margin-top: 1.2em; }
h2 { border-bottom: 2px solid #ddd; padding-bottom: .2em; margin-top: 2.2em; }
h3 { margin-top: 1.4em; }
table { border-collapse: collapse; margin: .6em 0 1.2em; font-size: 0.92em; }
th, td { border: 1px solid #ccc; padding: .25em .6em; text-align: right; vertical-align: top; }
th { background: #f3f3f3; }
td.text, th.text { text-align: left; }
caption { caption-side: top; text-align: left; font-weight: bold; padding: .3em 0; }
figure { margin: 1em 0 1.6em; }
figure img { max-width: 100%; border: 1px solid #eee; }
figcaption { font-size: 0.9em; color: #444; margin-top: .3em; }
.verdict { display: inline-block; padding: .05em .55em; border-radius: .6em; font-weight: bold;
           font-size: 0.9em; white-space: nowrap; }
.verdict.ok { background: #d7f0d3; color: #1d5e16; }
.verdict.partly { background: #fbeec5; color: #7a5600; }
.verdict.no { background: #f7d4d2; color: #8a1c14; }
.verdict.na { background: #e4e4e4; color: #444; }
.claim { background: #f6f8fa; border-left: 4px solid #8aa4c8; padding: .4em .9em; margin: .6em 0; }
.found { border-left: 4px solid #c8c8c8; padding: .1em .9em; margin: .6em 0; }
.meta { color: #555; font-size: 0.9em; }
code, pre { font-family: Menlo, Consolas, monospace; font-size: 0.9em; background: #f4f4f4; }
pre { padding: .6em; overflow-x: auto; }
nav ol { columns: 2; }
"""


class Raw(str):
    """A string that is already HTML (not escaped again)."""


def esc(value) -> str:
    """HTML-escape ``value`` unless it is :class:`Raw`."""
    if isinstance(value, Raw):
        return str(value)
    return html.escape(str(value), quote=True)


def verdict_badge(verdict: str) -> Raw:
    cls = VERDICT_CLASSES.get(verdict, "na")
    return Raw(f'<span class="verdict {cls}">{esc(verdict)}</span>')


def table(header, rows, caption: str | None = None, text_columns=(0,)) -> str:
    """An HTML table; columns in ``text_columns`` are left-aligned."""
    out = ["<table>"]
    if caption:
        out.append(f"<caption>{esc(caption)}</caption>")
    out.append(
        "<tr>"
        + "".join(f'<th class="{"text" if i in text_columns else ""}">{esc(h)}</th>' for i, h in enumerate(header))
        + "</tr>"
    )
    for row in rows:
        out.append(
            "<tr>"
            + "".join(f'<td class="{"text" if i in text_columns else ""}">{esc(c)}</td>' for i, c in enumerate(row))
            + "</tr>"
        )
    out.append("</table>")
    return "\n".join(out)


def figure(src: str, caption: str) -> str:
    return f'<figure><img src="{esc(src)}" alt="{esc(caption)}"><figcaption>{esc(caption)}</figcaption></figure>'


def paragraphs(texts) -> str:
    return "\n".join(f"<p>{esc(t)}</p>" for t in texts)


def case_section(case) -> str:
    """One case (a :class:`~exudyn_gearbox.report.protocol.CaseResult`): title with verdict,
    the paper's claim, the findings, tables, figures, the time it took."""
    verdict = case.verdict
    badge = verdict_badge(verdict) if verdict else ""
    parts = [f'<h2 id="{esc(case.id)}">{esc(case.title)} {badge}</h2>']
    if case.claim:
        parts.append(f'<div class="claim"><b>Claim.</b> {esc(case.claim)}</div>')
    lead = f"<b>Verdict: {esc(verdict)}.</b> " if verdict else ""
    parts.append(f'<div class="found"><p>{lead}{esc(case.summary)}</p>{paragraphs(case.findings)}</div>')
    for t in case.tables:
        parts.append(table(t.header, t.rows, t.caption, tuple(t.text_columns)))
    for f in case.figures:
        parts.append(figure(f.file, f.caption))
    for extra in case.html:
        parts.append(str(extra))
    if case.time_s:
        parts.append(f'<p class="meta">Time: {esc(time_text(case.time_s))}.</p>')
    return "\n".join(parts)


def time_text(time_s: dict) -> str:
    """``simulations 12.3 s (worker wall time), evaluation and figures 1.2 s``."""
    sim, ev = time_s.get("simulations"), time_s.get("evaluate_render")
    parts = []
    if sim:
        parts.append(f"simulations {sim:.1f} s (summed worker wall time; runs shared with other cases included)")
    if ev is not None:
        parts.append(f"evaluation and figures {ev:.1f} s")
    return ", ".join(parts) or "none"


def page(title: str, body: str) -> str:
    return (
        '<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
        f"<title>{esc(title)}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n"
        f"{body}\n</body>\n</html>\n"
    )


def write_index(path: Path, title: str, intro: list[str], cases: list, meta_rows) -> Path:
    """Write ``index.html``: summary table of verdicts, then one section per case."""
    body = [f"<h1>{esc(title)}</h1>", paragraphs(intro)]
    body.append(table(["setting", "value"], meta_rows, caption="Build", text_columns=(0, 1)))
    rows = [(Raw(f'<a href="#{esc(c.id)}">{esc(c.title)}</a>'), verdict_badge(c.verdict) if c.verdict else "",
             c.summary) for c in cases]
    body.append(table(["case", "verdict", "summary"], rows, caption="Verdicts", text_columns=(0, 1, 2)))
    body.extend(case_section(c) for c in cases)
    path.write_text(page(title, "\n".join(body)), encoding="utf-8")
    return path


# --- a small Markdown renderer for the project's docs ----------------------------------


def _slug(text: str) -> str:
    s = re.sub(r"[^\w\s-]", "", text.lower()).strip()
    return re.sub(r"[\s]+", "-", s)


def inline_markdown(text: str) -> str:
    """Inline Markdown: code, bold, italics, links (``.md`` targets become ``.html``).

    Code spans are set aside first (as placeholders), so bold or italics may enclose them.
    """
    codes: list[str] = []

    def keep(m):
        codes.append(f"<code>{html.escape(m.group(1))}</code>")
        return f"\x00{len(codes) - 1}\x00"

    s = re.sub(r"`([^`]*)`", keep, text)
    s = html.escape(s, quote=False)
    s = re.sub(r"\*\*(.+?)\*\*", r"<b>\1</b>", s)
    s = re.sub(r"(?<![\w*])\*(?![\s*])(.+?)(?<![\s*])\*(?![\w*])", r"<i>\1</i>", s)

    def link(m):
        target = m.group(2)
        if not re.match(r"[a-z]+:", target):
            target = re.sub(r"\.md(#|$)", r".html\1", target)
        return f'<a href="{html.escape(target, quote=True)}">{m.group(1)}</a>'

    s = re.sub(r"\[([^\]]+)\]\(([^)\s]+)\)", link, s)
    return re.sub("\x00(\\d+)\x00", lambda m: codes[int(m.group(1))], s)


def markdown_to_html(text: str) -> tuple[str, list[tuple[int, str, str]]]:
    """Render a Markdown subset; returns (html, headings as (level, text, anchor))."""
    lines = text.splitlines()
    out: list[str] = []
    headings: list[tuple[int, str, str]] = []
    i = 0
    para: list[str] = []

    def flush():
        if para:
            out.append("<p>" + inline_markdown(" ".join(para)) + "</p>")
            para.clear()

    while i < len(lines):
        line = lines[i]
        stripped = line.strip()
        if stripped.startswith("```"):
            flush()
            i += 1
            code = []
            while i < len(lines) and not lines[i].strip().startswith("```"):
                code.append(lines[i])
                i += 1
            out.append("<pre>" + html.escape("\n".join(code)) + "</pre>")
            i += 1
            continue
        m = re.match(r"^(#{1,6})\s+(.*)$", stripped)
        if m:
            flush()
            level, title = len(m.group(1)), m.group(2).strip()
            anchor = _slug(title)
            headings.append((level, title, anchor))
            out.append(f'<h{level} id="{anchor}">{inline_markdown(title)}</h{level}>')
            i += 1
            continue
        if stripped.startswith("|"):
            flush()
            rows = []
            while i < len(lines) and lines[i].strip().startswith("|"):
                cells = [c.strip() for c in lines[i].strip().strip("|").split("|")]
                if not all(re.fullmatch(r":?-{2,}:?", c) for c in cells if c):
                    rows.append(cells)
                i += 1
            if rows:
                width = len(rows[0])
                # a '|' inside a cell splits it: give the surplus back to the last column
                rows = [r[: width - 1] + [" | ".join(r[width - 1 :])] if len(r) > width else r for r in rows]
                t = [
                    "<table>",
                    "<tr>" + "".join(f'<th class="text">{inline_markdown(c)}</th>' for c in rows[0]) + "</tr>",
                ]
                for r in rows[1:]:
                    t.append("<tr>" + "".join(f'<td class="text">{inline_markdown(c)}</td>' for c in r) + "</tr>")
                t.append("</table>")
                out.append("\n".join(t))
            continue
        m = re.match(r"^(\s*)([-*]|\d+\.)\s+(.*)$", line)
        if m:
            flush()
            ordered = m.group(2)[0].isdigit()
            tag = "ol" if ordered else "ul"
            items = []
            while i < len(lines):
                m = re.match(r"^(\s*)([-*]|\d+\.)\s+(.*)$", lines[i])
                if m:
                    items.append(m.group(3))
                elif lines[i].strip() and lines[i].startswith((" ", "\t")) and items:
                    items[-1] += " " + lines[i].strip()
                else:
                    break
                i += 1
            out.append(f"<{tag}>" + "".join(f"<li>{inline_markdown(it)}</li>" for it in items) + f"</{tag}>")
            continue
        if not stripped:
            flush()
            i += 1
            continue
        if line.startswith("    ") and not para:
            code = []
            while i < len(lines) and (lines[i].startswith("    ") or not lines[i].strip()):
                code.append(lines[i][4:])
                i += 1
            out.append("<pre>" + html.escape("\n".join(code).rstrip()) + "</pre>")
            continue
        para.append(stripped)
        i += 1
    flush()
    return "\n".join(out), headings


def write_markdown_page(md_path: Path, out_path: Path, back_link: str = "index.html") -> list:
    """Render ``md_path`` to ``out_path``; returns its headings."""
    body, headings = markdown_to_html(md_path.read_text(encoding="utf-8"))
    title = headings[0][1] if headings else md_path.stem
    nav = (
        f'<p class="meta"><a href="{esc(back_link)}">back to the report</a> | '
        f'source: <a href="{esc(md_path.name)}">{esc(md_path.name)}</a></p>'
    )
    out_path.write_text(page(title, nav + body), encoding="utf-8")
    return headings
