"""Reading logs and differentiating them (airtank.measure.log, airtank.measure.signal)."""

from __future__ import annotations

import io

import numpy as np
import pytest

from airtank.constants import PSI
from airtank.errors import InputError
from airtank.measure.log import read_log
from airtank.measure.signal import local_poly, noise_sigma


def _csv(text: str):
    return read_log(io.StringIO(text))


@pytest.mark.parametrize(
    ("header", "value", "expected"),
    [
        ("p [bar(g)]", "6", 6e5 + 101325.0),
        ("p [bar(a)]", "6", 6e5),
        ("p (psig)", "100", 100 * PSI + 101325.0),
        ("p [psia]", "100", 100 * PSI),
        ("p [MPa(g)]", "0.5", 5e5 + 101325.0),
        ("p [kPa(a)]", "350", 3.5e5),
        ("pressure_bar_abs", "2.5", 2.5e5),
        ("pressure_bar_g", "2.5", 2.5e5 + 101325.0),
        ("p / barg", "1", 1e5 + 101325.0),
    ],
)
def test_pressure_units_from_headers(header, value, expected):
    log = _csv(f"t [s],{header}\n0,{value}\n1,{value}\n2,{value}\n")
    # exact unit algebra (rtol 1e-12: conversion factors only)
    assert log.p[0] == pytest.approx(expected, rel=1e-12)


def test_time_and_temperature_units_and_gaps():
    log = _csv("time [ms],p [bar(a)],T [°C]\n0,5,20\n500,4.9,\n1000,4.8,19.5\n1500,4.7,19\n")
    assert log.t.tolist() == [0.0, 0.5, 1.0, 1.5]
    tT, TT = log.channel("T")
    assert tT.tolist() == [0.0, 1.0, 1.5]          # the gap is left out, not filled in
    assert TT[0] == pytest.approx(293.15, abs=1e-9)
    assert log.T is None                            # no T at every pressure sample
    assert any("empty cell" in n for n in log.notes)
    t, p, T = log.joint("p", "T")
    assert t.tolist() == [0.0, 1.0, 1.5] and p[1] == pytest.approx(4.8e5) and T[2] == pytest.approx(292.15)


def test_underscore_headers_like_the_validation_data():
    log = read_log("examples/logs/validation/haque1992-n2-blowdown-I1/pressure.csv")
    assert log.columns == {"t": "time_s", "p": "pressure_bar_abs"}
    assert log.p[0] == pytest.approx(150.02e5)


def test_semicolon_decimal_comma_comments_and_option_units():
    text = "# logger X\n# second line\ntime;druck;temp\n0;6,5;20,0\n1;6,1;19,5\n2;5,9;19,0\n"
    log = read_log(io.StringIO(text), p_unit="bar(g)", T_unit="degC")
    assert log.p.tolist() == pytest.approx([6.5e5 + 101325, 6.1e5 + 101325, 5.9e5 + 101325])
    assert log.channel("T")[1][1] == pytest.approx(292.65)


def test_second_header_row_of_units():
    log = _csv("time,pressure,temperature\ns,bar(g),degC\n0,6,20\n1,5.5,19\n2,5.1,18\n")
    assert log.p[0] == pytest.approx(6e5 + 101325.0)
    assert log.channel("T")[1][2] == pytest.approx(291.15)
    with pytest.raises(InputError, match=r"row 2 \(line 4\)"):
        _csv("time,pressure\ns,bar(g)\n0,6\n1,x\n")


def test_clock_time_stamps():
    log = _csv("timestamp,p [bar(g)]\n2024-05-01 10:00:00.000,6\n2024-05-01 10:00:00.250,5.9\n"
               "2024-05-01 10:00:01.000,5.8\n")
    assert log.t.tolist() == pytest.approx([0.0, 0.25, 1.0])


