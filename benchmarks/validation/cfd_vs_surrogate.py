"""h_max(t) of the modified sine (CFD) against the surrogate's phi(t) as a level, r tan phi.

    .venv/bin/python benchmarks/validation/cfd_vs_surrogate.py [--mesh study]

Same motion for both (Table II, lag included).  The surrogate tilt becomes a
level rise at the wall, r tan phi, with r the bottle radius at the rest level.
Reports the ratio of their H1 and H2 and the frequency of each signal's
residual oscillation (t >= t_r), beside the first sloshing mode of a
cylinder of that radius and the modelled depth,
f = sqrt(g k tanh(k h)) / (2 pi) with k = 1.8412 / r, and the pendulum's
sqrt(g / l) / (2 pi).  h_max and phi are both envelopes over the free surface
(never negative), so each oscillates at twice its mode frequency.
Writes benchmarks/results/cfd_vs_surrogate.{csv,png}.
"""

import argparse
import tempfile
from pathlib import Path

import numpy as np
from sloshopt.curves.standard import standard_curve
from sloshopt.evaluators import SurrogateEvaluator
from sloshopt.evaluators.cfd import CFDEvaluator, CFDSettings
from sloshopt.figures.plots import plot_series
from sloshopt.foam.mesh import PRESETS
from sloshopt.physics.spectra import cylinder_mode_frequency, dominant_frequency

OUT = Path(__file__).resolve().parents[1] / "results"


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--mesh", default="study", choices=list(PRESETS))
    args = parser.parse_args()
    curve = standard_curve("modified-sine")
    surrogate = SurrogateEvaluator()
    with tempfile.TemporaryDirectory() as work:
        settings = CFDSettings(mesh=args.mesh, work_dir=work)
        cfd = CFDEvaluator(settings).evaluate([curve])[0]
    geometry = settings.geometry
    r = float(geometry.radius(np.array([geometry.rest_level]))[0])
    pend = surrogate.evaluate([curve])[0]
    level = r * np.tan(pend.series)
    t_r = surrogate.t_r
    f_cfd = dominant_frequency(cfd.t, cfd.series, t_r)
    f_pend = dominant_frequency(pend.t, level, t_r)
    g, l = surrogate.pendulum.g, surrogate.pendulum.l
    f_mode = cylinder_mode_frequency(r, geometry.rest_level, g)
    H1_level, H2_level = r * np.tan(pend.H1), r * np.tan(pend.H2)
    print(
        f"modified sine, CFD mesh {args.mesh} ({cfd.info.cells} cells, {cfd.info.wall_time_s} s): "
        f"status {cfd.status}, H1 {cfd.H1 * 1e3:.2f} mm, H2 {cfd.H2 * 1e3:.2f} mm"
    )
    print(f"surrogate as r tan phi (r = {r * 1e3:g} mm): H1 {H1_level * 1e3:.2f} mm, H2 {H2_level * 1e3:.2f} mm")
    print(f"ratio surrogate / CFD: H1 {H1_level / cfd.H1:.2f}, H2 {H2_level / cfd.H2:.2f}")
    print(
        f"residual oscillation of the envelopes: CFD {f_cfd:.2f} Hz, pendulum {f_pend:.2f} Hz "
        f"(mode frequencies {f_cfd / 2:.2f} and {f_pend / 2:.2f} Hz)"
    )
    print(
        f"analytic: first cylinder sloshing mode {f_mode:.2f} Hz "
        f"(r {r * 1e3:g} mm, depth {geometry.rest_level * 1e3:g} mm); "
        f"pendulum sqrt(g/l)/2pi {np.sqrt(g / l) / (2 * np.pi):.2f} Hz"
    )
    OUT.mkdir(exist_ok=True)
    (OUT / "cfd_vs_surrogate.csv").write_text(
        "mesh,cells,cfd_H1_m,cfd_H2_m,surrogate_H1_m,surrogate_H2_m,ratio_H1,ratio_H2,"
        "cfd_envelope_hz,pendulum_envelope_hz,cylinder_mode_hz,pendulum_hz\n"
        f"{args.mesh},{cfd.info.cells},{cfd.H1:.6g},{cfd.H2:.6g},{H1_level:.6g},{H2_level:.6g},"
        f"{H1_level / cfd.H1:.4g},{H2_level / cfd.H2:.4g},{f_cfd:.4g},{f_pend:.4g},{f_mode:.4g},"
        f"{np.sqrt(g / l) / (2 * np.pi):.4g}\n"
    )
    plot_series(
        [
            (f"CFD h_max(t), mesh {args.mesh}", cfd.t, cfd.series),
            (f"surrogate r tan phi(t), r = {r * 1e3:g} mm", pend.t, level),
        ],
        "m",
        surrogate.motion.t_f,
        t_r,
        OUT / "cfd_vs_surrogate.png",
        title="modified sine: CFD level rise against the pendulum surrogate",
        objectives=[(cfd.H1, cfd.H2), (H1_level, H2_level)],
    )


if __name__ == "__main__":
    main()
