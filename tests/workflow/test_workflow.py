"""The study through the real snakemake, in temporary directories."""

import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from conftest import REPO, SNAKEMAKE, read_csv, run_snakemake

SMALL = ["evaluator=surrogate", "mode=plain", "generations=12", "population=12", "seed=3", "study=small"]


def all_verdicts(root):
    return {p.parent.name: p.read_text() for p in sorted(Path(root).glob("gen*/verdicts.csv"))}


@pytest.fixture(scope="module")
def small_study(tmp_path_factory):
    work = tmp_path_factory.mktemp("study2")
    run_snakemake(work, "--cores", "2", "--config", *SMALL)
    return work / "results" / "small"


def test_small_study_outputs(small_study):
    history = read_csv(small_study / "history.csv")
    assert [int(h["generation"]) for h in history] == list(range(12))
    assert int(history[-1]["evaluations"]) == 12 * 12
    best = [float(h["best_H1"]) for h in history]
    assert all(b2 <= b1 for b1, b2 in zip(best, best[1:])), "elitism: best H1 never gets worse"
    hv = [float(h["hypervolume"]) for h in history]
    assert all(h2 >= h1 - 1e-12 for h1, h2 in zip(hv, hv[1:])), "elitism: hypervolume never drops"
    pareto = read_csv(small_study / "pareto.csv")
    assert pareto
    F = np.array([[float(r["H1"]), float(r["H2"])] for r in pareto])
    for i in range(len(F)):  # mutually non-dominated
        dominated = np.all(F <= F[i], axis=1) & np.any(F < F[i], axis=1)
        assert not dominated.any()
    # Every Pareto curve is a curve CSV that `sloshopt evaluate` accepts and scores the same.
    sloshopt = Path(sys.executable).with_name("sloshopt")
    for row in pareto[:3]:
        out = subprocess.run(
            [str(sloshopt), "evaluate", str(small_study / row["curve_csv"]), "--json"],
            capture_output=True,
            text=True,
            check=True,
        )
        import json

        got = json.loads(out.stdout)
        assert got["H1"] == pytest.approx(float(row["H1"]), abs=1e-9)
        assert got["H2"] == pytest.approx(float(row["H2"]), abs=1e-9)


def test_generation_files_are_readable(small_study):
    gen = small_study / "gen003"
    population = read_csv(gen / "population.csv")
    verdicts = read_csv(gen / "verdicts.csv")
    assert [p["id"] for p in population] == [v["id"] for v in verdicts]
    assert {v["status"] for v in verdicts} <= {"ok"}
    assert all(v["units"] == "rad" for v in verdicts)
    survivors = read_csv(gen / "survivors.csv")
    assert len(survivors) == 12
    assert (gen / "survive.log").read_text().startswith("generation   3")


def test_same_result_with_one_core(small_study, tmp_path):
    run_snakemake(tmp_path, "--cores", "1", "--config", *SMALL)
    assert all_verdicts(tmp_path / "results" / "small") == all_verdicts(small_study)
    assert (tmp_path / "results/small/pareto.csv").read_text() == (small_study / "pareto.csv").read_text()


def kill_at_and_resume(workdir, config, marker, finished_glob, study):
    """Run the study, kill -9 its process group once ``marker`` exists, then unlock and resume.

    Returns the mtimes of the ``finished_glob`` files as they were at the kill and after the resume."""
    cmd = [
        str(SNAKEMAKE),
        "--snakefile",
        str(REPO / "Snakefile"),
        "--directory",
        str(workdir),
        "--cores",
        "2",
        "--config",
        *config,
    ]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.time() + 120
    while not marker.exists() and time.time() < deadline and proc.poll() is None:
        time.sleep(0.02)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    root = workdir / "results" / study
    assert marker.exists(), f"the study did not reach {marker.name} before the kill"
    assert not (root / "pareto.csv").exists(), "killed too late to test resume"
    done = {p: p.stat().st_mtime_ns for p in root.glob(finished_glob)}
    run_snakemake(workdir, "--unlock", "--cores", "1", "--config", *config)
    run_snakemake(workdir, "--cores", "2", "--rerun-incomplete", "--config", *config)
    return done, {p: p.stat().st_mtime_ns for p in done}


