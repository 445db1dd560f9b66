"""Every contact patch wears (paper method: one eq. (6) stamp per patch at its own position and
size; strip method: every used strip slot with its own width), and wear sits where it was worn:
a wear track symmetric about y0 gives a transverse profile whose centroid is y0 (cell values
belong to the cell centres)."""

import numpy as np
import pytest

from components.variables import MAX_PATCHES, MAX_STRIPS, STRIPS_PER_PATCH
from components.wear.analysis import profile_centroid
from components.wear.grid import TreadGrid
from components.wear.model import PAPER, STRIP, WearModel, WearParameters
from components.wear.strip import lateral_depth
from support import Patch, patch_inputs, rolled

H = 0.01
T_END = 1.0
HARDNESS = 2.55e9
#: Two patches of a two-point contact on a grooved tread: different places, sizes, loads and
#: sliding (the second one in Jendel's region 2 once the wheel rolls faster than 3.3 m/s).
TWO = (Patch(yc=0.0215, a=5e-3, b=3e-3, normal_force=4.2e4, creep=0.003),
       Patch(yc=0.0391, a=3.5e-3, b=2.5e-3, normal_force=2.6e4, creep=0.06))
#: Three patches filling all 48 strip slots, strips narrower towards the patch edges.
THREE = (Patch(yc=0.0123, b=3e-3, n_strips=STRIPS_PER_PATCH, graded=True),
         Patch(yc=0.0302, b=4e-3, normal_force=2e4, creep=0.01, n_strips=STRIPS_PER_PATCH, graded=True),
         Patch(yc=0.0477, b=2.5e-3, normal_force=1e4, creep=0.08, n_strips=STRIPS_PER_PATCH, graded=True))


def jendel_k(v_slide):
    """The default Jendel map at the moderate pressures of these patches (< 0.8 H)."""
    return 5e-4 if abs(v_slide) < 0.2 else 35e-4


def run(params, patches, h=H, t_end=T_END):
    model = WearModel(params, s_roll=patch_inputs(0.0, patches)["s_roll"])
    for k in range(1, int(round(t_end / h)) + 1):
        model.step(patch_inputs(k * h, patches), h)
    return model


def archard_paper(patch, h=H, t_end=T_END):
    """Archard volume of one patch over the run, V = sum over steps of k N v_slide h / H."""
    total = 0.0
    for k in range(1, int(round(t_end / h)) + 1):
        v_slide = patch.creep * rolled(k * h)[1]
        total += jendel_k(v_slide) * patch.normal_force * v_slide * h / HARDNESS
    return total


def archard_strips(patch, h=H, t_end=T_END):
    """Archard volume of one patch's strips over the run: rolled distance times sum_j d_j w_j."""
    inp = patch_inputs(0.0, [patch])
    total, s_prev = 0.0, rolled(0.0)[0]
    for k in range(1, int(round(t_end / h)) + 1):
        s, v = rolled(k * h)
        work, width = inp["strip_work"][:patch.n_strips], inp["strip_w"][:patch.n_strips]
        total += (s - s_prev) * jendel_k(patch.creep * v) * float(np.sum(work * width)) / HARDNESS
        s_prev = s
    return total


def columns_of(grid, lo, hi):
    centres = grid.column_centres()
    return (centres > lo) & (centres < hi)


def test_two_patches_give_two_stamps_at_their_own_places_and_sizes():
    model = run(WearParameters(method=PAPER, volume_conserving=True, amplification=0), TWO)
    grid = model.grid
    mean = model.depth.mean(axis=0)
    expected = [archard_paper(p) for p in TWO]
    assert model.volume_archard == pytest.approx(sum(expected), rel=1e-12)
    assert grid.volume(model.depth) == pytest.approx(sum(expected), rel=1e-12)
    assert jendel_k(TWO[1].creep * 4.0) == 35e-4  # the second patch does reach region 2
    covered = np.zeros(grid.n_y, bool)
    for patch, volume in zip(TWO, expected):
        mine = columns_of(grid, patch.yc - patch.b, patch.yc + patch.b)
        covered |= mine
        assert mean[mine].sum() * grid.dy * grid.circumference == pytest.approx(volume, rel=1e-12)
        centroid = float(mean[mine] @ grid.column_centres()[mine]) / mean[mine].sum()
        assert centroid == pytest.approx(patch.yc, abs=5e-5)
        assert np.count_nonzero(mean[mine]) == np.count_nonzero(mine)  # each its own width 2 b
    assert not mean[~covered].any()


def test_paper_patches_without_load_or_sliding_wear_nothing():
    resting = (TWO[0], Patch(yc=0.04, normal_force=0.0), Patch(yc=0.05, creep=0.0))
    both = run(WearParameters(method=PAPER, amplification=0), resting)
    alone = run(WearParameters(method=PAPER, amplification=0), TWO[:1])
    assert both.volume_archard == alone.volume_archard and np.array_equal(both.depth, alone.depth)


