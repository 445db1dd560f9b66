"""The unrolled wheel tread as a grid of cells (paper section 3.3.2, Fig. 3).

x runs along the circumference (0 .. 2 pi R0, periodic), y across the tread (0 .. tread_width).
Cell (i, j) spans [i dx, (i+1) dx) x [j dy, (j+1) dy) and is named by its lower-left node
(i dx, j dy), as in the paper; its value is the wear depth z of the cell, which belongs to the
cell's centre ((i + 1/2) dx, (j + 1/2) dy): the strip method puts the cell's mean depth there
(overlap of a strip with the cell), the paper method evaluates eq. (1) and (6) there.  The
grid's volume is sum(z) dx dy.  The cell edges are the nominal ``cell`` size adjusted so that
whole cells tile the circumference and the tread: n_x = round(2 pi R0 / cell),
n_y = round(tread_width / cell).

The transverse profile points y_k = k tread_width / (TREAD_POINTS - 1) are read from the column
values by linear interpolation between the two nearest column centres (constant beyond the
outermost centres, i.e. within half a cell of a tread edge).  With the default 1 mm grid on a
60 mm tread the y_k are the cell edges, y_k = k mm reads the mean of columns k - 1 and k, and
the trapezoidal integral of the profile over the y_k is exactly the grid's volume per unit
length of circumference, its centroid exactly the columns' centroid (tested).

Position semantics of the paper's Table 1: the paper tests eq. (1) at the lower-left node and
reports the lateral position of the deepest node; a stamp centred at yc = 30.00 mm has its
deepest node at 30.00 mm.  Here the same stamp is symmetric about 30.00 mm on the column centres
(29.5 and 30.5 mm equally deep), and its profile read at the y_k peaks at y_k = 30.00 mm: the
positions in our Table 1 are profile points y_k, comparable to the paper's node positions.
``depth_max_y`` is the vertex of the parabola through the deepest column and its neighbours
(``TreadGrid.peak_position``): 30.00 mm for that stamp, as in the paper.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from components.crane_params import R0, TREAD_WIDTH
from components.variables import TREAD_POINTS

#: Nominal edge of the tread grid's cells, m: 1 x 1 mm (paper section 3.3.2).
CELL = 1e-3


def profile_positions(tread_width: float) -> np.ndarray:
    """Tread positions y_k = k tread_width / (TREAD_POINTS - 1) of the profile points, m."""
    return np.linspace(0.0, tread_width, TREAD_POINTS)


@dataclass(frozen=True)
class TreadGrid:
    """Geometry of the tread grid of one wheel."""

    R0: float = R0
    tread_width: float = TREAD_WIDTH
    cell: float = CELL

    def __post_init__(self) -> None:
        problems = []
        if not (self.R0 > 0.0 and math.isfinite(self.R0)):
            problems.append(f"R0 = {self.R0!r}: the wheel radius must be positive and finite")
        if not (self.tread_width > 0.0 and math.isfinite(self.tread_width)):
            problems.append(f"tread_width = {self.tread_width!r}: must be positive and finite")
        if not (self.cell > 0.0 and math.isfinite(self.cell)):
            problems.append(f"cell = {self.cell!r}: the cell size must be positive and finite")
        elif not problems and (self.cell > self.tread_width or self.cell > self.circumference):
            problems.append(f"cell = {self.cell!r}: larger than the tread width or the circumference")
        if problems:
            raise ValueError("; ".join(problems))

    @property
    def circumference(self) -> float:
        return 2.0 * math.pi * self.R0

    @property
    def n_x(self) -> int:
        return max(1, int(round(self.circumference / self.cell)))

    @property
    def n_y(self) -> int:
        return max(1, int(round(self.tread_width / self.cell)))

    @property
    def dx(self) -> float:
        return self.circumference / self.n_x

    @property
    def dy(self) -> float:
        return self.tread_width / self.n_y

    @property
    def shape(self) -> tuple[int, int]:
        return (self.n_x, self.n_y)

    @property
    def cell_area(self) -> float:
        return self.dx * self.dy

    def zeros(self) -> np.ndarray:
        return np.zeros(self.shape)

    def profile_positions(self) -> np.ndarray:
        """Tread positions y_k of the transverse profile points, m."""
        return profile_positions(self.tread_width)

    def column_centres(self) -> np.ndarray:
        """Lateral position (j + 1/2) dy of the centre of each grid column, m."""
        return (np.arange(self.n_y) + 0.5) * self.dy

    def profile_weights(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(lo, hi, w): profile point y_k reads (1 - w) v[lo] + w v[hi] from column values v,
        linear between the column centres, constant beyond the outermost ones (module docstring);
        components/native/wear.c uses the same formula."""
        t = self.profile_positions() / self.dy - 0.5
        lo = np.clip(np.floor(t), 0, max(self.n_y - 2, 0)).astype(int)
        hi = np.minimum(lo + 1, self.n_y - 1)
        w = np.clip(t - lo, 0.0, 1.0) if self.n_y > 1 else np.zeros_like(t)
        return lo, hi, w

    def at_profile_points(self, column_values: np.ndarray) -> np.ndarray:
        """Column values (one per grid column, at the column centres) read at the profile points
        y_k by linear interpolation (module docstring)."""
        v = np.asarray(column_values, dtype=float)
        lo, hi, w = self.profile_weights()
        return (1.0 - w) * v[lo] + w * v[hi]

    def peak_position(self, column_values: np.ndarray) -> float:
        """Tread position of the largest column value, m: the vertex of the parabola through the
        deepest column and its two neighbours (at their centres), within half a cell of the
        deepest column's centre; the centre itself at a tread edge or without curvature.  It is
        continuous where two columns tie (both give their common edge)."""
        v = np.asarray(column_values, dtype=float)
        c = int(np.argmax(v))
        centre = (c + 0.5) * self.dy
        if c == 0 or c == self.n_y - 1:
            return centre
        curvature = v[c - 1] - 2.0 * v[c] + v[c + 1]
        if not curvature < 0.0:
            return centre
        offset = 0.5 * (v[c - 1] - v[c + 1]) / curvature
        return centre + min(0.5, max(-0.5, offset)) * self.dy

    def wrap(self, x: float) -> float:
        """Circumferential position x mod the circumference, in [0, 2 pi R0)."""
        c = self.circumference
        xw = x - c * math.floor(x / c)
        return xw - c if xw >= c else xw

    def volume(self, depth: np.ndarray) -> float:
        """Worn volume of a depth grid, m^3."""
        return float(np.sum(depth)) * self.cell_area


def write_grid(path: str | Path, depth: np.ndarray) -> None:
    """Write a depth grid as .npy (format 1.0, little-endian float64, C order), as the FMU does."""
    np.save(Path(path), np.ascontiguousarray(depth, dtype="<f8"), allow_pickle=False)


def read_grid(path: str | Path, grid: TreadGrid | None = None) -> np.ndarray:
    """Read a depth grid written by the wear FMU (shape (n_x, n_y), m); check its shape when the
    grid geometry is given."""
    depth = np.load(Path(path), allow_pickle=False)
    if depth.ndim != 2 or depth.dtype != np.float64:
        raise ValueError(f"{path}: expected a 2-D float64 wear grid, got {depth.dtype} of shape {depth.shape}")
    if grid is not None and depth.shape != grid.shape:
        raise ValueError(f"{path}: grid shape {depth.shape} does not match the tread grid {grid.shape}")
    return depth
