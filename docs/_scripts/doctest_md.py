"""A Python-Markdown extension.  Doctest blocks (``>>>`` lines and their output, up to a blank
line) outside fenced code become ``pycon`` code blocks, so that a docstring's free-text
examples render as code (and their ``[a][b]`` or ``x(y)`` are not read as links); and ``] [``
or ``][`` outside code, as in units in brackets ``T [K] [kg/s]`` or the CLI's optional
arguments ``a=1[, b=2]``, is escaped so that it is not read as a reference link.  The
docstrings' reST markup is translated: ``.. math::`` blocks and ``:math:`` roles to
arithmatex math, ``:func:`x``` (and the other Python roles) to code."""

from __future__ import annotations

import re

from markdown import Extension
from markdown.preprocessors import Preprocessor

_FENCE = re.compile(r"^\s*(```|~~~)")
_ROLE = re.compile(r":(?:func|class|mod|meth|attr|data|exc|obj|py:\w+):`~?([^`]+)`")
_MATH_ROLE = re.compile(r":math:`([^`]+)`")
_CODE = re.compile(r"(`+)(?:(?!\1).)+?\1")
# units in brackets, 'T [K] [kg/s]', and optional arguments, 'a=1[, b=2]', are not references
_NOT_REF = re.compile(r"\]( ?)\[(?=[^\]]*\])")


def _unref(line: str) -> str:
    if ":" in line:  # reST roles of the docstrings: :func:`x` -> `x`, :math:`x` -> $x$
        line = _MATH_ROLE.sub(lambda m: "$" + m.group(1) + "$", _ROLE.sub(r"`\1`", line))
    if "[" not in line:
        return line
    parts, last = [], 0
    for m in _CODE.finditer(line):
        parts += [_NOT_REF.sub(_escape, line[last:m.start()]), m.group(0)]
        last = m.end()
    parts.append(_NOT_REF.sub(_escape, line[last:]))
    return "".join(parts)


def _escape(m: re.Match[str]) -> str:
    return "]" + m.group(1) + "\\["


class _Doctests(Preprocessor):
    def run(self, lines: list[str]) -> list[str]:
        out: list[str] = []
        fence: str | None = None
        i = 0
        while i < len(lines):
            line = lines[i]
            m = _FENCE.match(line)
            if m:
                fence = None if fence == m.group(1) else (fence or m.group(1))
                out.append(line)
                i += 1
                continue
            stripped = line.lstrip()
            if fence is None and stripped.startswith(".. math::"):
                # reST display math (the docstrings' Sphinx markup) -> arithmatex $$ ... $$
                indent = len(line) - len(stripped)
                body = [stripped[len(".. math::"):].strip()]
                i += 1
                while i < len(lines) and (not lines[i].strip() or len(lines[i]) - len(lines[i].lstrip()) > indent):
                    body.append(lines[i].strip())
                    i += 1
                while body and not body[-1]:
                    body.pop()
                out += ["", "$$", *[b for b in body if b], "$$", ""]
                continue
            if fence is None and (stripped.startswith(">>> ") or stripped == ">>>"):
                indent = len(line) - len(stripped)
                block = []
                while i < len(lines) and lines[i].strip():
                    block.append(lines[i][indent:] if lines[i][:indent].isspace() else lines[i].lstrip())
                    i += 1
                out += ["", "```pycon", *block, "```", ""]
                continue
            out.append(line if fence else _unref(line))
            i += 1
        return out


class DoctestExtension(Extension):
    def extendMarkdown(self, md):
        md.preprocessors.register(_Doctests(md), "airtank_doctests", 40)


def makeExtension(**kwargs):
    return DoctestExtension(**kwargs)
