"""Generate ``docs/cli.md`` from the typer app, so the CLI reference stays true.

Every command of ``airtank`` gets its help text, its options (from the app itself) and an
example; the examples are *run* while the page is generated and their (shortened) output
is printed under them, so an example that stops working shows up as an error in the page
and in the generator's return value.  Regenerate with::

    airtank cli-reference --out docs/cli.md
"""

from __future__ import annotations

import contextlib
import io
import os
import shlex
import tempfile
from pathlib import Path
from typing import Any

__all__ = ["EXAMPLES", "commands", "generate"]

#: one example per command path (run from the repository root)
EXAMPLES: dict[str, str] = {
    "discharge": "airtank discharge --p0 '7 bar(g)' --until '1 bar(g)' --outlet 'd=3 mm, cd=0.8' --volume '50 L' --gas ideal",
    "charge": "airtank charge --p0 '0 bar(g)' --until '7 bar(g)' --supply '8 bar(g)' --inlet 'C=1.2 dm3/(s*bar), b=0.45' --volume '50 L' --gas ideal",
    "both": "airtank both --p0 '3 bar(g)' --supply '7 bar(g)' --inlet 'C=0.6 dm3/(s*bar), b=0.4' --outlet 'nozzle, d=2.5 mm, cd=0.84' --volume '30 L' --duration '2 min' --gas ideal",
    "transfer": "airtank transfer --p0 '12 bar(g)' --p0-2 '1 bar(g)' --component 'C=0.8 dm3/(s*bar), b=0.3' --volume '10 L' --volume-2 '40 L' --thermal isothermal --gas ideal",
    "flow": "airtank flow --component 'C=2 dm3/(s*bar), b=0.3' --p1 '0.4 MPa(g)' --p2 '0.3 MPa(g)'",
    "convert": "airtank convert --component 'd=3 mm, cd=0.8; C=1.2 dm3/(s*bar), b=0.45'",
    "indicators": "airtank indicators --power '45 kW' --flow '7.5 m3/min FAD' --pressure '7 bar(g)' --hours '4000 h' --rate '0.15 EUR/kWh'",
    "savings": "airtank savings --power '45 kW' --p-old '8 bar(g)' --p-new '7 bar(g)' --hours '4000 h' --rate '0.15 EUR/kWh'",
    "cylinder": "airtank cylinder --bore '50 mm' --rod '20 mm' --stroke '200 mm' --p-extend '6 bar(g)' --rate '10 /min'",
    "vehicle": "airtank vehicle examples/vehicle-htb.toml",
    "system": "airtank system examples/system-vsd-csv.toml",
    "compressor": "airtank compressor --control load_unload --fad '10 m3/min FAD' --power-loaded '55 kW' --power-unloaded '15 kW' --load-pressure '6.5 bar(g)' --unload-pressure '7.5 bar(g)' --receiver-volume '3 m3' --blowdown-time '40 s' --load '40 %'",
    "audit": "airtank audit examples/audit-week.csv --volume '12 m3' --start '2026-03-02 00:00' --compressor 'C1: fad=7.5 m3/min FAD' --compressor 'C2: fad=5 m3/min FAD'",
    "brake": "airtank brake --case examples/brake-truck.toml",
    "recovery": "airtank recovery --case examples/recovery-fig11.toml",
    "caes": "airtank caes --case examples/caes-harvesting.toml",
    "sweep": "airtank sweep examples/sweep-discharge-mc.toml --out mc.parquet",
    "check": "airtank check examples/demo.toml",
    "run": "airtank run examples/demo.toml --out demo-out",
    "serve": "airtank serve --port 8000",
    "size general": "airtank size general --demand '2 m3 FAD' --dp '1 bar'",
    "size dedicated": "airtank size dedicated --duration '30 s' --flow '500 L/min ANR' --p-start '7 bar(g)' --p-end '5 bar(g)'",
    "size metered": "airtank size metered --duration '30 s' --flow '800 L/min ANR' --metered-flow '300 L/min ANR' --p-start '7 bar(g)' --p-end '5 bar(g)'",
    "size bridging": "airtank size bridging --distance '50 m' --velocity '6 m/s' --flow '2 m3/min FAD' --dp '0.5 bar'",
    "size cycle": "airtank size cycle --capacity '7.5 m3/min FAD' --dp '1 bar' --load-time '30 s' --unload-time '60 s'",
    "size loadunload": "airtank size loadunload --capacity '7.5 m3/min FAD' --demand '4 m3/min FAD' --cycles '30 /h' --p-max '8 bar(g)' --p-min '7 bar(g)'",
    "size usable": "airtank size usable --volume '500 L' --p-start '8 bar(g)' --p-end '6 bar(g)'",
    "leak decay": "airtank leak decay --volume '2 m3' --p-start '7 bar(g)' --p-end '6 bar(g)' --duration '5 min'",
    "leak timing": "airtank leak timing --load-time '20 s' --unload-time '80 s' --capacity '7.5 m3/min FAD'",
    "leak two-interval": "airtank leak two-interval --reference-flow '1 m3/min FAD' --p-start1 '7 bar(g)' --p-end1 '6.5 bar(g)' --duration1 '60 s' --p-start2 '5 bar(g)' --p-end2 '4.6 bar(g)' --duration2 '60 s'",
    "leak orifice": "airtank leak orifice --diameter '1 mm' --pressure '7 bar(g)' --cd 0.61",
    "leak bag": "airtank leak bag --fill-time '20 s' --volume '30 L'",
    "leak cost": "airtank leak cost --flow '0.5 m3/min FAD' --spc '0.11 kWh/Nm3' --hours '8000 h' --rate '0.15 EUR/kWh'",
    "energy stored": "airtank energy stored --volume '50 L' --pressure '8 bar(g)'",
    "energy usable": "airtank energy usable --volume '50 L' --p-start '8 bar(g)' --p-end '6 bar(g)'",
    "energy density": "airtank energy density --pressure '300 bar(g)'",
    "fit flow": "airtank fit flow examples/logs/discharge_isothermal.csv --volume '10 L'",
    "fit jis": "airtank fit jis examples/logs/jis.csv --volume '10 L'",
    "fit receiving": "airtank fit receiving examples/logs/valve_signal.csv --volume '50 L'",
    "fit polytropic": "airtank fit polytropic examples/logs/polytropic.csv",
    "fit heat": "airtank fit heat examples/logs/recovery.csv --vessel 'D=0.3 m, L=0.7074 m, wall=4 mm'",
    "fit leak": "airtank fit leak examples/logs/leak.csv --volume '500 L'",
    # issue 18 (review2): the review's eqs. (6), (7), inlet rule, humidity
    "mass-balance": "airtank mass-balance --volume '1 m3' --p-start '0 bar(g)' --p-end '7 bar(g)' --t-end '60 degC'",
    "air-power": "airtank air-power --flow '1 m3/min' --pressure '6 bar(g)' --form review",
    "inlet-savings": "airtank inlet-savings --power '90 kW' --t-old '35 degC' --t-new '25 degC' --hours '6000 h'",
    "humidity": "airtank humidity --flow '10 m3/min FAD' --pressure '7 bar(g)' --rh 0.7 --t-receiver '35 degC' --dryer refrigerated",
    "examples copy": "airtank examples copy ex demo.toml case-fit-flow.toml",
}
#: examples that are shown but not run (they do not return)
NOT_RUN = {"serve"}


