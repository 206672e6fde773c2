"""Values of the wrong type are refused by key before any dataclass sees them."""

import dataclasses

import pytest

from multilift.config_types import check_fields, check_value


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