def test_kill_and_resume_finishes_without_rerunning(small_study, tmp_path):
    before, after = kill_at_and_resume(
        tmp_path, SMALL, tmp_path / "results/small/gen005/survivors.npz", "gen00[0-4]/verdicts.csv", "small"
    )
    assert len(before) == 5
    assert after == before, "finished evaluations were run again"
    assert all_verdicts(tmp_path / "results/small") == all_verdicts(small_study)
    assert (tmp_path / "results/small/pareto.csv").read_text() == (small_study / "pareto.csv").read_text()


@pytest.mark.parametrize(
    "override, words",
    [
        ("generations=0", ["generations", "integer >= 1"]),
        ("population=2", ["population", ">= 4"]),
        ("evaluator=fem", ["evaluator", "one of surrogate, cfd"]),
        ("sigma_m=1.5", ["sigma_m", "< 1"]),
        ("t_r=2.0", ["t_r", "t_c = 1.5"]),
        ("t_c=0.1", ["t_c", "t_f"]),
        ("colour=red", ["colour"]),
        ("cfd={mesh: smok}", ["config field 'cfd'", "smoke, study, fine"]),
        ("cfd={treads: 2}", ["config field 'cfd'", "treads", "threads"]),
        ("sigma_c=nan", ["sigma_c", "finite"]),
        ("t_f=inf", ["t_f"]),
        ("resources={runtime: 0}", ["resources.runtime", ">= 1"]),
        (("extra_seeds=[no-such-seed.csv]", "population=21"), ["extra_seeds", "no-such-seed.csv"]),
        (
            ("extra_seeds=[a.csv]", "population=20"),
            ["population", ">= 21", "16 standard curves + 1 extra_seeds + surrogate_seeds.count 4"],
        ),
        ("confirm={mesh: fine, count: 40}", ["confirm.count", "population = 20"]),
        (
            "cfd={geometry: {profile: no-such-bottle.csv, rest_level: 0.02}}",
            ["config field 'cfd'", "no-such-bottle.csv"],
        ),
    ],
)
def test_bad_config_stops_before_any_job(tmp_path, override, words):
    args = [override] if isinstance(override, str) else list(override)
    proc = run_snakemake(tmp_path, "--cores", "1", "--config", *args, check=False)
    assert proc.returncode != 0
    text = proc.stdout + proc.stderr
    for word in words:
        assert word in text, text[-2000:]
    assert not (tmp_path / "results").exists()


def test_binary_seed_file_is_named_before_any_job(tmp_path):
    seed = tmp_path / "seed.csv"
    seed.write_bytes(b"\x00\x01\xff\xfe garbage")
    proc = run_snakemake(
        tmp_path, "--cores", "1", "--config", "evaluator=surrogate", f"extra_seeds=[{seed}]", check=False
    )
    assert proc.returncode != 0
    assert "extra_seeds" in proc.stderr and str(seed) in proc.stderr and "UTF-8" in proc.stderr
    assert not (tmp_path / "results").exists()


def test_lint_is_clean(tmp_path):
    proc = run_snakemake(tmp_path, "--lint", "--config", "evaluator=surrogate", check=False)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "Lints for" not in proc.stdout + proc.stderr


def test_lint_of_the_cfd_path_asks_only_for_a_software_definition(tmp_path):
    # OpenFOAM comes from Debian's package (scripts/setup.sh); no conda package or
    # container of it can be had here, so the linter's request for one stays.
    proc = run_snakemake(tmp_path, "--lint", "--config", "evaluator=cfd", check=False)
    text = proc.stdout + proc.stderr
    assert text.count("Lints for") == 3, text  # the loop's runs, the confirmation's at its step and at the refined step
    for rule in ("evaluate_individual", "confirm_individual", "confirm_refined"):
        assert f"Lints for rule {rule}" in text
    assert text.count("    * ") == 3 and text.count("Specify a conda environment or container") == 3


