"""Write an interFoam case directory from the template, a geometry, a mesh preset
and an acceleration table.

The template (``cases/bottle_top``) holds what never changes (fields, phases,
schemes, the fvOption); this module writes what depends on the parameters:
``system/blockMeshDict``, ``system/topoSetDict`` (the castellated bottle),
``system/topoSetDict.groups`` (columns of each length, for the level monitor),
``system/setFieldsDict``, ``system/fvSolution`` (pRefPoint),
``system/controlDict`` (times, function objects), ``system/decomposeParDict``
and ``constant/acceleration-terms.dat``, plus ``sloshopt-case.json`` with the
layout that ``levels`` needs.
"""

from __future__ import annotations

import json
import re
import shutil
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from .acceleration import AccelerationTable, WheelAngleTable, write_motion_table, write_table
from .geometry import BottleGeometry
from .mesh import Layout, MeshPreset, castellate

__all__ = ["TEMPLATE_DIR", "RunControl", "CaseSpec", "write_case", "read_case_spec", "CASE_JSON"]

TEMPLATE_DIR = Path(__file__).resolve().parents[3] / "cases" / "bottle_top"
CASE_JSON = "sloshopt-case.json"
_TEMPLATE_ITEMS = ("0.orig", "constant/transportProperties", "constant/turbulenceProperties", "constant/g",
                   "constant/fvOptions", "system/fvSchemes", "Allrun", "Allclean", "case.foam")

HEADER = """/*--------------------------------*- C++ -*----------------------------------*\\
| Written by sloshopt.foam.case: edits are overwritten                        |
\\*---------------------------------------------------------------------------*/
FoamFile
{{
    version     2.0;
    format      ascii;
    class       {cls};
    location    "{loc}";
    object      {obj};
}}
// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

"""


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
                isinstance(self.write_interval, (int, float)) and 1e-4 <= self.write_interval <= self.end_time):
            raise ValueError(f"write_interval must be None or in [1e-4, end_time = {self.end_time:g}] s, "
                             f"got {self.write_interval!r}")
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
        raise ValueError(f"{Path(case_dir) / CASE_JSON}: written by an older sloshopt (levels at column centres "
                         "only, no wall probes); write and run the case again")
    data["n"] = tuple(data["n"])
    data["groups"] = tuple(tuple(g) for g in data["groups"])
    data["pref_point"] = tuple(data["pref_point"])
    data["table_span"] = tuple(data["table_span"])
    data["wall_columns"] = tuple(tuple(c) for c in data["wall_columns"])
    data["wall_pairs"] = tuple(tuple(p) for p in data["wall_pairs"])
    return CaseSpec(**data)


def _vec(v) -> str:
    return "(" + " ".join(f"{x:.10g}" for x in v) + ")"


def _write(path: Path, cls: str, obj: str, body: str):
    path.parent.mkdir(parents=True, exist_ok=True)
    loc = path.parent.name
    path.write_text(HEADER.format(cls=cls, loc=loc, obj=obj) + body + "\n// " + "*" * 73 + " //\n")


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
    return "\n".join(f"            {_vec((x0, y0, z0))} {_vec((x1, y1, z1))}"
                     for x0, y0, x1, y1 in layout.column_boxes(n_cells))


def topo_set_dict(layout: Layout) -> str:
    """cellSet ``bottle``: the kept cells, as boxes of whole columns (one boxToCell per column length)."""
    acts = []
    for i, (n_cells, n_columns) in enumerate(layout.groups):
        acts.append(f"""    {{
        // {n_columns} columns of {n_cells} cells
        name    bottle;
        type    cellSet;
        action  {'new' if i == 0 else 'add'};
        source  boxToCell;
        sourceInfo
        {{
            boxes
            (
{_boxes(layout, n_cells, 0.0, n_cells * layout.dx)}
            );
        }}
    }}""")
    return ("// The castellated bottle: the cells whose centres lie inside the wall, column by column.\n"
            "actions\n(\n" + "\n".join(acts) + "\n);\n")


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
    return ("// The columns of each length (cells above a face of the bottom patch); run after subsetMesh.\n"
            "actions\n(\n" + "\n".join(acts) + "\n);\n")


def set_fields_dict(layout: Layout) -> str:
    g = layout.geometry
    R = g.body_radius
    return f"""// Water below the rest level z = {g.rest_level:.6g} m (a cell face: the fill is exact).
defaultFieldValues
(
    volScalarFieldValue alpha.water 0
);

regions
(
    boxToCell
    {{
        box {_vec((-2 * R, -2 * R, -1))} {_vec((2 * R, 2 * R, g.rest_level))};
        fieldValues
        (
            volScalarFieldValue alpha.water 1
        );
    }}
);
"""


