"""Build hook: the wheel carries the repository's ``examples/`` as ``airtank/examples/``.

The repository keeps ``examples/`` at the top (the README, the docs, the tests and
``make demo`` name ``examples/...``); ``build_py`` copies it into the built package so that
an installed airtank has its example cases and their side files (``airtank examples``,
the web app).  Everything else is in ``pyproject.toml``.  See docs/architecture.md,
"Examples in the wheel".
"""

from __future__ import annotations

import shutil
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

HERE = Path(__file__).resolve().parent


class build_py_with_examples(build_py):  # noqa: N801  (setuptools' command naming)
    def run(self) -> None:
        super().run()
        src = HERE / "examples"
        if not src.is_dir():  # an sdist without examples/ cannot make a complete wheel
            raise SystemExit("examples/ is missing: build from the repository or from the sdist")
        dest = Path(self.build_lib) / "airtank" / "examples"
        if dest.exists():
            shutil.rmtree(dest)
        shutil.copytree(src, dest, ignore=shutil.ignore_patterns("__pycache__", "*.pyc", ".*"))


setup(cmdclass={"build_py": build_py_with_examples})
