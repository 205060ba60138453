"""Write ``oval_flask.stl``: an example bottle that is not axisymmetric (``docs/bottles.md``).

An oval flask: a body 50 mm across away from the wheel (x) and 30 mm along the motion (y),
its section a superellipse of exponent 2.5, up to 45 mm; a shoulder (half cosine in the
half-axes and the exponent) to a round neck of 9 mm radius at 65 mm; the mouth at 90 mm.
Use with ``rest_level: 0.025`` (m above the cut, on a cell face of every mesh preset).

    .venv/bin/python cases/surfaces/make_oval_flask.py
"""

from pathlib import Path

import numpy as np
from sloshopt.foam.loft import loft, write_surface

A, B, P = 0.025, 0.015, 2.5  # m, m, -: the body's half-axes along x and y and its exponent
NECK, Z0, Z1, MOUTH = 0.009, 0.045, 0.065, 0.090  # m

t = np.linspace(0.0, 1.0, 25)  # along the shoulder
s = 0.5 * (1.0 - np.cos(np.pi * t))  # 0 -> 1 over the shoulder, smoothly
z = np.concatenate([[0.0], Z0 + (Z1 - Z0) * t, [MOUTH]])
blend = np.concatenate([[0.0], s, [1.0]])
a, b, p = A + (NECK - A) * blend, B + (NECK - B) * blend, P + (2.0 - P) * blend
print(write_surface(Path(__file__).with_name("oval_flask.stl"), *loft(z, a, b, p, n_phi=120)))
