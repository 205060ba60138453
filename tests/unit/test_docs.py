"""The README and docs/ against the repository: links resolve, numbers match the result files.

Links: every relative markdown link and image in README.md and docs/**/*.md must point at
an existing file or folder (resolved from the page's folder); a ``#anchor`` into a page
must name one of its headings.  Numbers: each result table preceded by
``<!-- checked: NAME -->`` is compared, row by row and at the precision it is printed,
with the committed file it quotes (the CHECKERS below); the README must have the default
study's table.  A number in such a table that disagrees with its file, or a row the
checker does not know, fails.
"""

from __future__ import annotations

import csv
import json
import re
import subprocess
import sys
import unicodedata
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]
RESULTS = ROOT / "benchmarks" / "results"
STUDY = RESULTS / "cfd_study" / "screened"

FENCE = re.compile(r"^(```|~~~).*?^\1[^\n]*$", re.S | re.M)
CODE_SPAN = re.compile(r"(`+)(?:(?!\1).)+?\1")
LINK = re.compile(r"!?\[(?:[^\[\]]|\[[^\]]*\])*\]\(\s*<?([^)\s>]*)>?(?:\s+\"[^\"]*\")?\s*\)")
REF_DEF = re.compile(r"^\s{0,3}\[[^\]]+\]:\s*<?(\S+?)>?(?:\s+.*)?$", re.M)
HEADING = re.compile(r"^(#{1,6})\s+(.*?)\s*#*\s*$", re.M)
MARKER = re.compile(r"<!--\s*checked:\s*([\w-]+)")
ID = re.compile(r"\bg\d{3}-i\d{3}\b")


def _prose(text: str) -> str:
    """The page without fenced code blocks and code spans (links there are examples)."""
    return CODE_SPAN.sub("", FENCE.sub("", text))


def _targets(page: Path) -> list[str]:
    text = _prose(page.read_text(encoding="utf-8"))
    return LINK.findall(text) + REF_DEF.findall(text)


def _is_external(target: str) -> bool:
    return re.match(r"^[a-zA-Z][a-zA-Z0-9+.-]*:", target) is not None  # http:, https:, mailto:, ...


def _slug(heading: str) -> str:
    """GitHub's anchor of a heading: lower case, markup and punctuation dropped, spaces to dashes."""
    text = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", heading)  # a link keeps its text
    text = text.replace("`", "").replace("*", "").strip().lower()
    text = "".join(ch for ch in text if ch in " -_" or unicodedata.category(ch)[0] in "LN")
    return text.replace(" ", "-")


def _anchors(page: Path) -> set[str]:
    seen: dict[str, int] = {}
    anchors = set()
    for _, title in HEADING.findall(FENCE.sub("", page.read_text(encoding="utf-8"))):
        slug = _slug(title)
        n = seen.get(slug, 0)
        seen[slug] = n + 1
        anchors.add(slug if n == 0 else f"{slug}-{n}")
    return anchors


def _page_id(page: Path) -> str:
    return str(page.relative_to(ROOT))


def test_pages_exist():
    assert (ROOT / "README.md").is_file()
    assert (ROOT / "docs" / "index.md").is_file()
    assert len(PAGES) > 2


@pytest.mark.parametrize("page", PAGES, ids=_page_id)
def test_relative_links_and_images_resolve(page):
    broken = []
    for target in _targets(page):
        if not target or _is_external(target) or target.startswith("#"):
            continue
        path = target.split("#", 1)[0].split("?", 1)[0]
        if not (page.parent / path).exists():
            broken.append(target)
    assert not broken, f"{_page_id(page)}: links to missing files: {broken}"


@pytest.mark.parametrize("page", PAGES, ids=_page_id)
def test_anchors_name_headings(page):
    broken = []
    for target in _targets(page):
        if _is_external(target) or "#" not in target:
            continue
        path, anchor = target.split("#", 1)
        dest = (page.parent / path) if path else page
        if dest.suffix != ".md" or not dest.is_file():
            continue  # a missing file is the other test's failure
        if anchor not in _anchors(dest):
            broken.append(target)
    assert not broken, f"{_page_id(page)}: anchors that name no heading: {broken}"


def test_readme_is_short():
    lines = (ROOT / "README.md").read_text(encoding="utf-8").splitlines()
    assert len(lines) <= 250, f"README.md has {len(lines)} lines; at most 250"


