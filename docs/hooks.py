"""MkDocs hooks of the documentation site (declared in ``mkdocs.yml``).

* **Gallery.** Every ``docs/gallery/*.py`` is run, each in a process of its own with the
  Agg backend, and becomes the page ``gallery/NAME.md``: its code, what it printed and the
  figures it drew, cell by cell. A script that raises, or runs longer than
  ``GALLERY_TIMEOUT_S``, fails the build. ``gallery/index.md`` lists them all.
* **API reference.** Every page ``reference/NAME.md`` named in the navigation that does not
  exist is written as ``::: NAME`` for mkdocstrings; ``reference/railride.md`` is the
  package docstring and a table of the top-level names.

A gallery script is plain Python. Its module docstring gives the title (first line) and an
introduction in Markdown; a line ``# %%`` starts a new cell, the comment lines right after
it are that cell's text in Markdown (``# %% Heading`` also gives it a heading). Figures
left open at the end of a cell are shown after it and closed.

The runner side of this file (``python docs/hooks.py SCRIPT OUTDIR``) is what executes a
script: it writes ``manifest.json`` and the PNG files into ``OUTDIR``.
"""

from __future__ import annotations

import ast
import contextlib
import hashlib
import io
import json
import logging
import os
import re
import subprocess
import sys
import tempfile
import time
import traceback
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

#: Longest a gallery script may run [s] before it fails the build.
GALLERY_TIMEOUT_S = 120.0
#: Resolution of the gallery figures [dots per inch].
FIGURE_DPI = 90

_CELL = re.compile(r"^# %%(.*)$")
log = logging.getLogger("mkdocs.hooks.railride")


# --------------------------------------------------------------------------- runner


def _split_cells(source: str) -> tuple[str, str, list[dict[str, Any]]]:
    """Title, introduction and cells (heading, text, code, first line) of a script."""
    tree = ast.parse(source)
    doc = ast.get_docstring(tree) or ""
    title, _, intro = doc.partition("\n")
    lines = source.splitlines()
    start = 0
    if tree.body and isinstance(tree.body[0], ast.Expr) and doc:
        start = tree.body[0].end_lineno or 0
    cells: list[dict[str, Any]] = []
    current: dict[str, Any] = {"heading": "", "lines": [], "first": start + 1}
    for i in range(start, len(lines)):
        m = _CELL.match(lines[i])
        if m:
            cells.append(current)
            current = {"heading": m.group(1).strip(), "lines": [], "first": i + 2}
        else:
            current["lines"].append(lines[i])
    cells.append(current)
    out = []
    for c in cells:
        body = c["lines"]
        text: list[str] = []
        k = 0
        if c is not cells[0]:  # the comment lines right after "# %%" are its text
            while k < len(body) and body[k].startswith("#"):
                text.append(body[k][2:] if body[k].startswith("# ") else body[k][1:])
                k += 1
        rest = body[k:]
        leading = next((j for j, line in enumerate(rest) if line.strip()), len(rest))
        code = "\n".join(rest[leading:]).rstrip()
        first = c["first"] + k + leading
        if c["heading"] or "".join(text).strip() or code:
            out.append({"heading": c["heading"], "text": "\n".join(text).strip(),
                        "code": code, "first_line": first})
    return title.strip(), intro.strip(), out


