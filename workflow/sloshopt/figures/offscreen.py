"""Whether this machine can draw off-screen (EGL or OSMesa through VTK), asked once per process."""

from __future__ import annotations

import importlib.util
import os
import re
import subprocess
import sys
from functools import lru_cache

from ..study.config import ConfigError

__all__ = ["OffscreenUnavailable", "check_offscreen", "check_render_setting"]

INSTALL = "install EGL (Debian: libegl1 libgl1-mesa-dri, in envs/apt-cfd.txt) or OSMesa (libosmesa6)"

_PROBE = """
import pyvista as pv
p = pv.Plotter(off_screen=True, window_size=(16, 16))
p.add_mesh(pv.Sphere(), color="red")
img = p.screenshot(return_img=True)
assert img.shape == (16, 16, 3) and img.std() > 0, "blank picture"
print(p.ren_win.GetClassName())
"""


class OffscreenUnavailable(RuntimeError):
    """No off-screen OpenGL (or no pyvista): the one-line message says what to install."""


@lru_cache(maxsize=1)
def check_offscreen() -> str:
    """Render a tiny picture in a child process; the VTK window class that worked.

    A child, since VTK crashes the process when no OpenGL library loads.  The
    class found is then used by this process too (``VTK_DEFAULT_OPENGL_WINDOW``).
    Raises ``OffscreenUnavailable`` with one line.
    """
    if importlib.util.find_spec("pyvista") is None:
        raise OffscreenUnavailable("rendering needs pyvista and vtk: pip install 'sloshopt[fields]'")
    try:
        proc = subprocess.run([sys.executable, "-c", _PROBE], capture_output=True, text=True, timeout=120)
    except subprocess.TimeoutExpired:
        raise OffscreenUnavailable(
            f"off-screen rendering is not available (a test picture took > 120 s); {INSTALL}"
        ) from None
    if proc.returncode != 0:
        raise OffscreenUnavailable(f"off-screen rendering is not available{_vtk_reason(proc.stderr)}; {INSTALL}")
    window = proc.stdout.strip().splitlines()[-1]
    os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", window)
    return window


def _vtk_reason(stderr: str) -> str:
    """The first sentence of the probe's first EGL/OSMesa warning or Python error, as ' (VTK: ...)' (or '')."""
    for line in stderr.splitlines():
        if "EGL" in line or "OSMesa" in line or "Error" in line:
            text = re.sub(r"\x1b\[[0-9;]*m", "", line.split("| ", 1)[-1]).strip()
            first = re.split(r"(?<=[.!])\s", text, maxsplit=1)[0]
            return f" (VTK: {first[:80]})"
    return ""


def check_render_setting(renders: bool) -> None:
    """Raise ConfigError naming the ``render`` field when a study that ``renders`` cannot draw here."""
    if not renders:
        return
    try:
        check_offscreen()
    except OffscreenUnavailable as exc:
        raise ConfigError(f"config field 'render': {exc}; or set render: false") from None