# --- result tables ------------------------------------------------------------------------


def _cells(line: str) -> list[str]:
    line = line.strip()
    if line.startswith("|"):
        line = line[1:]
    if line.endswith("|") and not line.endswith("\\|"):
        line = line[:-1]
    return [c.strip() for c in re.split(r"(?<!\\)\|", line)]


def _tables(page: Path) -> list[tuple[str, list[str], list[list[str]], int]]:
    """Every ``(checker name, header, rows, line number)`` of a table after a checked marker."""
    lines = page.read_text(encoding="utf-8").splitlines()
    found = []
    for i, line in enumerate(lines):
        m = MARKER.search(line)
        if not m:
            continue
        j = i + 1
        while j < len(lines) and not lines[j].strip():
            j += 1
        block = []
        while j < len(lines) and lines[j].lstrip().startswith("|"):
            block.append(_cells(lines[j]))
            j += 1
        assert len(block) >= 3 and set("".join(block[1])) <= set("-: "), (
            f"{_page_id(page)}:{i + 1}: a '<!-- checked: {m.group(1)} -->' marker must be followed by a table"
        )
        found.append((m.group(1), block[0], block[2:], i + 1))
    return found


def _plain(cell: str) -> str:
    return cell.replace("**", "").replace("`", "").replace("\\|", "|").strip()


def _number(cell: str) -> tuple[float, int]:
    """A printed number and its decimals: ``'−30 %'`` -> (-30.0, 0), ``'12.96'`` -> (12.96, 2)."""
    text = _plain(cell).replace("−", "-").replace("%", "").replace(",", "").replace("*", "").strip()
    m = re.fullmatch(r"[-+]?\d+(?:\.(\d+))?", text)
    assert m, f"not a number: {cell!r}"
    return float(text), len(m.group(1) or "")


def _agrees(cell: str, value: float, what: str) -> None:
    shown, decimals = _number(cell)
    assert abs(value - shown) <= 0.5 * 10.0**-decimals + 1e-9, (
        f"{what}: the page says {_plain(cell)}, the result file gives {value:.6g}"
    )


def _percent(value: float, reference: float) -> float:
    return 100.0 * (value / reference - 1.0)


def _read_csv(path: Path) -> list[dict]:
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def _study_json() -> dict:
    return json.loads((RESULTS / "cfd_study.json").read_text())


def _check_levels(header, rows, values: dict, reference: tuple[float, float], where: str) -> int:
    """Rows naming an id (or the modified sine) against ``values[id] = {H1, H2[, loop_H1, loop_H2]}`` in m."""
    checked = 0
    for row in rows:
        label = _plain(row[0])
        m = ID.search(label)
        key = m.group(0) if m else ("modified-sine" if "modified sine" in label.lower() else None)
        assert key in values, f"{where}: row {label!r} names no curve of the result file"
        v = values[key]
        for name, cell in zip(header[1:], row[1:]):
            name = _plain(name)
            if not _plain(cell) or not re.search(r"\d", cell):
                continue
            what = f"{where}, {label}, {name}"
            if "smoke" in name and "/" in name:
                loop = [c.strip() for c in _plain(cell).split("/")]
                _agrees(loop[0], 1e3 * v["loop_H1"], what + " (H1)")
                _agrees(loop[1], 1e3 * v["loop_H2"], what + " (H2)")
            elif re.fullmatch(r"H[12] \(mm\)", name):
                _agrees(cell, 1e3 * v[name[:2]], what)
            elif re.fullmatch(r"H[12] at zero step \(mm\)", name):  # "value ± GCI"
                value, band = [c.strip() for c in _plain(cell).split("±")]
                _agrees(value, 1e3 * v[name[:2] + "_extrapolated"], what)
                _agrees(band, 1e3 * v[name[:2] + "_u"], what + " (GCI)")
            elif re.fullmatch(r"H[12] vs modified sine", name):
                k = name[:2]
                zero = k + "_extrapolated" in v and any("zero step" in _plain(h) for h in header)
                _agrees(
                    cell,
                    _percent(
                        v[k + "_extrapolated"] if zero else v[k],
                        reference[(0 if k == "H1" else 1) + (2 if zero else 0)],
                    ),
                    what,
                )
            elif name == "H1 / H2 (mm)" or name.endswith("H1 / H2 (mm)"):
                pair = [c.strip() for c in _plain(cell).split("/")]
                _agrees(pair[0], 1e3 * v["H1"], what + " (H1)")
                _agrees(pair[1], 1e3 * v["H2"], what + " (H2)")
            else:
                raise AssertionError(f"{what}: column unknown to the checker")
        checked += 1
    return checked


