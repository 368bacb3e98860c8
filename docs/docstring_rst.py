"""A Sphinx extension: the project's docstrings, as written for ``help()``, read as reStructuredText.

The docstrings are plain text with ASCII equations (``|V_x|``, ``gamma*``, indented formula blocks
right under the sentence that introduces them) and a few reST constructs: roles such as
:func:`...`, ``literals``, **bold**, *emphasis* and bullet lists. Read as reST unchanged, the
equations are markup errors (``|x|`` is a substitution, an indented block without a blank line an
"unexpected indentation"). Before autodoc parses a docstring, this extension

* makes every indented block that is not part of a list a literal block (the equations keep their
  alignment, in a fixed-width font, as in ``help()``), and
* escapes ``|`` and ``*`` (and a trailing ``_``) where they are not reST markup,

so that the build can treat every remaining warning as an error without rewriting the
docstrings for Sphinx. Nothing here changes what ``help()`` shows. It also prints the aliases
of :mod:`tyre.typing` by name inside generic types (``tuple[ArrayLike, ArrayLike]``).
"""

from __future__ import annotations

import re
from typing import Any

_BULLET = re.compile(r"^(\s*)([*+-]|\d+[.)]|\(\d+\))\s+")
# inline markup kept as is: ``literal``, :role:`text`, `text`_ / `text`, **strong**, *emphasis*
_PROTECTED = re.compile(
    r"``.+?``"
    r"|:[\w:.-]+:`[^`]+`"
    r"|`[^`]+`_{0,2}"
    r"|(?<![\w*\\])\*\*(?=\S)[^*]+?(?<=\S)\*\*(?![\w*])"
    r"|(?<![\w*\\])\*(?=[^\s*])[^*]+?(?<=[^\s*\\])\*(?![\w*])",
    re.DOTALL,
)


def _indent(line: str) -> int:
    return len(line) - len(line.lstrip())


def _escape(text: str) -> str:
    """Escape ``|``, ``*`` and a word-final ``_`` outside the protected inline markup."""
    out, last = [], 0
    for match in _PROTECTED.finditer(text):
        out.append(_escape_plain(text[last:match.start()]))
        out.append(match.group(0))
        last = match.end()
    out.append(_escape_plain(text[last:]))
    return "".join(out)


def _escape_plain(text: str) -> str:
    text = text.replace("\\", "\\\\").replace("|", "\\|")
    # a * that is not a bullet at the start of a line
    text = text.replace("*", "\\*")
    text = re.sub(r"(^|\n)([ \t]*)\\\*(?=\s)", r"\1\2*", text)      # the bullets again
    text = re.sub(r"(\w)_(?=\W|$)", r"\1\\_", text)                  # name_ is a reference
    return text


def _blank(out: list[str]) -> None:
    if out and out[-1].strip():
        out.append("")


def to_rst(lines: list[str]) -> list[str]:
    """The docstring ``lines`` as reST: literal blocks for indented text, markup escaped."""
    out: list[str] = []
    context = 0            # the indentation a non-literal line may have here
    literal_indent = None  # inside a literal block: the indentation that ends it
    paragraph: list[str] = []
    bullets: list[int] = []  # the indentations of the bullets of the lists we are in

    def flush() -> None:
        if paragraph:
            out.extend(_escape("\n".join(paragraph)).split("\n"))
            paragraph.clear()

    for line in lines:
        if not line.strip():
            flush()
            out.append(line)
            continue
        indent = _indent(line)
        if literal_indent is not None:
            if indent > literal_indent:
                out.append(line)
                continue
            literal_indent = None
            _blank(out)                         # a literal block ends with a blank line
        bullet = _BULLET.match(line)
        if indent > context and not bullet:
            # an indented block: a literal block, introduced by the "::" of the line before it
            flush()
            previous = next((text for text in reversed(out) if text.strip()), "")
            if not previous.rstrip().endswith("::"):
                while out and not out[-1].strip():
                    out.pop()
                out += ["", " " * context + "::", ""]
            else:
                _blank(out)
            out.append(line)
            literal_indent = context
            continue
        if bullet:
            flush()
            if indent not in bullets:           # a new list (or a nested one) after text
                _blank(out)
            bullets[:] = [level for level in bullets if level < indent] + [indent]
            context = len(bullet.group(0))
        elif indent < context:
            flush()
            _blank(out)                         # a list ends with a blank line
            context = indent
            bullets[:] = [level for level in bullets if level < indent]
        paragraph.append(line)
        if line.rstrip().endswith("::"):
            flush()
            literal_indent = indent
            out.append("")
    flush()
    return out


def _process(app: Any, what: str, name: str, obj: Any, options: Any, lines: list[str]) -> None:
    lines[:] = to_rst(lines)


_ALIAS_REPR = re.compile(r"TypeAliasForwardRef\('([\w.]+)'\)")


def _signature(app: Any, what: str, name: str, obj: Any, options: Any, signature: str | None,
               return_annotation: str | None) -> tuple[str | None, str | None]:
    """An alias of tyre.typing inside a generic (``tuple[ArrayLike, ...]``) by its name, not by
    the repr of Sphinx's placeholder for it."""
    def clean(text: str | None) -> str | None:
        return None if text is None else _ALIAS_REPR.sub(r"\1", text)
    return clean(signature), clean(return_annotation)


def setup(app: Any) -> dict[str, Any]:
    app.connect("autodoc-process-docstring", _process, priority=100)
    app.connect("autodoc-process-signature", _signature)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
