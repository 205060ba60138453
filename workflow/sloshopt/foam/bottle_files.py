"""Reading a bottle's file (a profile CSV or a surface), with errors that name the file."""

from __future__ import annotations

from pathlib import Path

__all__ = ["GeometryError", "read_bottle_file"]


class GeometryError(ValueError):
    """A geometry field is out of its allowed range."""


def read_bottle_file(path: str | Path, kind: str) -> bytes:
    """The bytes of a bottle's ``kind`` ("profile", "surface") file; GeometryError naming it if it cannot be read."""
    try:
        return Path(path).read_bytes()
    except FileNotFoundError:
        raise GeometryError(f"{path}: no such {kind} file") from None
    except OSError as exc:
        raise GeometryError(f"{path}: cannot read the {kind} ({exc.strerror or exc})") from None