def run_script(script: Path, outdir: Path) -> None:
    """Run ``script`` cell by cell; write its figures and ``manifest.json`` to ``outdir``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    source = script.read_text(encoding="utf-8")
    title, intro, cells = _split_cells(source)
    namespace: dict[str, Any] = {"__name__": "__main__", "__file__": str(script)}
    n_figures = 0
    t0 = time.perf_counter()
    for cell in cells:
        buffer = io.StringIO()
        images: list[str] = []
        if cell["code"]:
            code = compile("\n" * (cell["first_line"] - 1) + cell["code"], str(script), "exec")
            with contextlib.redirect_stdout(buffer), contextlib.redirect_stderr(buffer):
                exec(code, namespace)
            for num in plt.get_fignums():
                n_figures += 1
                name = f"{script.stem}_{n_figures}.png"
                plt.figure(num).savefig(outdir / name, dpi=FIGURE_DPI, bbox_inches="tight")
                images.append(name)
            plt.close("all")
        cell["output"] = buffer.getvalue()
        cell["images"] = images
    manifest = {"title": title, "intro": intro, "cells": cells,
                "seconds": time.perf_counter() - t0}
    (outdir / "manifest.json").write_text(json.dumps(manifest), encoding="utf-8")


# --------------------------------------------------------------------------- gallery

_cache: dict[str, dict[str, Any]] = {}


def _execute(script: Path) -> dict[str, Any]:
    """Run ``script`` in a process of its own; its manifest with the figures' bytes."""
    key = hashlib.sha256(script.read_bytes()).hexdigest()
    if key in _cache:  # `mkdocs serve` rebuilds: an unchanged script is not run again
        return _cache[key]
    with tempfile.TemporaryDirectory(prefix="railride-gallery-") as tmp:
        env = {**os.environ, "MPLBACKEND": "Agg"}
        t0 = time.perf_counter()
        try:
            proc = subprocess.run(
                [sys.executable, str(Path(__file__).resolve()), str(script), tmp],
                cwd=tmp, env=env, capture_output=True, text=True, timeout=GALLERY_TIMEOUT_S,
            )
        except subprocess.TimeoutExpired as exc:
            raise _error(f"gallery example {script.name} ran longer than "
                         f"{GALLERY_TIMEOUT_S:g} s") from exc
        if proc.returncode != 0:
            raise _error(f"gallery example {script.name} failed (exit status "
                         f"{proc.returncode}):\n{proc.stdout[-3000:]}{proc.stderr[-3000:]}")
        manifest = json.loads((Path(tmp) / "manifest.json").read_text(encoding="utf-8"))
        manifest["wall_seconds"] = time.perf_counter() - t0
        manifest["png"] = {
            name: (Path(tmp) / name).read_bytes()
            for cell in manifest["cells"] for name in cell["images"]
        }
    _cache[key] = manifest
    return manifest


def _error(message: str) -> Exception:
    from mkdocs.exceptions import PluginError

    return PluginError(message)


def _fence(text: str, lang: str) -> str:
    ticks = "````" if "```" in text else "```"
    return f"{ticks}{lang}\n{text.rstrip()}\n{ticks}\n"


def _page(script: Path, m: dict[str, Any]) -> str:
    parts = [f"# {m['title']}\n", m["intro"] + "\n" if m["intro"] else "",
             f"The script: [{script.name}]({script.name}) (ran in {m['seconds']:.1f} s "
             "when this page was built).\n"]
    for cell in m["cells"]:
        if cell["heading"]:
            parts.append(f"## {cell['heading']}\n")
        if cell["text"]:
            parts.append(cell["text"] + "\n")
        if cell["code"]:
            parts.append(_fence(cell["code"], "python"))
        if cell["output"].strip():
            parts.append(_fence(cell["output"], 'text title="printed"'))
        for k, name in enumerate(cell["images"], 1):
            caption = f"{m['title']}: figure {k} of this step"
            parts.append(f"![{caption}]({name})\n")
    return "\n".join(p for p in parts if p)


def _index(entries: list[tuple[Path, dict[str, Any]]]) -> str:
    lines = ["# Gallery\n",
             "Worked examples, each a Python script run when this site is built: what is "
             "shown is what the code printed and drew with this version of railride. "
             "Each page links its script; run one with `.venv/bin/python SCRIPT.py` "
             "(add `plt.show()` for the figures in a window).\n"]
    for script, m in entries:
        summary = m["intro"].split("\n\n")[0].replace("\n", " ")
        lines.append(f"## [{m['title']}]({script.stem}.md)\n\n{summary}\n")
        first = next((c["images"][0] for c in m["cells"] if c["images"]), None)
        if first:
            lines.append(f"[![{m['title']}]({first}){{ width=\"360\" }}]({script.stem}.md)\n")
    return "\n".join(lines)


def _gallery(files: Any, config: Any) -> None:
    from mkdocs.structure.files import File

    listed = _nav_pages(config["nav"])
    scripts = sorted((Path(config["docs_dir"]) / "gallery").glob("*.py"))
    missing = [s.name for s in scripts if f"gallery/{s.stem}.md" not in listed]
    if missing:
        raise _error(f"gallery examples not in the navigation of mkdocs.yml: {missing}")
    if not scripts:
        return
    scripts.sort(key=lambda s: listed.index(f"gallery/{s.stem}.md"))  # as in the navigation
    t0 = time.perf_counter()
    with ThreadPoolExecutor(max_workers=min(2, os.cpu_count() or 1)) as pool:
        manifests = list(pool.map(_execute, scripts))
    for script, m in zip(scripts, manifests, strict=True):
        log.info("gallery: %s ran in %.1f s", script.name, m["wall_seconds"])
        files.append(File.generated(config, f"gallery/{script.stem}.md",
                                    content=_page(script, m)))
        for name, data in m["png"].items():
            files.append(File.generated(config, f"gallery/{name}", content=data))
    files.append(File.generated(config, "gallery/index.md",
                                content=_index(list(zip(scripts, manifests, strict=True)))))
    log.info("gallery: %d examples in %.1f s", len(scripts), time.perf_counter() - t0)