def _confirmed_values() -> tuple[dict, tuple[float, ...]]:
    """Per confirmed curve its values (m); the modified sine's H1, H2 as run and, when the
    confirmation refined the step, at zero step (the basis of a table with zero-step columns)."""
    values = {}
    for r in _read_csv(STUDY / "confirm" / "confirmed.csv"):
        assert r["units"] == "m"
        key = "modified-sine" if r["slot"] == "modified-sine" else r["id"]
        values[key] = {
            k: float(r[k])
            for k in ("H1", "H2", "loop_H1", "loop_H2", "H1_extrapolated", "H2_extrapolated", "H1_u", "H2_u")
            if r.get(k)
        }
    ms = values["modified-sine"]
    return values, (ms["H1"], ms["H2"], ms.get("H1_extrapolated"), ms.get("H2_extrapolated"))


def check_confirmed(header, rows, where):
    """The confirmation table of the default study (``confirm/confirmed.csv``, metres)."""
    values, reference = _confirmed_values()
    return _check_levels(header, rows, values, reference, where)


def check_alternatives(header, rows, where):
    """Each arm's pick on the study mesh (``cfd_study.json``, metres)."""
    d = _study_json()
    ms = d["modified_sine_study_mesh"]
    values = {
        "modified-sine": ms,
        d["screened"]["optimum"]["id"]: d["screened"].get("study_mesh", d["screened"]["optimum"]),
        d["plain"]["optimum"]["id"]: d["plain"]["study_mesh"],
        d["pendulum"]["optimum"]["id"]: d["pendulum"]["study_mesh"],
    }
    return _check_levels(header, rows, values, (ms["H1"], ms["H2"]), where)


def check_loop(header, rows, where):
    """The loop fronts on the smoke mesh (``cfd_study.json`` ``loop_smoke``: m, m²)."""
    d = _study_json()
    runs = {"screened": d["screened"]["evaluations_loop"], "plain": d["plain"]["evaluations_loop"]}
    columns = {
        "best H1 (mm)": ("best_H1", 1e3),
        "best H2 (mm)": ("best_H2", 1e3),
        "hypervolume (mm²)": ("hypervolume", 1e6),
    }
    checked = 0
    for row in rows:
        label = _plain(row[0]).lower()
        arm = "plain" if "plain" in label else "screened" if "screened" in label else None
        assert arm, f"{where}: row {row[0]!r} is neither the screened nor the plain arm"
        for name, cell in zip(header[1:], row[1:]):
            name = _plain(name)
            if name == "CFD runs":
                _agrees(cell, runs[arm], f"{where}, {arm}, {name}")
            else:
                key, scale = columns[name]
                _agrees(cell, scale * d["loop_smoke"][arm][key], f"{where}, {arm}, {name}")
        checked += 1
    return checked


def check_mesh_convergence(header, rows, where):
    """The mesh-convergence table (``cfd_mesh_convergence.csv``, mm and s)."""
    data = {
        (r["curve"], r["preset"]): r
        for r in _read_csv(RESULTS / "cfd_mesh_convergence.csv")
        if r["drive"] == "acceleration" and r["geometry"] == "bottle"
    }
    columns = {"cells": "cells", "H1 (mm)": "H1_mm", "H2 (mm)": "H2_mm", "wall (s)": "wall_time_s"}
    curve = None
    checked = 0
    for row in rows:
        curve = _plain(row[0]).lower().replace(" ", "-") or curve
        key = (curve, _plain(row[1]))
        assert key in data, f"{where}: no run {key} in cfd_mesh_convergence.csv"
        for name, cell in zip(header[2:], row[2:]):
            _agrees(cell, float(data[key][columns[_plain(name)]]), f"{where}, {key}, {_plain(name)}")
        checked += 1
    return checked


