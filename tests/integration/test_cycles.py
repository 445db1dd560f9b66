"""One cycle's wear (orchestrator.cycles) against the full co-simulation: the replay of the
recorded kinematics against the co-simulated cycle it was recorded from, the cycle jump of a
paper-scheme iteration against co-simulating every cycle of it, and a short adaptive life end to
end with the rows the integrator writes (DESIGN 10)."""

from __future__ import annotations

import numpy as np
import pytest

from components.variables import TREAD_POINTS
from orchestrator.cycles import CraneRun, Replayer, cosimulate, replay
from orchestrator.life import LifeSpec, run_life
from orchestrator.runner import JumpSpec, WheelState, chunk_specs, run_chunk, run_jump
from orchestrator.study import parse_study

WHEELS = ("front", "rear")


@pytest.fixture(scope="module", autouse=True)
def fmus(fmu_path):
    return {name: fmu_path(name) for name in ("motion", "crane", "contact", "wear")}


def _study(per_iteration=1, **evolution):
    return parse_study({"study": {"iterations": 1, "cycles_per_iteration": per_iteration, "chunks": 1, "workers": 0,
                                  "profile_update": True, "warmup": True},
                        "motion": {"mode": "double", "placement": "fem"}, "wear": {"smoothing": 0.006},
                        "evolution": evolution})


@pytest.fixture(scope="module")
def cycle():
    study = _study()
    new = {w: np.zeros(TREAD_POINTS) for w in WHEELS}
    return study, new, cosimulate(study, new, stride=20, probe=3)


def test_the_replay_of_a_recorded_cycle_wears_what_the_cycle_wore(cycle):
    """The contact and wear stepped through the crane's kinematics every 20 H (the rectangle
    rule), standstill skipped, against the co-simulated cycle they were recorded from: volume and
    depth profile."""
    study, new, cw = cycle
    rp = replay(study, new, cw.kinematics)
    for w in WHEELS:
        assert rp.stats[w]["volume"] == pytest.approx(cw.stats[w]["volume"], rel=2e-3)
        d_cosim, d_replay = cw.depth(w), rp.depth(w)
        assert np.max(np.abs(d_replay - d_cosim)) <= 5e-3 * np.max(d_cosim)
        assert rp.roll[w] == pytest.approx(cw.roll[w])


def test_the_replay_keeps_the_recorded_creepage_on_a_smaller_wheel(cycle):
    """Every profile point 20 um lower: the crane turns the wheels faster (its drive holds the
    travel, the idle wheel's torque balance its creepage), so the wear is the new wheel's.  The
    new wheel's record replayed on it, with omega rescaled by r_rec / r_now, wears what the
    co-simulation on it wears (volume within 2e-3); with the recorded omega held, the creepage
    moved by dr / R = 8e-5 and the idle rear wheel wore 5.1 times as much (DESIGN 10.3)."""
    study, new, cw = cycle
    lower = {w: np.full(TREAD_POINTS, 2e-5) for w in WHEELS}
    co = cosimulate(study, lower, stride=20, probe=3)
    rp = replay(study, lower, cw.kinematics)
    for w in WHEELS:
        assert rp.stats[w]["volume"] == pytest.approx(co.stats[w]["volume"], rel=2e-3)
        assert np.max(np.abs(rp.depth(w) - co.depth(w))) <= 5e-3 * np.max(co.depth(w))


def test_a_kept_crane_run_goes_on_from_its_periodic_state(cycle):
    """The crane kept running: after the first evaluation (the warm-up and 3 cycles from rest)
    the next one on the same profile co-simulates only 2 cycles, from the crane's state where
    the one before ended, and wears what an evaluation from rest wears (volume within 1e-3,
    depth within 3e-3 of the largest: the cycles of the FEM placement repeat); its two cycles
    repeat better than the ones after a start from rest (the mast's transient has decayed)."""
    study, new, cold = cycle
    run = CraneRun(study, stride=20, probe=3, warm_probe=2)
    try:
        first = run(new)
        warm = run(new)
    finally:
        run.close()
    assert first.simulated == 4 and warm.simulated == 2
    for w in WHEELS:
        np.testing.assert_array_equal(first.grid[w], cold.grid[w])
        assert warm.stats[w]["volume"] == pytest.approx(cold.stats[w]["volume"], rel=1e-3)
        assert np.max(np.abs(warm.depth(w) - cold.depth(w))) <= 3e-3 * np.max(cold.depth(w))
    assert warm.difference < cold.difference


def test_a_kept_replayer_gives_what_a_fresh_one_gives(cycle):
    """The replayer resets and re-initialises its instances for each profile: the same wear,
    bit for bit, as instances loaded for that profile alone, whatever it replayed before."""
    study, new, cw = cycle
    worn = {w: 2e-5 * np.exp(-0.5 * ((np.arange(TREAD_POINTS) - 30) / 4.0) ** 2) for w in WHEELS}
    kept = Replayer(study)
    try:
        kept(new, cw.kinematics)
        again = kept(worn, cw.kinematics)
    finally:
        kept.close()
    fresh = replay(study, worn, cw.kinematics)
    for w in WHEELS:
        np.testing.assert_array_equal(again.grid[w], fresh.grid[w])
        assert again.stats[w] == fresh.stats[w]


#: A worn tread like the adaptive life's at 30,000 cycles: 0.85 mm deep, conformal over 20-40 mm.
WORN = 0.85e-3 * np.clip(1.0 - ((np.arange(TREAD_POINTS) - 30.0) / 26.0) ** 2, 0.0, None) ** 1.5


