"""Seeds from the retuned-pendulum surrogate study for a CFD study's generation 0."""

import math

import numpy as np
import pytest
import yaml
from conftest import REPO, run_snakemake
from sloshopt.curves.curve import read_curve_csv
from sloshopt.evaluators import SurrogateEvaluator
from sloshopt.optimize.drive import DriveLimits
from sloshopt.physics.pendulum import PendulumParams
from sloshopt.study.config import ConfigError, StudySettings, validate_config
from sloshopt.study.records import read_population
from sloshopt.study.steps import write_seeds
from sloshopt.study.surrogate_seeds import seeds_step, tuned_pendulum

J11 = 1.8411837813406593  # first zero of J1'


def test_tuned_pendulum_has_the_first_sloshing_mode_of_the_liquid():
    # omega_1^2 = g k tanh(k h), k = j11 / R, so l = g / omega_1^2 = 1 / (k tanh(k h)), whatever g and l were.
    for radius, depth, g in ((0.025, 0.03, 9.81), (0.04, 0.2, 3.7)):
        k = J11 / radius
        p = tuned_pendulum(k, depth, PendulumParams(l=0.0082, g=g, c_m=0.3))
        assert p.l == pytest.approx(1.0 / (k * math.tanh(k * depth)), rel=1e-9)
        assert (p.g, p.c_m) == (g, 0.3)


def test_the_default_cfd_study_seeds_from_the_bottle_tuned_surrogate():
    s = StudySettings.from_config(yaml.safe_load((REPO / "config" / "config.yaml").read_text()))
    seeding = s.surrogate_seeding()
    assert seeding.count == 4 and s.population >= 16 + seeding.count
    assert seeding.pendulum.l == pytest.approx(0.01428, abs=5e-5)  # 4.17 Hz, the default bottle's first mode
    assert s.loop_budget == s.population + (s.generations - 1) * s.screening.evaluations <= 150


def test_a_surface_bottle_seeds_from_the_pendulum_of_its_mode_along_the_motion(tmp_path):
    from conftest import write_box_stl

    b, depth = 0.015, 0.025  # a 50 x 30 mm box, 30 mm along the motion
    box = write_box_stl(tmp_path / "box.stl", 0.025, b, 0.06)
    config = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    config["cfd"]["geometry"] = {"surface": str(box), "rest_level": depth}
    s = StudySettings.from_config(config)
    k = math.pi / (2 * b)
    assert s.surrogate_seeding().pendulum.l == pytest.approx(1.0 / (k * math.tanh(k * depth)), rel=2e-3)


def test_the_surrogate_evaluator_and_count_0_take_no_surrogate_seeds():
    assert StudySettings.from_config({"evaluator": "surrogate", "population": 12}).surrogate_seeding() is None
    assert StudySettings.from_config({"surrogate_seeds": {"count": 0}, "population": 16}).surrogate_seeding() is None


@pytest.mark.parametrize(
    "override, field",
    [
        ({"evaluator": "cfd", "population": 19, "surrogate_seeds": {"count": 4}}, "'population'"),
        ({"surrogate_seeds": {"count": -1}}, "'surrogate_seeds.count'"),
        ({"surrogate_seeds": {"generations": 0}}, "'surrogate_seeds.generations'"),
        ({"surrogate_seeds": {"populaton": 36}}, "populaton"),
    ],
)
def test_bad_surrogate_seed_settings_name_the_field(override, field):
    with pytest.raises(ConfigError, match=field):
        validate_config(override)


@pytest.fixture(scope="module")
def seeded(tmp_path_factory):
    out = tmp_path_factory.mktemp("surrogate-seeds")
    s = StudySettings.from_config(
        {"evaluator": "cfd", "n_points": 257, "surrogate_seeds": {"count": 4}, "population": 20}
    )
    seeding = s.surrogate_seeding()._replace(generations=12, population=20)
    seeds_step(seeding, [], 257, out / "seeds.npz", out / "seeds.csv", out / "curves", out / "log")
    return seeding, out


def test_surrogate_seeds_are_spread_along_a_front_of_feasible_curves(seeded):
    seeding, out = seeded
    z = read_population(out / "seeds.npz")
    assert list(z["names"]) == [f"surrogate-{k}" for k in range(1, 5)]
    F = z["F"]
    assert np.all(np.diff(F[:, 0]) > 0) and np.all(np.diff(F[:, 1]) < 0)  # along the front: no seed dominates another
    again = SurrogateEvaluator(seeding.motion, seeding.pendulum, seeding.t_r).evaluate(
        [read_curve_csv(out / "curves" / f"{n}.csv", 257) for n in z["names"]]
    )
    np.testing.assert_allclose([[r.H1, r.H2] for r in again], F, rtol=1e-9)
    assert all(read_curve_csv(out / "curves" / f"{n}.csv", 257).check().ok for n in z["names"])
    assert "pendulum l = 14.28 mm (the bottle's first mode along the motion, 4.17 Hz)" in (out / "log").read_text()


def test_surrogate_seeds_are_reproducible_and_depend_on_the_seed(seeded, tmp_path):
    seeding, out = seeded
    for seed, same in ((seeding.seed, True), (seeding.seed + 1, False)):
        d = tmp_path / str(seed)
        seeds_step(seeding._replace(seed=seed), [], 257, d / "s.npz", d / "s.csv", d / "c")
        assert (
            np.array_equal(read_population(d / "s.npz")["samples"], read_population(out / "seeds.npz")["samples"])
            is same
        )


