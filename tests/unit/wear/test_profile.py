"""Worn-profile update: circumferential mean, out-of-roundness, smoothing, the 0.1 mm guard."""

import numpy as np
import pytest

from components.variables import TREAD_POINTS
from components.wear.grid import TreadGrid
from components.wear.profile import UPDATE_LIMIT, profile_update, smooth, smoothing_half_width


def test_update_subtracts_the_circumferential_mean():
    grid = TreadGrid()
    rng = np.random.default_rng(2)
    wear = rng.uniform(0.0, 2e-6, grid.shape)
    wheel_dr = np.linspace(0.0, 1e-5, TREAD_POINTS)
    update = profile_update(grid, wear, wheel_dr)
    cols = grid.profile_columns()
    assert cols.tolist() == list(range(60)) + [59]
    assert update.wheel_dr_new == pytest.approx(wheel_dr + wear.mean(axis=0)[cols], rel=1e-14)
    assert update.out_of_roundness == pytest.approx(np.max(wear.max(axis=0) - wear.mean(axis=0)))
    assert not update.exceeds_limit


def test_profile_points_on_a_finer_grid_read_the_cell_above_the_node():
    grid = TreadGrid(cell=0.5e-3)
    assert grid.profile_columns()[:3].tolist() == [0, 2, 4] and grid.profile_columns()[-1] == grid.n_y - 1


def test_uniform_wear_is_round():
    grid = TreadGrid()
    wear = np.full(grid.shape, 3e-6)
    update = profile_update(grid, wear, np.zeros(TREAD_POINTS))
    assert update.out_of_roundness == pytest.approx(0.0, abs=1e-12 * 3e-6)
    assert update.wheel_dr_new == pytest.approx(np.full(TREAD_POINTS, 3e-6), rel=1e-14)


def test_smoothing_keeps_volume_and_flattens():
    grid = TreadGrid()
    profile = np.zeros(grid.n_y)
    profile[[0, 1, 30, 59]] = [1.0, 2.0, 5.0, 3.0]
    h = smoothing_half_width(grid, 5e-3)
    assert h == 2
    out = smooth(profile, h)
    assert out.sum() == pytest.approx(profile.sum(), rel=1e-14)
    assert out[28:33] == pytest.approx([1.0] * 5)
    with pytest.raises(ValueError, match="smoothing"):
        smoothing_half_width(grid, 1.0)


def test_exceeding_one_tenth_mm_is_flagged():
    grid = TreadGrid()
    wear = np.zeros(grid.shape)
    wear[:, 30] = 1.01 * UPDATE_LIMIT
    assert profile_update(grid, wear, np.zeros(TREAD_POINTS)).exceeds_limit
    wear[:, 30] = 0.99 * UPDATE_LIMIT
    assert not profile_update(grid, wear, np.zeros(TREAD_POINTS)).exceeds_limit


def test_chunks_combine_exactly_because_the_update_is_linear():
    from components.wear.amplify import NORMAL, amplify
    from components.wear.profile import combine_chunks

    grid = TreadGrid()
    rng = np.random.default_rng(4)
    chunks = [rng.uniform(0.0, 1e-7, grid.shape) * (np.arange(grid.n_y) > 20) for _ in range(3)]
    wheel_dr = np.linspace(0.0, 1e-5, TREAD_POINTS)

    def update(w):
        return profile_update(grid, amplify(w, grid, NORMAL, 100, 1e-3, seed=9)[0], wheel_dr, 4e-3).wheel_dr_new

    whole = update(sum(chunks))
    assert combine_chunks(wheel_dr, [update(w) for w in chunks]) == pytest.approx(whole, rel=1e-13)
