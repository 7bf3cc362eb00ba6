"""``python -m airtank`` -- same as the ``airtank`` console script."""

from airtank.cli.main import main

if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
