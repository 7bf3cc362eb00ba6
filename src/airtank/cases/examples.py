"""The built-in example cases, wherever airtank is: in an installed wheel (``airtank/examples/``,
copied there by the build, see ``setup.py``) or in the source tree (``examples/`` at the top
of the repository, which the README, the docs and ``make demo`` name).

``airtank examples`` lists them, ``airtank examples copy DIR`` writes them with their side
files (the CSV logs and demand series the cases name) and the web app offers them.

>>> ex = {e.name: e for e in list_examples()}
>>> ex["demo.toml"].kind, ex["case-fit-flow.toml"].side_files
('sequence', ('logs/discharge_isothermal.csv',))
"""

from __future__ import annotations

import shutil
import tomllib
from dataclasses import dataclass
from pathlib import Path

from ..errors import InputError

__all__ = ["Example", "copy_examples", "examples_dir", "list_examples"]


def examples_dir() -> Path | None:
    """The directory of the example cases: the installed package's ``airtank/examples``, else the
    source tree's ``examples/`` (None if neither exists)."""
    pkg = Path(__file__).resolve().parents[1]  # .../airtank
    inside = pkg / "examples"
    if inside.is_dir():
        return inside
    repo = pkg.parents[1] / "examples"  # src/airtank -> the repository
    if repo.is_dir() and (pkg.parents[1] / "pyproject.toml").is_file():
        return repo
    return None


@dataclass(frozen=True)
class Example:
    """One example case: its file name, kind, title (the case's ``title``) and side files."""

    name: str
    kind: str
    title: str
    side_files: tuple[str, ...]
    path: Path

    def line(self) -> str:
        """The one-line description ``airtank examples`` prints."""
        extra = f" (with {', '.join(self.side_files)})" if self.side_files else ""
        return f"{self.name:<28} {self.kind:<16} {self.title}{extra}"


def _kind(data: dict[str, object]) -> str:
    k = data.get("kind")
    if isinstance(k, str):
        return k
    if isinstance(data.get("sweep"), dict):
        return "sweep"
    if "compressor" in data:
        return "system"
    if "scenario" in data:
        return "engine"
    return "?"


def list_examples() -> list[Example]:
    """Every example case (``*.toml`` of the examples directory), sorted by name."""
    from . import _side_files

    d = examples_dir()
    if d is None:
        return []
    out = []
    for p in sorted(d.glob("*.toml")):
        try:
            data = tomllib.loads(p.read_text(encoding="utf-8"))
        except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError):
            continue
        sides = tuple(str(v) for _, v in _side_files(data) if isinstance(v, str))
        title = data.get("title")
        if not isinstance(title, str):  # the file's first comment line says what it is
            first = next((ln for ln in p.read_text(encoding="utf-8").splitlines() if ln.startswith("#")), "")
            title = first.lstrip("# ").strip()
        out.append(Example(p.name, _kind(data), title, sides, p))
    return out


def copy_examples(dest: str | Path, names: list[str] | None = None, *, overwrite: bool = False) -> list[Path]:
    """Copy the example cases (all, or those named) with their side files into ``dest``.

    The side files keep their place relative to the case (``logs/...``), so every copied case
    runs from ``dest`` as it does from the examples directory.  An existing file is not
    replaced unless ``overwrite``.  Returns the files written.
    """
    src = examples_dir()
    if src is None:
        raise InputError("no example cases in this installation (airtank/examples is missing): reinstall "
                         "airtank from a wheel or use the source tree", param=None)
    known = {e.name: e for e in list_examples()}
    chosen = list(known) if not names else names
    for n in chosen:
        if n not in known:
            raise InputError(f"no example named {n!r}: choose among {', '.join(known)}", param=None)
    files: list[Path] = []
    for n in chosen:
        files.append(Path(n))
        files += [Path(s) for s in known[n].side_files]
    if not names:  # everything: the logs' notes and validation data go along
        files = sorted({p.relative_to(src) for p in src.rglob("*")
                        if p.is_file() and "__pycache__" not in p.parts and p.suffix != ".pyc"})
    out = Path(dest)
    if out.exists() and not out.is_dir():
        raise InputError(f"{str(out)!r} is a file, not a directory", param=None)
    clash = [f for f in files if (out / f).exists()]
    if clash and not overwrite:
        raise InputError(f"{str(out / clash[0])!r} exists ({len(clash)} of the files do): choose another "
                         "directory or use --overwrite", param=None)
    written = []
    for f in files:
        target = out / f
        try:
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(src / f, target)
        except OSError as exc:
            raise InputError(f"cannot write {str(target)!r}: {exc.strerror or exc}", param=None) from None
        written.append(target)
    return written
