"""The bottle's liquid: density, dynamic viscosity and surface tension against air (config ``cfd.liquid``).

A liquid is a named preset (``water``, the default, and the others of ``PRESETS``) or its three values.
The interFoam case takes them through ``constant/transportProperties`` (``foam.case``); the surrogate's
damping follows them through the boundary-layer estimate of ``physics.damping`` (``damping_ratio``).
Presets are Newtonian at 20 °C; the values and their sources are in docs/cfd.md ("The liquid").
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

from .damping import viscous_damping

__all__ = ["Liquid", "LiquidError", "PRESETS", "WATER", "liquid_from_config", "damping_ratio"]

RANGES = {
    "density": (500.0, 2000.0, "kg/m^3"),
    "viscosity": (2.0e-4, 0.5, "Pa s"),
    "surface_tension": (0.0, 0.1, "N/m"),
}
"""Allowed values of each field (low, high, unit): liquids a bottling line fills, and a thin enough
Stokes layer (viscosity) for the boundary-layer damping estimate and the meshes' near-wall cells."""


class LiquidError(ValueError):
    """A bad liquid: ``field`` (``liquid`` or ``liquid.<name>``) and what was wrong with it (``detail``)."""

    def __init__(self, field: str, detail: str):
        super().__init__(f"cfd.{field}: {detail}")
        self.field, self.detail = field, detail


@dataclass(frozen=True)
class Liquid:
    """A Newtonian liquid: ``density`` (kg/m³), dynamic ``viscosity`` (Pa·s), ``surface_tension`` against
    air (N/m); ``name`` labels it in the case and the reports."""

    density: float
    viscosity: float
    surface_tension: float
    name: str = "liquid"

    def __post_init__(self):
        for field, (lo, hi, unit) in RANGES.items():
            value = getattr(self, field)
            number = isinstance(value, (int, float)) and not isinstance(value, bool)
            if not number or not math.isfinite(value) or not lo <= value <= hi:
                raise LiquidError(f"liquid.{field}", f"got {value!r}, allowed: a number in [{lo:g}, {hi:g}] {unit}")
        if not isinstance(self.name, str) or not self.name:
            raise LiquidError("liquid.name", f"got {self.name!r}, allowed: a non-empty string")

    @property
    def nu(self) -> float:
        """Kinematic viscosity mu / rho, m²/s."""
        return self.viscosity / self.density

    def as_dict(self) -> dict:
        return asdict(self)


WATER = Liquid(density=998.2, viscosity=1.004e-6 * 998.2, surface_tension=0.0728, name="water")
"""Water at 20 °C (nu = 1.004e-6 m²/s)."""

PRESETS = {
    "water": WATER,
    "milk": Liquid(density=1030.0, viscosity=2.0e-3, surface_tension=0.047, name="milk"),
    "syrup": Liquid(density=1229.6, viscosity=15.4e-3, surface_tension=0.076, name="syrup"),
    "olive-oil": Liquid(density=915.0, viscosity=84.0e-3, surface_tension=0.032, name="olive-oil"),
}
"""The named liquids at 20 °C: water; whole milk; syrup, sucrose 50 % by mass; olive oil."""


def liquid_from_config(data: str | dict | Liquid | None) -> Liquid:
    """The liquid of config ``cfd.liquid``: a preset name, a dict of ``density``, ``viscosity``,
    ``surface_tension`` (and optionally ``name``), or None (water)."""
    if data is None:
        return WATER
    if isinstance(data, Liquid):
        return data
    if isinstance(data, str):
        if data not in PRESETS:
            raise LiquidError("liquid", f"got {data!r}, allowed: {', '.join(PRESETS)} or a dict of {', '.join(RANGES)}")
        return PRESETS[data]
    if not isinstance(data, dict):
        raise LiquidError("liquid", f"got {data!r}, allowed: a preset name or a dict of {', '.join(RANGES)}")
    missing = [k for k in RANGES if k not in data]
    unknown = sorted(set(data) - {*RANGES, "name"})
    if missing or unknown:
        what = "; ".join([*(f"missing {k}" for k in missing), *(f"unknown {k}" for k in unknown)])
        raise LiquidError("liquid", f"{what}; allowed fields: {', '.join(RANGES)}, name")
    return Liquid(**data)


def damping_ratio(radius: float, depth: float, liquid: Liquid, g: float = 9.81) -> float:
    """The first mode's viscous damping ratio of ``liquid`` relative to water's, in an upright cylinder of
    ``radius`` and ``depth`` (m): zeta(liquid) / zeta(water) of ``physics.damping.viscous_damping``
    (exactly 1.0 for water).  The surrogate scales its water damping (c/m, the features' zeta) by it."""
    return viscous_damping(radius, depth, liquid.nu, g).zeta / viscous_damping(radius, depth, WATER.nu, g).zeta
