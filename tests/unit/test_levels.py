"""The level at the wall (``levels.wall_extrapolation``, ``Layout.wall_pairs``), without a CFD run.

* Linear extrapolation from the wall column's centre and its neighbour's, one cell apart, to
  the face half a cell beyond: exact for a plane of any slope; never above the wall column's top.
* The wall faces of the castellated footprint are its perimeter: the footprint is orthogonally
  convex (a disc of cells), so it has 2 (width + height) exposed side faces, in cells; each pair
  is a kept column with no neighbour outward and a kept neighbour inward, and the set has the
  symmetry of the square grid about the bottle's axis (x -> -x, y -> -y, x <-> y).
"""

from __future__ import annotations

import numpy as np
import pytest
from sloshopt.foam import DEFAULT_BOTTLE, PRESETS, castellate, cylinder
from sloshopt.foam.case import wall_columns
from sloshopt.foam.levels import wall_extrapolation


@pytest.mark.parametrize("slope", [-0.3, 0.0, 0.1, 2.0])
def test_wall_extrapolation_is_exact_for_a_plane(slope):
    dx, x_wall, z0 = 2.5e-3, 0.02375, 0.04
    plane = lambda x: z0 + slope * x  # noqa: E731
    face = wall_extrapolation(plane(x_wall), plane(x_wall - dx), top_wall=1.0)
    assert face == pytest.approx(plane(x_wall + dx / 2), abs=1e-15)


def test_wall_extrapolation_stops_at_the_wall_columns_top():
    # A full wall column (level = its top, 50 mm) beside a lower one: the steep rise would put the
    # face above the column's top, where the wall ends.
    assert wall_extrapolation(0.050, 0.046, top_wall=0.050) == 0.050
    np.testing.assert_allclose(
        wall_extrapolation(np.array([0.03, 0.05]), np.array([0.02, 0.04]), 0.05), [0.035, 0.05], rtol=0, atol=1e-15
    )


def _mirror(pairs: np.ndarray, nx: int, transform) -> set:
    j, i = np.divmod(pairs, nx)
    jj, ii = transform(j, i, nx - 1)
    return set(map(tuple, (jj * nx + ii).reshape(-1, 2)))


@pytest.mark.parametrize("geometry", [DEFAULT_BOTTLE, cylinder()], ids=["bottle", "cylinder"])
@pytest.mark.parametrize("mesh", ["smoke", "study", "fine"])
def test_wall_faces_are_the_footprint_perimeter(geometry, mesh):
    layout = castellate(geometry, PRESETS[mesh])
    nx, ny = layout.n[0], layout.n[1]
    kept = layout.column_cells.ravel() > 0
    pairs = layout.wall_pairs()
    rows, cols = np.nonzero(layout.column_cells > 0)
    width, height = np.ptp(cols) + 1, np.ptp(rows) + 1
    assert len(pairs) == 2 * (width + height)
    assert len(set(map(tuple, pairs))) == len(pairs)
    wall_j, wall_i = np.divmod(pairs[:, 0], nx)
    opp_j, opp_i = np.divmod(pairs[:, 1], nx)
    assert np.all(kept[pairs[:, 0]]) and np.all(kept[pairs[:, 1]])
    assert np.all(np.abs(wall_j - opp_j) + np.abs(wall_i - opp_i) == 1)  # neighbours along x or y
    out_j, out_i = 2 * wall_j - opp_j, 2 * wall_i - opp_i
    inside = (out_j >= 0) & (out_j < ny) & (out_i >= 0) & (out_i < nx)
    assert not np.any(kept[(out_j * nx + out_i)[inside]])  # nothing kept beyond the face
    as_set = set(map(tuple, pairs))
    for transform in (lambda j, i, m: (j, m - i), lambda j, i, m: (m - j, i), lambda j, i, m: (i, j)):
        assert _mirror(pairs, nx, transform) == as_set


def test_case_probes_each_wall_column_once_with_its_length():
    layout = castellate(DEFAULT_BOTTLE, PRESETS["study"])
    columns, pairs = wall_columns(layout)
    flat = [c for c, _ in columns]
    assert flat == sorted(set(flat))
    np.testing.assert_array_equal(np.array(flat)[np.array(pairs)], layout.wall_pairs())
    assert all(n == layout.column_cells.ravel()[c] for c, n in columns)


def test_monitor_times_written_at_two_precisions_are_the_same_steps():
    """A run ending at t_c = 1.6055556 s (an index time 1.2346 x t_f): the solver raised its timePrecision
    to 9 for the last, shortened step, so volFieldValue wrote 1.60555556 and the probes 1.6055556."""
    from sloshopt.foam.levels import same_times

    group = np.array([1.6019539, 1.6037547, 1.60555556])
    probes = np.array([1.6019539, 1.6037547, 1.6055556])
    assert same_times(probes, group)
    assert not same_times(probes[[0, 2, 1]], group)  # another step is another time
    assert not same_times(group + 1e-5, group)  # 10 us apart: a step, not a rounding
    assert same_times(np.array([0.0, 1e-9]), np.array([0.0, 0.0]))  # near zero: absolute