def test_excel_round_trip(tmp_path):
    import pandas as pd

    path = tmp_path / "log.xlsx"
    pd.DataFrame({"t [s]": [0.0, 0.1, 0.2, 0.3], "p [bar(g)]": [6.0, 5.9, 5.8, 5.7],
                  "u [V]": [0, 0, 5, 5]}).to_excel(path, index=False)
    log = read_log(path)
    assert log.p[3] == pytest.approx(5.7e5 + 101325.0)
    assert log.channel("u")[1].tolist() == [0, 0, 5, 5]


def test_bare_bar_refused_with_both_spellings():
    with pytest.raises(InputError, match=r"'p \[bar\]'.*gauge or absolute.*bar\(g\).*bar\(a\)") as e:
        _csv("t [s],p [bar]\n0,6\n1,5\n2,4\n")
    assert e.value.param == "p_unit"


def test_unreadable_cell_names_column_row_and_line():
    with pytest.raises(InputError, match=r"column 'p \[bar\(g\)\]', row 3 \(line 4\): cannot read 'abc'"):
        _csv("t [s],p [bar(g)]\n0,6\n1,5\n2,abc\n3,4\n")


def test_time_not_increasing_names_row():
    with pytest.raises(InputError, match=r"row 3 \(line 4\): time 1 s is not after 2 s") as e:
        _csv("t [s],p [bar(g)]\n0,6\n2,5\n1,4\n3,4\n")
    assert e.value.param == "time_col"


def test_missing_columns_and_units():
    with pytest.raises(InputError, match="no time column"):
        _csv("a,p [bar(g)]\n0,6\n1,5\n2,4\n")
    with pytest.raises(InputError, match="no pressure column"):
        _csv("t [s],x\n0,6\n1,5\n2,4\n")
    with pytest.raises(InputError, match="has no unit"):
        _csv("t [s],p\n0,6\n1,5\n2,4\n")
    with pytest.raises(InputError, match="below absolute zero"):
        _csv("t [s],p [bar(a)],T [K]\n0,6,-3\n1,5,290\n2,4,290\n")
    with pytest.raises(InputError, match="not a positive absolute pressure"):
        _csv("t [s],p [bar(g)]\n0,6\n1,-2\n2,4\n")
    with pytest.raises(InputError, match="does not exist"):
        read_log("no/such/file.csv")


def test_derivative_exact_for_quadratic_at_the_ends_on_irregular_grid():
    rng = np.random.default_rng(0)
    t = np.sort(rng.uniform(0, 10, 200))
    y = 2.0 + 0.5 * t - 0.03 * t**2
    lf = local_poly(t, y, window=1.5)
    # the local quadratic is exact for a quadratic (1e-9: round-off of the local solves)
    assert lf.valid.all()
    assert np.allclose(lf.dy, 0.5 - 0.06 * t, atol=1e-9)
    assert np.allclose(lf.y, y, atol=1e-9)


def test_derivative_does_not_invent_values_beside_a_gap():
    t = np.concatenate([np.arange(0, 5, 0.1), np.arange(8, 10, 0.1)])
    y = np.sin(t)
    lf = local_poly(t, y, window=0.25)      # only 2-3 samples per window: not enough
    assert not lf.valid.any()
    lf = local_poly(t, y, window=0.7)
    # next to the gap the window is one-sided real data; the slope error stays within the
    # bias of a centred local quadratic, max|y'''|·h²/10 = 0.35²/10 = 0.01225
    assert lf.valid.all()
    assert np.allclose(lf.dy, np.cos(t), atol=0.01225)


def test_noise_sigma_recovers_white_noise():
    rng = np.random.default_rng(5)
    t = np.linspace(0, 20, 5000)
    y = 7e5 * np.exp(-t / 8) + rng.normal(0, 300.0, t.size)
    # robust MAD estimate: within 5 % for 5000 samples
    assert noise_sigma(y) == pytest.approx(300.0, rel=0.05)
