"""interFoam against the linear sloshing model of an upright cylinder at small amplitude."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import special
from sloshopt.curves.standard import standard_curve
from sloshopt.physics.modal import CylinderModel, Modes, cylinder_modes, linear_levels, wall_rise
from sloshopt.physics.motion import MotionParams, bottle_accelerations, wheel_kinematics
from sloshopt.physics.spectra import cylinder_mode_frequency, dominant_frequency

G = 9.81
R = H = 0.025


def _capillary_rise(curve, motion: MotionParams, sigma: float, rho: float, n_modes: int = 10, dt: float = 1e-3):
    """Linear wall rise (m) with surface tension: t (m,), rise (m,), and the modes used."""
    plain = cylinder_modes(R, H, G, n_modes)
    b = sigma * (special.jnp_zeros(1, n_modes) / R) ** 2 / (rho * G)
    modes = Modes(plain.omega * np.sqrt(1 + b), plain.gain / (1 + b))
    kin = wheel_kinematics(curve.samples[None], motion, motion.t_c, int(round(motion.t_c / dt)))
    a_t, a_c = bottle_accelerations(kin, motion.R_w)
    return kin.t, wall_rise(a_t, a_c, dt, modes)[0], modes


@pytest.mark.cfd
def test_cfd_follows_linear_theory_at_small_amplitude(tmp_path):
    from sloshopt.evaluators.cfd import CFDEvaluator, CFDSettings
    from sloshopt.foam import INSTALL_HINT, cylinder, have_interfoam

    if not have_interfoam():
        pytest.skip(f"interFoam is not installed; {INSTALL_HINT}")
    curve, motion, t_r = standard_curve("modified-sine"), MotionParams(theta_f=0.01), 0.6
    settings = CFDSettings(mesh="smoke", geometry=cylinder(R, H), motion=motion, t_r=t_r, work_dir=tmp_path)
    r = CFDEvaluator(settings).evaluate([curve])[0]
    assert r.status == "ok", r.message
    t, rise, modes = _capillary_rise(curve, motion, sigma=0.0728, rho=998.2)
    h1, h2 = rise.max(), rise[t >= t_r].max()
    f, f_theory, f_plain = (
        dominant_frequency(r.t, r.series, t_r),
        2 * modes.frequency[0],
        2 * cylinder_mode_frequency(R, H),
    )
    plain = linear_levels(curve.samples[None], motion, CylinderModel(R, H), t_r)
    print(
        f"\nCFD smoke vs linear theory with capillarity: H1 {1e3 * r.H1:.4f} / {1e3 * h1:.4f} mm "
        f"({100 * (r.H1 / h1 - 1):+.1f} %), H2 {1e3 * r.H2:.4f} / {1e3 * h2:.4f} mm ({100 * (r.H2 / h2 - 1):+.1f} %), "
        f"frequency {f:.3f} / {f_theory:.3f} Hz ({100 * (f / f_theory - 1):+.2f} %); "
        f"without capillarity (modal.linear_levels) H1 {1e3 * plain.H1[0]:.4f} mm, H2 {1e3 * plain.H2[0]:.4f} mm, "
        f"{f_plain:.3f} Hz"
    )
    assert -0.08 < r.H1 / h1 - 1 < 0.02
    assert -0.08 < r.H2 / h2 - 1 < 0.02
    assert f == pytest.approx(f_theory, rel=0.01)
    assert abs(f - f_theory) < abs(f - f_plain)
