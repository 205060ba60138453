"""Write an interFoam case directory from the template, a geometry, a mesh preset
and an acceleration table.

The template (``cases/bottle_top``) holds the OpenFOAM settings: fields, phases,
``system/controlDict``, ``fvSolution``, ``fvSchemes``, ``decomposeParDict``,
``setFieldsDict`` and the fvOption, copied as they are.  This module writes what
depends on the parameters: ``system/caseParameters`` (the ``$case...`` values
those dictionaries include: times, Courant limits, pRefPoint, fill box, ranks,
wall probes), ``system/levelGroups`` (one column-group monitor per length of
column), ``system/blockMeshDict``, ``system/topoSetDict`` (the castellated
bottle), ``system/topoSetDict.groups`` (columns of each length, for the level
monitor) and ``constant/acceleration-terms.dat``, plus ``sloshopt-case.json``
with the layout that ``levels`` needs.
"""

from __future__ import annotations

import json
import re
import shutil
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from ..physics.liquid import WATER, Liquid
from .acceleration import AccelerationTable, WheelAngleTable, write_motion_table, write_table
from .geometry import BottleGeometry
from .mesh import Layout, MeshPreset, castellate

__all__ = ["TEMPLATE_DIR", "RunControl", "CaseSpec", "write_case", "read_case_spec", "read_end_time", "CASE_JSON"]

TEMPLATE_DIR = Path(__file__).resolve().parents[3] / "cases" / "bottle_top"
CASE_JSON = "sloshopt-case.json"
_TEMPLATE_ITEMS = (
    "0.orig",
    "constant/transportProperties",
    "constant/turbulenceProperties",
    "constant/g",
    "constant/fvOptions",
    "system/controlDict",
    "system/fvSolution",
    "system/fvSchemes",
    "system/decomposeParDict",
    "system/setFieldsDict",
    "Allrun",
    "Allclean",
    "case.foam",
)
"""What a case copies from the template unchanged; ``write_case`` writes the rest."""
PARAMETERS = "system/caseParameters"
"""The per-run values the template's dictionaries read as ``$case...`` macros."""

_BANNER = """/*--------------------------------*- C++ -*----------------------------------*\\
| Written by sloshopt.foam.case: edits are overwritten                        |
\\*---------------------------------------------------------------------------*/
"""
HEADER = (
    _BANNER
    + """FoamFile
{{
    version     2.0;
    format      ascii;
    class       {cls};
    location    "{loc}";
    object      {obj};
}}
// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

"""
)
INCLUDED = _BANNER + "// {what}\n\n"
"""Head of a file the template's dictionaries ``#include`` (no FoamFile header of its own)."""


@dataclass(frozen=True)
class RunControl:
    """Times of one run: ``end_time`` (s); ``write_interval`` (s) for field output,
    None for the end time only."""

    end_time: float = 1.5
    write_interval: float | None = None
    threads: int = 1

    def __post_init__(self):
        if not (isinstance(self.end_time, (int, float)) and 0.0 < self.end_time <= 100.0):
            raise ValueError(f"end_time must be in (0, 100] s, got {self.end_time!r}")
        if self.write_interval is not None and not (
            isinstance(self.write_interval, (int, float)) and 1e-4 <= self.write_interval <= self.end_time
        ):
            raise ValueError(
                f"write_interval must be None or in [1e-4, end_time = {self.end_time:g}] s, got {self.write_interval!r}"
            )
        if not isinstance(self.threads, int) or not 1 <= self.threads <= 1024:
            raise ValueError(f"threads must be an integer in [1, 1024], got {self.threads!r}")


