"""Numbers and booleans that arrive as strings, read by the field types of a dataclass.

Snakemake's ``--config 'cfd={geometry: {rest_level: 0.024}}'`` passes every scalar nested in a
mapping as a string (YAML's base loader); the settings dataclasses take them by their declared
``float``, ``int`` and ``bool`` fields, and leave every other value as it came.
"""

from __future__ import annotations

from dataclasses import fields

__all__ = ["typed_fields"]

_TRUE, _FALSE = ("true", "yes", "on"), ("false", "no", "off")


def _typed(value: str, kind: str):
    text = value.strip()
    try:
        if kind == "float":
            return float(text)
        if kind == "int":
            number = float(text)
            return int(number) if number.is_integer() else value
    except ValueError:
        return value
    if kind == "bool" and text.lower() in _TRUE + _FALSE:
        return text.lower() in _TRUE
    return value


def typed_fields(cls, data: dict) -> dict:
    """``data`` with each string value of a ``float``/``int``/``bool`` field of dataclass ``cls`` made
    that type (a string that does not read as one is left, for the class's own check to name)."""
    kinds = {f.name: str(f.type).split("|")[0].strip() for f in fields(cls)}
    return {
        k: _typed(v, kinds[k]) if isinstance(v, str) and kinds.get(k) in ("float", "int", "bool") else v
        for k, v in data.items()
    }