def check_standard_curves(header, rows, where):
    """Table I's characteristic values against ``sloshopt curves``."""
    out = subprocess.run(
        [sys.executable, "-m", "sloshopt.cli", "curves"], capture_output=True, text=True, check=True, cwd=ROOT
    ).stdout
    values = {}
    for line in out.splitlines()[1:]:
        parts = line.split()
        if len(parts) >= 7 and parts[0].isdigit():  # No, name, Vm, +A, -A, |J|, |A·V|, ...
            values[int(parts[0])] = {
                "name": parts[1],
                "Vm": float(parts[2]),
                "Am": float(parts[3]),
                "Jm": float(parts[5]),
            }
    checked = 0
    for row in rows:
        number = int(_plain(row[0]))
        assert _plain(row[1]).split()[0] == values[number]["name"], f"{where}: No. {number} is not {row[1]!r}"
        for name, cell in zip(header[2:], row[2:]):
            if _plain(name) in ("Vm", "Am", "Jm"):
                _agrees(cell, values[number][_plain(name)], f"{where}, No. {number}, {_plain(name)}")
        checked += 1
    assert checked == 16, f"{where}: {checked} of the 16 standard curves"
    return checked


def _check_keyed(header, rows, by_key: dict, columns: dict, where: str, source: str, texts=()) -> int:
    """Rows keyed by their first cell against ``by_key[key]`` (rows of ``source``): numeric columns by
    ``columns[name] = (csv column, scale)``, text columns (``texts``) as they are; blank cells skipped."""
    for row in rows:
        r = by_key.get(_plain(row[0]))
        assert r is not None, f"{where}: no row {_plain(row[0])!r} in {source}"
        for name, cell in zip(header[1:], row[1:]):
            name = _plain(name)
            if not _plain(cell):  # a blank cell claims nothing (the reference's own ratios)
                continue
            if name in texts:
                assert _plain(cell) == r[texts[name]], f"{where}: {row[0]}: {name} {cell} is not {r[texts[name]]}"
                continue
            assert name in columns, f"{where}: column {name!r} unknown to the checker"
            key, scale = columns[name]
            _agrees(cell, scale * float(r[key]), f"{where}, {_plain(row[0])}, {name}")
    return len(rows)


def check_drive_tradeoff(header, rows, where):
    """The optimum under each drive limit (``drive_tradeoff.csv``: mm, relative changes, peaks)."""
    by_limit = {r["limit"]: r for r in _read_csv(RESULTS / "drive_tradeoff.csv")}
    columns = {
        "H1 (mm)": ("H1_mm", 1.0),
        "H2 (mm)": ("H2_mm", 1.0),
        "H1 vs modified sine": ("H1_vs_ms", 100.0),
        "H2 vs modified sine": ("H2_vs_ms", 100.0),
        "peak |A|": ("peak_A", 1.0),
        "peak |J|": ("peak_J", 1.0),
    }
    return _check_keyed(header, rows, by_limit, columns, where, "drive_tradeoff.csv", {"optimum": "optimum"})


def check_damping(header, rows, where):
    """The free decay per liquid, preset and step (``damping.csv``); rows named ``<preset> step / <ratio>``
    (water) or ``<liquid>, <preset> step / <ratio>``."""
    by_run = {
        ("" if r["liquid"] == "water" else f"{r['liquid']}, ") + f"{r['mesh']} step / {r['step_ratio']}": r
        for r in _read_csv(RESULTS / "damping.csv")
    }
    columns = {
        "mean step (ms)": ("step_ms", 1.0),
        "frequency (Hz)": ("frequency_hz", 1.0),
        "damping ratio (%)": ("zeta", 100.0),
        "× viscous": ("zeta_over_viscous", 1.0),
    }
    return _check_keyed(header, rows, by_run, columns, where, "damping.csv")


def check_early_stop(header, rows, where):
    """The default study with and without early stopping (``early_stop.csv``)."""
    by_arm = {f"early stopping {r['arm']}": r for r in _read_csv(RESULTS / "early_stop.csv")}
    columns = {
        "CFD runs": ("cfd_runs", 1.0),
        "stopped": ("stopped_runs", 1.0),
        "interFoam CPU (s)": ("interfoam_s", 1.0),
        "wall (s)": ("wall_s", 1.0),
        "loop wall (s)": ("loop_wall_s", 1.0),
        "optimum H1 (mm)": ("optimum_H1_mm", 1.0),
        "optimum H2 (mm)": ("optimum_H2_mm", 1.0),
        "optimum H1 at the study step (mm)": ("optimum_H1_as_run_mm", 1.0),
        "optimum H2 at the study step (mm)": ("optimum_H2_as_run_mm", 1.0),
    }
    return _check_keyed(header, rows, by_arm, columns, where, "early_stop.csv", {"optimum": "optimum"})