def test_cfd_study_without_openfoam_stops_at_once_saying_how_to_install(tmp_path):
    # A PATH with the basic tools Snakemake needs but without OpenFOAM's binaries.
    import shutil

    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    for tool in ("which", "bash", "sh", "env", "uname", "cat"):
        (bin_dir / tool).symlink_to(shutil.which(tool))
    env = {**os.environ, "PATH": f"{SNAKEMAKE.parent}:{bin_dir}"}
    proc = subprocess.run(
        [
            str(SNAKEMAKE),
            "--snakefile",
            str(REPO / "Snakefile"),
            "--directory",
            str(tmp_path),
            "-n",
            "--cores",
            "1",
            "--config",
            "evaluator=cfd",
        ],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
    )
    assert proc.returncode != 0
    assert "interFoam is not on PATH" in proc.stderr + proc.stdout
    assert "scripts/install-openfoam.sh" in proc.stderr + proc.stdout
    assert not (tmp_path / "results").exists()


# -- screened studies (the model picks which children are evaluated) -----------------------

SCREENED = [
    "evaluator=surrogate",
    "mode=screened",
    "generations=8",
    "population=12",
    "seed=4",
    "study=scr",
    "screening={evaluations: 6, pool: 48, explore: 0.34}",
    "optimum={rule: min_H2_with_H1_margin, H1_margin: 0.1}",
]  # a margin the surrogate reaches: focus picks


def screened_files(root):
    """Everything a screened generation decides: verdicts, the picks and their predictions."""
    return {
        p.relative_to(root).as_posix(): p.read_text()
        for pattern in ("gen*/verdicts.csv", "gen*/predictions.csv", "gen*/population.csv", "pareto.csv")
        for p in sorted(Path(root).glob(pattern))
    }


@pytest.fixture(scope="module")
def screened_study(tmp_path_factory):
    work = tmp_path_factory.mktemp("screened")
    proc = run_snakemake(work, "--cores", "2", "--config", *SCREENED)
    return work / "results" / "scr", proc.stdout + proc.stderr


def test_screened_study_spends_its_stated_budget(screened_study):
    root, output = screened_study
    history = read_csv(root / "history.csv")
    budget = 12 + 7 * 6
    assert [int(h["evaluations"]) for h in history] == [12 + 6 * g for g in range(8)]
    assert {int(h["budget"]) for h in history} == {budget}
    assert f"evaluations    {budget}/{budget}" in output
    focus = []
    for g in range(1, 8):
        picks = read_csv(root / f"gen{g:03d}/predictions.csv")
        pool = read_csv(root / f"gen{g:03d}/pool.csv")
        assert len(picks) == 6 and len(pool) == 48
        assert [p["reason"] for p in picks].count("explore") == 2
        focus += [p for p in picks if p["reason"] == "focus"]
        assert {p["candidate"] for p in picks} <= {p["id"] for p in pool}
        assert {p["model"] for p in picks} == {"gp"}
        assert "model of" in (root / f"gen{g:03d}/screen.log").read_text()
    # the margin rule sends a share of the exploitation picks to the least predicted H2 within 0.9 x the
    # modified sine's H1 (g000-i006); at most half of the 4 per generation, and only candidates inside
    ms = {r["id"]: r for r in read_csv(root / "gen000/verdicts.csv")}["g000-i006"]
    assert 0 < len(focus) <= 2 * 7
    assert "focus (H1 <= " in (root / "gen007/screen.log").read_text()
    assert np.median([float(p["pred_H1"]) for p in focus]) <= 0.9 * float(ms["H1"])
    # held-out accuracy is recorded for every screened generation
    assert all(h["model_rho_H1"] not in ("", "None") for h in history[1:])
    # the features' mode is fitted to the results: those of the paper's pendulum (l = 8.2 mm),
    # whose frequency sqrt(g / l) / 2 pi is 5.50 Hz, not the 25 mm cylinder's 4.17 Hz.  The fit
    # is on a grid of 1 % of the cylinder's mode, and its pendulum's damping is not the paper's
    # (c/m 2 zeta omega = 1.4 against 0.05 1/s): within one grid step.
    from sloshopt.optimize.frequency_fit import SCALES
    from sloshopt.physics.modal import cylinder_modes

    step = float(SCALES[1] - SCALES[0]) * float(cylinder_modes(0.025, 0.025, n_modes=1).frequency[0])
    for h in history[1:]:
        assert float(h["model_f1_Hz"]) == pytest.approx(np.sqrt(9.81 / 0.0082) / (2 * np.pi), abs=1.01 * step)
    best = [float(h["best_H2"]) for h in history]
    assert all(b2 <= b1 for b1, b2 in zip(best, best[1:]))


