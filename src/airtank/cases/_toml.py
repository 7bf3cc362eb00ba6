"""Reading and writing TOML case files, and finding the line of a key (for error messages).

:func:`case_to_toml` writes a case dict back as TOML text (the web app's "save as TOML", the
case runner's files for the application models).

``tomllib`` gives no positions, so :func:`locate` scans the text: it follows table
headers (``[tank]``, ``[[step]]`` with their array index) and ``key = value`` lines.
Inline tables and multi-line values are located at their first line.

>>> text = 'kind = "sequence"\\n[tank]\\nvolume = "50 L"\\n[[step]]\\nscenario = "charge"\\n[[step]]\\noutlet = "d=3 mm"\\n'
>>> locate(text, ("tank", "volume")), locate(text, ("step", 1, "outlet")), locate(text, ("step", 1))
(3, 7, 6)
>>> locate(text, ("nothing",)) is None
True
"""

from __future__ import annotations

import re
import tomllib
from pathlib import Path
from typing import Any

from ..errors import InputError

__all__ = ["case_to_toml", "format_key", "locate", "parse_toml", "read_toml", "toml_string"]

_HEADER = re.compile(r"^\s*(\[\[?)\s*([^\]]+?)\s*(\]\]?)\s*(?:#.*)?$")
_KEY = re.compile(r"""^\s*("[^"]*"|'[^']*'|[A-Za-z0-9_\-]+(?:\s*\.\s*[A-Za-z0-9_\-"']+)*)\s*=""")

MAX_CASE_BYTES = 1_000_000


def _split_dotted(key: str) -> list[str]:
    parts = []
    for p in re.findall(r'"[^"]*"|\'[^\']*\'|[^.\s]+', key):
        parts.append(p.strip("\"'"))
    return parts


def format_key(path: tuple[Any, ...] | list[Any]) -> str:
    """``("step", 1, "outlet")`` → ``"step[1].outlet"``.

    >>> format_key(("tank", "p0")), format_key(("step", 0)), format_key(())
    ('tank.p0', 'step[0]', '')
    """
    out = ""
    for part in path:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + str(part)
    return out


def locate(text: str | None, path: tuple[Any, ...] | list[Any]) -> int | None:
    """1-based line of the key ``path`` in the TOML ``text`` (None if not found).

    A path to a table gives its header line; a path to a key that is not written gives
    the line of the nearest written ancestor table (None for a missing top-level key).
    """
    if not text or not path:
        return None
    want = [p for p in path]
    table: list[Any] = []
    counts: dict[tuple[Any, ...], int] = {}
    best: tuple[int, int] | None = None  # (depth matched, line)

    def consider(full: list[Any], line: int) -> None:
        nonlocal best
        n = 0
        for a, b in zip(full, want, strict=False):
            if a != b:
                break
            n += 1
        if n == len(full) and n > 0 and (best is None or n > best[0]):
            best = (n, line)

    in_multiline = False
    for lineno, raw in enumerate(text.splitlines(), start=1):
        s = raw.strip()
        if in_multiline:
            if s.count('"""') % 2 == 1 or s.count("'''") % 2 == 1:
                in_multiline = False
            continue
        if not s or s.startswith("#"):
            continue
        m = _HEADER.match(raw)
        if m and not _KEY.match(raw):
            names = _split_dotted(m.group(2))
            if m.group(1) == "[[":
                k = tuple(names)
                idx = counts.get(k, -1) + 1
                counts[k] = idx
                table = [*names[:-1], names[-1], idx]
            else:
                table = list(names)
            consider(table, lineno)
            continue
        km = _KEY.match(raw)
        if km:
            keys = _split_dotted(km.group(1))
            consider([*table, *keys], lineno)
            rest = raw[km.end():]
            if rest.count('"""') % 2 == 1 or rest.count("'''") % 2 == 1:
                in_multiline = True
    return None if best is None else best[1]


