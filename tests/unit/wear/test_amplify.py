"""Amplification of one iteration's wear (paper eq. (7)): linear, normal and its expectation."""

import math

import numpy as np
import pytest

from components.wear.amplify import (GAUSSIAN, LINEAR, NONE, NORMAL, SplitMix64, amplify, gaussian_kernel,
                                     normal_shifts, shift_kernel)
from components.wear.grid import TreadGrid


def track(grid, centre=0.030, half_width=4e-3, depth=1e-8):
    """A wear track: parabolic across, varying around the circumference."""
    y = (np.arange(grid.n_y)) * grid.dy
    across = np.clip(1 - ((y - centre) / half_width) ** 2, 0, None)
    around = 1 + 0.3 * np.sin(np.arange(grid.n_x) * grid.dx / grid.R0)
    return depth * np.outer(around, across)


def test_splitmix64_reference_values():
    """Published splitmix64 outputs for seed 0 (Vigna's reference implementation)."""
    rng = SplitMix64(0)
    assert [rng.next_u64() for _ in range(3)] == [0xE220A8397B1DCDAF, 0x6E789E6AA1B965F4, 0x06C45D188009454F]


def test_normal_shifts_have_the_set_spread_and_are_seeded():
    y = normal_shifts(20000, 1e-3, seed=5)
    assert abs(y.mean()) < 4 * 1e-3 / math.sqrt(y.size)
    assert y.std() == pytest.approx(1e-3, rel=0.03)
    assert np.array_equal(normal_shifts(101, 1e-3, 5), y[:101])
    assert not np.array_equal(normal_shifts(10, 1e-3, 6), y[:10])


def test_linear_is_n_times():
    grid = TreadGrid()
    w = track(grid)
    amplified, lost = amplify(w, grid, LINEAR, 100)
    assert np.array_equal(amplified, 100 * w) and lost == 0.0
    assert np.array_equal(amplify(w, grid, NONE)[0], w)


@pytest.mark.parametrize("mode", [NORMAL, GAUSSIAN])
def test_volume_kept_inside_the_tread(mode):
    grid = TreadGrid()
    w = track(grid)
    amplified, lost = amplify(w, grid, mode, 100, 1e-3, seed=1)
    assert lost == pytest.approx(0.0, abs=1e-12 * grid.volume(w))
    assert grid.volume(amplified) == pytest.approx(100 * grid.volume(w), rel=1e-12)


@pytest.mark.parametrize("mode", [NORMAL, GAUSSIAN])
def test_volume_leaving_the_tread_is_counted(mode):
    grid = TreadGrid()
    w = track(grid, centre=0.058, half_width=3e-3)
    amplified, lost = amplify(w, grid, mode, 100, 2e-3, seed=1)
    assert lost > 0.01 * 100 * grid.volume(w)
    assert grid.volume(amplified) + lost == pytest.approx(100 * grid.volume(w), rel=1e-12)


def test_sub_cell_shift_interpolates_linearly():
    kernel = shift_kernel(np.array([0.25e-3, -1.5e-3]), 1e-3)
    assert kernel == pytest.approx({0: 0.75, 1: 0.25, -2: 0.5, -1: 0.5})


def test_gaussian_kernel_is_the_expectation_of_one_shift():
    """Monte Carlo mean of the interpolated single-shift weights against the closed form."""
    dy, sigma = 1e-3, 0.8e-3
    exact = gaussian_kernel(1.0, sigma, dy)
    assert sum(exact.values()) == pytest.approx(1.0, abs=1e-14)
    shifts = np.random.default_rng(0).normal(0.0, sigma, 400000)
    mc = shift_kernel(shifts, dy)
    for o in range(-3, 4):
        assert mc.get(o, 0.0) / shifts.size == pytest.approx(exact[o], abs=3e-3)
    # variance of the kernel: sigma^2 plus that of the hat weights, dy^2 / 6
    var = sum(w * (o * dy) ** 2 for o, w in exact.items())
    assert var == pytest.approx(sigma ** 2 + dy ** 2 / 6, rel=1e-9)


def test_normal_tends_to_gaussian_as_n_grows():
    grid = TreadGrid()
    w = track(grid)
    errors = []
    for n in (100, 1000, 10000):
        normal, _ = amplify(w, grid, NORMAL, n, 1e-3, seed=11)
        gaussian, _ = amplify(w, grid, GAUSSIAN, n, 1e-3)
        errors.append(np.max(np.abs(normal - gaussian)) / np.max(gaussian))
    assert errors[2] < errors[0] / 4
    assert errors[2] < 0.01