def test_screened_study_same_with_one_core(screened_study, tmp_path):
    root, _ = screened_study
    run_snakemake(tmp_path, "--cores", "1", "--config", *SCREENED)
    assert screened_files(tmp_path / "results" / "scr") == screened_files(root)


def test_screened_kill_and_resume_gives_the_same_study(screened_study, tmp_path):
    root, _ = screened_study
    before, after = kill_at_and_resume(
        tmp_path, SCREENED, tmp_path / "results/scr/gen003/predictions.csv", "gen00[0-2]/verdicts.csv", "scr"
    )
    assert len(before) == 3
    assert after == before, "finished evaluations were run again"
    assert screened_files(tmp_path / "results" / "scr") == screened_files(root)


def test_the_model_proposes_curves_it_searched_for_in_silico(screened_study, tmp_path):
    """With screening.propose_generations the pool grows by the in-silico search's last population (ids
    gNNN-mKKK): picks come from it, every other pick from the bred pool, at the same budget."""
    root, _ = screened_study
    config = [c for c in SCREENED if not c.startswith("screening")]
    proposing = "screening={evaluations: 6, pool: 48, explore: 0.34, propose_generations: 8, propose_population: 16}"
    run_snakemake(tmp_path, "--cores", "2", "--config", *config, proposing)
    new = tmp_path / "results" / "scr"
    history = read_csv(new / "history.csv")
    assert [int(h["evaluations"]) for h in history] == [12 + 6 * g for g in range(8)]
    proposed = 0
    for g in range(1, 8):
        picks = read_csv(new / f"gen{g:03d}/predictions.csv")
        pool = {p["id"] for p in read_csv(new / f"gen{g:03d}/pool.csv")}
        from_model = [p for p in picks if p["candidate"].startswith(f"g{g:03d}-m")]
        assert {p["candidate"] for p in picks} - pool == {p["candidate"] for p in from_model}
        proposed += len(from_model)
    assert proposed > 0
    assert read_csv(root / "gen000/verdicts.csv") == read_csv(new / "gen000/verdicts.csv")


def test_too_few_results_fall_back_to_the_stated_rule_and_the_study_goes_on(tmp_path):
    config = [c for c in SCREENED if not c.startswith(("generations", "screening"))]
    run_snakemake(
        tmp_path,
        "--cores",
        "2",
        "--config",
        *config,
        "generations=3",
        "screening={evaluations: 4, pool: 16, min_results: 20}",
    )
    root = tmp_path / "results" / "scr"
    log = (root / "gen001/screen.log").read_text()
    # generation 0's curves within the default drive limits (the rest get no evaluation: invalid)
    usable = sum(v["status"] == "ok" for v in read_csv(root / "gen000/verdicts.csv"))
    assert 0 < usable < 12 and {v["status"] for v in read_csv(root / "gen000/verdicts.csv")} <= {"ok", "invalid"}
    assert "fallback rule" in log and f"{usable} usable results < screening.min_results = 20" in log
    assert {p["model"] for p in read_csv(root / "gen001/predictions.csv")} == {"fallback"}
    assert "fallback rule" in (root / "gen002/screen.log").read_text()  # 16 results: still too few
    assert read_csv(root / "history.csv")[-1]["evaluations"] == "20"