def check_envelope(header, rows, where):
    """Each curve's worst case over the envelope's 9 points on smoke, and its design point (``envelope/worst.csv``)."""
    by_curve = {r["curve"]: r for r in _read_csv(RESULTS / "envelope" / "worst.csv")}
    columns = {
        "worst H1 (mm)": ("worst_H1_mm", 1.0),
        "worst H2 (mm)": ("worst_H2_mm", 1.0),
        "worst H1 vs modified sine": ("worst_H1_vs_ms", 100.0),
        "worst H2 vs modified sine": ("worst_H2_vs_ms", 100.0),
        "design H1 (mm)": ("design_H1_mm", 1.0),
        "design H2 (mm)": ("design_H2_mm", 1.0),
        "design H1 vs modified sine": ("design_H1_vs_ms", 100.0),
        "design H2 vs modified sine": ("design_H2_vs_ms", 100.0),
        "worst H1 ratio": ("worst_H1_ratio", 1.0),
        "worst H2 ratio": ("worst_H2_ratio", 1.0),
    }
    texts = {
        "worst at": "worst_H1_at",
        "H1 ratio worst at": "worst_H1_ratio_at",
        "H2 ratio worst at": "worst_H2_ratio_at",
    }
    return _check_keyed(header, rows, by_curve, columns, where, "envelope/worst.csv", texts)


def check_speedup(header, rows, where):
    """``sloshopt speedup`` of each optimum on ``study`` (``envelope/speedup.json``)."""
    found = json.loads((RESULTS / "envelope" / "speedup.json").read_text())
    by_curve = {
        name: {
            "t_f_s": sp["t_f_s"],
            "reduction": sp["index_time_reduction"],
            "gain": sp["throughput_gain"],
            "runs": sp["evaluations"],
        }
        for name, sp in found.items()
    }
    columns = {
        "shortest t_f (s)": ("t_f_s", 1.0),
        "index time": ("reduction", -100.0),
        "throughput": ("gain", 100.0),
        "CFD runs": ("runs", 1.0),
    }
    return _check_keyed(header, rows, by_curve, columns, where, "envelope/speedup.json")


def check_envelope_drive(header, rows, where):
    """Surrogate robust studies per drive limit and budget, best of their seeds (``envelope_drive.csv``)."""
    groups = {}
    for r in _read_csv(RESULTS / "envelope_drive.csv"):
        groups.setdefault(f"{r['limit']}, {r['curves']} curves", []).append(r)

    def best(rs, key):
        values = [float(r[key]) for r in rs if r[key]]
        return min(values) if values else float("nan")

    by_key = {
        k: {
            "H1": best(rs, "least_H1_vs_ms"),
            "H2": best(rs, "H2_vs_ms_within_H1_margin"),
            "meets": f"{sum(r['meets_both'] == 'True' for r in rs)} of {len(rs)}",
        }
        for k, rs in groups.items()
    }
    columns = {
        "least worst-case H1 vs modified sine": ("H1", 100.0),
        "least worst-case H2 with H1 at −25 %": ("H2", 100.0),
    }
    return _check_keyed(
        header, rows, by_key, columns, where, "envelope_drive.csv", {"seeds with −25 % H1 and −50 % H2": "meets"}
    )


def check_bottle_suite(header, rows, where):
    """Per bottle of the suite, the four curves on ``study`` at zero step (``bottle_suite/<bottle>/table.csv``:
    mm, ``value ± GCI``, changes as fractions); rows keyed by bottle (blank: the row above's) and curve."""
    data = {
        (t.parent.name, r["curve"]): r
        for t in sorted((RESULTS / "bottle_suite").glob("*/table.csv"))
        for r in _read_csv(t)
    }
    bottle = None
    for row in rows:
        bottle = _plain(row[0]) or bottle
        key = (bottle, _plain(row[1]))
        assert key in data, f"{where}: no curve {key[1]!r} in bottle_suite/{bottle}/table.csv"
        r = data[key]
        for name, cell in zip(header[2:], row[2:]):
            name, what = _plain(name), f"{where}, {key}, {_plain(name)}"
            if not _plain(cell):
                continue
            if re.fullmatch(r"H[12] \(mm\)", name):
                value, _, band = _plain(cell).partition("±")
                _agrees(value, float(r[name[:2] + "_mm"]), what)
                if band:
                    _agrees(band, float(r[name[:2] + "_u_mm"]), what + " (GCI)")
            else:
                column = name.replace(" ", "_")
                assert column in r, f"{what}: column unknown to the checker"
                _agrees(cell, 100.0 * float(r[column]), what)
    return len(rows)


