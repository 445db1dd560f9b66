"""The report's profile-evolution plot (coloured by real cycles, with a colour bar) and the
paper's stages shaded on Fig. 8 (DESIGN 9)."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402
from matplotlib import colormaps  # noqa: E402

from orchestrator.report import plot_profile_evolution, shade_paper_stages  # noqa: E402

Y = np.linspace(0.0, 0.060, 61)
#: Real cycles after each iteration: uneven, as when max_update lowers N in iteration 2.
CYCLES = {0: 0, 1: 10_000, 2: 15_000, 3: 30_000}


def _profiles() -> pd.DataFrame:
    rows = []
    for it, cycles in CYCLES.items():
        wear = 1e-4 * it * np.exp(-((Y - 0.030) / 0.005) ** 2)
        rows += [{"variant": "update", "iteration": it, "wheel": "front", "real_cycles": cycles, "y": y,
                  "wheel_dr": w, "wear": w} for y, w in zip(Y, wear)]
    return pd.DataFrame(rows)


@pytest.fixture
def ax():
    fig, ax = plt.subplots()
    yield ax
    plt.close(fig)


def test_each_curve_is_coloured_by_its_real_cycles_on_a_labelled_colour_bar(ax):
    g = _profiles()
    bar = plot_profile_evolution(ax, g, "front")
    assert bar.ax.get_ylabel() == "real work cycles"
    assert (bar.mappable.norm.vmin, bar.mappable.norm.vmax) == (0.0, 30_000.0)
    lines = ax.get_lines()
    assert len(lines) == 3  # the new wheel (iteration 0) is not drawn
    viridis = colormaps["viridis"]
    # by cycles, 15,000 of 30,000 is the middle of the scale (by iteration count it would be 2/3)
    for line, cycles in zip(lines, (10_000, 15_000, 30_000)):
        assert line.get_color() == pytest.approx(viridis(cycles / 30_000))
    last = g[g["iteration"] == 3]
    np.testing.assert_array_equal(lines[-1].get_ydata(), -last["wear"].to_numpy() * 1e3)
    np.testing.assert_array_equal(lines[-1].get_xdata(), last["y"].to_numpy() * 1e3)
    assert ax.get_legend() is None


def test_the_plot_can_show_the_profile_column_instead_of_the_wear(ax):
    plot_profile_evolution(ax, _profiles(), "front", depth="wheel_dr")
    assert "radius loss of the profile" in ax.get_ylabel()


@pytest.mark.parametrize("last, spans", [
    (80_000.0, [(0.0, 3.0), (3.0, 7.0), (7.0, 8.0)]),
    (20_000.0, [(0.0, 2.0)]),
    (50_000.0, [(0.0, 3.0), (3.0, 5.0)]),
])
def test_the_paper_stages_are_shaded_up_to_the_last_cycle(ax, last, spans):
    shade_paper_stages(ax, last, 1e4)
    patches = ax.patches
    assert len(patches) == len(spans)
    for patch, (lo, hi) in zip(patches, spans):
        x = patch.get_patch_transform().transform(patch.get_path().vertices)[:, 0]  # Rectangle or Polygon
        assert (float(np.min(x)), float(np.max(x))) == pytest.approx((lo, hi))
    labels = [p.get_label() for p in patches]
    assert labels[0] == "paper stage I: 0 - 30,000 cycles"
    if len(labels) == 3:
        assert labels[2] == "paper stage III: above 70,000 cycles"
