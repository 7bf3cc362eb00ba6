"""The TOML writer behind 'save case' round-trips any case the API accepts (hypothesis)."""

from __future__ import annotations

import tomllib

from hypothesis import given, settings
from hypothesis import strategies as st

from airtank.cases._toml import case_to_toml, locate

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


leaf = st.one_of(st.text(max_size=12), st.integers(-5, 10**6), st.floats(allow_nan=True), st.booleans(),
                 st.sampled_from(["7 bar(g)", "7 bar", "50 L", "d=3 mm, cd=0.8", "20 degC", "heat-transfer",
                                  "charge", "discharge", "polytropic", "1 bar(a)"]))
anything = st.recursive(leaf, lambda c: st.lists(c, max_size=3) | st.dictionaries(
    st.sampled_from(["volume", "p0", "T0", "outlet", "inlet", "supply", "until", "back", "scenario", "thermal",
                     "n", "gas", "points", "vessel", "component", "x"]), c, max_size=4), max_leaves=12)
engine_like = st.fixed_dictionaries(
    {}, optional={"kind": st.sampled_from(["discharge", "charge", "charge-discharge", "transfer", "sequence", 3]),
                  "tank": anything, "tank2": anything, "model": anything, "site": anything,
                  "discharge": anything, "charge": anything, "transfer": anything, "step": anything,
                  "title": anything})


@settings(max_examples=300, deadline=None)
@given(engine_like)
def test_any_engine_case_is_accepted_or_refused_with_a_key(data):
    from airtank.cases import parse_case
    from airtank.errors import InputError

    try:
        case = parse_case(data)
    except InputError as exc:
        assert exc.param and exc.message
        return
    assert case.kind in ("discharge", "charge", "charge-discharge", "transfer", "sequence")
