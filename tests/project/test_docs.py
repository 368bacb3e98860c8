"""The documentation build (issue 14): its pages, its module lists and its docstring reader.

The build itself (Sphinx, warnings as errors) is ``./run docs``, which CI runs; these tests keep
what it reads consistent and fast to check.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs"
sys.path.insert(0, str(DOCS))

import docstring_rst  # noqa: E402  (docs/docstring_rst.py)


def _equation_modules() -> set[str]:
    text = "".join(path.read_text() for path in (DOCS / "equations").glob("*.rst"))
    return set(re.findall(r"^\.\. automodule:: (\S+)", text, re.M))


def test_every_module_of_the_equation_table_is_on_the_equations_pages():
    table = (DOCS / "architecture.md").read_text().split("## Where each equation lives", 1)[1]
    table = table.split("\n## ", 1)[0]
    modules = {path.removesuffix(".py").rstrip("/").replace("/", ".")
               for path in re.findall(r"`((?:tyre|vehicle|scenarios)/[\w/]+(?:\.py|/))`", table)}
    assert modules and modules <= _equation_modules(), modules - _equation_modules()


def test_equation_and_reference_pages_are_in_the_tables_of_contents():
    index = (DOCS / "index.md").read_text()
    for page in ("equations", "deviations", "conventions", "architecture", "reference/index"):
        assert page in index, page
    equations = (DOCS / "equations.rst").read_text()
    for path in (DOCS / "equations").glob("*.rst"):
        assert f"equations/{path.stem}" in equations, path


def test_the_readme_says_how_to_build_the_docs_and_links_the_deviations():
    readme = (ROOT / "README.md").read_text()
    assert "./run docs" in readme and "(docs/deviations.md)" in readme
    assert "./run docs" in (ROOT / ".ci" / "run").read_text()
    assert "./run typecheck" in (ROOT / ".ci" / "run").read_text()


@pytest.mark.parametrize("docstring, expected", [
    # |x| is not a substitution, a trailing * not emphasis, name_ not a reference
    ("The force |Fx| at gamma* and a_", ["The force \\|Fx\\| at gamma\\* and a\\_"]),
    # reST markup is kept
    ("See :func:`tyre.load`, ``a|b``, **bold** and *this*.",
     ["See :func:`tyre.load`, ``a|b``, **bold** and *this*."]),
    # an indented block right under a sentence is a literal block
    ("The law:\n    y = |x|\nafter", ["The law:", "", "::", "", "    y = |x|", "", "after"]),
    # a list right under a sentence, and the text after it
    ("Items:\n* one\n* two\nafter", ["Items:", "", "* one", "* two", "", "after"]),
])
def test_docstrings_are_read_as_rst(docstring, expected):
    assert docstring_rst.to_rst(docstring.split("\n")) == expected


def test_the_readme_deviation_table_quotes_the_measured_page():
    """The README's short table repeats numbers of docs/deviations.md, which the tests measure
    (tests/tyre/test_deviations.py): every number in it must stand on that page too."""
    readme = (ROOT / "README.md").read_text()
    section = readme.split("## Where the code departs from the paper", 1)[1].split("\n## ", 1)[0]
    page = (DOCS / "deviations.md").read_text()
    rows = [line for line in section.splitlines() if line.startswith("| ") and "---" not in line]
    assert len(rows) >= 5 and "(docs/deviations.md)" in section
    for number in re.findall(r"\d+(?:\.\d+)?", "\n".join(rows[1:])):
        assert number in page, number