def test_the_seed_file_puts_them_after_the_standard_curves(seeded, tmp_path):
    _, out = seeded
    write_seeds([], 257, tmp_path / "seeds.npz", tmp_path / "seeds.csv", surrogate_npz=out / "seeds.npz")
    z = read_population(tmp_path / "seeds.npz")
    assert (
        len(z["names"]) == 20
        and z["names"][0] == "cubic"
        and list(z["names"][16:]) == list(read_population(out / "seeds.npz")["names"])
    )
    np.testing.assert_array_equal(z["samples"][16:], read_population(out / "seeds.npz")["samples"])


def test_a_cfd_study_starts_from_the_standard_curves_and_the_surrogate_seeds(tmp_path):
    from sloshopt.foam import have_interfoam

    if not have_interfoam():
        pytest.skip(
            "interFoam is not installed here (scripts/setup.sh installs it): a CFD study does not load without it"
        )
    # Generation 0 of the default study, built for real (the surrogate study, the seeds, the population); no CFD run.
    target = "results/cfd-screened/gen000/population.npz"
    run_snakemake(tmp_path, "--cores", "2", target, "--config", "n_points=257")
    root = tmp_path / "results" / "cfd-screened"
    pop, mine = read_population(tmp_path / target), read_population(root / "surrogate_seeds" / "seeds.npz")
    assert [p[0] for p in pop["parents"][16:]] == list(mine["names"]) == [f"surrogate-{k}" for k in range(1, 5)]
    np.testing.assert_array_equal(pop["samples"][16:], mine["samples"])
    assert "surrogate study: 50 x 36" in (root / "logs" / "surrogate_seeds.log").read_text()
    plan = run_snakemake(
        tmp_path,
        "-n",
        "--cores",
        "1",
        target,
        "--config",
        "n_points=257",
        "surrogate_seeds={count: 0}",
        "population=16",
    ).stdout
    assert "rule surrogate_seeds:" not in plan and "rule seeds:" in plan


def test_surrogate_seeds_keep_the_studys_drive_limits(tmp_path):
    """Without limits the surrogate front's curves brake hard (peak |J| far above the modified sine's 69.5);
    under the CFD study's limits every seed keeps them, so none is lost to an invalid verdict."""
    config = {"evaluator": "cfd", "n_points": 257, "surrogate_seeds": {"count": 4}, "population": 20}
    limits = {"max_abs_A": 6.91, "max_abs_J": 694.7}
    free = StudySettings.from_config(config).surrogate_seeding()
    kept = StudySettings.from_config({**config, "drive": limits}).surrogate_seeding()
    assert kept.drive == DriveLimits(**limits)
    for name, seeding in (("free", free), ("kept", kept)):
        seeding = seeding._replace(generations=12, population=20)
        seeds_step(seeding, [], 257, tmp_path / f"{name}.npz", tmp_path / f"{name}.csv", tmp_path / name, None)
    assert np.any(DriveLimits(**limits).violations(read_population(tmp_path / "free.npz")["samples"]) > 0)
    assert np.all(DriveLimits(**limits).violations(read_population(tmp_path / "kept.npz")["samples"]) <= 0)


def test_under_an_envelope_the_seeds_come_from_a_robust_surrogate_study(tmp_path):
    """Each point's pendulum is tuned to its fill (l = 1 / (k tanh(k h)), k = j11 / R), and each seed's
    objectives are the largest over the points of the pendulum's H1, H2 at the point's index time, the
    dwell and t_r - t_f kept (computed here by hand)."""
    from sloshopt.curves.curve import Curve
    from sloshopt.physics.motion import MotionParams

    s = StudySettings.from_config(
        {
            "evaluator": "cfd",
            "n_points": 257,
            "surrogate_seeds": {"count": 3},
            "population": 20,
            "envelope": {"t_f_scale": [0.9, 1.1], "rest_level": [0.02, 0.03]},
        }
    )
    seeding = s.surrogate_seeding()._replace(generations=6, population=16)
    assert [p.label for p, _ in seeding.points] == ["tf0.9-h0.02", "tf0.9-h0.03", "tf1.1-h0.02", "tf1.1-h0.03"]
    k = J11 / 0.025  # the default bottle's body radius
    for p, pendulum in seeding.points:
        assert pendulum.l == pytest.approx(1.0 / (k * math.tanh(k * p.rest_level)), rel=1e-9)
    seeds_step(seeding, [], 257, tmp_path / "s.npz", tmp_path / "s.csv", tmp_path / "c", tmp_path / "s.log")
    got = np.load(tmp_path / "s.npz")
    m = s.motion
    for samples, F in zip(got["samples"], got["F"]):
        by_hand = []
        for p, pendulum in seeding.points:
            t_f = p.t_f_scale * m.t_f
            motion = MotionParams(R_w=m.R_w, theta_f=m.theta_f, t_f=t_f, t_c=m.t_c - m.t_f + t_f, tau=m.tau)
            r = SurrogateEvaluator(motion, pendulum, s.t_r - m.t_f + t_f).evaluate([Curve(samples)])[0]
            by_hand.append((r.H1, r.H2))
        assert F == pytest.approx(np.max(by_hand, axis=0), rel=1e-6)  # batch and single runs round apart
    assert "worst case over 4 points" in (tmp_path / "s.log").read_text()
