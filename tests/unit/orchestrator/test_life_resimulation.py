"""When the life re-simulates the crane (orchestrator.life, DESIGN 10.3): every ``resimulate``
cycles, or once the profile has moved by the interval in depth since the last co-simulation,
that interval adapted to the measured multi-rate mismatch like a step size to its error."""

from __future__ import annotations

import math

import numpy as np
import pytest

from components.variables import TREAD_POINTS
from orchestrator.life import LifeSpec, LifeResult, _Rates
from orchestrator.study import parse_study


def _rates(**evolution) -> _Rates:
    study = parse_study({"study": {"iterations": 1, "cycles_per_iteration": 1, "chunks": 1, "workers": 0},
                         "evolution": {"scheme": "adaptive", **evolution}})
    spec = LifeSpec("update", True, 0.0)
    rates = _Rates(study, spec, LifeResult(spec))
    rates.kinematics = object()  # as after the first co-simulation
    rates.last_cosim = 0.0
    rates.at_cosim = {w: np.zeros(TREAD_POINTS) for w in ("front", "rear")}
    return rates


def _profile(change: float) -> dict[str, np.ndarray]:
    p = {w: np.zeros(TREAD_POINTS) for w in ("front", "rear")}
    p["rear"][30] = change
    return p


def test_the_crane_is_re_simulated_once_the_profile_has_moved_by_the_interval():
    rates = _rates(resimulate=5000.0, resimulate_depth=1e-5)
    try:
        assert not rates._due(_profile(0.99e-5), 100.0, 1)
        assert rates._due(_profile(1.0e-5), 100.0, 1)        # either wheel's largest change
        assert not rates._due(_profile(2e-5), 100.0, 2)      # a step's second stage replays
        assert rates._due(_profile(0.0), 5000.0, 1)          # the cap in cycles
        rates.spec = LifeSpec("no_update", False, 0.0)
        assert not rates._due(_profile(2e-5), 6000.0, 1)     # the crane does not see an unchanged profile
    finally:
        rates.replay.close()


@pytest.mark.parametrize("mismatch, factor", [(0.05, 1.8), (0.09, 1.0), (0.18, 0.5), (5.0, 0.2), (0.0, 2.0), (math.nan, 1.0)])
def test_the_interval_follows_the_mismatch_like_a_step_its_error(mismatch, factor):
    """Next interval = last x 0.9 tol / mismatch within [1/5, 2] (tol 0.1); a mismatch not
    measured leaves it."""
    rates = _rates(resimulate_depth=1e-5, resimulate_tolerance=0.1)
    try:
        rates.mismatch = mismatch
        rates._adapt()
        assert rates.depth == pytest.approx(1e-5 * factor, rel=1e-12)
    finally:
        rates.replay.close()


def test_without_a_tolerance_the_interval_stays():
    rates = _rates(resimulate_depth=1e-5)
    try:
        rates.mismatch = 0.5
        rates._adapt()
        assert rates.depth == 1e-5
    finally:
        rates.replay.close()
