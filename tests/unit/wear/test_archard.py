"""Jendel's four-region wear map and Archard's law (paper eq. (2), Fig. 5)."""

import numpy as np
import pytest

from components.wear.archard import JendelMap


def test_regions_follow_sliding_velocity_and_pressure_bounds():
    jm = JendelMap()
    p_low, p_high = 0.5 * jm.p_ratio * jm.hardness, jm.p_ratio * jm.hardness
    vs = np.array([0.0, 0.199, 0.2, 0.699, 0.7, 5.0])
    assert jm.region(p_low, vs).tolist() == [1, 1, 2, 2, 3, 3]
    assert jm.region(p_high, vs).tolist() == [4] * 6
    assert jm.coefficient(p_low, vs).tolist() == [5e-4, 5e-4, 35e-4, 35e-4, 5e-4, 5e-4]
    assert jm.coefficient(p_high, 0.1) == 350e-4


def test_sliding_velocity_sign_does_not_matter():
    jm = JendelMap()
    assert jm.region(1e8, -0.5) == jm.region(1e8, 0.5) == 2


def test_archard_volume():
    jm = JendelMap()
    # V = k F_N s / H with k2 for 0.3 m/s at moderate pressure
    assert jm.volume(1e4, 2.0, 1e9, 0.3) == pytest.approx(35e-4 * 1e4 * 2.0 / 2.55e9, rel=1e-15)


def test_bad_parameters_are_named():
    with pytest.raises(ValueError, match="hardness"):
        JendelMap(hardness=0.0)
    with pytest.raises(ValueError, match="vs_12"):
        JendelMap(vs_12=0.8, vs_23=0.7)
    with pytest.raises(ValueError, match="k3"):
        JendelMap(k3=-1.0)