def commands() -> list[tuple[str, Any]]:
    """``[(path, click command), ...]`` of every leaf command of the airtank app."""
    import typer

    from .main import build_app

    root = typer.main.get_command(build_app())
    out: list[tuple[str, Any]] = []

    def walk(c: Any, path: list[str]) -> None:
        if hasattr(c, "commands"):
            for n, sc in c.commands.items():
                if not getattr(sc, "hidden", False):
                    walk(sc, [*path, n])
        else:
            out.append((" ".join(path), c))

    walk(root, [])
    return out


def _run(example: str, root: Path, workdir: Path) -> tuple[int, str]:
    from .main import main

    args = shlex.split(example)[1:]
    args = [str(root / a) if a.startswith("examples/") else a for a in args]
    buf = io.StringIO()
    old = Path.cwd()
    env_cols = os.environ.get("COLUMNS")
    os.environ["COLUMNS"] = "100"
    try:
        os.chdir(workdir)
        with contextlib.redirect_stdout(buf), contextlib.redirect_stderr(buf):
            rc = main(args)
    except SystemExit as exc:  # pragma: no cover - main() returns codes
        rc = int(exc.code or 0)
    finally:
        os.chdir(old)
        if env_cols is None:
            os.environ.pop("COLUMNS", None)
        else:
            os.environ["COLUMNS"] = env_cols
    text = buf.getvalue().replace(str(root) + "/", "").replace(str(workdir) + "/", "")
    return rc, text


