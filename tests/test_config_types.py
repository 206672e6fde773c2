"""Unknown keys and values of the wrong type are refused by name before any dataclass sees them."""

import dataclasses

import pytest

from multilift.config_types import check_fields, check_keys, check_value, typed_config


@dataclasses.dataclass
class Example:
    count: int = 1
    rate: float = 0.5
    flag: bool = False
    name: str = "a"
    limit: float | None = None
    pair: tuple[float, float] = (0.0, 1.0)
    sizes: tuple[int, ...] = (8,)


@pytest.mark.parametrize("values", [
    {"count": 3, "rate": 2, "flag": True, "name": "b", "limit": None, "pair": [1, 2.5],
     "sizes": [16, 16]},
    {"count": 4e8, "rate": 1e-3, "limit": 2.0, "pair": 0.0, "sizes": []},  # 4e8: YAML float
])
def test_values_of_the_right_type_pass(values):
    check_fields("x.", Example, values)


@pytest.mark.parametrize("key,value,message", [
    ("count", "abc", "x.count='abc' must be an integer"),
    ("count", 2.5, "x.count=2.5 must be an integer"),
    ("count", True, "x.count=True must be an integer"),
    ("rate", "abc", "x.rate='abc' must be a number"),
    ("flag", "yes", "x.flag='yes' must be true or false"),
    ("name", 3, "x.name=3 must be a string"),
    ("limit", "abc", "x.limit='abc' must be a number or null"),
    ("pair", "abc", "x.pair='abc' must be a list of 2 numbers"),
    ("pair", [1, "b"], r"x.pair=\[1, 'b'\] must be a list of 2 numbers"),
    ("sizes", ["a"], r"x.sizes=\['a'\] must be a list of integers"),
])
def test_a_wrong_type_names_the_key(key, value, message):
    with pytest.raises(ValueError, match=message):
        check_fields("x.", Example, {key: value})


def test_unknown_keys_are_left_to_the_caller():
    check_fields("x.", Example, {"not_a_field": "abc"})


def test_check_value():
    check_value("seed", 3, int)
    with pytest.raises(ValueError, match="seed='abc' must be an integer"):
        check_value("seed", "abc", int)


def test_typed_config_builds_the_dataclass_with_tuples():
    built = typed_config(Example, {"count": 2, "pair": [1.0, 2.0], "sizes": [4, 4]}, "x")
    assert built == Example(count=2, pair=(1.0, 2.0), sizes=(4, 4))


def test_typed_config_names_an_unknown_key_and_lists_the_allowed_ones():
    with pytest.raises(ValueError) as info:
        typed_config(Example, {"count": 2, "rat": 0.1}, "x")
    assert str(info.value) == ("unknown x key(s) ['rat']; allowed: ['count', 'flag', 'limit', "
                               "'name', 'pair', 'rate', 'sizes']")


def test_typed_config_names_a_wrong_type_by_key():
    with pytest.raises(ValueError, match="x.rate='fast' must be a number"):
        typed_config(Example, {"rate": "fast"}, "x")
    with pytest.raises(ValueError, match="^rate='fast' must be a number"):
        typed_config(Example, {"rate": "fast"}, "x", prefix="")


def test_fixed_fields_are_set_by_the_caller_not_the_dict():
    assert typed_config(Example, {"rate": 1.0}, "x", fixed={"name": "b"}).name == "b"
    with pytest.raises(ValueError, match=r"unknown x key\(s\) \['name'\]"):
        typed_config(Example, {"name": "c"}, "x", fixed={"name": "b"})


def test_check_keys():
    check_keys("g", ["a"], ("a", "b"))
    with pytest.raises(ValueError, match=r"unknown g key\(s\) \['c'\]; allowed: \['a', 'b'\]"):
        check_keys("g", ["a", "c"], ("b", "a"))
