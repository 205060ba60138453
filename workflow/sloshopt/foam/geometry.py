"""Axisymmetric bottle-top profiles: radius against height, rest level, freeboard.

Coordinates: the bottle axis is the z axis, z = 0 is the bottom of the
computational domain (a horizontal cut through the liquid: the mesh covers only
the top of the bottle, as in the paper's Fig. 5), z = ``height`` is the mouth.
The liquid at rest fills the bottle up to ``rest_level``; the freeboard is
``height - rest_level``.  All lengths in metres.

Three shapes:

* ``bottle`` (default): a straight body of ``body_radius`` up to
  ``shoulder_start``, a shoulder narrowing smoothly (half cosine) to
  ``neck_radius`` at ``shoulder_end``, and a straight neck up to ``height``.
  The defaults are a 50 mm body with a 25 mm bore neck, rest level 15 mm
  below the start of the shoulder and 50 mm below the mouth.
* ``cylinder``: ``body_radius`` all the way up (shoulder and neck ignored).
* ``profile``: any axisymmetric bottle, radius against height from a CSV
  (``read_profile``), linear in z between its rows.  ``body_radius`` is the
  radius at the cut (the widest point: every mesh column starts at the cut),
  ``height`` the last row's z (the mouth), ``neck_radius`` the narrowest radius;
  shoulder fields unused.  Config: ``geometry: {profile: PATH, rest_level: M}``.
* ``surface``: any bottle, axisymmetric or not, as a closed triangulated surface
  (STL and the other formats of ``foam.surface``), read by ``read_surface``.
  ``body_radius`` is the half-width W of the mesh box (the largest |x| or |y|),
  ``height`` the surface's highest z (the mouth), ``radius(z)`` the radius of
  the circle of the same area as the section at z (what the linear model and the
  features take; the mesher asks the surface itself, ``wall_gap``; the surrogate
  seeds' pendulum, the section's own mode along the motion, ``mode_wavenumber``).
  Config: ``geometry: {surface: PATH, rest_level: M}``.

A profile CSV has the header ``z_m,r_m`` and one row per height, z from 0 (the
cut through the liquid) strictly up to the mouth, r > 0 and nowhere above the
radius at the cut; lines starting with ``#`` are comments.  Example files:
``cases/profiles/``; ``docs/bottles.md`` says how to make one, and how to give a
bottle as a surface (``cases/surfaces/``).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from ..physics.modal import XI_1, section_wavenumber
from .bottle_files import GeometryError, read_bottle_file
from .field_strings import typed_fields
from .surface import SURFACE_SUFFIXES, equal_area_radii, read_surface_file
from .surface import wall_gap as surface_wall_gap

__all__ = [
    "BottleGeometry",
    "GeometryError",
    "DEFAULT_BOTTLE",
    "cylinder",
    "read_profile",
    "read_surface",
    "read_bottle",
    "PROFILE_HEADER",
]

SHAPES = ("bottle", "cylinder", "profile", "surface")
SECTION_STEP = 2.5e-4
"""m: spacing of the sections at which a surface bottle's equal-area radius is tabulated."""
PROFILE_HEADER = "z_m,r_m"
SECTION_CELLS = 160
"""Cells across 2 W of the grid on which a surface bottle's section is sampled for its sloshing mode."""