def check_bottle_suite_runs(header, rows, where):
    """Per bottle the optimum, its drive peaks and the studies' cost (``bottle_suite/bottle_suite.csv``)."""
    by_bottle = {r["bottle"]: r for r in _read_csv(RESULTS / "bottle_suite" / "bottle_suite.csv")}
    columns = {
        "peak |A|": ("peak_A", 1.0),
        "peak |J|": ("peak_J", 1.0),
        "screened wall (s)": ("screened_wall_s", 1.0),
        "plain wall (s)": ("plain_wall_s", 1.0),
        "loop runs stopped early": ("screened_stopped_runs", 1.0),
        "lower-margin wall (s)": ("lowered_wall_s", 1.0),
    }
    return _check_keyed(
        header,
        rows,
        by_bottle,
        columns,
        where,
        "bottle_suite.csv",
        {"optimum": "optimum", "best standard curve": "best_standard"},
    )


def check_section4(header, rows, where):
    """Section IV's min, mean, max per reading and algorithm: ours (``section4.csv``) and as published."""
    from sloshopt.optimize.paper import PAPER_RESULTS

    ours = {(r["reading"], r["algorithm"]): r for r in _read_csv(RESULTS / "section4.csv")}
    assert [_plain(h) for h in header] == ["reading", "algorithm", "min", "mean", "max"], where
    for row in rows:
        reading, algorithm = _plain(row[0]), _plain(row[1])
        if reading == "as published":
            values = PAPER_RESULTS[algorithm]
        else:
            assert (reading, algorithm) in ours, f"{where}: row {reading}, {algorithm} is not in section4.csv"
            values = [float(ours[reading, algorithm][k]) for k in ("min", "mean", "max")]
        for cell, value, name in zip(row[2:], values, header[2:]):
            _agrees(cell, value, f"{where}, {reading} {algorithm}, {_plain(name)}")
    return len(rows)


CHECKERS = {
    "section4": check_section4,
    "bottle_suite": check_bottle_suite,
    "bottle_suite_runs": check_bottle_suite_runs,
    "drive_tradeoff": check_drive_tradeoff,
    "envelope_drive": check_envelope_drive,
    "damping": check_damping,
    "early_stop": check_early_stop,
    "envelope": check_envelope,
    "speedup": check_speedup,
    "confirmed": check_confirmed,
    "alternatives": check_alternatives,
    "loop": check_loop,
    "mesh_convergence": check_mesh_convergence,
    "standard_curves": check_standard_curves,
}

TABLES = [(page, *t) for page in PAGES for t in _tables(page)]


@pytest.mark.parametrize(
    "page,name,header,rows,line", TABLES, ids=[f"{_page_id(p)}:{line}:{n}" for p, n, _, _, line in TABLES]
)
def test_result_table_matches_its_file(page, name, header, rows, line):
    assert name in CHECKERS, f"{_page_id(page)}:{line}: no checker {name!r} (known: {', '.join(CHECKERS)})"
    assert CHECKERS[name](header, rows, f"{_page_id(page)}:{line}") == len(rows) > 0


def test_readme_result_table_is_the_default_study():
    """The README shows the modified sine and the committed optimum, with its ratios, on the study mesh."""
    tables = [t for t in _tables(ROOT / "README.md") if t[0] == "confirmed"]
    assert len(tables) == 1, "README.md needs one '<!-- checked: confirmed -->' result table"
    _, header, rows, _ = tables[0]
    optimum = json.loads((STUDY / "report" / "optimum.json").read_text())
    labels = [_plain(r[0]) for r in rows]
    assert any("modified sine" in x.lower() for x in labels), "the README's table lacks the modified sine"
    row = next((r for r in rows if optimum["id"] in r[0]), None)
    assert row is not None, f"the README's table lacks the optimum {optimum['id']} of report/optimum.json"
    assert "optimum" in _plain(row[0]).lower()
    assert [_plain(h) for h in header[1:]] == [
        "H1 at zero step (mm)",
        "H2 at zero step (mm)",
        "H1 vs modified sine",
        "H2 vs modified sine",
    ]
    # the ratios agree with the report's own table of the standard curves as well
    opt = next(r for r in _read_csv(STUDY / "report" / "standards.csv") if r["no"] == "opt")
    assert optimum["id"] in opt["curve"]
    _agrees(row[3], 100 * (float(opt["H1_vs_modified_sine"]) - 1), "README, optimum, H1 vs standards.csv")
    _agrees(row[4], 100 * (float(opt["H2_vs_modified_sine"]) - 1), "README, optimum, H2 vs standards.csv")


