"""MkDocs hooks: the pages that are generated at build time, so that none can go stale.

* ``index.md`` from README.md (links into docs/ rewritten), ``changelog.md`` from CHANGELOG.md;
* ``api/*.md``: the API reference, one page per subpackage, listing every public name
  (``docs/_scripts/public_names.py``) as a mkdocstrings ``:::`` block rendered from its
  numpydoc docstring;
* ``examples/index.md``: the notebook gallery, one entry per ``docs/examples/*.ipynb``
  (rendered, not executed, by mkdocs-jupyter);
* the nav of mkdocs.yml is kept to the pages that exist; a page of docs/ that the nav does
  not list is appended under "More", and every notebook under "Notebook gallery".
"""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path
from typing import Any

from mkdocs.plugins import event_priority

HERE = Path(__file__).resolve().parent
DOCS = HERE.parent
ROOT = DOCS.parent
if str(ROOT / "src") not in sys.path:
    sys.path.insert(0, str(ROOT / "src"))


def _names_module() -> Any:
    import importlib.util

    spec = importlib.util.spec_from_file_location("_airtank_public_names", HERE / "public_names.py")
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod  # dataclasses look the module up
    spec.loader.exec_module(mod)
    return mod

GENERATED = {"index.md", "changelog.md", "api/index.md", "examples/index.md"}


def _api_pages() -> dict[str, str]:
    pn_mod = _names_module()
    PAGES = pn_mod.PAGES
    names = pn_mod.public_names()
    by_page: dict[str, dict[str, list[str]]] = {}
    for pn in names:
        by_page.setdefault(pn.page, {}).setdefault(pn.module, []).append(pn.name)
    pages: dict[str, str] = {}
    index = [
        "# API reference",
        "",
        "Generated at build time from the `__all__` of `airtank` and of each public module, and",
        "rendered from the numpydoc docstrings (parameters with units in brackets, returns, the",
        "review's equation or the source, and an example that runs as a doctest in `make test`).",
        f"{len(names)} public names.",
        "",
        "| page | modules | names |",
        "| --- | --- | --- |",
    ]
    for page, title in PAGES.items():
        mods = by_page.get(page)
        if not mods:
            continue
        lines = [f"# {title}", ""]
        for mod, members in sorted(mods.items()):
            lines += [
                f"## `{mod}`",
                "",
                f"::: {mod}",
                "    options:",
                "      show_root_heading: false",
                "      show_root_toc_entry: false",
                f"      members: {json.dumps(sorted(members))}",
                "",
            ]
        pages[f"api/{page}.md"] = "\n".join(lines)
        n = sum(len(m) for m in mods.values())
        index.append(f"| [{title}]({page}.md) | {len(mods)} | {n} |")
    pages["api/index.md"] = "\n".join(index) + "\n"
    return pages


def _index_page() -> str:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    text = re.sub(r"\]\(docs/", "](", text)
    text = text.replace("](CHANGELOG.md)", "](changelog.md)")
    # links to repository files outside docs/ are not pages of the site: keep their text
    text = re.sub(r"\[([^\]]*)\]\((?!https?:|#|[\w./-]+\.(?:md|png|ipynb)\b)([^)]*)\)", r"\1 (`\2`)", text)
    return text


def _gallery() -> str:
    lines = [
        "# Notebook gallery",
        "",
        "Worked studies as Jupyter notebooks (in `docs/examples/`).  The site shows them as they",
        "were saved; the test suite executes them.",
        "",
    ]
    nbs = sorted((DOCS / "examples").glob("*.ipynb"))
    for nb in nbs:
        title = nb.stem.replace("-", " ").capitalize()
        try:
            cells = json.loads(nb.read_text(encoding="utf-8"))["cells"]
            first = next(c for c in cells if c["cell_type"] == "markdown")
            src = "".join(first["source"]).strip().splitlines()
            head = next((s for s in src if s.startswith("#")), None)
            if head:
                title = head.lstrip("# ").strip()
        except (ValueError, KeyError, StopIteration):
            pass
        lines.append(f"- [{title}]({nb.name})")
    if not nbs:
        lines.append("No notebooks yet.")
    return "\n".join(lines) + "\n"


def _exists(path: str) -> bool:
    return path in GENERATED or path.startswith("api/") or (DOCS / path).is_file()


def _filter(nav: list[Any]) -> list[Any]:
    out: list[Any] = []
    for item in nav:
        if isinstance(item, dict):
            ((title, value),) = item.items()
            if isinstance(value, list):
                kept = _filter(value)
                if kept:
                    out.append({title: kept})
            elif _exists(value):
                out.append(item)
        elif _exists(item):
            out.append(item)
    return out


def _listed(nav: list[Any]) -> set[str]:
    found: set[str] = set()
    for item in nav:
        value = next(iter(item.values())) if isinstance(item, dict) else item
        found |= _listed(value) if isinstance(value, list) else {value}
    return found


def _load(name: str) -> Any:
    import importlib.util

    spec = importlib.util.spec_from_file_location(f"_airtank_docs_{name}", HERE / f"{name}.py")
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod
    spec.loader.exec_module(mod)
    return mod


@event_priority(100)  # before mkdocstrings reads the Markdown extensions
def on_config(config: Any) -> Any:
    config["markdown_extensions"].append(_load("doctest_md").DoctestExtension())
    PAGES = _names_module().PAGES
    nav = _filter(config["nav"] or [])
    api = ["api/index.md", *(f"api/{p}.md" for p in PAGES)]
    for i, item in enumerate(nav):
        if isinstance(item, dict) and "API reference" in item:
            nav[i] = {"API reference": api}
    nbs = [f"examples/{nb.name}" for nb in sorted((DOCS / "examples").glob("*.ipynb"))]
    for i, item in enumerate(nav):
        if isinstance(item, dict) and "Notebook gallery" in item:
            nav[i] = {"Notebook gallery": ["examples/index.md", *nbs]}
    listed = _listed(nav)
    more = [p.name for p in sorted(DOCS.glob("*.md")) if p.name not in listed and not p.name.startswith("_")]
    if more:
        nav.append({"More": more})
    config["nav"] = nav
    return config


def on_files(files: Any, config: Any) -> Any:
    from mkdocs.structure.files import File

    pages = {"index.md": _index_page(), "changelog.md": (ROOT / "CHANGELOG.md").read_text(encoding="utf-8"),
             "examples/index.md": _gallery(), **_api_pages()}
    for path, content in pages.items():
        if files.get_file_from_path(path) is None:
            files.append(File.generated(config, path, content=content))
    return files
