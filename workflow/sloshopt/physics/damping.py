"""The viscous damping of the first sloshing mode of an upright cylinder (a free decay's damping
ratio, to compare with it: ``spectra.fit_damped_cosine``).

Viscous estimate (clean walls, no contact-line or surface-film losses): the linear potential
mode of an upright cylinder (radius R, depth h, flat bottom),
phi = J1(k r) cos(theta) cosh(k (z + h)) / cosh(k h), k = 1.8412 / R, loses energy in the
Stokes layers on the wall and the bottom, (rho / 2) sqrt(nu omega / 2) |u_t|^2 per unit area
on average (u_t the amplitude of the slip velocity of the potential flow), and in the interior,
2 mu |grad grad phi|^2 per unit volume.  With the mode's energy E (its kinetic energy at the
crest of velocity), the damping ratio is zeta = mean dissipation / (2 omega E).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from scipy import integrate, special

from .spectra import BESSEL_J1_PRIME_ZERO, cylinder_mode_frequency

__all__ = ["ViscousDamping", "viscous_damping"]


@dataclass(frozen=True)
class ViscousDamping:
    """The first mode's angular frequency ``omega`` (rad/s) and damping ratios: ``wall``, ``bottom``
    (Stokes layers), ``interior`` (bulk viscous dissipation) and their sum ``zeta``."""

    omega: float
    wall: float
    bottom: float
    interior: float

    @property
    def zeta(self) -> float:
        return self.wall + self.bottom + self.interior


def viscous_damping(radius: float, depth: float, nu: float = 1.0e-6, g: float = 9.81) -> ViscousDamping:
    """Boundary-layer estimate of the first mode's damping ratio in an upright cylinder
    (``radius``, ``depth`` in m, kinematic viscosity ``nu`` in m^2/s)."""
    R, h = float(radius), float(depth)
    k = BESSEL_J1_PRIME_ZERO / R
    omega = 2 * math.pi * cylinder_mode_frequency(R, h, g)
    J1 = lambda r: special.jv(1, k * r)  # noqa: E731
    dJ1 = lambda r: k * special.jvp(1, k * r)  # noqa: E731
    c2 = math.cosh(k * h) ** 2
    # 2 x the kinetic energy per rho (the integral of |grad phi|^2 over the liquid), by Green's identity:
    # the walls have d(phi)/dn = 0, the surface d(phi)/dz = k tanh(k h) phi.
    energy2 = k * math.tanh(k * h) * math.pi * integrate.quad(lambda r: J1(r) ** 2 * r, 0, R)[0]
    # |u_t|^2 integrated over the wall (the theta integrals of sin^2 and cos^2 are both pi)
    wall = (
        math.pi
        * R
        * integrate.quad(
            lambda z: (
                ((J1(R) / R) ** 2 * math.cosh(k * (z + h)) ** 2 + (k * J1(R)) ** 2 * math.sinh(k * (z + h)) ** 2) / c2
            ),
            -h,
            0,
        )[0]
    )
    bottom = (
        math.pi * integrate.quad(lambda r: (dJ1(r) ** 2 + (J1(r) / r) ** 2 if r > 0 else k**2 / 2) * r / c2, 0, R)[0]
    )
    layer = math.sqrt(nu * omega / 2) / 2  # mean dissipation per unit area per |u_t|^2 (over rho)
    zeta = lambda loss: loss / (2 * omega * energy2 / 2)  # noqa: E731
    # interior: a free wave's amplitude decays at 2 nu k^2 (Lamb); a few hundredths of a per cent here
    return ViscousDamping(omega, zeta(layer * wall), zeta(layer * bottom), 2 * nu * k**2 / omega)