def _options(cmd: Any) -> list[str]:
    rows = ["| option | default | help |", "| --- | --- | --- |"]
    for p in cmd.params:
        if p.param_type_name == "argument":
            name = f"`{p.name.upper()}`"
            default = "(required)"
        else:
            name = ", ".join(f"`{o}`" for o in p.opts)
            if p.required:
                default = "(required)"
            elif p.is_flag:
                default = ""
            else:
                default = "" if p.default is None else f"`{p.default}`"
        h = (getattr(p, "help", None) or "").replace("|", "\\|").replace("\n", " ")
        rows.append(f"| {name} | {default} | {h} |")
    return rows


def generate(root: str | Path = ".", *, run_examples: bool = True, max_lines: int = 14) -> tuple[str, list[str]]:
    """The Markdown page and the list of problems (missing or failing examples)."""
    from .. import __version__

    root = Path(root).resolve()
    problems: list[str] = []
    cmds = commands()
    lines = [
        "# airtank command line",
        "",
        f"Generated from the CLI of airtank {__version__} by `airtank cli-reference --out docs/cli.md`;",
        "the examples were run when the page was generated (from the repository root) and their",
        "output is shown shortened.  Every pressure says gauge or absolute (`7 bar(g)`, `8 bar(a)`,",
        "`100 psig`); every quantity carries a unit.  `--json` prints one JSON object in SI units",
        "with the unit in the key.  User errors print one line `error: ...` and exit with code 2.",
        "",
        "| command | what it does |",
        "| --- | --- |",
    ]
    for path, cmd in cmds:
        first = " ".join((cmd.help or "").strip().split("\n\n")[0].split())
        short = (first if len(first) <= 140 else first[:137] + "...").replace("|", "\\|")
        lines.append(f"| [`airtank {path}`](#airtank-{path.replace(' ', '-')}) | {short} |")
    with tempfile.TemporaryDirectory() as tmp:
        for path, cmd in cmds:
            lines += ["", f"## airtank {path}", ""]
            lines.append((cmd.help or "").strip())
            args = " ".join(p.name.upper() for p in cmd.params if p.param_type_name == "argument")
            lines += ["", "```", f"airtank {path} [OPTIONS] {args}".rstrip(), "```", ""]
            lines += _options(cmd)
            ex = EXAMPLES.get(path)
            lines += ["", "Example:", ""]
            if ex is None:
                problems.append(f"{path}: no example (add one to airtank.cli.clidoc.EXAMPLES)")
                ex = f"airtank {path} --help"
            lines += ["```console", f"$ {ex}"]
            if run_examples and path not in NOT_RUN:
                wd = Path(tmp) / path.replace(" ", "_")
                wd.mkdir()
                rc, out = _run(ex, root, wd)
                if rc != 0:
                    problems.append(f"{path}: example exits with {rc}: {out.strip().splitlines()[-1:]}")
                out_lines = out.rstrip().splitlines()
                if len(out_lines) > max_lines:
                    out_lines = [*out_lines[:max_lines], f"... ({len(out_lines) - max_lines} more lines)"]
                lines += out_lines
            lines.append("```")
    return "\n".join(lines) + "\n", problems

