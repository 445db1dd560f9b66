"""Local Archard over the FASTSIM strips (DESIGN 7.4) and the step independence of both
methods."""

import numpy as np
import pytest

from components.variables import MAX_STRIPS
from components.wear.archard import JendelMap
from components.wear.grid import TreadGrid
from components.wear.model import PAPER, STRIP, WearModel, WearParameters, zero_inputs
from components.wear.strip import lateral_depth, strip_step, swept_cover
from support import rolling_inputs


def run(params, h, t_end=2.0):
    model = WearModel(params, s_roll=rolling_inputs(0.0)["s_roll"])
    for k in range(1, int(round(t_end / h)) + 1):
        model.step(rolling_inputs(k * h), h)
    return model


def test_swept_cover_counts_partial_cells_and_revolutions():
    grid = TreadGrid()
    cover = swept_cover(grid, 0.3 * grid.dx, 2.5 * grid.dx)
    assert cover[:4] == pytest.approx([0.7, 1.0, 0.5, 0.0])
    cover = swept_cover(grid, 5.0, 5.0 - 2.4 * grid.circumference)  # backwards, wrapping, 2 revolutions
    assert cover.sum() == pytest.approx(2.4 * grid.circumference / grid.dx, rel=1e-12)
    assert cover.min() >= 2.0 - 1e-12 and cover.max() <= 3.0 + 1e-12


def test_lateral_spread_keeps_volume():
    grid = TreadGrid(cell=0.7e-3, tread_width=0.06)
    y = 0.0301 + np.arange(7) * 0.9e-3
    d = np.linspace(1e-9, 3e-9, 7)
    q = lateral_depth(grid, y, d, 0.9e-3)
    assert q.sum() * grid.dy == pytest.approx(d.sum() * 0.9e-3, rel=1e-13)


def test_strip_method_keeps_volume_exactly():
    """Grid volume equals the Archard volume |ds| sum_j d_j w_j of the run, steps of any length
    (partial cells, wrap-around, full revolutions, both directions)."""
    grid = TreadGrid()
    jendel = JendelMap()
    depth = grid.zeros()
    archard_total = 0.0
    rng = np.random.default_rng(3)
    s = 0.0
    for ds in [0.0123, -0.0456, 3.7, -1.9, 0.00031, 0.0, 2 * grid.circumference]:
        inp = rolling_inputs(1.5)
        inp["strip_vs"][:4] = 0.5  # region 2 in some strips
        archard, got = strip_step(depth, grid, jendel, s, s + ds, inp["strip_y"], inp["strip_w"], inp["strip_work"] *
                                  rng.uniform(0.5, 1.5), inp["strip_p"], inp["strip_vs"])
        s += ds
        archard_total += archard
        assert got == pytest.approx(archard, rel=1e-13)
    assert grid.volume(depth) == pytest.approx(archard_total, rel=1e-12)


def test_strip_model_volume_equals_archard_volume_of_the_run():
    model = run(WearParameters(method=STRIP), 0.005)
    assert model.volume_archard > 0.0
    assert model.grid.volume(model.depth) == pytest.approx(model.volume_archard, rel=1e-12)
    assert model.volume == pytest.approx(model.volume_archard, rel=1e-12)


def test_strip_depth_matches_passages():
    """Constant patch: every cell of the wear track gets d_j per passage, so the mean depth at
    the track centre is path / circumference times the centre strip's depth."""
    model = run(WearParameters(method=STRIP), 0.005)
    path = rolling_inputs(2.0)["s_roll"]
    inp = rolling_inputs(2.0)
    d = model.jendel.coefficient(inp["strip_p"], inp["strip_vs"]) * inp["strip_work"] / model.jendel.hardness
    expected = path / model.grid.circumference * d[:12].max()
    assert model.outputs()["depth_max"] == pytest.approx(expected, rel=0.02)


@pytest.mark.parametrize("method", [PAPER, STRIP])
def test_wear_does_not_depend_on_the_communication_step(method):
    results = []
    for h in (0.0025, 0.005, 0.01):
        out = run(WearParameters(method=method, amplification=0), h).outputs()
        results.append((out["volume_archard"], out["volume"], out["depth_max"], out["depth_profile"]))
    ref = results[0]
    for archard, volume, depth_max, profile in results[1:]:
        assert archard == pytest.approx(ref[0], rel=0.02)
        assert volume == pytest.approx(ref[1], rel=0.02)
        assert depth_max == pytest.approx(ref[2], rel=0.02)
        assert np.max(np.abs(profile - ref[3])) <= 0.02 * ref[2]
    if method == STRIP:
        assert results[2][1] == pytest.approx(ref[1], rel=1e-12)


def test_paper_method_reports_the_volume_it_carries():
    model = run(WearParameters(method=PAPER), 0.005)
    assert model.volume == pytest.approx(model.grid.volume(model.depth), rel=1e-12)
    assert model.volume / model.volume_archard == pytest.approx(0.8, abs=0.03)
    conserving = run(WearParameters(method=PAPER, volume_conserving=True), 0.005)
    assert conserving.grid.volume(conserving.depth) == pytest.approx(conserving.volume_archard, rel=1e-12)


def test_nothing_at_standstill():
    model = WearModel(WearParameters(method=STRIP), s_roll=1.0)
    inp = rolling_inputs(1.5)
    inp["s_roll"] = 1.0
    model.step(inp, 0.005)
    assert model.volume_archard == 0.0 and not model.depth.any()


def test_nan_input_is_named():
    model = WearModel(WearParameters(method=STRIP))
    inp = zero_inputs()
    inp["strip_work"] = np.full(MAX_STRIPS, np.nan)
    with pytest.raises(ValueError, match="strip_work"):
        model.step(inp, 0.005)