@dataclass(frozen=True)
class BottleGeometry:
    """Axisymmetric bottle top; see the module docstring for the coordinates."""

    shape: str = "bottle"
    body_radius: float = 0.025  # m
    neck_radius: float = 0.0125  # m, bottle only
    rest_level: float = 0.025  # m above the bottom cut: the liquid depth modelled
    shoulder_start: float = 0.040  # m, bottle only
    shoulder_end: float = 0.060  # m, bottle only
    height: float = 0.075  # m, the mouth (top of the domain)
    profile: str | None = None  # profile only: the CSV it was read from (for messages and records)
    profile_points: tuple = ()  # profile: ((z, r), ...) in m, as read; surface: (z, equal-area radius) sections
    surface: str | None = None  # surface only: the file it was read from
    surface_sha256: str = ""  # surface only: of the file's bytes (a changed file is refused)

    def __post_init__(self):
        if self.shape not in SHAPES:
            raise GeometryError(f"geometry.shape must be one of {', '.join(SHAPES)}, got {self.shape!r}")
        if self.shape == "profile":
            self._check_profile()
            return
        if self.shape == "surface":
            object.__setattr__(self, "profile_points", tuple(tuple(float(v) for v in p) for p in self.profile_points))
            self._check_rest_level()
            return
        for name in ("body_radius", "neck_radius", "rest_level", "shoulder_start", "shoulder_end", "height"):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not np.isfinite(value):
                raise GeometryError(f"geometry.{name} must be a finite number, got {value!r}")
        if not 0.002 <= self.body_radius <= 0.5:
            raise GeometryError(f"geometry.body_radius must be in [0.002, 0.5] m, got {self.body_radius!r}")
        if not 0.0 < self.rest_level < self.height:
            raise GeometryError(
                f"geometry.rest_level must be in (0, height = {self.height:g}) m, got {self.rest_level!r}"
            )
        if not self.height <= 2.0:
            raise GeometryError(f"geometry.height must be in (rest_level, 2] m, got {self.height!r}")
        if self.shape == "bottle":
            if not 0.0 < self.neck_radius <= self.body_radius:
                raise GeometryError(
                    f"geometry.neck_radius must be in (0, body_radius = {self.body_radius:g}] m, "
                    f"got {self.neck_radius!r}"
                )
            if not self.rest_level <= self.shoulder_start:
                raise GeometryError(
                    f"geometry.shoulder_start must be in [rest_level = {self.rest_level:g}, "
                    f"shoulder_end] m, got {self.shoulder_start!r}"
                )
            if not self.shoulder_start <= self.shoulder_end <= self.height:
                raise GeometryError(
                    f"geometry.shoulder_end must be in [shoulder_start = {self.shoulder_start:g}, "
                    f"height = {self.height:g}] m, got {self.shoulder_end!r}"
                )

    @property
    def source(self) -> str:
        """What error messages name: the profile's or the surface's file, else ``geometry``."""
        return self.profile or self.surface or "geometry"

    def _check_profile(self):
        z, r = _profile_arrays(self.profile_points)
        object.__setattr__(self, "profile_points", tuple((float(a), float(b)) for a, b in zip(z, r)))  # JSON lists
        where = self.source
        _check_points(z, r, where)
        if self.body_radius != r[0] or self.height != z[-1] or self.neck_radius != r.min():
            raise GeometryError(
                f"{where}: body_radius, height and neck_radius of a profile come from its points "
                f"(use BottleGeometry.from_profile)"
            )
        self._check_rest_level()

    def _check_rest_level(self):
        where = self.source
        if not (isinstance(self.rest_level, (int, float)) and np.isfinite(self.rest_level)):
            raise GeometryError(f"{where}: rest_level must be a finite number, got {self.rest_level!r}")
        if not 0.0 < self.rest_level < self.height:
            raise GeometryError(
                f"{where}: rest level {self.rest_level:g} m must lie above the cut (z = 0) and below "
                f"the mouth (z = {self.height:g} m)"
            )

    @classmethod
    def from_profile(cls, z, r, rest_level: float, source: str | None = None, rows=None) -> BottleGeometry:
        """A ``profile`` bottle from heights ``z`` (m, from 0 up to the mouth) and radii ``r`` (m), shape (n,);
        ``rows`` labels each point in error messages (default ``point i``)."""
        z, r = np.asarray(z, dtype=float), np.asarray(r, dtype=float)
        _check_points(z, r, source or "geometry", rows)
        return cls(
            shape="profile",
            body_radius=float(r[0]),
            neck_radius=float(r.min()),
            rest_level=rest_level,
            shoulder_start=float(z[-1]),
            shoulder_end=float(z[-1]),
            height=float(z[-1]),
            profile=source,
            profile_points=tuple((float(a), float(b)) for a, b in zip(z, r)),
        )

    @property
    def freeboard(self) -> float:
        """Rest level to mouth, m."""
        return self.height - self.rest_level

    def radius(self, z) -> np.ndarray:
        """Inner radius (m) at height ``z`` (m), any shape (a surface's: of the circle of its section's area);
        NaN outside [0, height]."""
        z = np.asarray(z, dtype=float)
        r = np.full(z.shape, float(self.body_radius))
        if self.shape in ("profile", "surface"):
            zp, rp = _profile_arrays(self.profile_points)
            r = np.interp(z, zp, rp)
        elif self.shape == "bottle":
            z0, z1 = self.shoulder_start, self.shoulder_end
            if z1 > z0:
                s = np.clip((z - z0) / (z1 - z0), 0.0, 1.0)
                r = self.neck_radius + (self.body_radius - self.neck_radius) * 0.5 * (1.0 + np.cos(np.pi * s))
            r = np.where(z >= z1, self.neck_radius, r)
        return np.where((z < 0) | (z > self.height), np.nan, r)

    def wall_gap(self, x, y, z) -> np.ndarray:
        """How far inside the wall (m, > 0 inside, < 0 outside) the points x, y, z (m, broadcast together) lie:
        radius(z) - sqrt(x^2 + y^2) for the axisymmetric shapes, the distance to the surface for a surface.
        The mesher keeps the cells whose centres have a gap > 0."""
        x, y, z = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (x, y, z)))
        if self.shape != "surface":
            return self.radius(z) - np.hypot(x, y)
        points = np.column_stack([x.ravel(), y.ravel(), z.ravel()])
        return surface_wall_gap(self.load_surface(), points).reshape(x.shape)

    def mode_wavenumber(self, z: float) -> float:
        """Wavenumber k (1/m) of the first sloshing mode along the motion (y) of liquid whose surface is at ``z``
        (m): 1.8412 / radius(z) for the axisymmetric shapes; for a surface, of its section just below z on a
        grid of ``SECTION_CELLS`` cells across (``physics.modal.section_wavenumber``), which sees an oval's
        width along the motion, not only its area.  omega^2 = g k tanh(k depth) with depth = z."""
        if not 0.0 < z <= self.height:
            raise GeometryError(f"{self.source}: a liquid surface at z = {z!r} m is outside (0, {self.height:g}] m")
        if self.shape != "surface":
            return XI_1 / float(self.radius(z))
        cell = 2.0 * self.body_radius / SECTION_CELLS
        centres = (np.arange(SECTION_CELLS) + 0.5) * cell - self.body_radius
        x, y = np.meshgrid(centres, centres)  # rows along y
        inside = self.wall_gap(x, y, np.full(x.shape, z * (1.0 - 1e-6))) > 0.0
        return section_wavenumber(inside, cell)

    def load_surface(self):
        """The checked surface of a ``surface`` bottle (``foam.surface.Surface``); GeometryError if the file
        changed since it was read."""
        surface = read_surface_file(self.surface)
        if surface.sha256 != self.surface_sha256:
            raise GeometryError(f"{self.surface}: the file changed since this bottle was read from it; read it again")
        return surface

    def liquid_volume(self, n: int = 20001) -> float:
        """Volume (m^3) of the smooth profile below the rest level."""
        z = np.linspace(0.0, self.rest_level, n)
        return float(np.trapezoid(np.pi * self.radius(z) ** 2, z))

    def as_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict) -> BottleGeometry:
        """A geometry from config data: the built-in shapes' fields, ``{profile: PATH, rest_level: M}`` (a
        profile CSV) or ``{surface: PATH, rest_level: M}`` (a surface file); PATH relative to the working
        directory.  A recorded surface bottle (``as_dict``) is read from its file again, which must not have
        changed.  Numbers may come as strings (Snakemake's ``--config``)."""
        data = typed_fields(cls, data)
        unknown = set(data) - set(cls.__dataclass_fields__)
        if unknown:
            raise GeometryError(f"unknown geometry field(s): {', '.join(sorted(unknown))}")
        if data.get("surface") is not None and data.get("surface_sha256"):  # a recorded surface bottle
            geometry = read_surface(data["surface"], data.get("rest_level"))
            if geometry.surface_sha256 != data["surface_sha256"]:
                raise GeometryError(f"{data['surface']}: the file changed since this bottle was recorded")
            return geometry
        key = "profile" if data.get("profile") is not None else "surface" if data.get("surface") is not None else None
        if key is None or data.get("profile_points"):  # built-in, or a recorded profile (as_dict)
            return cls(**data)
        extra = set(data) - {key, "rest_level", "shape"}
        if extra or data.get("shape", key) != key:
            raise GeometryError(f"geometry.{key} gives the whole shape; drop {', '.join(sorted(extra)) or 'shape'}")
        if "rest_level" not in data:
            raise GeometryError(f"geometry.{key} {data[key]}: rest_level (m above the cut) is required")
        return (read_profile if key == "profile" else read_surface)(data[key], data["rest_level"])