def fv_solution(layout: Layout) -> str:
    return f"""solvers
{{
    "alpha.water.*"
    {{
        nAlphaCorr      2;
        nAlphaSubCycles 1;
        // Interface compression 2 (the v1912 default is 1): a sharper crest at the wall,
        // which the coarse meshes otherwise smear (the README's mesh table).
        cAlpha          2;
        MULESCorr       yes;
        nLimiterIter    3;
        solver          smoothSolver;
        smoother        symGaussSeidel;
        tolerance       1e-8;
        relTol          0;
    }}

    "pcorr.*"
    {{
        solver          PCG;
        preconditioner  DIC;
        tolerance       1e-5;
        relTol          0;
    }}

    p_rgh
    {{
        // Multigrid: the same converged pressure as conjugate gradients, in less time.
        solver          GAMG;
        smoother        DIC;
        tolerance       1e-7;
        relTol          0.05;
    }}

    p_rghFinal
    {{
        $p_rgh;
        relTol          0;
    }}

    "U.*"
    {{
        solver          smoothSolver;
        smoother        symGaussSeidel;
        tolerance       1e-6;
        relTol          0;
    }}
}}

PIMPLE
{{
    momentumPredictor   no;
    nOuterCorrectors    1;
    nCorrectors         3;
    nNonOrthogonalCorrectors 0;
    // Closed bottle: p_rgh needs a reference.  A cell centre in the top layer
    // next to the axis (strictly inside a cell, in the air).
    pRefPoint           {_vec(layout.pref_point())};
    pRefValue           0;
}}

relaxationFactors
{{
    equations
    {{
        ".*"            1;
    }}
}}
"""


_EVERY_STEP = """        writeFields     false;
        log             false;
        executeControl  timeStep;
        writeControl    timeStep;
        writeInterval   1;
"""
"""Output controls of a monitor that logs one value per time step."""


def wall_columns(layout: Layout) -> tuple[tuple, tuple]:
    """The columns the wall probes sample, (flat index, cells) each, and the wall pairs as
    positions in that list (see ``CaseSpec``)."""
    pairs = layout.wall_pairs()
    columns, positions = np.unique(pairs, return_inverse=True)
    cells = layout.column_cells.ravel()[columns]
    return (tuple((int(c), int(n)) for c, n in zip(columns, cells)),
            tuple(tuple(int(v) for v in p) for p in positions.reshape(pairs.shape)))