def test_strip_method_wears_every_slot_with_its_own_width():
    assert sum(p.n_strips for p in THREE) == MAX_STRIPS == MAX_PATCHES * STRIPS_PER_PATCH
    inp = patch_inputs(0.5, THREE)
    assert np.all(inp["strip_w"] > 0.0) and np.ptp(inp["strip_w"][:STRIPS_PER_PATCH]) > 0.5e-3  # unequal widths
    model = run(WearParameters(method=STRIP, amplification=0), THREE)
    grid = model.grid
    expected = [archard_strips(p) for p in THREE]
    assert model.volume_archard == pytest.approx(sum(expected), rel=1e-12)
    assert grid.volume(model.depth) == pytest.approx(sum(expected), rel=1e-12)
    mean = model.depth.mean(axis=0)
    for patch, volume in zip(THREE, expected):
        lo, hi = patch.yc - patch.b, patch.yc + patch.b
        mine = (grid.column_centres() > lo - 0.5 * grid.dy) & (grid.column_centres() < hi + 0.5 * grid.dy)
        assert mean[mine].sum() * grid.dy * grid.circumference == pytest.approx(volume, rel=1e-12)
        centroid = float(mean[mine] @ grid.column_centres()[mine]) / mean[mine].sum()
        assert centroid == pytest.approx(patch.yc, abs=5e-5)


def test_a_strip_covers_exactly_its_own_width():
    grid = TreadGrid()
    q = lateral_depth(grid, np.array([0.03025, 0.0104]), np.array([2e-9, 1e-9]), np.array([2.5e-3, 0.2e-3]))
    expected = np.zeros(grid.n_y)
    expected[[29, 30, 31]] = [2e-9, 2e-9, 1e-9]  # 29.0 .. 31.5 mm
    expected[10] = 0.2 * 1e-9  # 10.3 .. 10.5 mm
    assert q == pytest.approx(expected, rel=1e-12, abs=1e-20)  # abs: edges rounded at 1e-18 m


def test_negative_strip_width_is_named():
    model = WearModel(WearParameters(method=STRIP))
    inp = patch_inputs(0.5, TWO)
    inp["strip_w"][17] = -1e-4
    with pytest.raises(ValueError, match=r"strip_w\[17\]"):
        model.step(inp, H)


@pytest.mark.parametrize("method", [PAPER, STRIP])
@pytest.mark.parametrize("y0", [0.030, 0.0303, 0.02777, 0.0415])
def test_profile_centroid_is_where_the_wear_is(method, y0):
    """A symmetric wear track centred at y0: the transverse profile read at the y_k (unamplified,
    and after the symmetric "gaussian" amplification) has its centroid at y0 within 0.05 mm, and
    its trapezoidal integral times the circumference is the grid's volume (N times, amplified);
    the peak position depth_max_y is y0 too.  (Narrower patches, b below about 2.5 cells, move
    the paper method's centroid by up to 0.1 mm: eq. (6) sampled at a few cell centres.)"""
    patch = Patch(yc=y0, a=6e-3, b=3e-3)
    model = run(WearParameters(method=method, amplification=3, N_amp=100), [patch])
    out = model.outputs()
    y = model.grid.profile_positions()
    increment = out["wheel_dr_new"] - np.array(model.params.wheel_dr)
    assert profile_centroid(y, out["depth_profile"]) == pytest.approx(y0, abs=5e-5)
    assert profile_centroid(y, increment) == pytest.approx(y0, abs=5e-5)
    area = float(np.sum(0.5 * (out["depth_profile"][1:] + out["depth_profile"][:-1]) * np.diff(y)))
    assert area * model.grid.circumference == pytest.approx(out["volume"], rel=1e-12)
    area = float(np.sum(0.5 * (increment[1:] + increment[:-1]) * np.diff(y)))
    assert area * model.grid.circumference == pytest.approx(100 * out["volume"], rel=1e-9)
    assert out["depth_max_y"] == pytest.approx(y0, abs=5e-5)  # parabola vertex, not the deepest column's centre


def test_normal_amplification_moves_the_centroid_by_the_mean_shift():
    """Eq. (7): N copies shifted by y_i, each split onto two columns by linear interpolation,
    move the columns' centroid by exactly the mean of the y_i (nothing leaves the tread here)."""
    from components.wear.amplify import NORMAL, amplify, normal_shifts

    model = run(WearParameters(method=STRIP, amplification=0), [Patch(yc=0.02777, b=3e-3)])
    grid = model.grid
    amplified, lost = amplify(model.depth, grid, NORMAL, 100, 1e-3, seed=3)
    assert lost == 0.0

    def centroid(depth):
        mean = depth.mean(axis=0)
        return float(mean @ grid.column_centres()) / mean.sum()

    shift = float(np.mean(normal_shifts(100, 1e-3, 3)))
    assert abs(shift) > 2e-5  # a shift the test can see
    assert centroid(amplified) == pytest.approx(centroid(model.depth) + shift, abs=1e-12)
