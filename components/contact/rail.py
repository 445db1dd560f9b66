"""The 60E1 (UIC60) rail head built from its arcs (EN 13674-1; DESIGN 6.1).

Coordinates: y lateral from the rail centre line, z downward from the crown, both in m.  The
head is symmetric in y; from the crown outwards it is made of

    R300 centred (0, 300 mm)            for |y| <= 10.50 mm
    R80  centred (7.700, 80.135 mm)     for 10.50 .. 25.99 mm
    R13  centred (23.016, 14.909 mm)    for 25.99 .. 36.00 mm
    the flank, inclined 1:20 (dy/dz), tangent to R13, below

Consecutive arcs join tangentially (centre spacings 300 - 80 = 220 mm and 80 - 13 = 67 mm, to
the 0.001 mm of the published centres; here the centre depths are set to make them exactly
tangent).  The flank starts where R13 has the slope dz/dy = 20.  ``data/rail_60E1_head_points.csv`` (the Manchester benchmark profile) checks
the arcs.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

#: (radius, centre y) of the head arcs from the crown outwards, m (EN 13674-1 60E1).
_ARC_RADII_CENTRES = ((0.300, 0.0), (0.080, 0.0077), (0.013, 0.023016))
#: Flank inclination dy/dz (1:20).
FLANK_INCLINATION = 1.0 / 20.0
#: Half of the head width (72.0 mm): a contact farther out is beyond the rail head.
HEAD_HALF_WIDTH = 0.036

_POINTS_CSV = Path(__file__).with_name("data") / "rail_60E1_head_points.csv"


def _tangent_arcs() -> tuple[tuple[float, float, float], ...]:
    """(radius, centre y, centre z) of the arcs, each centre depth set so that the arc touches
    the previous one internally; this moves the published centres (80.135, 14.909 mm) by less
    than 0.001 mm and makes z(y) continuously differentiable."""
    arcs = [(0.300, 0.0, 0.300)]
    for radius, centre_y in _ARC_RADII_CENTRES[1:]:
        r_prev, y_prev, z_prev = arcs[-1]
        arcs.append((radius, centre_y, z_prev - math.sqrt((r_prev - radius) ** 2 - (centre_y - y_prev) ** 2)))
    return tuple(arcs)


#: (radius, centre y, centre z) of the head arcs (m).
ARCS = _tangent_arcs()


def _tangent_point(inner: tuple[float, float, float], outer: tuple[float, float, float]) -> float:
    """|y| where two internally tangent arcs touch: on the line of centres, r1 from the first."""
    (r1, y1, z1), (r2, y2, z2) = inner, outer
    return y1 + r1 * (y2 - y1) / (r1 - r2)


#: |y| of the joints R300/R80, R80/R13 and R13/flank (m).
JOINTS = (
    _tangent_point(ARCS[0], ARCS[1]),
    _tangent_point(ARCS[1], ARCS[2]),
    ARCS[2][1] + ARCS[2][0] / math.sqrt(1.0 + FLANK_INCLINATION**2),
)
#: z of the flank's upper end (m).
FLANK_TOP_Z = ARCS[2][2] - math.sqrt(ARCS[2][0] ** 2 - (JOINTS[2] - ARCS[2][1]) ** 2)


def _pieces(y_abs: np.ndarray) -> np.ndarray:
    """Index of the head piece (0 R300, 1 R80, 2 R13, 3 flank) at |y|."""
    return np.searchsorted(np.asarray(JOINTS), y_abs, side="left")


def _arc_values(y_abs: np.ndarray, piece: np.ndarray):
    radius = np.choose(np.minimum(piece, 2), [a[0] for a in ARCS])
    centre_y = np.choose(np.minimum(piece, 2), [a[1] for a in ARCS])
    centre_z = np.choose(np.minimum(piece, 2), [a[2] for a in ARCS])
    u = y_abs - centre_y
    root = np.sqrt(np.maximum(radius * radius - u * u, 0.0))
    return radius, u, root, centre_z


def rail_z(y) -> np.ndarray | float:
    """Depth z (m, down from the crown) of the head surface at lateral position y (m)."""
    y_abs = np.abs(np.asarray(y, dtype=float))
    piece = _pieces(y_abs)
    radius, u, root, centre_z = _arc_values(y_abs, piece)
    z = np.where(piece < 3, centre_z - root, FLANK_TOP_Z + (y_abs - JOINTS[2]) / FLANK_INCLINATION)
    return z if z.ndim else float(z)


def rail_slope(y) -> np.ndarray | float:
    """dz/dy of the head surface (positive where the surface falls away towards +y)."""
    y_arr = np.asarray(y, dtype=float)
    y_abs = np.abs(y_arr)
    piece = _pieces(y_abs)
    radius, u, root, _ = _arc_values(y_abs, piece)
    slope_abs = np.where(piece < 3, u / np.where(root > 0.0, root, 1.0), 1.0 / FLANK_INCLINATION)
    slope = np.sign(y_arr) * slope_abs
    return slope if slope.ndim else float(slope)


def rail_second_derivative(y) -> np.ndarray | float:
    """d^2z/dy^2 of the head surface (1/m): r^2 / root^3 on an arc, 0 on the flank."""
    y_abs = np.abs(np.asarray(y, dtype=float))
    piece = _pieces(y_abs)
    radius, u, root, _ = _arc_values(y_abs, piece)
    second = np.where(piece < 3, radius * radius / np.where(root > 0.0, root, 1.0) ** 3, 0.0)
    return second if second.ndim else float(second)


def rail_curvature(y) -> np.ndarray | float:
    """Transverse curvature of the head (1/m, convex positive): 1/R of the arc, 0 on the flank."""
    y_abs = np.abs(np.asarray(y, dtype=float))
    piece = _pieces(y_abs)
    curvature = np.where(piece < 3, 1.0 / np.choose(np.minimum(piece, 2), [a[0] for a in ARCS]), 0.0)
    return curvature if curvature.ndim else float(curvature)


def rail_radius(y) -> np.ndarray | float:
    """Transverse radius of the head (m): 0.300, 0.080, 0.013, or inf on the flank."""
    curvature = np.asarray(rail_curvature(y))
    with np.errstate(divide="ignore"):
        radius = np.where(curvature > 0.0, 1.0 / np.where(curvature > 0.0, curvature, 1.0), np.inf)
    return radius if radius.ndim else float(radius)


def measured_head_points() -> np.ndarray:
    """The 60E1 head points of the package's CSV as an (n, 2) array of (y, z) in m."""
    lines = [line for line in _POINTS_CSV.read_text().splitlines() if line and not line.startswith("#")]
    rows = np.array([[float(v) for v in line.split(",")] for line in lines[1:]])
    return rows * 1e-3


__all__ = [
    "ARCS",
    "FLANK_INCLINATION",
    "HEAD_HALF_WIDTH",
    "JOINTS",
    "FLANK_TOP_Z",
    "rail_z",
    "rail_slope",
    "rail_second_derivative",
    "rail_curvature",
    "rail_radius",
    "measured_head_points",
]
