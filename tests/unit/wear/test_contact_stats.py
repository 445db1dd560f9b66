"""What the contact did in the wearing steps (components.wear.contact_stats): the Archard volume
per Jendel region against a hand computation over inputs whose regions are stated by the test
(tests/support.py JENDEL_RUN), the volume-weighted means, the largest peak pressure and the
multi-patch share, the spread of the patch position and the time and volume in gross slip
against a brute-force recomputation over the same steps."""

import math

import numpy as np
import pytest

from components.wear.model import PAPER, STRIP, WearModel, WearParameters
from support import JENDEL_RUN_H as H, JENDEL_RUN_WEAR_FROM as WEAR_FROM, jendel_run_inputs

HARDNESS = 2.55e9
#: The default wear coefficients of Jendel's regions 1..4 (paper Fig. 5).
K = {1: 5e-4, 2: 35e-4, 3: 5e-4, 4: 350e-4}
WARM_UP_STEPS = 5  # steps ending at or before wear_from = 0.05 s


def run(params):
    start, steps = jendel_run_inputs()
    model = WearModel(params, s_roll=start["s_roll"])
    for _, inp in steps:
        model.step(inp, H)
    return model


def by_hand(method, label=lambda item: item.region):
    """Per counted step: (its patches' [(V_i, p0_i, a_i, b_i, yc_i)], number of loaded patches,
    in gross slip), and the Archard volume per region; V = k N |v_slide| h / H per patch (paper) or
    V = |ds| k W w / H per strip (strip), k from the region each item is labelled with."""
    _, steps = jendel_run_inputs()
    regions = np.zeros(4)
    counted = []
    for n, (phase, _) in enumerate(steps):
        if n < WARM_UP_STEPS:
            continue
        patches = []
        for patch in phase.patches:
            if method == PAPER:
                volume = K[label(patch)] * patch.normal_force * abs(patch.v_slide) * H / HARDNESS
                regions[label(patch) - 1] += volume
            else:
                volume = 0.0
                for strip in patch.strips:
                    v = phase.speed * H * K[label(strip)] * strip.work * strip.w / HARDNESS
                    regions[label(strip) - 1] += v
                    volume += v
            patches.append((volume, patch.p0, patch.a, patch.b, patch.yc))
        counted.append((patches, len(phase.patches), phase.gross_slip))
    return counted, regions


def brute_force_statistics(counted):
    """The statistics from the list of every counted step's patches (two-pass weighted variance)."""
    wore = [(patches, n) for patches, n, _ in counted if any(v > 0.0 for v, *_ in patches)]
    total = sum(v for patches, _ in wore for v, *_ in patches)
    mean = [sum(v * x[k] for patches, _ in wore for v, *x in patches) / total for k in range(4)]
    multi = sum(v for patches, n in wore if n >= 2 for v, *_ in patches)
    p0_max = max(p0 for patches, _ in wore for _, p0, *_ in patches)
    spread = sum(v * (yc - mean[3]) ** 2 for patches, _ in wore for v, *_, yc in patches) / total
    return {"p0_mean": mean[0], "a_mean": mean[1], "b_mean": mean[2], "multi_patch_share": multi / total,
            "p0_max": p0_max, "yc_mean": mean[3], "yc_std": math.sqrt(spread)}


@pytest.mark.parametrize("method", [PAPER, STRIP])
def test_volume_per_jendel_region_is_the_hand_computation(method):
    out = run(WearParameters(method=method, wear_from=WEAR_FROM)).outputs()
    _, expected = by_hand(method)
    assert np.all(expected > 0.0)  # the run reaches all four regions
    assert out["volume_region"] == pytest.approx(expected, rel=1e-12)
    assert float(np.sum(out["volume_region"])) == pytest.approx(out["volume_archard"], rel=1e-12)


@pytest.mark.parametrize("method", [PAPER, STRIP])
def test_means_spread_peak_pressure_and_multi_patch_share_are_the_brute_force_values(method):
    out = run(WearParameters(method=method, wear_from=WEAR_FROM)).outputs()
    counted, _ = by_hand(method)
    expected = brute_force_statistics(counted)
    for name, value in expected.items():
        assert out[name] == pytest.approx(value, rel=1e-12), name
    # neither the warm-up's 3.0 GPa nor the standstill's 2.8 GPa is seen; the loaded patch that
    # does not slide (last phase) makes its steps two-patch steps
    assert out["p0_max"] == 2.2e9
    assert 0.0 < out["multi_patch_share"] < 1.0


@pytest.mark.parametrize("method", [PAPER, STRIP])
def test_gross_slip_time_and_volume_are_the_hand_computation(method):
    """Gross slip in the warm-up (not counted), the standstill (5 steps counted, no wear) and
    region 3 (10 steps, the phase's whole volume)."""
    out = run(WearParameters(method=method, wear_from=WEAR_FROM)).outputs()
    counted, _ = by_hand(method)
    slipping = [v for patches, _, slip in counted if slip for v, *_ in patches]
    assert sum(1 for *_, slip in counted if slip) == 15
    assert out["gross_slip_time"] == pytest.approx(15 * H, rel=1e-12)
    assert out["volume_gross_slip"] == pytest.approx(sum(slipping), rel=1e-12)
    assert 0.0 < out["volume_gross_slip"] < out["volume_archard"]


def test_spread_of_two_alternating_positions_is_half_their_distance():
    """Equal volumes at yc = 20 and 22 mm, step by step: mean 21 mm, standard deviation 1 mm
    (analytic), whatever the rolling distance."""
    start, steps = jendel_run_inputs()
    model = WearModel(WearParameters(method=PAPER), s_roll=start["s_roll"])
    for k, (_, inp) in enumerate(steps[5:15]):
        inp = {**inp, "patch_N": inp["patch_N"].copy(), "patch_yc": inp["patch_yc"].copy()}
        inp["patch_N"][1:] = 0.0
        inp["patch_yc"][0] = 0.020 if k % 2 else 0.022
        model.step(inp, H)
    out = model.outputs()
    assert out["yc_mean"] == pytest.approx(0.021, rel=1e-12)
    assert out["yc_std"] == pytest.approx(0.001, rel=1e-9)


def test_regions_follow_the_map_parameters():
    """With vs_12 = 0.5 m/s the patch sliding at 0.4 m/s is in region 1: no paper-method volume
    is left in region 2 (no patch slides at 0.5 .. 0.7 m/s)."""
    def label(patch):
        return 1 if patch.region == 2 and abs(patch.v_slide) < 0.5 else patch.region

    out = run(WearParameters(method=PAPER, wear_from=WEAR_FROM, vs_12=0.5)).outputs()
    _, expected = by_hand(PAPER, label)
    assert expected[1] == 0.0 and out["volume_region"][1] == 0.0
    assert out["volume_region"] == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("method", [PAPER, STRIP])
def test_nothing_worn_gives_zero_statistics(method):
    out = run(WearParameters(method=method, wear_from=10.0)).outputs()
    assert out["volume_archard"] == 0.0
    for name in ("p0_max", "p0_mean", "a_mean", "b_mean", "multi_patch_share", "yc_mean", "yc_std",
                 "gross_slip_time", "volume_gross_slip"):
        assert out[name] == 0.0, name
    assert not out["volume_region"].any()
