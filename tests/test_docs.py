"""The documentation cannot rot: docs/seed-equations.md maps every review equation (1)–(103)
to tests that exist, every REFERENCE.md §7 erratum is listed as resolved, and the example
commands of README.md run (exit code 0) through ``airtank.cli.main.main``."""

import ast
import re
import shlex
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SEED = ROOT / "docs" / "seed-equations.md"
README = ROOT / "README.md"
N_EQUATIONS = 103  # the review's equations are numbered (1)–(103)

_DASH = r"\s*[–-]\s*"


def _test_functions() -> dict[str, set[str]]:
    """test function name -> the test files (tests/*.py) that define it."""
    found: dict[str, set[str]] = {}
    for f in (ROOT / "tests").glob("*.py"):
        tree = ast.parse(f.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef) and node.name.startswith("test_"):
                found.setdefault(node.name, set()).add(f.name)
    return found


def _equation_numbers(text: str) -> set[int]:
    """Equation numbers written as (N), (A)–(B), eq. N, eqs. A–B."""
    nums: set[int] = set()
    for a, b in re.findall(r"\((\d{1,3})\)" + _DASH + r"\((\d{1,3})\)", text):
        nums.update(range(int(a), int(b) + 1))
    nums.update(int(x) for x in re.findall(r"\((\d{1,3})\)", text))
    for a, b in re.findall(r"\beqs?\.\s*\(?(\d{1,3})\)?(?:" + _DASH + r"\(?(\d{1,3})\)?)?", text):
        nums.update(range(int(a), int(b or a) + 1))
    return nums


def _mapping_rows(text: str) -> list[list[str]]:
    """Rows (cells) of the equation → function → test tables (first header cell `eq.` or `source`)."""
    rows, in_map = [], False
    for line in text.splitlines():
        if not line.startswith("|"):
            in_map = False
            continue
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if cells[0] in ("eq.", "source"):
            in_map = True
            continue
        if in_map and not set(cells[0]) <= set("-: "):
            rows.append(cells)
    return rows


def test_every_review_equation_is_mapped():
    text = SEED.read_text(encoding="utf-8")
    mapped: set[int] = set()
    for cells in _mapping_rows(text):
        mapped |= _equation_numbers(cells[0])
    missing = sorted(set(range(1, N_EQUATIONS + 1)) - mapped)
    assert not missing, f"review equations without a row in a mapping table of {SEED.name}: {missing}"
    # and the whole page mentions each of them (rows, errata, notes)
    assert set(range(1, N_EQUATIONS + 1)) <= _equation_numbers(text)


def test_mapping_rows_name_a_function_and_a_test():
    """Each equation row names code (a backticked name) and a check (a test, a doctest or a reason)."""
    bad = []
    for cells in _mapping_rows(SEED.read_text(encoding="utf-8")):
        if len(cells) < 4 or not _equation_numbers(cells[0]):
            continue
        func, checks = cells[2], cells[3]
        if "`" not in func:
            bad.append(f"{cells[0]}: no function")
        if not re.search(r"`test_\w+`|doctest|tests/test_\w+\.py", checks):
            bad.append(f"{cells[0]}: no test named ({checks[:60]})")
    assert not bad, "\n".join(bad)


def test_errata_of_reference_section_7_are_resolved():
    text = SEED.read_text(encoding="utf-8")
    m = re.search(r"^Errata of REFERENCE\.md §7.*?\n\n(\|.*?)(?:\n\n|\Z)", text, re.S | re.M)
    assert m, "the errata index (REFERENCE.md §7 items 1–8) is missing"
    items = {}
    for line in m.group(1).splitlines()[2:]:
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        items[int(cells[0])] = cells
    assert sorted(items) == list(range(1, 9))
    for k, cells in items.items():
        assert len(cells) == 4 and all(cells), f"erratum {k}: review / resolution / section incomplete"
        for section in cells[3].split(";"):
            assert re.search(r"^## " + re.escape(section.strip()), text, re.M), f"erratum {k}: no section {section!r}"


