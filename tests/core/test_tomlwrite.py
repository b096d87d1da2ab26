"""The TOML writer: whatever it writes, tomllib reads back exactly (arbitrary keys and strings)."""

import math
import tomllib

from hypothesis import given, settings
from hypothesis import strategies as st

from aerokit.core.config import tomlwrite

scalars = st.one_of(st.text(), st.booleans(), st.integers(-2 ** 63, 2 ** 63 - 1),
                    st.floats(allow_nan=False), st.lists(st.text(), max_size=3))
tables = st.recursive(st.dictionaries(st.text(), scalars, max_size=4),
                      lambda inner: st.dictionaries(st.text(), st.one_of(scalars, inner, st.lists(inner, min_size=1,
                                                                                                  max_size=2)),
                                                    max_size=4),
                      max_leaves=20)


@settings(max_examples=300, deadline=None)
@given(tables)
def test_every_table_round_trips(data):
    assert tomllib.loads(tomlwrite.dumps(data)) == data


@given(st.text())
def test_control_characters_are_written_as_escapes(s):
    text = tomlwrite.dumps({"name": s})
    assert not any(ord(c) < 0x20 and c not in "\t\n" or 0x7f <= ord(c) <= 0x9f for c in text)
    assert tomllib.loads(text)["name"] == s


def test_the_strings_of_the_issue():
    for s in ("car\r\nline", "bell\x07", "esc\x1b[31m", "nul\x00", "[/oops]", 'q"uote\\', "\u0085next line"):
        assert tomllib.loads(tomlwrite.dumps({"vehicle": {"name": s}, s: 1.5}))["vehicle"]["name"] == s
    assert tomlwrite.dumps({"x": math.inf, "y": -math.inf}) == "x = inf\ny = -inf\n"
