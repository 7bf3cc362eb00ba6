"""The TOML writer behind 'save case' round-trips any case the API accepts (hypothesis)."""

from __future__ import annotations

import tomllib

from hypothesis import given, settings
from hypothesis import strategies as st

from airtank.cases._toml import locate
from airtank.web.app import case_to_toml

text = st.text(max_size=30)
table = st.dictionaries(st.sampled_from(["volume", "p0", "T0", "outlet", "back", "until", "odd key", "ü"]),
                        text, max_size=5)
cases = st.fixed_dictionaries(
    {"kind": st.sampled_from(["discharge", "sequence"]), "title": text},
    optional={"tank": table, "model": st.fixed_dictionaries({"n": st.floats(1, 2), "points": st.integers(20, 5000)}),
              "charge-discharge": table, "step": st.lists(table.filter(bool), min_size=1, max_size=3)})


@settings(max_examples=200, deadline=None)
@given(cases)
def test_case_to_toml_round_trips(case):
    out = tomllib.loads(case_to_toml(case))
    expect = {k: v for k, v in case.items() if not (isinstance(v, dict) and not v)}
    assert out == expect


def test_locate_finds_keys_written_by_the_writer():
    t = case_to_toml({"kind": "sequence", "tank": {"p0": "7 bar(g)"},
                      "step": [{"scenario": "charge"}, {"scenario": "discharge", "outlet": "d=3 mm"}]})
    lines = t.splitlines()
    assert lines[locate(t, ("step", 1, "outlet")) - 1] == 'outlet = "d=3 mm"'
    assert lines[locate(t, ("tank", "p0")) - 1] == 'p0 = "7 bar(g)"'
