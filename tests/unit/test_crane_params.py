"""The crane's parameter table (components.crane_params.PARAMETERS, DESIGN 8.2): every parameter
of every set has a unit and bounds, the crane FMU's variable table carries them, and the crane
model refuses a value just outside each finite bound and takes one just inside."""

from __future__ import annotations

import math

import pytest

from components.casadi_model import ParameterError
from components.crane import VARIABLES, crane_parameters
from components.crane_params import PARAMETER_SETS, PARAMETERS, Bounds

#: The SI unit each kind of crane parameter must have, by its name (DESIGN 8.2's table).
UNIT_BY_NAME = {"m_": "kg", "J_": "kg.m2", "L_": "m", "h_": "m", "x_": "m", "d_": "m", "irr_wavelength": "m",
                "irr_rms": "m", "wheelbase": "m", "z_carriage_max": "m", "R0": "m", "guide_clearance": "m",
                "EI_": "N.m2", "k_guide": "N/m", "v_eps": "m/s", "T_motor_max": "N.m", "speed_gain": "N.m.s/rad",
                "speed_reset_time": "s", "position_gain": "1/s"}
DIMENSIONLESS = {"zeta_mast", "c_roll", "mu", "irr_seed", "gear_ratio", "gear_efficiency", "traction_control",
                 "mu_bearing"}


@pytest.mark.parametrize("set_name", sorted(PARAMETER_SETS))
def test_every_parameter_of_every_set_has_a_unit_and_bounds(set_name):
    names = set(PARAMETER_SETS[set_name])
    assert names == set(PARAMETERS), names ^ set(PARAMETERS)
    for name in names:
        info = PARAMETERS[name]
        assert isinstance(info.bounds, Bounds) and info.description, name
        if name in DIMENSIONLESS:
            assert info.unit == "", name
        else:
            expected = [u for prefix, u in UNIT_BY_NAME.items() if name.startswith(prefix)]
            assert expected and info.unit == expected[0], (name, info.unit, expected)
        assert PARAMETER_SETS[set_name][name].value in info.bounds, name


def test_the_crane_fmu_declares_each_parameter_with_its_unit():
    declared = {v.name: v for v in VARIABLES if v.causality == "parameter"}
    assert {n: (v.unit, v.description) for n, v in declared.items()} == \
        {n: (i.unit, i.description) for n, i in PARAMETERS.items()}


def _outside_and_inside(bound: float, is_open: bool, side: int) -> tuple[float, float]:
    """A value just outside a bound and one just inside it; side -1 for a lower bound, +1 an upper."""
    step = 1e-6 * max(1.0, abs(bound))
    outside = bound if is_open else bound + side * step
    inside = bound - side * step if is_open else bound
    return outside, inside


BOUNDS = [(name, side) for name, info in PARAMETERS.items()
          for side, bound in ((-1, info.bounds.low), (1, info.bounds.high)) if bound is not None]


@pytest.mark.parametrize("name,side", BOUNDS, ids=[f"{n}-{'low' if s < 0 else 'high'}" for n, s in BOUNDS])
def test_the_crane_model_checks_each_bound(name, side):
    info = PARAMETERS[name]
    bound, is_open = (info.bounds.low, info.bounds.low_open) if side < 0 else (info.bounds.high, info.bounds.high_open)
    outside, inside = _outside_and_inside(bound, is_open, side)
    assert outside not in info.bounds and inside in info.bounds
    with pytest.raises(ParameterError) as refused:
        crane_parameters("paper_crane", {name: outside})
    assert f"crane: {info.rule(name)}" in refused.value.problems
    try:
        crane_parameters("paper_crane", {name: inside})
    except ParameterError as e:  # a relation to another parameter may refuse it, never the bound
        assert f"crane: {info.rule(name)}" not in e.problems


def test_bounds_read_as_the_model_says_them():
    assert PARAMETERS["m_mast"].rule("m_mast") == "m_mast must be > 0 (a mass)"
    assert PARAMETERS["zeta_mast"].bounds.text() == "must lie in [0, 1)"
    assert PARAMETERS["gear_efficiency"].bounds.text() == "must lie in (0, 1]"
    assert PARAMETERS["irr_seed"].bounds.text() == "any finite value"
    assert math.inf not in PARAMETERS["irr_seed"].bounds and 0.5 in Bounds(0.0, 1.0, True, True)
