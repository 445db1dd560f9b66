"""Local Archard integration over the contact FMU's strips (DESIGN 7.4, method "strip").

The baseline playing Simpack's built-in wear model.  Every used strip slot j of every patch
(MAX_STRIPS slots, patch i in slots i STRIPS_PER_PATCH .. (i + 1) STRIPS_PER_PATCH - 1, unused
slots all zero) wears per passage the depth d_j = k(p_j, v_s,j) W_j / H,
W_j = integral over the strip of p |s| dx (Archard's law in local form, eq. (5) of the paper
integrated along the strip).  In a step the wheel rolls ds; every cell of the circumference the
patch swept gets d_j once per passage at the strip's lateral position.  Laterally a strip
[y_j - w_j/2, y_j + w_j/2] (its own width w_j, strips need not be equally wide) is spread onto
the grid columns by its overlap with each cell, so a column gets the strip's mean depth over the
cell (a value of the cell centre, components.wear.grid); circumferentially partial cells at the
ends of the swept interval get the swept fraction and full revolutions add to every cell, so the
grid's volume is the Archard volume |ds| sum_j d_j w_j exactly (what lies off the tread is
lost), whatever the step.  A strip of zero width carries no volume.
"""

from __future__ import annotations

import math

import numpy as np

from components.wear.archard import JendelMap
from components.wear.grid import TreadGrid


def strip_depths(jendel: JendelMap, strip_work, strip_p, strip_vs) -> np.ndarray:
    """Depth worn by one passage in each strip, d_j = k(p_j, v_s,j) W_j / H, m."""
    k = jendel.coefficient(strip_p, strip_vs)
    return k * np.asarray(strip_work, dtype=float) / jendel.hardness


def strip_volumes(jendel: JendelMap, length: float, strip_w, strip_work, strip_p, strip_vs) -> np.ndarray:
    """Archard volume of each strip slot when the wheel rolls ``length`` (m), |ds| d_j w_j, m^3
    (slots of zero width carry none)."""
    width = np.maximum(np.asarray(strip_w, float), 0.0)
    return length * strip_depths(jendel, strip_work, strip_p, strip_vs) * width


def lateral_depth(grid: TreadGrid, strip_y, strip_depth, strip_width) -> np.ndarray:
    """Depth per passage of each grid column, m: strips spread over the columns by overlap of
    [y_j - w_j/2, y_j + w_j/2] with [c dy, (c+1) dy] (volume kept; what lies off the tread is
    lost).  ``strip_width``: one width per strip, or one for all (m)."""
    dy = grid.dy
    q = np.zeros(grid.n_y)
    widths = np.broadcast_to(np.asarray(strip_width, float), np.shape(strip_y))
    for yj, dj, wj in zip(np.asarray(strip_y, float), np.asarray(strip_depth, float), widths):
        if dj == 0.0 or not wj > 0.0:
            continue
        lo, hi = yj - 0.5 * wj, yj + 0.5 * wj
        c_lo = max(0, math.floor(lo / dy))
        c_hi = min(grid.n_y - 1, math.floor(hi / dy))
        for c in range(c_lo, c_hi + 1):
            overlap = min(hi, (c + 1) * dy) - max(lo, c * dy)
            if overlap > 0.0:
                q[c] += dj * overlap / dy
    return q


def _cover_interval(cover: np.ndarray, grid: TreadGrid, u: float, v: float) -> None:
    """Add the covered fraction of each cell of [u, v], 0 <= u <= v <= circumference."""
    dx = grid.dx
    i1 = min(math.floor(u / dx), grid.n_x - 1)
    i2 = min(math.floor(v / dx), grid.n_x - 1)
    if i1 == i2:
        cover[i1] += (v - u) / dx
        return
    cover[i1] += ((i1 + 1) * dx - u) / dx
    cover[i1 + 1:i2] += 1.0
    cover[i2] += (v - i2 * dx) / dx


def swept_cover(grid: TreadGrid, s_start: float, s_end: float) -> np.ndarray:
    """How often each circumferential cell row was swept by the patch centre rolling from s_start
    to s_end (fractions at the ends, full revolutions included); sums to |ds| / dx."""
    cover = np.zeros(grid.n_x)
    length = abs(s_end - s_start)
    if length == 0.0:
        return cover
    c = grid.circumference
    revolutions = math.floor(length / c)
    cover += revolutions
    rest = length - revolutions * c
    xa = grid.wrap(min(s_start, s_end))
    xb = xa + rest
    if xb <= c:
        _cover_interval(cover, grid, xa, xb)
    else:
        _cover_interval(cover, grid, xa, c)
        _cover_interval(cover, grid, 0.0, xb - c)
    return cover


def strip_step(depth: np.ndarray, grid: TreadGrid, jendel: JendelMap, s_start: float, s_end: float,
               strip_y, strip_w, strip_work, strip_p, strip_vs) -> tuple[float, float]:
    """Add one communication step of local Archard wear of every used strip slot to ``depth``;
    return (Archard volume, volume the grid got), m^3."""
    length = abs(s_end - s_start)
    if length == 0.0:
        return 0.0, 0.0
    width = np.maximum(np.asarray(strip_w, float), 0.0)  # unused slots: zero width and work
    d = strip_depths(jendel, strip_work, strip_p, strip_vs)
    q = lateral_depth(grid, np.asarray(strip_y, float), d, width)
    cover = swept_cover(grid, s_start, s_end)
    rows = np.nonzero(cover)[0]
    depth[rows] += cover[rows, None] * q[None, :]
    return length * float(np.sum(d * width)), length * float(np.sum(q)) * grid.dy