@dataclass(frozen=True)
class CaseSpec:
    """What was written: enough for ``levels`` to turn monitor output into h_max."""

    geometry: dict
    mesh: dict
    control: dict
    cells: int
    dx: float
    n: tuple
    groups: tuple
    """(cells, columns) for each length of column, in the order of the ``group<i>`` monitors."""
    liquid_volume: float
    pref_point: tuple
    table_span: tuple
    wall_columns: tuple
    """(flat index j nx + i, cells) of each column the ``wallColumns`` probes sample, in their order."""
    wall_pairs: tuple
    """(wall, opposite) positions in ``wall_columns`` for each wall face (``Layout.wall_pairs``)."""
    column_average_field: str = "columns:columnAverage(alpha.water)"

    def to_json(self) -> str:
        return json.dumps(asdict(self), indent=2)


def read_case_spec(case_dir: str | Path) -> CaseSpec:
    data = json.loads((Path(case_dir) / CASE_JSON).read_text())
    if "wall_columns" not in data or "groups" not in data:
        raise ValueError(
            f"{Path(case_dir) / CASE_JSON}: written by an older sloshopt (levels at column centres "
            "only, no wall probes); write and run the case again"
        )
    data["n"] = tuple(data["n"])
    data["groups"] = tuple(tuple(g) for g in data["groups"])
    data["pref_point"] = tuple(data["pref_point"])
    data["table_span"] = tuple(data["table_span"])
    data["wall_columns"] = tuple(tuple(c) for c in data["wall_columns"])
    data["wall_pairs"] = tuple(tuple(p) for p in data["wall_pairs"])
    return CaseSpec(**data)


def read_end_time(case_dir: str | Path) -> float:
    """The run's end time (s), as ``system/caseParameters`` gives it to controlDict."""
    path = Path(case_dir) / PARAMETERS
    m = re.search(r"^caseEndTime\s+([0-9.eE+-]+);", path.read_text(), re.MULTILINE)
    if m is None:
        raise ValueError(f"{path}: no caseEndTime entry")
    return float(m.group(1))


def _vec(v) -> str:
    return "(" + " ".join(f"{x:.10g}" for x in v) + ")"


def _write(path: Path, cls: str, obj: str, body: str):
    path.parent.mkdir(parents=True, exist_ok=True)
    loc = path.parent.name
    path.write_text(HEADER.format(cls=cls, loc=loc, obj=obj) + body + "\n// " + "*" * 73 + " //\n")


def _write_included(path: Path, what: str, body: str):
    path.write_text(INCLUDED.format(what=what) + body)


def block_mesh_dict(layout: Layout) -> str:
    g, (nx, ny, nz) = layout.geometry, layout.n
    R, H = g.body_radius, layout.top
    return f"""// Box around the bottle: cubes of {layout.dx:.6g} m; topoSet then keeps the bottle.
// The box sides are named walls so that subsetMesh adds the exposed faces to it.
scale   1;

vertices
(
    {_vec((-R, -R, 0))} {_vec((R, -R, 0))} {_vec((R, R, 0))} {_vec((-R, R, 0))}
    {_vec((-R, -R, H))} {_vec((R, -R, H))} {_vec((R, R, H))} {_vec((-R, R, H))}
);

blocks
(
    hex (0 1 2 3 4 5 6 7) ({nx} {ny} {nz}) simpleGrading (1 1 1)
);

edges
(
);

boundary
(
    bottom
    {{
        type wall;
        faces ((0 3 2 1));
    }}
    top
    {{
        type wall;
        faces ((4 5 6 7));
    }}
    walls
    {{
        type wall;
        faces ((0 1 5 4) (1 2 6 5) (2 3 7 6) (3 0 4 7));
    }}
);

mergePatchPairs
(
);
"""


def _boxes(layout: Layout, n_cells: int, z0: float, z1: float) -> str:
    """``boxes`` entries of boxToCell: the columns ``n_cells`` long, from z0 to z1 (m)."""
    return "\n".join(
        f"            {_vec((x0, y0, z0))} {_vec((x1, y1, z1))}" for x0, y0, x1, y1 in layout.column_boxes(n_cells)
    )