# --- numbers in the prose -------------------------------------------------------------------


def _page(name: str) -> str:
    return " ".join((ROOT / name).read_text(encoding="utf-8").split())  # line breaks as spaces


def test_section4_wall_time_is_the_benchmark_s():
    wall = {r["reading"]: float(r["wall_s"]) for r in _read_csv(RESULTS / "section4.csv")}
    found = re.search(r"1000 runs of both take (\d+) s on 2 cores", _page("docs/method.md"))
    assert found, "docs/method.md: the Section IV wall time sentence"
    _agrees(found.group(1), wall["paper"], "docs/method.md, Section IV wall time")


def test_early_stopping_saving_is_the_benchmark_s():
    arms = {r["arm"]: r for r in _read_csv(RESULTS / "early_stop.csv")}
    off, on = float(arms["off"]["interfoam_s"]), float(arms["on"]["interfoam_s"])
    found = re.search(
        r"(\d+) of the (\d+) runs of generations 1–8 stop early, and the loop's interFoam CPU time falls by "
        r"(\d+) % \((\d+) s\)",
        _page("docs/study.md"),
    )
    assert found, "docs/study.md: the early stopping saving sentence"
    stopped, later, percent, seconds = found.groups()
    assert int(stopped) == int(arms["on"]["stopped_runs"]) and int(later) == int(arms["on"]["cfd_runs"]) - 20
    _agrees(percent, 100 * (off - on) / off, "docs/study.md, saving (%)")
    _agrees(seconds, off - on, "docs/study.md, saving (s)")


def test_earlier_optimum_of_the_benchmarks_is_its_file():
    """method.md's benchmarks take the optimum without drive limits: its peak |A| and H1, H2 on study are its
    curve file's and the rows that name it."""
    from sloshopt.curves.curve import read_curve_csv

    text = _page("docs/method.md")
    found = re.search(r"\(g005-i011: ([\d.]+) / ([\d.]+) mm on `study` at its step, peak \|A\| ([\d.]+);", text)
    assert found and "benchmarks/results/curves/nolimits-g005-i011.csv" in text
    curve = read_curve_csv(RESULTS / "curves" / "nolimits-g005-i011.csv")
    _agrees(found.group(3), float(abs(curve.A).max()), "docs/method.md, peak |A| of nolimits-g005-i011")
    row = next(
        r
        for r in _read_csv(RESULTS / "amplitude_scaling.csv")
        if r["curve"] == "nolimits-g005-i011" and r["mesh"] == "study" and float(r["scale"]) == 1.0
    )
    _agrees(found.group(1), float(row["H1_mm"]), "docs/method.md, H1 of nolimits-g005-i011")
    _agrees(found.group(2), float(row["H2_mm"]), "docs/method.md, H2 of nolimits-g005-i011")


def test_rows_name_the_curve_they_hold():
    """A row named after a curve file holds that file's curve: the modal design rows' peak |A|."""
    from sloshopt.curves.curve import read_curve_csv

    for r in _read_csv(RESULTS / "modal_design.csv"):
        path = RESULTS / "curves" / f"{r['curve']}.csv"
        if path.exists():
            _agrees(r["peak_A"], float(abs(read_curve_csv(path).A).max()), f"modal_design.csv, {r['curve']}")
    labels = {
        r["curve"]
        for name in ("amplitude_scaling", "modal_design", "wall_level")
        for r in _read_csv(RESULTS / f"{name}.csv")
    } | {r["curve"] for r in _read_csv(RESULTS / "cfd_numerics.csv")}
    assert "cfd_study_optimum" not in labels  # the file is the current optimum; those rows hold earlier ones
