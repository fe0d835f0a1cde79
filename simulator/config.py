"""Settings as small documented dataclasses, validated from YAML mappings; errors name the key.

Every settings dataclass of a scene declares its fields with :func:`described` (a default and a
description that the documentation and the workflow's JSON schema show) and checks its values in
``__post_init__``. :func:`from_mapping` builds one from a mapping: unknown keys, wrong types and
values refused by ``__post_init__`` all raise :class:`ConfigError` with the key path
(``resolution.gap_d``). A field typed with an :class:`enum.Enum` takes the member's value
(``drain: both``) and lists the allowed values when refused.
"""
from __future__ import annotations

import dataclasses
import enum
import re
import types
import typing


class ConfigError(ValueError):
    """A settings file or value that does not validate; the message names the key."""


def described(default, description: str):
    """A dataclass field with its default and the description that docs and schemas show."""
    return dataclasses.field(default=default, metadata={"description": description})


def choices(enum_type: type[enum.Enum]) -> list[str]:
    """The values a field of ``enum_type`` accepts, in declaration order."""
    return [member.value for member in enum_type]


#: a decimal number as text, with or without an exponent (not nan or inf)
NUMBER = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?")


def _coerce(value, tp, key):
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        if value is None:
            return None
        return _coerce(value, args[0], key)
    if isinstance(tp, type) and issubclass(tp, enum.Enum):
        if isinstance(value, tp):
            return value
        try:
            return tp(value)
        except ValueError:
            raise ConfigError(f"key {key!r} = {value!r} must be one of {choices(tp)}") from None
    if tp is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"key {key!r}: expected true/false, got {value!r}")
        return value
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(f"key {key!r}: expected an integer, got {value!r}")
        return value
    if tp is float:
        if isinstance(value, str) and NUMBER.fullmatch(value.strip()):
            return float(value)  # YAML 1.1 reads 1.0e3 and 1e3 (no sign in the exponent) as text
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(f"key {key!r}: expected a number, got {value!r}")
        return float(value)
    if tp is str:
        if not isinstance(value, str):
            raise ConfigError(f"key {key!r}: expected a string, got {value!r}")
        return value
    if origin in (list, tuple):
        (inner, *_) = typing.get_args(tp) or (float,)
        if not isinstance(value, (list, tuple)):
            raise ConfigError(f"key {key!r}: expected a list, got {value!r}")
        return tuple(_coerce(v, inner, f"{key}[{k}]") for k, v in enumerate(value))
    return value


def from_mapping(cls, mapping: dict, where: str = ""):
    """Build dataclass ``cls`` from a mapping; unknown keys, wrong types and values refused by
    ``__post_init__`` all raise ConfigError naming the key (prefixed by ``where``)."""
    if not isinstance(mapping, dict):
        raise ConfigError(f"{where.rstrip('.') or 'settings'}: expected a mapping of keys, "
                          f"got {mapping!r}")
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls)}
    unknown = sorted(set(mapping) - set(fields))
    if unknown:
        raise ConfigError(f"unknown key {where + unknown[0]!r}; allowed keys: {sorted(fields)}")
    values = {k: _coerce(v, hints[k], where + k) for k, v in mapping.items()}
    try:
        return cls(**values)
    except ConfigError:
        raise
    except (ValueError, TypeError) as err:
        raise ConfigError(_with_path(str(err), where, fields)) from err


def _with_path(message: str, where: str, names) -> str:
    """The message of a value refused by ``__post_init__`` with its keys as full paths
    (``key 'gap_d'`` -> ``key 'resolution.gap_d'``); one that names no key says where it is."""
    if not where:
        return message
    pattern = re.compile(r"'(%s)'" % "|".join(map(re.escape, sorted(names, key=len, reverse=True))))
    qualified, n = pattern.subn(lambda m: f"'{where}{m.group(1)}'", message)
    return qualified if n else f"{where.rstrip('.')}: {message}"


def plain(value):
    """A settings value as YAML, JSON and netCDF write it: an enum member as its value."""
    return value.value if isinstance(value, enum.Enum) else value


def to_mapping(obj, only_changed: bool = True) -> dict:
    """The fields of a settings dataclass as plain values; with ``only_changed``, only those
    that differ from the class defaults."""
    out = {}
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        if only_changed and f.default is not dataclasses.MISSING and value == f.default:
            continue
        out[f.name] = plain(value)
    return out


def describe(cls) -> dict[str, str]:
    """key -> description, for documentation and the workflow schema."""
    return {f.name: f.metadata.get("description", "") for f in dataclasses.fields(cls)}
