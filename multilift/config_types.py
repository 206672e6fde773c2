"""Typed config dataclasses from plain dicts: unknown keys and wrong types refused by name.

Hydra hands the entry points plain values (`train.num_envs=abc` arrives as the string 'abc');
a dataclass would then fail deep inside with "could not convert string to float". These checks
run first and say which key holds what, and what it must be; ranges and cross-key rules stay
with each dataclass.
"""

import dataclasses
import json
import types
import typing
from collections.abc import Collection, Mapping
from typing import Any, TypeVar

T = TypeVar("T")

_NAMES = {bool: "true or false", int: "an integer", float: "a number", str: "a string",
          dict: "a mapping"}


def _is_number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def _matches(value: Any, hint: Any) -> bool:
    """Whether `value` (as YAML / the override grammar give it) can stand for type `hint`."""
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if origin in (typing.Union, types.UnionType):
        return any(_matches(value, a) for a in args)
    if hint is type(None):
        return value is None
    if hint is bool:
        return isinstance(value, bool)
    if hint is int:
        return _is_number(value) and float(value) == int(value)
    if hint is float:
        return _is_number(value)
    if origin is tuple or hint is tuple:
        if _is_number(value):  # a scalar stands for every entry where a dataclass allows it
            return all(a in (float, int, Ellipsis) for a in args)
        if not isinstance(value, list | tuple):
            return False
        inner = [a for a in args if a is not Ellipsis]
        return all(_matches(v, inner[0] if Ellipsis in args else inner[i])
                   for i, v in enumerate(value) if i < len(inner) or Ellipsis in args)
    if hint in (str, dict):
        return isinstance(value, hint)
    return True  # a type these checks do not know: left to the dataclass


def _describe(hint: Any) -> str:
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if origin in (typing.Union, types.UnionType):
        return " or ".join("null" if a is type(None) else _describe(a) for a in args)
    if origin is tuple:
        inner = [a for a in args if a is not Ellipsis]
        count = "" if Ellipsis in args else f"{len(inner)} "
        return f"a list of {count}{_describe(inner[0]).removeprefix('a ').removeprefix('an ')}s"
    return _NAMES.get(hint, getattr(hint, "__name__", str(hint)))


def check_fields(prefix: str, cls: type, values: Mapping[str, Any]) -> None:
    """Raise ValueError naming `<prefix>.<key>` for the first value that cannot be its field's
    type; keys that are not fields of `cls` are left to the caller."""
    hints = typing.get_type_hints(cls)
    for field in dataclasses.fields(cls):
        if field.name in values and not _matches(values[field.name], hints[field.name]):
            raise ValueError(f"{prefix}{field.name}={values[field.name]!r} must be "
                             f"{_describe(hints[field.name])}")


def check_value(key: str, value: Any, hint: Any) -> None:
    """Raise ValueError naming `key` if `value` cannot be of type `hint`."""
    if not _matches(value, hint):
        raise ValueError(f"{key}={value!r} must be {_describe(hint)}")


def check_keys(group: str, keys: Collection[str], allowed: Collection[str]) -> None:
    """Raise ValueError naming the keys of `group` that are not in `allowed`, listing those."""
    unknown = sorted(set(keys) - set(allowed))
    if unknown:
        raise ValueError(f"unknown {group} key(s) {unknown}; allowed: {sorted(allowed)}")


def _as_tuples(value: Any) -> Any:
    """Lists (as YAML and JSON give them) as tuples, nested ones too."""
    return tuple(_as_tuples(v) for v in value) if isinstance(value, list | tuple) else value


def typed_config(cls: type[T], values: Mapping[str, Any], group: str, prefix: str | None = None,
                 fixed: Mapping[str, Any] | None = None) -> T:
    """`cls(**values, **fixed)` with every check by name, before the dataclass sees a value.

    Args:
      cls: a dataclass; its fields are the keys `values` may hold.
      values: plain values (YAML, JSON, Hydra); a list becomes a tuple where the field is one.
      group: the keys' config group in messages ("unknown train key(s) [...]; allowed: [...]").
      prefix: what names a key in type errors (default `<group>.`: "train.num_envs='a' must be
        an integer"); "" for top-level keys.
      fixed: fields the caller sets (never `values`: they are not allowed keys there).
    """
    fixed = dict(fixed or {})
    hints = typing.get_type_hints(cls)
    names = [f.name for f in dataclasses.fields(cls) if f.name not in fixed]
    check_keys(group, values, names)
    check_fields(f"{group}." if prefix is None else prefix, cls, values)
    typed = {k: _as_tuples(v) if _is_tuple(hints[k]) else v for k, v in values.items()}
    return cls(**typed, **fixed)


def _is_tuple(hint: Any) -> bool:
    """Whether `hint` is a tuple type or an optional one."""
    if typing.get_origin(hint) in (typing.Union, types.UnionType):
        return any(_is_tuple(a) for a in typing.get_args(hint))
    return hint is tuple or typing.get_origin(hint) is tuple


def field_defaults(cls: type) -> dict:
    """A dataclass's fields and defaults as plain values, "???" (Hydra: must be set) where a
    field has none: the node a config schema registers."""
    def default(f):
        if f.default_factory is not dataclasses.MISSING:
            return f.default_factory()
        return "???" if f.default is dataclasses.MISSING else f.default

    return json.loads(json.dumps({f.name: default(f) for f in dataclasses.fields(cls)}))
