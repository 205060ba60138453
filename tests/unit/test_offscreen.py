"""Off-screen rendering: the probe, and the one-line stop without OpenGL."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

pv = pytest.importorskip("pyvista", reason="rendering needs pyvista and vtk: pip install 'sloshopt[fields]'")

from sloshopt.figures import offscreen  # noqa: E402 (after the skip: the probe draws with pyvista)


def _hidden_gl(tmp_path: Path) -> dict:
    """An environment in which VTK's EGL, GL and OSMesa libraries do not load (and no X display)."""
    lib = tmp_path / "no-gl"
    lib.mkdir()
    for name in (
        "libEGL.so.1",
        "libEGL.so",
        "libGL.so.1",
        "libGL.so",
        "libOSMesa.so.8",
        "libOSMesa.so.6",
        "libOSMesa.so",
    ):
        (lib / name).write_text("not a library\n")
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY", "VTK_DEFAULT_OPENGL_WINDOW")}
    env["LD_LIBRARY_PATH"] = f"{lib}:{env['LD_LIBRARY_PATH']}" if env.get("LD_LIBRARY_PATH") else str(lib)
    return env


def test_without_opengl_render_stops_with_one_line(tmp_path):
    out = tmp_path / "out"
    cli = Path(sys.executable).with_name("sloshopt")
    proc = subprocess.run(
        [str(cli), "evaluate", "modified-sine", "--evaluator", "cfd", "--mesh", "smoke", "--render", "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=120,
        env=_hidden_gl(tmp_path),
    )
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert lines[0].startswith("sloshopt: error: --render: off-screen rendering is not available")
    assert "libegl1" in lines[0] and "libosmesa6" in lines[0]
    assert not out.exists(), "a case was written although rendering was impossible"


def test_offscreen_works_here():
    """The probe renders on this machine (the pictures above need it): it names the VTK window that worked."""
    assert offscreen.check_offscreen() in ("vtkEGLRenderWindow", "vtkOSOpenGLRenderWindow", "vtkXOpenGLRenderWindow")
