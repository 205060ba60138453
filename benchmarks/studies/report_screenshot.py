"""The report's landing page as a reader first sees it: a screenshot in headless Chromium.

Runs a plain surrogate study (the paper's layout: breed, evaluate, survive per
generation) in a fresh directory with the repository's workflow, builds
its Snakemake report (one self-contained HTML file) and opens it in headless
Chromium (Debian: ``apt-get install chromium``) at a laptop's window size; writes
``benchmarks/results/report_screenshot.png``.  Chromium exits by itself once the
picture is taken (it is killed, with its children, if it has not after 2 min).

    .venv/bin/python benchmarks/studies/report_screenshot.py [--generations 50] [--population 8]
        [--size 1400x1000] [--work-dir DIR] [--out PNG]

What to see: the study's result (its Pareto front and response figures) at the top
left; the rule graph (one node per rule and generation) in a narrow column of its own.
"""

from __future__ import annotations

import argparse
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # benchmarks/common.py
from common import RESULTS, snakemake_command  # noqa: E402


def _snakemake(cmd: list[str]) -> None:
    """Run a Snakemake command; its error output on failure."""
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed:\n{proc.stderr[-3000:]}")


def screenshot(html: Path, png: Path, size: str, timeout_s: float = 120.0) -> Path:
    """``html`` rendered by headless Chromium into ``png`` (window ``size`` "WxH" pixels)."""
    browser = shutil.which("chromium") or shutil.which("chromium-browser")
    if browser is None:
        raise SystemExit("chromium is not installed (Debian: apt-get install chromium)")
    png.parent.mkdir(parents=True, exist_ok=True)
    cmd = [
        browser,
        "--headless=new",
        "--no-sandbox",
        "--disable-gpu",
        "--hide-scrollbars",
        f"--window-size={size.replace('x', ',')}",
        "--virtual-time-budget=15000",
        f"--screenshot={png}",
        html.resolve().as_uri(),
    ]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        proc.wait(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
        raise SystemExit(f"chromium did not finish within {timeout_s:g} s") from None
    if not png.is_file():
        raise SystemExit(f"chromium wrote no screenshot (exit {proc.returncode})")
    return png


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--generations", type=int, default=50)
    ap.add_argument("--population", type=int, default=8)
    ap.add_argument("--size", default="1400x1000", help="browser window, WxH pixels")
    ap.add_argument("--work-dir", default="/tmp/sloshopt-report-screenshot")
    ap.add_argument("--out", default=str(RESULTS / "report_screenshot.png"))
    args = ap.parse_args(argv)
    work = Path(args.work_dir)
    if work.exists():
        shutil.rmtree(work)
    work.mkdir(parents=True)
    config = [
        "evaluator=surrogate",
        "mode=plain",
        "confirm={mesh: none}",
        f"generations={args.generations}",
        f"population={args.population}",
        "study=rtest",
    ]
    t0 = time.perf_counter()
    _snakemake(snakemake_command(config, directory=work))
    html = work / "report.html"
    _snakemake(snakemake_command(config, cores=None, options=["--report", str(html)], directory=work))
    t1 = time.perf_counter()
    png = screenshot(html, Path(args.out), args.size)
    print(
        f"study and report {t1 - t0:.1f} s, screenshot {time.perf_counter() - t1:.1f} s; "
        f"report {html.stat().st_size / 1e6:.1f} MB; written {os.path.relpath(png)}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