# --------------------------------------------------------------------------- reference


def _nav_pages(nav: Any) -> list[str]:
    if isinstance(nav, str):
        return [nav]
    if isinstance(nav, dict):
        return [p for v in nav.values() for p in _nav_pages(v)]
    if isinstance(nav, list):
        return [p for v in nav for p in _nav_pages(v)]
    return []


def _summary(doc: str | None) -> str:
    """The first paragraph of a docstring, on one line, for a table cell."""
    first = (doc or "").strip().split("\n\n")[0]
    return _clean_rst(" ".join(first.split())).replace("|", "&#124;")


def _clean_rst(text: str) -> str:
    """Sphinx roles and footnote references as plain Markdown."""
    text = re.sub(r":[a-z]+:`~?([^`]+)`", lambda m: f"`{m.group(1)}`", text)
    return re.sub(r"\[(\d+)\]_", r"[\1]", text)


def _top_level() -> str:
    """The page of the package: its docstring and where each top-level name lives."""
    import railride

    rows = ["| name | defined in | what |", "|---|---|---|"]
    for name in railride.__all__:
        module, attr = railride._LAZY[name]  # where the lazy import finds it
        where = f"railride.{module}"
        obj = getattr(railride, name)
        if attr is None:
            rows.append(f"| [`{name}`]({where}.md) | `{where}` | the module: "
                        f"{_summary(obj.__doc__)} |")
        elif isinstance(obj, type) or callable(obj):
            rows.append(f"| [`{name}`][{where}.{attr}] | `{where}` | "
                        f"{_summary(obj.__doc__)} |")
        else:  # a constant: documented in its module's docstring or source
            rows.append(f"| [`{name}`]({where}.md) | `{where}` | "
                        f"a `{type(obj).__name__}` |")
    return ("::: railride\n    options:\n      members: false\n\n"
            "## Top-level names\n\n`import railride` gives these names (each is loaded on "
            "first use); the link leads to its documentation in the module that defines "
            "it.\n\n" + "\n".join(rows) + "\n")


_ROLE = re.compile(r":(?:py:)?[a-z]+:<code>~?([^<]*)</code>")


def on_page_content(html: str, page: Any, **kwargs: Any) -> str:
    """Sphinx markup of the docstrings (roles, footnotes, ``::``) as plain text on API pages."""
    if not page.file.src_uri.startswith("reference/"):
        return html
    html = _ROLE.sub(lambda m: f"<code>{m.group(1)}</code>", html)
    html = re.sub(r"\[(\d+)\]_", r"[\1]", html)
    html = re.sub(r"::</p>", ":</p>", html)  # reST's literal-block marker
    return re.sub(r"<p>\.\. \[(\d+)\]", r"<p>[\1]", html)


def _reference(files: Any, config: Any) -> None:
    from mkdocs.structure.files import File

    for page in _nav_pages(config["nav"]):
        if not page.startswith("reference/") or files.get_file_from_path(page):
            continue
        module = page.removeprefix("reference/").removesuffix(".md")
        body = _top_level() if module == "railride" else f"::: {module}\n"
        content = f"---\ntitle: {module}\n---\n\n{body}"
        files.append(File.generated(config, page, content=content))


# --------------------------------------------------------------------------- hooks

#: The site's own style: a wider page, so that code of 100 columns fits.
STYLESHEET = ("assets/railride.css", ".md-grid { max-width: 1440px; }\n")


def on_config(config: Any) -> Any:
    """Add the site's stylesheet."""
    config["extra_css"].append(STYLESHEET[0])
    return config


def on_files(files: Any, config: Any) -> Any:
    """Add the stylesheet, the gallery's pages and figures and the API reference pages."""
    from mkdocs.structure.files import File

    files.append(File.generated(config, STYLESHEET[0], content=STYLESHEET[1]))
    _reference(files, config)
    _gallery(files, config)
    return files


if __name__ == "__main__":
    try:
        run_script(Path(sys.argv[1]).resolve(), Path(sys.argv[2]))
    except Exception:
        traceback.print_exc()
        sys.exit(1)
