"""Amplification of one iteration's wear grid by the factor N (paper section 3.5, eq. (7)).

Every variant is a lateral kernel K[o] (weights on column offsets o) applied to every row of the
grid, A[i, c + o] += K[o] W[i, c]; what lands off the tread is lost and counted:

- "none": K = {0: 1};  "linear": K = {0: N} (Simpack's distance factor);
- "normal" (eq. (7)): the sum of N copies of W shifted laterally by y_i ~ N(0, sigma), each
  shift split onto the two neighbouring columns by linear interpolation (sub-cell shifts, volume
  kept); the y_i come from a seeded splitmix64 generator with the Box-Muller transform, specified
  below so that the C kernel draws the very same numbers;
- "gaussian": the expectation of "normal": N times the normal density integrated against the
  linear-interpolation weights, K[o] = N E[max(0, 1 - |Y/dy - o|)], Y ~ N(0, sigma).

The random numbers (components/native/wear.c implements the same):
  state = seed mod 2^64; next: state += 0x9E3779B97F4A7C15, z = state,
  z = (z ^ z >> 30) * 0xBF58476D1CE4E5B9, z = (z ^ z >> 27) * 0x94D049BB133111EB, z ^ z >> 31
  (Steele, Lea and Flood 2014, splitmix64); uniform u = (next >> 11) 2^-53 in [0, 1);
  per pair u1 = 1 - uniform, u2 = uniform, r = sqrt(-2 ln u1):
  z0 = r cos(2 pi u2), z1 = r sin(2 pi u2) (Box and Muller 1958); shifts y = sigma z0, sigma z1, ...
"""

from __future__ import annotations

import math

import numpy as np

from components.wear.grid import TreadGrid

NONE, LINEAR, NORMAL, GAUSSIAN = 0, 1, 2, 3
#: Amplification factor N of one iteration (paper section 4: 100).
N_AMP = 100
#: Standard deviation of the lateral shift of eq. (7), m (A: 1 mm).
SIGMA = 1e-3
_MASK64 = (1 << 64) - 1
#: Half width of the "gaussian" kernel in standard deviations; weights beyond are below 1e-15.
GAUSSIAN_HALF_WIDTH_SIGMAS = 8.0


class SplitMix64:
    """splitmix64 generator (Steele, Lea and Flood 2014), the one the C kernel uses."""

    def __init__(self, seed: int) -> None:
        self.state = int(seed) & _MASK64

    def next_u64(self) -> int:
        self.state = (self.state + 0x9E3779B97F4A7C15) & _MASK64
        z = self.state
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & _MASK64
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & _MASK64
        return z ^ (z >> 31)

    def uniform(self) -> float:
        """Uniform in [0, 1) with 53 random bits."""
        return (self.next_u64() >> 11) * (1.0 / 9007199254740992.0)


def normal_shifts(n: int, sigma: float, seed: int) -> np.ndarray:
    """The N lateral shifts y_i ~ N(0, sigma) of eq. (7), m (Box-Muller on splitmix64)."""
    rng = SplitMix64(seed)
    out = []
    while len(out) < n:
        u1 = 1.0 - rng.uniform()
        u2 = rng.uniform()
        r = math.sqrt(-2.0 * math.log(u1))
        out.append(sigma * (r * math.cos(2.0 * math.pi * u2)))
        out.append(sigma * (r * math.sin(2.0 * math.pi * u2)))
    return np.array(out[:n])


def shift_kernel(shifts: np.ndarray, dy: float) -> dict[int, float]:
    """Lateral kernel of a sum of copies shifted by ``shifts`` (m), each split between the two
    neighbouring columns by linear interpolation."""
    kernel: dict[int, float] = {}
    for y in shifts:
        s = float(y) / dy
        n = math.floor(s)
        f = s - n
        kernel[n] = kernel.get(n, 0.0) + (1.0 - f)
        kernel[n + 1] = kernel.get(n + 1, 0.0) + f
    return kernel


def _ramp_expectation(t: float, sigma: float) -> float:
    """psi(t) = E[max(0, t + Y)] = t Phi(t / sigma) + sigma phi(t / sigma), Y ~ N(0, sigma)."""
    z = t / sigma
    cdf = 0.5 * math.erfc(-z / math.sqrt(2.0))
    pdf = math.exp(-0.5 * z * z) / math.sqrt(2.0 * math.pi)
    return t * cdf + sigma * pdf


def gaussian_kernel(factor: float, sigma: float, dy: float) -> dict[int, float]:
    """Expectation of :func:`shift_kernel` for N = ``factor`` normal shifts: K[o] = N times the
    second difference (psi(c + dy) - 2 psi(c) + psi(c - dy)) / dy at c = -|o| dy (the hat weight
    integrated against the normal density; arguments kept <= dy to avoid cancellation)."""
    if sigma == 0.0:
        return {0: float(factor)}
    half = int(math.ceil(GAUSSIAN_HALF_WIDTH_SIGMAS * sigma / dy)) + 1
    kernel = {}
    for o in range(0, half + 1):
        c = -o * dy
        upper = _ramp_expectation(c + dy, sigma) if o > 0 else dy + _ramp_expectation(-dy, sigma)
        w = (upper - 2.0 * _ramp_expectation(c, sigma) + _ramp_expectation(c - dy, sigma)) / dy
        kernel[o] = factor * w
        kernel[-o] = factor * w
    return kernel


def amplification_kernel(mode: int, factor: int, sigma: float, seed: int, dy: float) -> dict[int, float]:
    """The lateral kernel of amplification ``mode`` (NONE, LINEAR, NORMAL, GAUSSIAN)."""
    if mode == NONE:
        return {0: 1.0}
    if mode == LINEAR:
        return {0: float(factor)}
    if mode == NORMAL:
        return shift_kernel(normal_shifts(factor, sigma, seed), dy)
    if mode == GAUSSIAN:
        return gaussian_kernel(factor, sigma, dy)
    raise ValueError(f"amplification = {mode!r}: must be 0 none, 1 linear, 2 normal or 3 gaussian")


def apply_kernel(depth: np.ndarray, kernel: dict[int, float]) -> np.ndarray:
    """Grid after applying a lateral kernel to every row; off-tread contributions dropped."""
    n_y = depth.shape[1]
    out = np.zeros_like(depth)
    for o, w in kernel.items():
        if w == 0.0 or abs(o) >= n_y:
            continue
        if o >= 0:
            out[:, o:] += w * depth[:, : n_y - o]
        else:
            out[:, : n_y + o] += w * depth[:, -o:]
    return out


def amplify(depth: np.ndarray, grid: TreadGrid, mode: int, factor: int = N_AMP, sigma: float = SIGMA,
            seed: int = 0) -> tuple[np.ndarray, float]:
    """Amplified grid and the volume (m^3) that left the tread laterally."""
    kernel = amplification_kernel(mode, factor, sigma, seed, grid.dy)
    amplified = apply_kernel(depth, kernel)
    columns = np.arange(grid.n_y)
    off_tread = np.zeros(grid.n_y)
    for o, w in kernel.items():
        off_tread += np.where((columns + o < 0) | (columns + o >= grid.n_y), w, 0.0)
    lost = float(np.sum(depth, axis=0) @ off_tread) * grid.cell_area
    return amplified, lost