def test_on_a_worn_tread_the_cycles_repeat_and_the_replay_wears_what_the_cycle_wore():
    """On a tread worn conformal to the rail head the cycles of the FEM placement still repeat
    (the last against the one before, within 1 % of the largest depth), and the replay every
    20 H of the last cycle's kinematics wears what it wore (volume within 1 %).  With the patch's
    mean sliding speed as P_fric / |F_t| single steps spiked past Jendel's bounds where the
    resultant passed zero, and neither held (DESIGN 6.6)."""
    study = _study()
    worn = {w: WORN.copy() for w in WHEELS}
    cw = cosimulate(study, worn, stride=20, probe=3)
    assert 0.0 <= cw.difference < 1e-2
    rp = replay(study, worn, cw.kinematics)
    for w in WHEELS:
        assert rp.stats[w]["volume"] == pytest.approx(cw.stats[w]["volume"], rel=1e-2)
        assert np.max(np.abs(rp.depth(w) - cw.depth(w))) <= 2e-2 * np.max(cw.depth(w))


def test_the_mean_of_several_cycles_and_its_interleaved_record():
    """mean = 3: the wear and statistics of the last three co-simulated cycles per cycle, and a
    record of one cycle's length that takes every third sample from each of them; replayed, it
    wears what the three cycles wore on average (volume within 2e-3, depth within 5e-3), and since
    the cycles repeat, that is the last cycle's wear (within 1 %)."""
    study = _study()
    new = {w: np.zeros(TREAD_POINTS) for w in WHEELS}
    last = cosimulate(study, new, stride=20, probe=3)
    mean = cosimulate(study, new, stride=20, probe=3, mean=3)
    n_last = len(last.kinematics.signals["front"]["N"])
    assert abs(len(mean.kinematics.signals["front"]["N"]) - n_last) <= 1
    rp = replay(study, new, mean.kinematics)
    for w in WHEELS:
        assert mean.stats[w]["volume"] == pytest.approx(last.stats[w]["volume"], rel=1e-2)
        assert mean.roll[w] == pytest.approx(last.roll[w], rel=1e-2, abs=1e-6)
        assert rp.stats[w]["volume"] == pytest.approx(mean.stats[w]["volume"], rel=2e-3)
        assert np.max(np.abs(rp.depth(w) - mean.depth(w))) <= 5e-3 * np.max(mean.depth(w))
    with pytest.raises(ValueError, match="mean = 4"):
        cosimulate(study, new, stride=20, probe=3, mean=4)


def test_the_fem_cycles_repeat(cycle):
    """With the FEM 9.851 placement the cycle after the warm-up repeats the one before to within
    1 % of its largest depth (the mast's slow transient; the difference falls with the probe)."""
    assert 0.0 <= cycle[2].difference < 1e-2


def test_the_cycle_jump_agrees_with_co_simulating_every_cycle(tmp_path):
    """A paper-scheme iteration of 8 cycles: the warm-up and 4 cycles co-simulated and the rest
    counted as repeats of the last (each shifted by the wheel's net rotation) against all 8
    co-simulated: transverse depth and volume, and the out-of-roundness of the tread grid."""
    study = _study(per_iteration=8, probe=4)
    states = {w: WheelState(np.zeros(TREAD_POINTS), np.zeros(TREAD_POINTS)) for w in WHEELS}
    full = run_chunk(chunk_specs(study, "update", 0, states, tmp_path, compare=False)[0])
    jump = run_jump(study, JumpSpec("update", 0, {w: np.zeros(TREAD_POINTS) for w in WHEELS}))
    assert not full.error and not jump.error
    for w in WHEELS:
        a, b = full.outputs[f"wear_{w}"], jump.outputs[f"wear_{w}"]
        assert b["volume"] == pytest.approx(a["volume"], rel=5e-3)
        assert np.max(np.abs(b["depth_profile"] - a["depth_profile"])) <= 5e-3 * np.max(a["depth_profile"])
        oor = [g.max(axis=0) - g.mean(axis=0) for g in (full.grids[f"wear_{w}"], jump.grids[f"wear_{w}"])]
        if w == "front":  # the driven wheel: its wear is where the out-of-roundness comes from
            assert np.max(oor[1]) == pytest.approx(np.max(oor[0]), rel=0.05)


def test_a_short_adaptive_life_writes_its_steps():
    """1,500 real cycles: every row's step, error estimate within the tolerance, the depth the
    sum of the steps' changes, the crane re-simulated at 1,000 cycles with its mismatch."""
    study = _study(scheme="adaptive", cycles=1500.0, tolerance=4e-6, max_step=1000.0, resimulate=1000.0)
    life = run_life(study, LifeSpec("update", True, 0.0))
    assert life.error == "" and life.cycles == pytest.approx(1500.0)
    front = [r for r in life.iterations if r["wheel"] == "front"]
    assert sum(r["step_cycles"] for r in front) == pytest.approx(1500.0)
    assert all(r["error_estimate_m"] <= 4e-6 or r["step_cycles"] <= 1.0 for r in front)
    assert [r["evaluation"] for r in front].count("cosim") == 2 and life.evaluations["replay"] >= 2
    assert any(np.isfinite(r["multirate_mismatch"]) for r in front)
    depths = [r["depth_max"] for r in front]
    assert all(b >= a for a, b in zip(depths, depths[1:]))  # wear only deepens
