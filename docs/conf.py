"""Sphinx configuration: the project's documentation, built by ``./run docs`` (warnings are errors).

The pages are the Markdown files of this folder (read by myst-parser), an equations page that
gathers the module docstrings where every equation is written (in the order of the table "Where
each equation lives" in architecture.md), and one API reference page per public module, generated
from the docstrings by autodoc: the modules are those of ``build_api.MODULES``, the one list that
also makes api.md, and a module's public names are its ``__all__``.
"""

from __future__ import annotations

import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(ROOT))      # the packages of this checkout, also without an install
sys.path.insert(0, str(HERE))

import build_api  # noqa: E402  (docs/build_api.py: the list of public modules)
import importlib  # noqa: E402

project = "magic-formula-vd"
author = "the magic-formula-vd contributors"
copyright = "the magic-formula-vd contributors, MIT licence"
try:
    from importlib.metadata import version as _version
    release = _version("magic-formula-vd")
except Exception:  # not installed: the checkout's pyproject.toml
    import tomllib
    release = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]
version = release

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "docstring_rst",           # docs/docstring_rst.py: the help() docstrings read as reST
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
]
source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build", "build", "api.md", "Thumbs.db", ".DS_Store"]
myst_enable_extensions = ["dollarmath", "colon_fence"]
myst_heading_anchors = 3

autodoc_member_order = "bysource"
autodoc_typehints = "signature"
autodoc_typehints_format = "short"
autodoc_preserve_defaults = True
python_use_unqualified_type_names = True   # ArrayLike, linked, not tyre.typing.ArrayLike
autodoc_default_options = {"members": True, "show-inheritance": True}
# the documented aliases of tyre.typing print by name, not expanded into their unions
autodoc_type_aliases = {name: f"tyre.typing.{name}" for name in
                        ("ArrayLike", "Numeric", "Symbolic", "Backend")}

highlight_language = "text"     # the literal blocks of the docstrings are equations, not Python
html_theme = "alabaster"
html_title = f"{project} {release}"
html_static_path: list[str] = []
html_theme_options = {"description": "Magic Formula tyres, vehicle models, manoeuvres, optimal control",
                      "fixed_sidebar": True, "page_width": "1240px", "sidebar_width": "300px"}


def write_reference_pages() -> None:
    """docs/reference/: one page per module of build_api.MODULES and their table of contents.

    Generated at every build (a file is rewritten only when its text changes, so incremental builds
    stay incremental) and not kept in git. An object appears once, on the first page whose module
    lists it in ``__all__`` (``SweepTable`` under ``scenarios.studies.sweep``, not again under
    ``.table``).
    """
    folder = HERE / "reference"
    folder.mkdir(exist_ok=True)
    seen: set[int] = set()
    pages = []
    for module_name, title in build_api.MODULES:
        module = importlib.import_module(module_name)
        names = list(getattr(module, "__all__", ()))
        again = [name for name in names if id(getattr(module, name, None)) in seen]
        seen.update(id(getattr(module, name, None)) for name in names)
        heading = f"``{module_name}``" + (f" — {title}" if title else "")
        text = [heading, "=" * len(heading), "", f".. automodule:: {module_name}"]
        if again:
            text.append(f"   :exclude-members: {', '.join(again)}")
        parent, _, leaf = module_name.rpartition(".")
        if parent and getattr(importlib.import_module(parent), leaf, None) is not module:
            # the parent's name is a function of the same name (vehicle.linearize): index that
            text.append("   :no-index:")
        if again:
            text += ["", "Also here, documented on an earlier page: "
                     + ", ".join(f"``{name}``" for name in again) + "."]
        pages.append(module_name)
        _write_if_changed(folder / f"{module_name}.rst", "\n".join(text) + "\n")
    toc = ["API reference", "=============", "",
           "One page per public module; a module's public names are its ``__all__``. The same "
           "list of modules makes the one-page summary ``docs/api.md`` (``docs/build_api.py``).",
           "", ".. toctree::", "   :maxdepth: 1", ""]
    toc += [f"   {name}" for name in pages] + ["   ../typing"]
    _write_if_changed(folder / "index.rst", "\n".join(toc) + "\n")


def _write_if_changed(path: Path, text: str) -> None:
    if not path.exists() or path.read_text(encoding="utf-8") != text:
        path.write_text(text, encoding="utf-8")


write_reference_pages()
