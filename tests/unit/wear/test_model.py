"""The Python wear model (oracle of the FMU): parameter checks, outputs, the .npy grid file."""

import numpy as np
import pytest

from components.wear import VARIABLES
from components.wear.grid import TreadGrid, read_grid, write_grid
from components.wear.model import WearModel, WearParameters


def test_parameters_match_the_variable_table():
    table = {v.base for v in VARIABLES if v.causality == "parameter"}
    assert table == set(WearParameters.names())
    for v in VARIABLES:
        if v.causality == "parameter" and "[" not in v.name:
            assert getattr(WearParameters(), v.name) == v.start, v.name


def test_every_problem_is_reported_by_name():
    with pytest.raises(ValueError) as err:
        WearParameters(method=3, N_amp=0, cell=-1.0, hardness=0.0)
    for name in ("method", "N_amp", "cell", "hardness"):
        assert name in str(err.value)


def test_grid_sizes_follow_the_cell():
    grid = TreadGrid(cell=0.5e-3)
    assert grid.shape == (3142, 120)
    assert grid.dx * grid.n_x == pytest.approx(grid.circumference, rel=1e-15)


def test_npy_round_trip(tmp_path):
    grid = TreadGrid()
    depth = np.random.default_rng(0).uniform(size=grid.shape)
    write_grid(tmp_path / "w.npy", depth)
    assert np.array_equal(read_grid(tmp_path / "w.npy", grid), depth)
    with pytest.raises(ValueError, match="does not match"):
        read_grid(tmp_path / "w.npy", TreadGrid(cell=2e-3))


def test_no_wear_gives_the_starting_profile():
    dr = tuple(np.linspace(0, 1e-5, 61))
    out = WearModel(WearParameters(wheel_dr=dr)).outputs()
    assert out["wheel_dr_new"] == pytest.approx(np.array(dr), abs=0)
    assert out["volume"] == out["depth_max"] == out["out_of_roundness"] == 0.0
