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
    mean = wear.mean(axis=0)
    # y_k = k mm lies on the edge between columns k - 1 and k (centres k - 1/2, k + 1/2 mm); the
    # tread edges lie half a cell beyond the outermost centres and read the edge columns
    read = np.concatenate([[mean[0]], 0.5 * (mean[:-1] + mean[1:]), [mean[-1]]])
    assert update.wheel_dr_new == pytest.approx(wheel_dr + read, rel=1e-14)
    assert update.out_of_roundness == pytest.approx(np.max(wear.max(axis=0) - wear.mean(axis=0)))
    assert not update.exceeds_limit


@pytest.mark.parametrize("cell", [0.5e-3, 0.7e-3, 1e-3, 2e-3])
def test_profile_points_interpolate_between_column_centres(cell):
    """A profile linear in y given at the column centres is read exactly at every y_k between
    the outermost centres, and as the edge column's value beyond them."""
    grid = TreadGrid(cell=cell)
    slope, offset = 3e-5, 1e-7
    read = grid.at_profile_points(offset + slope * grid.column_centres())
    y = grid.profile_positions()
    inside = (y >= grid.column_centres()[0]) & (y <= grid.column_centres()[-1])
    assert read[inside] == pytest.approx(offset + slope * y[inside], rel=1e-12)
    assert read[~inside] == pytest.approx(offset + slope * np.clip(y[~inside], grid.column_centres()[0],
                                                                    grid.column_centres()[-1]), rel=1e-12)


def test_profile_keeps_volume_and_centroid_of_the_columns():
    """Trapezoidal integral and centroid of the profile read at the y_k equal the columns' volume
    and centroid (cell values at cell centres) on the default grid."""
    from components.wear.analysis import profile_centroid

    grid = TreadGrid()
    columns = np.random.default_rng(5).uniform(0.0, 1e-6, grid.n_y)
    profile = grid.at_profile_points(columns)
    y = grid.profile_positions()
    assert np.sum(0.5 * (profile[1:] + profile[:-1]) * np.diff(y)) == pytest.approx(columns.sum() * grid.dy, rel=1e-13)
    centroid = float(columns @ grid.column_centres()) / columns.sum()
    assert profile_centroid(y, profile) == pytest.approx(centroid, rel=1e-13)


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
    assert out[28:33] == pytest.approx(5.0 * np.array([1, 2, 3, 2, 1]) / 9.0)  # the triangle over 5 columns
    with pytest.raises(ValueError, match="smoothing"):
        smoothing_half_width(grid, 1.0)


@pytest.mark.parametrize("h", [1, 2, 3, 6, 15])
def test_smoothing_inverts_no_wavelength(h):
    """The smoothing matrix (mirrored edges) is symmetric with eigenvalues in [0, 1], and in the
    interior it multiplies a cosine of frequency f (per column) by the Fejer kernel
    (sin(pi f L) / (L sin(pi f)))^2, L = h + 1: every lateral mode is damped, none turned round.
    A moving average over 2h + 1 columns fails this (gain -0.23 on 5 columns' period, h = 3)."""
    n = TreadGrid().n_y
    matrix = np.column_stack([smooth(e, h) for e in np.eye(n)])
    assert matrix == pytest.approx(matrix.T, abs=1e-15)
    eig = np.linalg.eigvalsh(matrix)
    assert eig.min() >= -1e-12 and eig.max() <= 1.0 + 1e-12
    y = np.arange(n)
    length = h + 1
    for f in (0.1, 0.2, 1.0 / 3.0, 0.45):
        out = smooth(np.cos(2.0 * np.pi * f * y), h)
        fejer = (np.sin(np.pi * f * length) / (length * np.sin(np.pi * f))) ** 2
        inner = slice(h, n - h)
        assert out[inner] == pytest.approx(fejer * np.cos(2.0 * np.pi * f * y[inner]), abs=1e-12)


def test_exceeding_one_tenth_mm_is_flagged():
    grid = TreadGrid()
    wear = np.zeros(grid.shape)
    wear[:, 29:32] = 1.01 * UPDATE_LIMIT  # columns 29..31: the profile points 30 and 31 mm read it whole
    assert profile_update(grid, wear, np.zeros(TREAD_POINTS)).exceeds_limit
    wear[:, 29:32] = 0.99 * UPDATE_LIMIT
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


def test_peak_position_is_the_vertex_of_a_sampled_parabola():
    grid = TreadGrid()
    for y_peak in (0.0300, 0.03037, 0.0123, 0.0005, 0.0599):
        columns = 1e-6 - (grid.column_centres() - y_peak) ** 2
        expected = min(max(y_peak, grid.column_centres()[0]), grid.column_centres()[-1])
        assert grid.peak_position(columns) == pytest.approx(expected, abs=1e-12)
    tie = np.zeros(grid.n_y)
    tie[[29, 30]] = 1.0
    tie[[28, 31]] = 0.5
    assert grid.peak_position(tie) == pytest.approx(0.030, abs=1e-15)
