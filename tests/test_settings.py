"""One way to write a setting on a command line or in a spec: KEY=VALUE and dotted keys."""

from __future__ import annotations

import pytest

from tnapf_sim.config_tree import ConfigError, parse_setting, parse_value, set_dotted


@pytest.mark.parametrize(
    "raw, value",
    [("3", 3), ("-2", -2), ("0.2", 0.2), ("1e3", 1000.0), ("true", True), ("False", False),
     ("none", None), ("null", None), ("octile", "octile"), ("[0.2, 0.4]", [0.2, 0.4]),
     ("{at_s: 4, close: door_west}", {"at_s": 4, "close": "door_west"})],
)  # fmt: skip
def test_values_read_as_a_user_writes_them(raw, value):
    assert parse_value(raw) == value and type(parse_value(raw)) is type(value)


def test_settings_and_their_errors():
    assert parse_setting("lidar.dropout=0.2") == ("lidar.dropout", 0.2)
    assert parse_setting(" heuristic = octile ") == ("heuristic", "octile")
    for bad in ("dropout", "=3", "lidar..dropout=1", "x=", "x=[1, 2"):
        with pytest.raises(ValueError) as err:
            parse_setting(bad)
        assert "\n" not in str(err.value)


def test_a_dotted_key_sets_a_copy_through_mappings_and_lists():
    data = {"lidar": {"dropout": 0.0}, "events": [{"at_s": 1.0}]}
    new = set_dotted(data, "events.0.at_s", 2.0)
    new = set_dotted(new, "wheels.slip", 0.5)
    assert new == {"lidar": {"dropout": 0.0}, "events": [{"at_s": 2.0}], "wheels": {"slip": 0.5}}
    assert data["events"][0]["at_s"] == 1.0  # the original is untouched
    with pytest.raises(ConfigError, match=r"lidar.dropout.x: faults.lidar.dropout is a value"):
        set_dotted(data, "lidar.dropout.x", 1, "faults")
    with pytest.raises(ConfigError, match=r"'3' does not index the list at faults.events"):
        set_dotted(data, "events.3.at_s", 1, "faults")
