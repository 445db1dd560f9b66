"""Worn-profile update (paper section 3.5; DESIGN 7.7).

Wear is taken as uniform around the circumference for the profile (Braghin et al. 2006): the new
radius loss is the old one plus the circumferential mean of the amplified wear, optionally
smoothed laterally by a triangular window that keeps the volume and inverts no wavelength.  The circumferential maximum
minus the mean is kept as the out-of-roundness.  Braghin et al. recommend updates of at most
0.1 mm; a larger one is flagged.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from components.wear.grid import TreadGrid

#: Largest recommended deepening of the profile in one update, m (Braghin et al. 2006).
UPDATE_LIMIT = 1e-4


def smoothing_half_width(grid: TreadGrid, window: float) -> int:
    """Half width h (columns) of the smoothing window of length ``window`` (m): 2h + 1 columns."""
    if window < 0.0:
        raise ValueError(f"smoothing = {window!r}: the window length must be >= 0 (m)")
    h = int(round(window / (2.0 * grid.dy)))
    if h > grid.n_y - 1:
        raise ValueError(f"smoothing = {window!r}: the window is wider than the tread ({grid.tread_width} m)")
    return h


def smoothing_weights(half_width: int) -> np.ndarray:
    """The triangular (Bartlett) window over 2h + 1 columns, offsets -h..h: (L - |o|) / L^2,
    L = h + 1; the moving average over L columns applied twice.

    Its transfer function is the Fejer kernel (sin(pi f L) / (L sin(pi f)))^2 >= 0, so the
    smoothing damps every lateral wavelength and inverts none.  A moving average over 2h + 1
    columns (used before) has negative lobes: over 7 columns of 1 mm it turns a 5 mm ripple
    of the wear increment round (gain -0.23), and since the contact wears a rippled tread's
    crests, that inversion deepens its grooves every update: the life's tread grew a 5 mm
    ripple of 0.5 mm from 133,000 cycles, with p0 to 12 GPa on the crests (DESIGN 7.7)."""
    length = half_width + 1
    return (length - np.abs(np.arange(-half_width, half_width + 1))) / float(length * length)


def smooth(profile: np.ndarray, half_width: int) -> np.ndarray:
    """The triangular window of ``smoothing_weights`` over 2h + 1 columns, mirrored at the tread
    edges (half-sample symmetric).

    The operator is symmetric and its rows sum to one, so its columns do too: the volume is kept.
    With the mirror it is diagonal in the cosine basis (DCT-II) with the window's transfer
    function as eigenvalues, all in [0, 1]: a contraction that inverts no mode."""
    if half_width == 0:
        return np.array(profile, dtype=float)
    n = profile.size
    out = np.zeros(n)
    idx = np.arange(n)
    for o, weight in zip(range(-half_width, half_width + 1), smoothing_weights(half_width)):
        j = idx + o
        j = np.where(j < 0, -1 - j, np.where(j >= n, 2 * n - 1 - j, j))
        out += weight * profile[j]
    return out


@dataclass(frozen=True)
class ProfileUpdate:
    """Result of one profile update."""

    wheel_dr_new: np.ndarray
    out_of_roundness: float
    exceeds_limit: bool


def profile_update(grid: TreadGrid, amplified: np.ndarray, wheel_dr: np.ndarray,
                   smoothing: float = 0.0) -> ProfileUpdate:
    """New radius loss at the profile points y_k from an amplified wear grid (DESIGN 7.7): the
    smoothed column means read at the y_k from the column centres (``TreadGrid.at_profile_points``)."""
    wheel_dr = np.asarray(wheel_dr, dtype=float)
    mean = amplified.mean(axis=0)
    out_of_roundness = float(np.max(amplified.max(axis=0) - mean))
    smoothed = smooth(mean, smoothing_half_width(grid, smoothing))
    new = wheel_dr + grid.at_profile_points(smoothed)
    return ProfileUpdate(new, out_of_roundness, bool(np.max(new - wheel_dr) > UPDATE_LIMIT))


def combine_chunks(wheel_dr, chunk_profiles) -> np.ndarray:
    """Profile after an iteration run in chunks (same seed): wheel_dr plus the sum over chunks of
    (wheel_dr_new - wheel_dr), exact because amplification and smoothing are linear (DESIGN 3.6).
    Out-of-roundness is a maximum and does not combine this way: sum the chunks' grids for it."""
    wheel_dr = np.asarray(wheel_dr, dtype=float)
    increments = [np.asarray(p, dtype=float) - wheel_dr for p in chunk_profiles]
    if any(inc.shape != wheel_dr.shape for inc in increments):
        raise ValueError(f"chunk_profiles: every profile needs {wheel_dr.size} points")
    return wheel_dr + np.sum(increments, axis=0) if increments else wheel_dr.copy()