DEFAULT_BOTTLE = BottleGeometry()
"""Body R 25 mm, shoulder 40-60 mm to a neck of R 12.5 mm, rest level 25 mm, mouth 75 mm."""


def _profile_arrays(points) -> tuple[np.ndarray, np.ndarray]:
    pts = np.asarray(points, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise GeometryError(f"profile points must be (z, r) pairs, got shape {pts.shape}")
    return pts[:, 0], pts[:, 1]


def _check_points(z: np.ndarray, r: np.ndarray, where: str, rows=None):
    """GeometryError naming ``where`` and the row (``rows``: a label per point) of the first bad point."""
    rows = rows if rows is not None else [f"point {i}" for i in range(1, z.size + 1)]
    if z.size < 2:
        raise GeometryError(f"{where}: a profile needs at least 2 rows (cut and mouth), got {z.size}")
    for name, v in (("z_m", z), ("r_m", r)):
        bad = ~np.isfinite(v)
        if bad.any():
            i = int(np.argmax(bad))
            raise GeometryError(f"{where}: {name} on {rows[i]} is not finite ({v[i]!r})")
    if z[0] != 0.0:
        raise GeometryError(f"{where}: z must start at 0 (the cut through the liquid), got {z[0]:g} m on {rows[0]}")
    step = np.diff(z) <= 0
    if step.any():
        i = int(np.argmax(step)) + 1
        raise GeometryError(
            f"{where}: z must increase strictly, but z = {z[i]:g} m on {rows[i]} follows {z[i - 1]:g} m"
        )
    if np.any(r <= 0):
        i = int(np.argmax(r <= 0))
        raise GeometryError(f"{where}: radius must be > 0, got {r[i]:g} m on {rows[i]}")
    if not 0.002 <= r[0] <= 0.5:
        raise GeometryError(f"{where}: the radius at the cut must be in [0.002, 0.5] m, got {r[0]:g} m")
    if np.any(r > r[0]):
        i = int(np.argmax(r > r[0]))
        raise GeometryError(
            f"{where}: radius {r[i]:g} m on {rows[i]} exceeds the body radius at the cut "
            f"({r[0]:g} m); every mesh column starts at the cut, so cut the bottle where it is widest"
        )
    if z[-1] > 2.0:
        raise GeometryError(f"{where}: the mouth must be at most 2 m above the cut, got {z[-1]:g} m")


def read_profile(path: str | Path, rest_level: float) -> BottleGeometry:
    """A ``profile`` bottle from a CSV ``z_m,r_m`` (see the module docstring); GeometryError naming the file
    and the problem (the line, for a bad row) otherwise."""
    where = str(path)
    raw = read_bottle_file(path, "profile")
    try:
        if b"\0" in raw:
            raise UnicodeDecodeError("utf-8", raw, 0, 1, "NUL byte")
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise GeometryError(f"{where}: not a text CSV (binary content)") from None
    lines = [
        (i, ln.strip())
        for i, ln in enumerate(text.splitlines(), start=1)
        if ln.strip() and not ln.lstrip().startswith("#")
    ]
    if not lines:
        raise GeometryError(f"{where}: empty profile (expected the header {PROFILE_HEADER} and rows)")
    header = ",".join(h.strip() for h in lines[0][1].split(","))
    if header != PROFILE_HEADER:
        raise GeometryError(f"{where}: header must be {PROFILE_HEADER}, got {lines[0][1][:60]!r}")
    values = []
    for number, ln in lines[1:]:
        cells = [c.strip() for c in ln.split(",")]
        if len(cells) != 2:
            raise GeometryError(f"{where}: line {number} has {len(cells)} values, expected 2 (z_m,r_m)")
        try:
            values.append([float(c) for c in cells])
        except ValueError:
            bad = next(c for c in cells if not _is_float(c))
            raise GeometryError(f"{where}: line {number}: {bad[:30]!r} is not a number") from None
    pts = np.array(values, dtype=float).reshape(-1, 2)
    rows = [f"line {n}" for n, _ in lines[1:]]
    return BottleGeometry.from_profile(pts[:, 0], pts[:, 1], rest_level, where, rows)


def read_surface(path: str | Path, rest_level: float) -> BottleGeometry:
    """A ``surface`` bottle from a closed surface file (``foam.surface``); GeometryError naming the file and the
    problem otherwise."""
    surface = read_surface_file(path)
    n = max(2, int(np.ceil(surface.height / SECTION_STEP)) + 1)
    z = np.linspace(0.0, surface.height, n)
    # The first and last sections just inside the caps (float32 vertices lie within ~1e-9 m of them).
    r = equal_area_radii(surface, np.clip(z, 1e-2 * SECTION_STEP, surface.height - 1e-2 * SECTION_STEP))
    return BottleGeometry(
        shape="surface",
        body_radius=surface.half_width,
        neck_radius=float(r.min()),
        rest_level=rest_level,
        shoulder_start=surface.height,
        shoulder_end=surface.height,
        height=surface.height,
        profile_points=tuple(zip(z.tolist(), r.tolist())),
        surface=str(path),
        surface_sha256=surface.sha256,
    )


def read_bottle(path: str | Path, rest_level: float) -> BottleGeometry:
    """A bottle from a file: a surface (``foam.surface.SURFACE_SUFFIXES``), else a profile CSV."""
    reader = read_surface if Path(path).suffix.lower() in SURFACE_SUFFIXES else read_profile
    return reader(path, rest_level)


def _is_float(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def cylinder(radius: float = 0.025, rest_level: float = 0.025, height: float = 0.06) -> BottleGeometry:
    """A plain cylinder (the physics checks use it: a tilted plane is exact there)."""
    return BottleGeometry(
        shape="cylinder",
        body_radius=radius,
        neck_radius=radius,
        rest_level=rest_level,
        shoulder_start=height,
        shoulder_end=height,
        height=height,
    )