def _probe_locations(layout: Layout) -> str:
    """Bottom cell centre of each wall-probe column, one ``(x y z)`` per line."""
    x, y, z = layout.centres()
    nx = layout.n[0]
    return "\n".join("            " + _vec((x[c % nx], y[c // nx], z[0])) for c, _ in wall_columns(layout)[0])


def control_dict(layout: Layout, mesh: MeshPreset, control: RunControl) -> str:
    lib = '("libfieldFunctionObjects.so")'
    probes = _probe_locations(layout)
    groups = []
    for i, (n_cells, _n) in enumerate(layout.groups):
        groups.append(f"""    group{i}
    {{
        // max over the columns of group{i} (all {n_cells} cells long) of their mean alpha
        type            volFieldValue;
        libs            {lib};
        regionType      cellZone;
        name            group{i};
        operation       max;
        fields          (columns:columnAverage(alpha.water));
{_EVERY_STEP}    }}
""")
    if control.write_interval is None:
        write = f"writeControl    adjustableRunTime;\nwriteInterval   {control.end_time:.10g};"
    else:
        write = f"writeControl    adjustableRunTime;\nwriteInterval   {control.write_interval:.10g};"
    return f"""application     interFoam;

startFrom       startTime;
startTime       0;
stopAt          endTime;
endTime         {control.end_time:.10g};
deltaT          1e-4;

{write}
purgeWrite      0;
writeFormat     binary;
writePrecision  8;
writeCompression off;
timeFormat      general;
timePrecision   8;
runTimeModifiable false;

adjustTimeStep  yes;
maxCo           {mesh.max_co:.6g};
maxAlphaCo      {mesh.max_alpha_co:.6g};
maxDeltaT       {mesh.time_step_cap(layout.geometry):.6g};

// Level monitors, every time step (v1912 only warns about an unknown type:
// sloshopt.foam.levels checks that each output file exists).
functions
{{
    columns
    {{
        // Mean alpha of each column of cells above a face of the bottom patch.
        type            columnAverage;
        libs            {lib};
        patches         (bottom);
        fields          (alpha.water);
        executeControl  timeStep;
        executeInterval 1;
        writeControl    timeStep;
        writeInterval   100000000;
    }}

{''.join(groups)}
    wallColumns
    {{
        // The column average at the bottom cell of each wall column and of its neighbour
        // inside (a column's average is the same in all its cells); the probes follow a
        // moving mesh.
        type            probes;
        libs            ("libsampling.so");
        fixedLocations  false;
        fields          (columns:columnAverage(alpha.water));
        probeLocations
        (
{probes}
        );
{_EVERY_STEP}    }}

    liquidVolume
    {{
        type            volFieldValue;
        libs            {lib};
        regionType      all;
        operation       volIntegrate;
        fields          (alpha.water);
{_EVERY_STEP}    }}

    topContact
    {{
        // Liquid at the mouth: max alpha on the top patch.
        type            surfaceFieldValue;
        libs            {lib};
        regionType      patch;
        name            top;
        operation       max;
        fields          (alpha.water);
{_EVERY_STEP}    }}
}}
"""


def decompose_dict(threads: int) -> str:
    return f"""// Only `method simple` works in Debian's v1912 (scotch and metis are stubs).
numberOfSubdomains {threads};

method          simple;

coeffs
{{
    n           (1 {threads} 1);
}}
"""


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


def write_case(case_dir: str | Path, geometry: BottleGeometry, mesh: MeshPreset,
               table: AccelerationTable | WheelAngleTable, control: RunControl = RunControl(),
               template: str | Path = TEMPLATE_DIR, sigma: float | None = None) -> CaseSpec:
    """Create ``case_dir`` (must not exist or be empty) ready for ``run.run_case``.

    Parameters
    ----------
    case_dir : new or empty directory.
    geometry, mesh : the bottle and the mesh preset (``castellate`` must accept them).
    table : the drive.  An ``AccelerationTable`` (the evaluator's input: body
        acceleration, fixed mesh) or a ``WheelAngleTable`` (cross-check: moving
        mesh, no acceleration source).  Must cover [0, end_time].
    control : end time, field output, MPI ranks.
    sigma : surface tension (N/m) to use instead of the template's water-air 0.0728
        (the physics checks switch it off to isolate the body force).

    Returns
    -------
    CaseSpec, also written to ``sloshopt-case.json``.
    """
    case_dir, template = Path(case_dir), Path(template)
    if case_dir.exists() and any(case_dir.iterdir()):
        raise FileExistsError(f"case directory {case_dir} exists and is not empty")
    t0, t1 = (float(table.t[0]), float(table.t[-1]))
    if t0 > 0.0 or t1 < control.end_time + 1e-3:
        raise ValueError(f"acceleration table covers [{t0:g}, {t1:g}] s but the run needs [0, "
                         f"{control.end_time:g}] s with a margin")
    layout = castellate(geometry, mesh)
    case_dir.mkdir(parents=True, exist_ok=True)
    for item in _TEMPLATE_ITEMS:
        src, dst = template / item, case_dir / item
        dst.parent.mkdir(parents=True, exist_ok=True)
        if src.is_dir():
            shutil.copytree(src, dst)
        else:
            shutil.copy2(src, dst)
    _write(case_dir / "system/blockMeshDict", "dictionary", "blockMeshDict", block_mesh_dict(layout))
    _write(case_dir / "system/topoSetDict", "dictionary", "topoSetDict", topo_set_dict(layout))
    _write(case_dir / "system/topoSetDict.groups", "dictionary", "topoSetDict", topo_set_groups(layout))
    _write(case_dir / "system/setFieldsDict", "dictionary", "setFieldsDict", set_fields_dict(layout))
    _write(case_dir / "system/fvSolution", "dictionary", "fvSolution", fv_solution(layout))
    _write(case_dir / "system/controlDict", "dictionary", "controlDict", control_dict(layout, mesh, control))
    _write(case_dir / "system/decomposeParDict", "dictionary", "decomposeParDict", decompose_dict(control.threads))
    if sigma is not None:
        if not (isinstance(sigma, (int, float)) and 0.0 <= sigma <= 1.0):
            raise ValueError(f"sigma must be in [0, 1] N/m, got {sigma!r}")
        tp = case_dir / "constant/transportProperties"
        text, n = re.subn(r"^sigma\s+[^;]+;", f"sigma           {sigma:.6g};", tp.read_text(), flags=re.MULTILINE)
        if n != 1:
            raise ValueError(f"{tp}: no single 'sigma' entry to replace")
        tp.write_text(text)
    if isinstance(table, WheelAngleTable):
        (case_dir / "constant/fvOptions").unlink()
        _write(case_dir / "0.orig/U", "volVectorField", "U", MOVING_U)
        _write(case_dir / "constant/dynamicMeshDict", "dictionary", "dynamicMeshDict", dynamic_mesh_dict(table))
        write_motion_table(table, case_dir / "constant/wheel-motion.dat")
    else:
        write_table(table, case_dir / "constant/acceleration-terms.dat")
    spec = CaseSpec(geometry.as_dict(), asdict(mesh), asdict(control), layout.cells, layout.dx, layout.n,
                    layout.groups, layout.liquid_volume(), layout.pref_point(), (t0, t1), *wall_columns(layout))
    (case_dir / CASE_JSON).write_text(spec.to_json() + "\n")
    return spec