def topo_set_dict(layout: Layout) -> str:
    """cellSet ``bottle``: the kept cells, as boxes of whole columns (one boxToCell per column length)."""
    acts = []
    for i, (n_cells, n_columns) in enumerate(layout.groups):
        acts.append(f"""    {{
        // {n_columns} columns of {n_cells} cells
        name    bottle;
        type    cellSet;
        action  {"new" if i == 0 else "add"};
        source  boxToCell;
        sourceInfo
        {{
            boxes
            (
{_boxes(layout, n_cells, 0.0, n_cells * layout.dx)}
            );
        }}
    }}""")
    return (
        "// The castellated bottle: the cells whose centres lie inside the wall, column by column.\n"
        "actions\n(\n" + "\n".join(acts) + "\n);\n"
    )


def topo_set_groups(layout: Layout) -> str:
    """cellZones group0..: the columns of each length, for the column-level monitor."""
    acts = []
    H = layout.top
    for i, (n_cells, _n) in enumerate(layout.groups):
        acts.append(f"""    {{
        name    group{i}Set;
        type    cellSet;
        action  new;
        source  boxToCell;
        sourceInfo
        {{
            boxes
            (
{_boxes(layout, n_cells, -1.0, H + 1.0)}
            );
        }}
    }}
    {{
        name    group{i};
        type    cellZoneSet;
        action  new;
        source  setToCellZone;
        sourceInfo {{ set group{i}Set; }}
    }}""")
    return (
        "// The columns of each length (cells above a face of the bottom patch); run after subsetMesh.\n"
        "actions\n(\n" + "\n".join(acts) + "\n);\n"
    )


def wall_columns(layout: Layout) -> tuple[tuple, tuple]:
    """The columns the wall probes sample, (flat index, cells) each, and the wall pairs as
    positions in that list (see ``CaseSpec``)."""
    pairs = layout.wall_pairs()
    columns, positions = np.unique(pairs, return_inverse=True)
    cells = layout.column_cells.ravel()[columns]
    return (
        tuple((int(c), int(n)) for c, n in zip(columns, cells)),
        tuple(tuple(int(v) for v in p) for p in positions.reshape(pairs.shape)),
    )


