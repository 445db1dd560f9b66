"""The runner's combination of the chunks' contact position statistics (orchestrator.runner
_combine: yc_mean weighted by the chunks' Archard volume, yc_std pooled from each chunk's mean
and deviation) equals the statistics of one wear model that saw every chunk's steps."""

from __future__ import annotations

import numpy as np
import pytest

from components.variables import MAX_PATCHES
from components.wear.contact_stats import ContactStatistics
from orchestrator.runner import _pooled_std, _volume_weighted


def _steps(rng, n, centre):
    for _ in range(n):
        volume = np.where(rng.random(MAX_PATCHES) < 0.6, rng.random(MAX_PATCHES) * 1e-12, 0.0)
        yc = centre + rng.normal(0.0, 1e-3, MAX_PATCHES)
        yield volume, yc


def _add(stats, volume, yc):
    n = (volume > 0).astype(float)
    stats.add(volume, np.ones(MAX_PATCHES, int), volume, n, n, n, n, yc)


def test_pooled_chunks_equal_one_run_over_all_steps():
    rng = np.random.default_rng(3)
    whole = ContactStatistics()
    outs = []
    for centre, n in ((0.029, 40), (0.031, 25), (0.0305, 60)):  # chunks whose contact sat at different places
        chunk = ContactStatistics()
        for volume, yc in _steps(rng, n, centre):
            _add(chunk, volume, yc)
            _add(whole, volume, yc)
        outs.append({**chunk.outputs(), "volume_archard": chunk.volume})
    expected = whole.outputs()
    mean = _volume_weighted(outs, "yc_mean")
    assert mean == pytest.approx(expected["yc_mean"], rel=1e-12)
    assert _pooled_std(outs, mean) == pytest.approx(expected["yc_std"], rel=1e-9)
    assert expected["yc_std"] > max(o["yc_std"] for o in outs)  # the chunks' different centres widen it
