"""The paper's wear distribution: contact cells by eq. (1), parabolic depth by eq. (6).

Yu, Zhang and Fottner 2025, sections 3.3.3 and 3.4.2.  At a communication step every contact
patch i (load N_i > 0) is stamped on its own: its equivalent ellipse (semi-axes a_i along x, b_i
along y) is centred at x0 = wheel position on the circumference, y0 = yc_i, and carries the
Archard volume V_i = k(p0_i, v_slide,i) N_i s_i / H with s_i = |v_slide,i| h (eq. (2)).  A cell
is in contact when its point (x, y) satisfies (x - x0)^2 / a^2 + (y - y0)^2 / b^2 <= 1
(eq. (1)); it gets the depth z = 1.5 (1 - rho)^(1/2) V / (pi a b) (eq. (6)), rho the point's
normalised elliptic radius (the paper's d / d_max, 1 on the edge).  The paper takes the cell's
lower-left node as its point; here it is the cell centre, where every cell value belongs
(components.wear.grid), so that a stamp at yc is symmetric about yc.  Over a continuous ellipse this carries
1.5 * 8/15 = 80 % of V; that is the paper's formula and it is kept, the volume it carries is
reported, and a volume-conserving normalisation is an option.
"""

from __future__ import annotations

import math

import numpy as np

from components.wear.archard import JendelMap
from components.wear.grid import TreadGrid

#: Fraction of V that eq. (6) carries over a continuous ellipse: 1.5 * integral of
#: 2 rho (1 - rho)^(1/2) d rho over 0..1 = 1.5 * 8/15.
PAPER_VOLUME_FRACTION = 0.8


def contact_cells(grid: TreadGrid, x0: float, y0: float, a: float, b: float):
    """Cells in contact by eq. (1), searched in the ellipse's bounding box only.

    Returns (i, j, rho): circumferential and lateral cell indices (i wrapped onto the grid) and
    the normalised elliptic radius of each cell's centre.  Cells off the tread are left
    out.
    """
    empty = (np.zeros(0, int), np.zeros(0, int), np.zeros(0))
    if not (a > 0.0 and b > 0.0):
        return empty
    dx, dy = grid.dx, grid.dy
    i_raw = np.arange(math.floor((x0 - a) / dx), math.floor((x0 + a) / dx) + 2)
    i_raw = i_raw[: grid.n_x]
    j_lo = max(0, math.floor((y0 - b) / dy))
    j_hi = min(grid.n_y - 1, math.floor((y0 + b) / dy) + 1)
    if j_hi < j_lo:
        return empty
    j = np.arange(j_lo, j_hi + 1)
    u = ((i_raw + 0.5) * dx - x0) / a
    v = ((j + 0.5) * dy - y0) / b
    rho2 = u[:, None] ** 2 + v[None, :] ** 2
    ii, jj = np.nonzero(rho2 <= 1.0)
    return np.mod(i_raw[ii], grid.n_x), j[jj], np.sqrt(rho2[ii, jj])


def contact_cells_brute_force(grid: TreadGrid, x0: float, y0: float, a: float, b: float):
    """Eq. (1) tested at the centre of every cell of the grid, taken at its periodic images next
    to x0: the reference for :func:`contact_cells`."""
    dx, dy = grid.dx, grid.dy
    found = []
    for i in range(grid.n_x):
        for wrap in (-1, 0, 1):
            u = ((i + wrap * grid.n_x + 0.5) * dx - x0) / a
            for j in range(grid.n_y):
                v = ((j + 0.5) * dy - y0) / b
                rho2 = u * u + v * v
                if rho2 <= 1.0:
                    found.append((i, j, math.sqrt(rho2)))
    found.sort()
    if not found:
        return np.zeros(0, int), np.zeros(0, int), np.zeros(0)
    i, j, rho = zip(*found)
    return np.array(i), np.array(j), np.array(rho)


def parabolic_depth(rho: np.ndarray, volume: float, a: float, b: float) -> np.ndarray:
    """Wear depth of the cells at normalised elliptic radius rho, m (paper eq. (6))."""
    return 1.5 * np.sqrt(np.maximum(1.0 - rho, 0.0)) * volume / (math.pi * a * b)


def stamp_positions(s_start: float, s_end: float, a: float) -> np.ndarray:
    """Rolled distances at which a step's wear is stamped: the step's end when the wheel rolled
    at most a, else ceil(|ds| / a) points evenly along the path, ending at s_end, so that
    consecutive ellipses overlap as they did at the paper's short time steps."""
    ds = s_end - s_start
    n = 1 if abs(ds) <= a else int(math.ceil(abs(ds) / a))
    return s_start + ds * (np.arange(1, n + 1) / n)


def stamp(depth: np.ndarray, grid: TreadGrid, x0: float, y0: float, a: float, b: float,
          volume: float, volume_conserving: bool = False) -> float:
    """Add one eq. (6) stamp of Archard volume ``volume`` centred at (x0, y0) to ``depth``;
    return the volume the grid got, m^3.  With ``volume_conserving`` the stamp is rescaled to
    carry exactly ``volume``."""
    i, j, rho = contact_cells(grid, grid.wrap(x0), y0, a, b)
    if i.size == 0 or volume <= 0.0:
        return 0.0
    z = parabolic_depth(rho, volume, a, b)
    carried = float(np.sum(z)) * grid.cell_area
    if volume_conserving and carried > 0.0:
        z = z * (volume / carried)
        carried = volume
    np.add.at(depth, (i, j), z)
    return carried


def patch_volumes(jendel: JendelMap, h: float, patch_N, patch_a, patch_b, patch_p0, patch_v_slide) -> np.ndarray:
    """Archard volume of each patch in a step of length h (s), V_i = k(p0_i, v_slide,i) N_i
    |v_slide,i| h / H (eq. (2)), m^3; 0 for patches with N <= 0 (unused slots), a zero semi-axis
    or no sliding."""
    volumes = np.zeros(len(patch_N))
    for i, (normal_force, a, b, p0, v_slide) in enumerate(zip(patch_N, patch_a, patch_b, patch_p0, patch_v_slide)):
        sliding = abs(v_slide) * h
        if a > 0.0 and b > 0.0 and normal_force > 0.0 and sliding > 0.0:
            volumes[i] = jendel.volume(normal_force, sliding, p0, v_slide)
    return volumes


def paper_step(depth: np.ndarray, grid: TreadGrid, jendel: JendelMap, h: float, s_start: float, s_end: float,
               patch_N, patch_yc, patch_a, patch_b, patch_p0, patch_v_slide,
               volume_conserving: bool = False) -> tuple[float, float]:
    """Add one communication step of length h (s) of every patch's eq. (6) stamps to ``depth``
    along the rolled path s_start .. s_end (each patch at its own yc with its own a, b and
    sub-positions no more than its a apart); return (Archard volume, volume the grid got), m^3.
    Patches with N <= 0 (unused slots), a zero semi-axis or no sliding wear nothing."""
    archard = got = 0.0
    volumes = patch_volumes(jendel, h, patch_N, patch_a, patch_b, patch_p0, patch_v_slide)
    for volume, yc, a, b in zip(volumes, patch_yc, patch_a, patch_b):
        if volume == 0.0:
            continue
        positions = stamp_positions(s_start, s_end, a)
        share = volume / positions.size
        for s in positions:
            got += stamp(depth, grid, s, yc, a, b, share, volume_conserving)
        archard += volume
    return archard, got