def case_parameters(layout: Layout, mesh: MeshPreset, control: RunControl, liquid: Liquid = WATER) -> str:
    """``system/caseParameters``: the ``$case...`` values of controlDict, fvSolution,
    setFieldsDict and decomposeParDict (lengths in m, times in s; the time-step cap of ``liquid``)."""
    g = layout.geometry
    R = g.body_radius
    write = control.end_time if control.write_interval is None else control.write_interval
    x, y, z = layout.centres()
    nx = layout.n[0]
    probes = "\n".join("    " + _vec((x[c % nx], y[c // nx], z[0])) for c, _ in wall_columns(layout)[0])
    return f"""caseEndTime         {control.end_time:.10g};
caseWriteInterval   {write:.10g};
// Mesh preset {mesh.name}: Courant limits; time-step cap (lowered to the capillary limit)
caseMaxCo           {mesh.max_co:.6g};
caseMaxAlphaCo      {mesh.max_alpha_co:.6g};
caseMaxDeltaT       {mesh.time_step_cap(g, liquid):.6g};
// p_rgh reference: a cell centre in the top layer next to the axis (in the air)
casePRefPoint       {_vec(layout.pref_point())};
// Box of the liquid: below the rest level z = {g.rest_level:.6g} m (a cell face)
caseFillMin         {_vec((-2 * R, -2 * R, -1))};
caseFillMax         {_vec((2 * R, 2 * R, g.rest_level))};
// MPI ranks (decomposeParDict)
caseSubdomains      {control.threads};
// Wall probes: the bottom cell centre of each wall column and of its neighbour inside
caseWallProbes
(
{probes}
);
"""


def level_groups(layout: Layout) -> str:
    """``system/levelGroups``: one ``group<i>`` monitor (controlDict's ``groupMonitor``) per
    cellZone of ``topoSetDict.groups``."""
    return "".join(
        f"group{i} {{ $groupMonitor; name group{i}; }}  // {n_columns} columns of {n_cells} cells\n"
        for i, (n_cells, n_columns) in enumerate(layout.groups)
    )


MOVING_U = """dimensions      [0 1 -1 0 0 0 0];

internalField   uniform (0 0 0);

boundaryField
{
    walls   { type movingWallVelocity; value uniform (0 0 0); }
    top     { type movingWallVelocity; value uniform (0 0 0); }
    bottom  { type slip; }
}
"""


def dynamic_mesh_dict(table: WheelAngleTable) -> str:
    return f"""// Cross-check only: the mesh turns rigidly with the wheel about its axis.
dynamicFvMesh   dynamicMotionSolverFvMesh;
motionSolverLibs ("libfvMotionSolvers.so");
motionSolver    solidBody;
solidBodyMotionFunction tabulated6DoFMotion;
CofG            {_vec((-table.R_w, 0, 0))};
timeDataFileName "constant/wheel-motion.dat";
"""


def write_case(
    case_dir: str | Path,
    geometry: BottleGeometry,
    mesh: MeshPreset,
    table: AccelerationTable | WheelAngleTable,
    control: RunControl = RunControl(),
    template: str | Path = TEMPLATE_DIR,
    liquid: Liquid = WATER,
) -> CaseSpec:
    """Create ``case_dir`` (must not exist or be empty) ready for ``run.run_case``.

    Parameters
    ----------
    case_dir : new or empty directory.
    geometry, mesh : the bottle and the mesh preset (``castellate`` must accept them).
    table : the drive.  An ``AccelerationTable`` (the evaluator's input: body
        acceleration, fixed mesh) or a ``WheelAngleTable`` (cross-check: moving
        mesh, no acceleration source).  Must cover [0, end_time].
    control : end time, field output, MPI ranks.
    template : the template case whose settings the run copies.
    liquid : the liquid (``physics.liquid``; the template's is water at 20 C): its density, viscosity and
        surface tension go into ``constant/transportProperties`` and its capillary time-step cap into
        ``caseParameters`` (the physics checks switch surface tension off to isolate the body force).

    Returns
    -------
    CaseSpec, also written to ``sloshopt-case.json``.

    The case is written beside ``case_dir`` (``<name>.writing``) and moved into place when whole, so a
    process killed while writing leaves no partial ``case_dir`` (the next attempt clears the leftover).
    """
    case_dir, template = Path(case_dir), Path(template)
    if case_dir.exists() and any(case_dir.iterdir()):
        raise FileExistsError(f"case directory {case_dir} exists and is not empty")
    span = _table_span(table, control.end_time)
    layout = castellate(geometry, mesh)
    writing = case_dir.with_name(case_dir.name + ".writing")
    shutil.rmtree(writing, ignore_errors=True)  # what a killed attempt left
    _copy_template(template, writing)
    _write_mesh_and_monitors(writing, layout, mesh, control, liquid)
    _set_liquid(writing, liquid)
    _write_drive(writing, table)
    spec = CaseSpec(
        geometry.as_dict(),
        asdict(mesh),
        asdict(control),
        layout.cells,
        layout.dx,
        layout.n,
        layout.groups,
        layout.liquid_volume(),
        layout.pref_point(),
        span,
        *wall_columns(layout),
    )
    (writing / CASE_JSON).write_text(spec.to_json() + "\n")
    if case_dir.exists():
        case_dir.rmdir()  # empty (checked above)
    writing.rename(case_dir)
    return spec


def _table_span(table: AccelerationTable | WheelAngleTable, end_time: float) -> tuple[float, float]:
    """(first, last) time of ``table`` (s); raises ValueError unless it covers [0, end_time] with 1 ms to spare."""
    t0, t1 = (float(table.t[0]), float(table.t[-1]))
    if t0 > 0.0 or t1 < end_time + 1e-3:
        raise ValueError(
            f"acceleration table covers [{t0:g}, {t1:g}] s but the run needs [0, {end_time:g}] s with a margin"
        )
    return t0, t1


def _copy_template(template: Path, case_dir: Path) -> None:
    """Make ``case_dir`` with the template's unchanged items (``_TEMPLATE_ITEMS``)."""
    case_dir.mkdir(parents=True)
    for item in _TEMPLATE_ITEMS:
        src, dst = template / item, case_dir / item
        dst.parent.mkdir(parents=True, exist_ok=True)
        if src.is_dir():
            shutil.copytree(src, dst)
        else:
            shutil.copy2(src, dst)


def _write_mesh_and_monitors(
    case_dir: Path, layout: Layout, mesh: MeshPreset, control: RunControl, liquid: Liquid
) -> None:
    """The run's own dictionaries: blockMesh, the two topoSets, ``caseParameters`` and ``levelGroups``."""
    _write(case_dir / "system/blockMeshDict", "dictionary", "blockMeshDict", block_mesh_dict(layout))
    _write(case_dir / "system/topoSetDict", "dictionary", "topoSetDict", topo_set_dict(layout))
    _write(case_dir / "system/topoSetDict.groups", "dictionary", "topoSetDict", topo_set_groups(layout))
    _write_included(
        case_dir / PARAMETERS,
        "The values of this run that system/ reads as $case... macros.",
        case_parameters(layout, mesh, control, liquid),
    )
    _write_included(
        case_dir / "system/levelGroups", "The group<k> level monitors of controlDict's functions.", level_groups(layout)
    )


def _set_liquid(case_dir: Path, liquid: Liquid) -> None:
    """Write ``liquid`` into ``constant/transportProperties``: the liquid phase's nu (m^2/s) and rho
    (kg/m^3), the surface tension sigma (N/m) and the comment naming it (the phase keeps the name
    ``water`` of the template's fields).  Water's values leave the template's text as it is."""
    tp = case_dir / "constant/transportProperties"
    text = tp.read_text()
    label = "Water" if liquid.name == "water" else f"{liquid.name} (mu {liquid.viscosity:.6g} Pa s)"
    for pattern, value in (
        (r"^// \S.* and air at 20 C, 1 atm\.", f"// {label} and air at 20 C, 1 atm."),
        (r"^(water\s*\{[^}]*?\bnu\s+)[^;]+;", rf"\g<1>{liquid.nu:.6g};"),
        (r"^(water\s*\{[^}]*?\brho\s+)[^;]+;", rf"\g<1>{liquid.density:.6g};"),
        (r"^sigma(\s+)[^;]+;", rf"sigma\g<1>{liquid.surface_tension:.6g};"),
    ):
        text, n = re.subn(pattern, value, text, flags=re.MULTILINE)
        if n != 1:
            raise ValueError(f"{tp}: no single entry matching {pattern!r} to replace")
    tp.write_text(text)


def _write_drive(case_dir: Path, table: AccelerationTable | WheelAngleTable) -> None:
    """The drive: the acceleration table of the fvOption, or (``WheelAngleTable``) the moving mesh
    that replaces it (no fvOption, moving-wall velocity, the solid-body motion and its table)."""
    if isinstance(table, WheelAngleTable):
        (case_dir / "constant/fvOptions").unlink()
        _write(case_dir / "0.orig/U", "volVectorField", "U", MOVING_U)
        _write(case_dir / "constant/dynamicMeshDict", "dictionary", "dynamicMeshDict", dynamic_mesh_dict(table))
        write_motion_table(table, case_dir / "constant/wheel-motion.dat")
    else:
        write_table(table, case_dir / "constant/acceleration-terms.dat")
