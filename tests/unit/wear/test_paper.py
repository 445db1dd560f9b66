"""The paper's contact-cell search (eq. (1)) and parabolic depth (eq. (6))."""

import math

import numpy as np
import pytest

from components.wear.grid import TreadGrid
from components.wear.paper import (PAPER_VOLUME_FRACTION, contact_cells, contact_cells_brute_force,
                                   parabolic_depth, stamp, stamp_positions)


def _as_set(cells):
    i, j, rho = cells
    return {(int(a), int(b)): float(r) for a, b, r in zip(i, j, rho)}


@pytest.mark.parametrize("x0, y0, a, b", [
    (0.1234, 0.0307, 6.2e-3, 4.1e-3),     # mid tread
    (0.0011, 0.0305, 5.5e-3, 3.3e-3),     # ellipse across x = 0 (wrap)
    (1.5703, 0.0011, 4.0e-3, 6.0e-3),     # near x = circumference and the tread edge y = 0
    (0.777, 0.0597, 3.0e-3, 2.5e-3),      # at the far tread edge
    (0.5, 0.03, 0.4e-3, 0.3e-3),          # smaller than a cell
])
def test_eq1_search_equals_brute_force(x0, y0, a, b):
    grid = TreadGrid()
    fast = _as_set(contact_cells(grid, x0, y0, a, b))
    brute = _as_set(contact_cells_brute_force(grid, x0, y0, a, b))
    assert fast.keys() == brute.keys()
    for key, rho in fast.items():
        assert rho == brute[key]


def test_eq1_includes_cell_centres_on_the_boundary():
    # binary-exact lateral spacing: the centre of cell (100, 40), y = 40.5 / 1024, lies exactly on
    # the ellipse ((y - y0) / b = 1), the centre of cell (100, 41) outside
    grid = TreadGrid(tread_width=1 / 16, cell=1 / 1024)
    cells = _as_set(contact_cells(grid, 100.5 * grid.dx, 36.5 / 1024, 3e-3, 4 / 1024))
    assert cells[(100, 40)] == 1.0 and (100, 41) not in cells
    assert cells[(100, 32)] == 1.0 and (100, 31) not in cells


def test_eq1_is_tested_at_cell_centres():
    """A stamp centred on a cell edge is symmetric about it: the two columns beside it get equal
    depth (the paper's lower-left node would have put the edge column deepest)."""
    grid = TreadGrid()
    depth = grid.zeros()
    stamp(depth, grid, 0.2, 0.030, 5e-3, 3.2e-3, 1e-9)
    mean = depth.mean(axis=0)
    assert mean[29] == pytest.approx(mean[30], rel=1e-12) and mean[28] == pytest.approx(mean[31], rel=1e-12)
    assert mean[29] > mean[28] > 0.0


def test_eq6_carries_80_percent_when_cells_are_small_against_the_patch():
    for cell, tolerance in ((0.2e-3, 0.02), (0.05e-3, 0.004)):
        grid = TreadGrid(R0=0.05, tread_width=0.02, cell=cell)
        depth = grid.zeros()
        carried = stamp(depth, grid, 0.1, 0.01, 3e-3, 2e-3, 1e-9)
        assert carried == pytest.approx(grid.volume(depth), rel=1e-12)
        assert carried / 1e-9 == pytest.approx(PAPER_VOLUME_FRACTION, abs=tolerance)


def test_eq6_shape_centre_and_edge():
    assert parabolic_depth(np.array([0.0]), 1e-9, 2e-3, 1e-3)[0] == pytest.approx(1.5e-9 / (math.pi * 2e-6))
    assert parabolic_depth(np.array([1.0]), 1e-9, 2e-3, 1e-3)[0] == 0.0


def test_volume_conserving_stamp_carries_exactly_v():
    grid = TreadGrid()
    depth = grid.zeros()
    carried = stamp(depth, grid, 0.3, 0.03, 5e-3, 3e-3, 2e-9, volume_conserving=True)
    assert carried == 2e-9
    assert grid.volume(depth) == pytest.approx(2e-9, rel=1e-12)


def test_stamp_positions_no_more_than_a_apart():
    assert stamp_positions(0.0, 0.004, 0.005).tolist() == [0.004]
    pos = stamp_positions(1.0, 1.0 - 0.0301, 0.005)
    assert pos.size == 7 and pos[-1] == pytest.approx(1.0 - 0.0301)
    assert np.all(np.abs(np.diff(np.concatenate([[1.0], pos]))) <= 0.005 + 1e-15)