@pytest.mark.parametrize(
    "override, words",
    [
        ("screening={pool: 2}", ["screening.pool", ">= screening.evaluations = 16"]),
        ("mode=clever", ["mode", "one of auto, screened, plain"]),
        ("confirm={mesh: sm0ke}", ["confirm.mesh", "none, smoke, study, fine"]),
    ],
)
def test_bad_screening_config_stops_before_any_job(tmp_path, override, words):
    proc = run_snakemake(tmp_path, "--cores", "1", "--config", "evaluator=surrogate", override, check=False)
    assert proc.returncode != 0
    for word in words:
        assert word in proc.stdout + proc.stderr, (proc.stdout + proc.stderr)[-2000:]
    assert not (tmp_path / "results").exists()


def test_deleted_intermediates_are_rebuilt_with_the_same_result(tmp_path):
    config = ["evaluator=surrogate", "mode=plain", "generations=3", "population=6", "study=holes"]
    run_snakemake(tmp_path, "--cores", "2", "--config", *config)
    root = tmp_path / "results" / "holes"
    before = {name: (root / name).read_bytes() for name in ("pareto.csv", "gen001/summary.json", "gen002/verdicts.csv")}
    (root / "gen001/summary.json").unlink()
    (root / "gen000/survivors.npz").unlink()
    run_snakemake(tmp_path, "--cores", "2", "--config", *config)
    assert (root / "gen000/survivors.npz").is_file()
    assert {name: (root / name).read_bytes() for name in before} == before


def test_a_damaged_intermediate_stops_the_run_naming_the_file_and_the_fix(tmp_path):
    config = ["evaluator=surrogate", "mode=plain", "generations=3", "population=6", "study=dmg"]
    run_snakemake(tmp_path, "--cores", "2", "--config", *config)
    root = tmp_path / "results" / "dmg"
    bad = root / "gen001/survivors.npz"
    bad.write_bytes(bad.read_bytes()[:200])
    (root / "gen002/population.npz").unlink()  # so breed(2) has to read the damaged file
    proc = run_snakemake(tmp_path, "--cores", "2", "--config", *config, check=False)
    assert proc.returncode != 0
    assert "results/dmg/gen001/survivors.npz: cannot be read" in proc.stderr
    assert "--forcerun results/dmg/gen001/survivors.npz" in proc.stderr
    run_snakemake(tmp_path, "--cores", "2", "--forcerun", "results/dmg/gen001/survivors.npz", "--config", *config)
    assert read_csv(root / "history.csv")[-1]["evaluations"] == "18"


def test_a_changed_setting_reruns_the_steps_that_read_it(screened_study):
    """Each rule passes the settings it reads as plain params, which Snakemake compares between runs: the
    same config has nothing to do; a changed screening field reruns the screen steps for it; the machine's
    index time reruns the evaluations too."""
    work = screened_study[0].parents[1]

    def dry_run(*overrides):
        config = [c for c in SCREENED if not c.startswith(tuple(o.split("=")[0] + "=" for o in overrides))]
        proc = run_snakemake(work, "-n", "--cores", "1", "--config", *config, *overrides)
        return proc.stdout + proc.stderr

    assert "Nothing to be done" in dry_run()
    screening = next(c for c in SCREENED if c.startswith("screening="))
    changed = dry_run(screening.replace("}", ", kappa: 2.5}"))
    params_changed = re.findall(r"rule (\w+):\n(?:    .*\n)*?    reason: Params have changed", changed)
    assert set(params_changed) == {"screen"}
    machine = re.findall(r"rule (\w+):\n(?:    .*\n)*?    reason: Params have changed", dry_run("t_f=0.46"))
    assert "evaluate_generation" in machine
