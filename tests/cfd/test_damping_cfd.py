"""The first mode's free decay in interFoam on the smoke mesh (``foam.free_decay``), one run of ~30 s.

Stated tolerances: the ringing is one mode (fit residual below 5 % of its amplitude) at the
cylinder's first mode within 2 % (linear potential flow; water's surface tension raises it by
about 1 % at this size); its damping ratio between 0.8 and 2.5 times the clean-wall viscous
estimate (0.55 % for R = h = 25 mm): the scheme may add damping, but a change to the case
or its schemes that more than doubles what smoke adds (1.9 x in benchmarks/results/damping.csv)
fails here.
"""

import pytest
from conftest import require_interfoam
from sloshopt.foam import cylinder
from sloshopt.foam.free_decay import free_decay
from sloshopt.physics.damping import viscous_damping

pytestmark = pytest.mark.cfd


def test_the_first_mode_rings_down_at_its_frequency_and_near_the_viscous_damping(tmp_path):
    require_interfoam()
    r = free_decay(tmp_path / "decay", "smoke", cylinder())
    assert r.fit.rms < 0.05 * r.fit.amplitude
    assert r.fit.frequency_hz == pytest.approx(r.theory_hz, rel=0.02)
    visc = viscous_damping(0.025, 0.025).zeta
    assert 0.8 * visc < r.fit.zeta < 2.5 * visc, f"damping ratio {r.fit.zeta:.4f} against viscous {visc:.4f}"
    assert 0.5e-3 < r.fit.amplitude < 3e-3  # a linear wave: about a millimetre
