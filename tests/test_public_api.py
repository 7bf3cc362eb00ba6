"""The public surface: every name in airtank.__all__ resolves; import stays light."""

import subprocess
import sys

import airtank


def test_all_names_resolve():
    missing = []
    for name in airtank.__all__:
        try:
            getattr(airtank, name)
        except (AttributeError, ImportError) as exc:
            missing.append(f"{name}: {exc}")
    assert not missing, missing
    assert all(not n.startswith("_") or n == "__version__" for n in airtank.__all__)
    assert sorted(set(airtank.__all__)) == sorted(airtank.__all__)


def test_unknown_attribute():
    try:
        airtank.does_not_exist  # noqa: B018
    except AttributeError as exc:
        assert "does_not_exist" in str(exc)
    else:  # pragma: no cover
        raise AssertionError("expected AttributeError")


def test_import_is_light():
    code = ("import sys, airtank; "
            "print(','.join(m for m in ('scipy', 'CoolProp', 'plotly', 'pint', 'pandas', 'numpy') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""
