"""``cranewear compare RESULTS...`` on synthetic results folders whose curves are known lines:
the depth at common cycle counts is the line's value there (between iterations too), the ratio
to the first study is the ratio of the slopes, the labels are the studies' names, variants and
the N their iterations ran with; bad folders are listed each with its problem, nothing written."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from orchestrator.compare import common_cycles, read_curves, write_comparison
from orchestrator.engine.errors import ConfigError
from support import cranewear, synthetic_results


def _line(rate_mm_per_1e4: float, cycles) -> np.ndarray:
    return rate_mm_per_1e4 * 1e-3 * np.asarray(cycles, float) / 1e4


@pytest.fixture
def folders(tmp_path):
    """brute force: 0.3 mm / 1e4 cycles every 100 cycles to 24,000; amplified: 0.66 (update, N
    capped to 14-22) and 0.9 (no update) mm / 1e4 cycles at uneven real cycles to 30,000."""
    brute_cycles = np.arange(0, 241) * 100.0
    brute = synthetic_results(tmp_path / "brute", {"update": _line(0.3, brute_cycles)}, brute_cycles,
                              name="brute_force", amplification="none", n_amp=1)
    amp_cycles = np.array([0.0, 2200.0, 5000.0, 6400.0, 11_000.0, 17_000.0, 23_500.0, 30_000.0])
    amplified = synthetic_results(tmp_path / "paper", {"update": _line(0.66, amp_cycles),
                                                       "no_update": _line(0.9, amp_cycles)}, amp_cycles,
                                  name="paper", n_amp=np.array([22, 28, 14, 46, 60, 65, 65]))
    return brute, amplified


def test_depths_at_common_cycles_and_ratios_to_the_first(folders, tmp_path):
    out = tmp_path / "cmp"
    md = write_comparison(folders, out)
    table = pd.read_csv(out / "compare.csv")
    assert (out / "compare.png").stat().st_size > 0
    cycles = np.sort(table["real_cycles"].unique())
    assert cycles[-1] <= 24_000 and {10_000.0, 20_000.0} <= set(cycles)  # the common range, with the marks
    assert len(cycles) >= 8
    labels = list(dict.fromkeys(table["label"]))
    assert labels == ["brute_force: with update, none N = 1", "paper: with update, normal N = 14-65",
                      "paper: without update, normal N = 14-65"]
    for label, rate in zip(labels, (0.3, 0.66, 0.9)):
        g = table[table["label"] == label].sort_values("real_cycles")
        np.testing.assert_allclose(g["depth_max_mm"], _line(rate, g["real_cycles"]) * 1e3, rtol=1e-12)
        np.testing.assert_allclose(g["ratio_to_first"], rate / 0.3, rtol=1e-12)
    text = md.read_text()
    assert "| 10,000 | 0.3 | 0.66 (2.2) | 0.9 (3) |" in text
    assert "| 20,000 | 0.6 | 1.32 (2.2) | 1.8 (3) |" in text


def test_common_cycles_are_round_and_inside_every_curve(folders):
    curves = read_curves(folders)
    cycles = common_cycles(curves)
    assert cycles[0] > 0 and cycles[-1] <= min(c.cycles[-1] for c in curves)
    # 24,000 common cycles: 2,000 apart (1, 2 or 5 times a power of ten, at least 10 points), the marks on it
    np.testing.assert_array_equal(cycles, np.arange(1, 13) * 2000.0)


def test_short_curves_are_read_at_whole_cycles(tmp_path):
    cycles = np.array([0.0, 2.0, 4.0, 6.0, 8.0])
    short = [synthetic_results(tmp_path / n, {"update": _line(r, cycles)}, cycles, name=n, n_amp=1)
             for n, r in (("a", 0.8), ("b", 0.4))]
    np.testing.assert_array_equal(common_cycles(read_curves(short)), np.arange(1.0, 9.0))


def test_bad_folders_are_each_named_and_nothing_is_written(folders, tmp_path):
    (tmp_path / "a_file").write_text("x")
    (tmp_path / "empty").mkdir()
    bad = [str(folders[0]), str(tmp_path / "missing"), str(tmp_path / "a_file"), str(tmp_path / "empty")]
    with pytest.raises(ConfigError) as info:
        read_curves(bad)
    assert [p.split(": ", 1)[0] for p in info.value.problems] == bad[1:]
    done = cranewear("compare", *bad, "--out", str(tmp_path / "cmp"), cwd=tmp_path)
    assert done.returncode == 2
    for text in ("missing: no such folder", "a_file: not a folder", "empty: no iterations.parquet"):
        assert text in done.stderr
    assert not (tmp_path / "cmp").exists()


def test_cranewear_compare_writes_the_plot_and_the_tables(folders, tmp_path):
    done = cranewear("compare", *map(str, folders), "--out", str(tmp_path / "cmp"), "--wheel", "rear", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert all((tmp_path / "cmp" / f).exists() for f in ("compare.png", "compare.md", "compare.csv"))
    assert "rear wheel" in (tmp_path / "cmp" / "compare.md").read_text()
