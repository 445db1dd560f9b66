"""The unrolled wheel tread as a grid of cells (paper section 3.3.2, Fig. 3).

x runs along the circumference (0 .. 2 pi R0, periodic), y across the tread (0 .. tread_width).
Cell (i, j) spans [i dx, (i+1) dx) x [j dy, (j+1) dy) and is named by its lower-left node
(i dx, j dy); its value is the wear depth z of that node, and the grid's volume is
sum(z) dx dy.  The cell edges are the nominal ``cell`` size adjusted so that whole cells tile
the circumference and the tread: n_x = round(2 pi R0 / cell), n_y = round(tread_width / cell).

The transverse profile points y_k = k tread_width / (TREAD_POINTS - 1) are read from the cell
whose lower-left node is at or just below y_k (the last point from the last cell): with the
default 1 mm grid on a 60 mm tread the profile points are exactly the grid nodes.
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

#: Relative tolerance that keeps a profile point lying on a node in the cell above it.
_NODE_TOLERANCE = 1e-9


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

    def profile_columns(self) -> np.ndarray:
        """Grid column read for each profile point y_k (module docstring)."""
        k = np.arange(TREAD_POINTS)
        cols = np.floor(k * (self.n_y / (TREAD_POINTS - 1)) + _NODE_TOLERANCE).astype(int)
        return np.minimum(cols, self.n_y - 1)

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