def read_toml(path: str | Path) -> tuple[dict[str, Any], str]:
    """Read a TOML file; returns ``(data, text)``.  Errors are :class:`InputError` with
    the file name and, for syntax errors, tomllib's line and column."""
    p = Path(path)
    if not p.exists():
        raise InputError(f"case file {str(p)!r} not found", param="case")
    if p.is_dir():
        raise InputError(f"case file {str(p)!r} is a directory, not a TOML file", param="case")
    if p.stat().st_size > MAX_CASE_BYTES:
        raise InputError(f"case file {str(p)!r} is larger than {MAX_CASE_BYTES // 1000} kB", param="case")
    try:
        text = p.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise InputError(f"case file {str(p)!r} is not UTF-8 text", param="case") from None
    return parse_toml(text, p.name), text


def parse_toml(text: str, name: str = "case") -> dict[str, Any]:
    """Parse TOML text; a syntax error becomes an :class:`InputError` naming the line.

    >>> parse_toml('kind = "discharge"')
    {'kind': 'discharge'}
    >>> parse_toml('kind = discharge', 'x.toml')
    Traceback (most recent call last):
    ...
    airtank.errors.InputError: x.toml is not valid TOML: Invalid value (at line 1, column 8)
    """
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{name} is not valid TOML: {exc}", param="case") from None


# --- writing ----------------------------------------------------------------------
_ESC = {'"': '\\"', "\\": "\\\\", "\b": "\\b", "\t": "\\t", "\n": "\\n", "\f": "\\f", "\r": "\\r"}


def toml_string(s: str) -> str:
    r"""A TOML basic string: quotes, backslashes and control characters escaped.

    >>> print(toml_string('say "hi"\tC:\\tmp' + chr(127)))
    "say \"hi\"\tC:\\tmp\u007F"
    """
    out = []
    for ch in s:
        if ch in _ESC:
            out.append(_ESC[ch])
        elif ord(ch) < 0x20 or ord(ch) == 0x7F:
            out.append(f"\\u{ord(ch):04X}")
        else:
            out.append(ch)
    return '"' + "".join(out) + '"'


def case_to_toml(data: dict[str, Any]) -> str:
    """Write a case dict as TOML text: strings, numbers, booleans, arrays, tables nested to any
    depth (``[brake.compressor]``), arrays of tables (``[[step]]``, ``[[brake.circuits]]``) and
    inline tables inside arrays; ``None`` values and empty tables are left out.

    >>> print(case_to_toml({"kind": "sequence", "tank": {"p0": "0 bar(g)"}, "step": [{"scenario": "charge"}]}))
    kind = "sequence"
    <BLANKLINE>
    [tank]
    p0 = "0 bar(g)"
    <BLANKLINE>
    [[step]]
    scenario = "charge"
    <BLANKLINE>
    >>> import tomllib
    >>> d = {"a": {"b": {"c": 1.5, "d": [["0 h", "1 L/s"]]}, "e": [{"f": True, "g": {"h": "x"}}],
    ...      "i": [{"j": 1}, 2]}}
    >>> tomllib.loads(case_to_toml(d)) == d
    True
    """
    def key(k: str) -> str:
        return k if re.fullmatch(r"[A-Za-z0-9_\-]+", k) else toml_string(k)

    def val(v: Any) -> str:
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, int | float):
            return repr(v)
        if isinstance(v, list | tuple):
            return "[" + ", ".join(val(x) for x in v) + "]"
        if isinstance(v, dict):
            return "{" + ", ".join(f"{key(str(k))} = {val(x)}" for k, x in v.items() if x is not None) + "}"
        return toml_string(str(v))

    def is_table(v: Any) -> bool:
        return isinstance(v, dict)

    def is_aot(v: Any) -> bool:
        return isinstance(v, list) and bool(v) and all(isinstance(x, dict) for x in v)

    def empty(v: Any) -> bool:
        return isinstance(v, dict) and not any(x is not None for x in v.values())

    lines: list[str] = []

    def table(tbl: dict[str, Any], path: list[str]) -> None:
        for k, v in tbl.items():
            if v is None or is_table(v) or is_aot(v):
                continue
            lines.append(f"{key(str(k))} = {val(v)}")
        for k, v in tbl.items():
            sub = [*path, key(str(k))]
            if is_table(v) and not empty(v):
                lines.append("")
                lines.append(f"[{'.'.join(sub)}]")
                table(v, sub)
            elif is_aot(v):
                for it in v:
                    lines.append("")
                    lines.append(f"[[{'.'.join(sub)}]]")
                    table(it, sub)

    table({k: v for k, v in data.items()}, [])
    return "\n".join(lines) + "\n"
