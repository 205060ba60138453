"""OpenFOAM (interFoam) cases of the bottle's top region driven by body acceleration.

One job per module: ``environment`` (find OpenFOAM), ``bottle_files`` (read a bottle's
file), ``surface`` (a bottle as a closed surface), ``loft`` (a surface from sections),
``geometry`` (the bottle), ``mesh`` (presets and castellated layout), ``acceleration``
(the tabulatedAccelerationSource table), ``case`` (a case from the template), ``run``
(run it, verdict), ``levels`` (h_max(t) from the volume fraction), ``field_strings``
(settings' numbers that Snakemake's ``--config`` passes as strings).
"""

from .acceleration import AccelerationTable, at_rest, from_curve, lateral, write_table
from .case import TEMPLATE_DIR, CaseSpec, RunControl, read_case_spec, write_case
from .environment import INSTALL_HINT, FoamInstallation, FoamNotFound, find_openfoam, foam_env, have_interfoam
from .geometry import DEFAULT_BOTTLE, BottleGeometry, GeometryError, cylinder
from .levels import (
    AGREEMENT_TOL,
    SAMPLE_INTERVAL,
    LevelSeries,
    MonitorMissing,
    column_levels,
    field_series,
    monitor_series,
    objectives,
    resample,
)
from .mesh import PRESETS, Layout, MeshPreset, castellate, preset

__all__ = [
    "AGREEMENT_TOL",
    "AccelerationTable",
    "BottleGeometry",
    "CaseSpec",
    "DEFAULT_BOTTLE",
    "FoamInstallation",
    "FoamNotFound",
    "GeometryError",
    "INSTALL_HINT",
    "Layout",
    "LevelSeries",
    "MeshPreset",
    "MonitorMissing",
    "PRESETS",
    "RunControl",
    "SAMPLE_INTERVAL",
    "TEMPLATE_DIR",
    "at_rest",
    "castellate",
    "column_levels",
    "cylinder",
    "field_series",
    "find_openfoam",
    "foam_env",
    "from_curve",
    "have_interfoam",
    "lateral",
    "monitor_series",
    "objectives",
    "preset",
    "read_case_spec",
    "resample",
    "write_case",
    "write_table",
]