def test_cited_tests_exist():
    text = SEED.read_text(encoding="utf-8")
    spans = re.findall(r"`([^`]+)`", text)
    paths = {p for s in spans for p in re.findall(r"tests/test_\w+\.py", s)}
    missing_files = sorted(p for p in paths if not (ROOT / p).is_file())
    defined = _test_functions()
    names = {n for s in spans for n in re.findall(r"\b(test_\w+)\b(?!\.py)", s)}
    names -= {Path(p).stem for p in paths}  # a file path, not a function
    missing = sorted(n for n in names if n not in defined)
    assert not missing_files, f"{SEED.name} cites test files that do not exist: {missing_files}"
    assert not missing, f"{SEED.name} cites test functions that do not exist: {missing}"
    assert len(names) > 100  # the parser still finds the mapping


# ------------------------------------------------------------------ README commands

# reason for every README command that is not run here.  The README's `sweep` example is run:
# it is 40,000 closed-form cases (< 1 s in-process); a long sweep (engine cases, a year of
# `system`) would be listed here or in LONG with its reason instead.
SKIP = {
    "serve": "starts a web server that does not return",
}
LONG = ("365 d", "8760 h")  # a year of plant simulation takes about a minute on 2 cores


def _readme_commands() -> list[str]:
    text = README.read_text(encoding="utf-8")
    cmds = []
    for block in re.findall(r"```sh\n(.*?)```", text, re.S):
        for line in block.replace("\\\n", " ").splitlines():
            line = line.strip()
            if line.startswith("airtank "):
                cmds.append(line)
    for line in text.splitlines():  # the table's example column (a cell may contain "|")
        if line.startswith("|"):
            cmds += re.findall(r"`(airtank [^`]+)`", line)
    return cmds


def _needs_outside_files(argv: list[str]) -> bool:
    for a in argv:
        if re.search(r"\.(toml|csv|json|parquet)$", a) and not a.startswith("examples/"):
            if a.startswith("-"):
                continue
            # outputs (after --out / --csv) are written, not read
            i = argv.index(a)
            if i and argv[i - 1] in ("--out", "--csv", "--plot"):
                continue
            return True
    return False


README_COMMANDS = _readme_commands()


def test_readme_commands_found():
    assert len(README_COMMANDS) >= 10
    assert any(c.startswith("airtank discharge") for c in README_COMMANDS)


@pytest.mark.slow
@pytest.mark.parametrize("cmd", README_COMMANDS, ids=lambda c: " ".join(shlex.split(c)[1:3])[:40])
def test_readme_command_runs(cmd, tmp_path, monkeypatch, capsys):
    from airtank.cli.main import main

    argv = shlex.split(cmd)[1:]
    if argv[0] in SKIP:
        pytest.skip(SKIP[argv[0]])
    if _needs_outside_files(argv):
        pytest.skip("needs a file outside examples/")
    if any(y in argv for y in LONG):
        pytest.skip("a year-long run: too slow for the docs check")
    # run where outputs may be written; the examples are reachable under the same relative path
    (tmp_path / "examples").symlink_to(ROOT / "examples", target_is_directory=True)
    monkeypatch.chdir(tmp_path)
    t0 = time.perf_counter()
    rc = main(argv)
    out, err = capsys.readouterr()
    assert rc == 0, f"{cmd!r} exited {rc}: {err.strip()}"
    assert out.strip(), f"{cmd!r} printed nothing"
    assert time.perf_counter() - t0 < 30, f"{cmd!r} is too slow for a README example"


@pytest.mark.slow
def test_readme_python_example_runs(tmp_path, monkeypatch):
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(encoding="utf-8"), re.S)
    assert blocks, "README has no Python example"
    monkeypatch.chdir(tmp_path)  # it writes run.csv and run.html
    ns: dict = {}
    exec(compile(blocks[0], "README.md", "exec"), ns)  # our own README
    r = ns["r"]
    assert r.reached and r.time_s > 0
    assert (tmp_path / "run.csv").is_file() and (tmp_path / "run.html").is_file()
