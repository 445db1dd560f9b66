"""One wear FMU instance in Python: the oracle of components/native/wear.c.

It accumulates the run's wear grid step by step (method "paper" or "strip") and computes the
outputs of DESIGN 3.5 from it: unamplified depths and profiles, the amplified and smoothed
profile update (eq. (7) with ``sigma``, or with ``sigma_measured`` the run's own ``yc_std`` as it
stands when read), out-of-roundness and the volumes; besides, what the contact did in the wearing
steps (``contact_stats``: volume per Jendel region, peak pressures, patch sizes).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

import numpy as np

from components.variables import EVENT_TOLERANCE, MAX_PATCHES, MAX_STRIPS, TREAD_POINTS, start_values
from components.wear import VARIABLES
from components.wear.amplify import amplify
from components.wear.archard import JendelMap
from components.wear.contact_stats import ContactStatistics, strip_volumes_by_patch
from components.wear.grid import TreadGrid
from components.wear.paper import paper_step, patch_volumes
from components.wear.profile import profile_update, smoothing_half_width
from components.wear.strip import strip_step, strip_volumes

PAPER, STRIP = 0, 1
#: The FMU's parameter start values: the defaults of WearParameters.
_START = start_values(VARIABLES)
SCALAR_INPUTS = ("s_roll", "V")
#: Per contact patch (MAX_PATCHES slots; N = 0: no patch).
PATCH_INPUTS = ("patch_N", "patch_yc", "patch_a", "patch_b", "patch_p0", "patch_v_slide")
#: Per strip (MAX_STRIPS slots, patch i in slots i STRIPS_PER_PATCH ..; unused slots all zero).
STRIP_INPUTS = ("strip_y", "strip_w", "strip_work", "strip_p", "strip_vs")


@dataclass(frozen=True)
class WearParameters:
    """Parameters of the wear FMU (names and defaults of its variable table)."""

    method: int = _START["method"]
    hardness: float = _START["hardness"]
    k1: float = _START["k1"]
    k2: float = _START["k2"]
    k3: float = _START["k3"]
    k4: float = _START["k4"]
    vs_12: float = _START["vs_12"]
    vs_23: float = _START["vs_23"]
    p_ratio: float = _START["p_ratio"]
    cell: float = _START["cell"]
    R0: float = _START["R0"]
    tread_width: float = _START["tread_width"]
    amplification: int = _START["amplification"]
    N_amp: int = _START["N_amp"]
    sigma: float = _START["sigma"]
    sigma_measured: bool = _START["sigma_measured"]
    seed: int = _START["seed"]
    smoothing: float = _START["smoothing"]
    volume_conserving: bool = _START["volume_conserving"]
    wear_from: float = _START["wear_from"]
    wheel_dr: tuple[float, ...] = field(default=(0.0,) * TREAD_POINTS)
    output_path: str = _START["output_path"]

    def __post_init__(self) -> None:
        problems = []
        if self.method not in (PAPER, STRIP):
            problems.append(f"method = {self.method!r}: must be 0 (paper) or 1 (strip)")
        if self.amplification not in (0, 1, 2, 3):
            problems.append(f"amplification = {self.amplification!r}: must be 0 none, 1 linear, 2 normal or 3 gaussian")
        if self.N_amp < 1:
            problems.append(f"N_amp = {self.N_amp!r}: the amplification factor must be >= 1")
        if not math.isfinite(self.wear_from):
            problems.append(f"wear_from = {self.wear_from!r}: must be finite (s)")
        if not (self.sigma >= 0.0 and math.isfinite(self.sigma)):
            problems.append(f"sigma = {self.sigma!r}: must be >= 0 and finite (m)")
        if len(self.wheel_dr) != TREAD_POINTS or not all(math.isfinite(v) for v in self.wheel_dr):
            problems.append(f"wheel_dr: needs {TREAD_POINTS} finite values")
        for make in (self.grid, self.jendel):
            try:
                make()
            except ValueError as err:
                problems.append(str(err))
        if not problems:
            try:
                smoothing_half_width(self.grid(), self.smoothing)
            except ValueError as err:
                problems.append(str(err))
        if problems:
            raise ValueError("invalid wear parameters: " + "; ".join(problems))

    def grid(self) -> TreadGrid:
        return TreadGrid(self.R0, self.tread_width, self.cell)

    def jendel(self) -> JendelMap:
        return JendelMap(self.hardness, self.k1, self.k2, self.k3, self.k4, self.vs_12, self.vs_23, self.p_ratio)

    @classmethod
    def names(cls) -> tuple[str, ...]:
        return tuple(f.name for f in fields(cls))


def zero_inputs() -> dict[str, float | np.ndarray]:
    """The wear FMU's inputs at their start values."""
    inputs: dict[str, float | np.ndarray] = {name: 0.0 for name in SCALAR_INPUTS}
    for name in PATCH_INPUTS:
        inputs[name] = np.zeros(MAX_PATCHES)
    for name in STRIP_INPUTS:
        inputs[name] = np.zeros(MAX_STRIPS)
    inputs["gross_slip"] = False
    return inputs


class WearModel:
    """Accumulates one wheel's wear over a run, as the wear FMU does."""

    def __init__(self, params: WearParameters | None = None, s_roll: float = 0.0) -> None:
        self.params = params or WearParameters()
        self.grid = self.params.grid()
        self.jendel = self.params.jendel()
        self.depth = self.grid.zeros()
        self.s_roll = float(s_roll)
        self.volume_archard = 0.0
        self.volume = 0.0
        self.statistics = ContactStatistics()
        self.time = 0.0

    def step(self, inputs: dict, h: float) -> None:
        """Advance one communication step of length h (s) with the inputs at its end."""
        for name in SCALAR_INPUTS + PATCH_INPUTS + STRIP_INPUTS:
            if not np.all(np.isfinite(inputs[name])):
                raise ValueError(f"input {name} is not finite: {inputs[name]!r}")
        negative = np.nonzero(np.asarray(inputs["strip_w"], dtype=float) < 0.0)[0]
        if negative.size:
            raise ValueError(f"input strip_w[{int(negative[0])}] is negative: {inputs['strip_w'][negative[0]]!r}")
        s_start, s_end = self.s_roll, float(inputs["s_roll"])
        self.s_roll = s_end
        self.time += h
        if self.time <= self.params.wear_from + EVENT_TOLERANCE * h:
            return  # warm-up: the wheel rolls, nothing is counted
        gross_slip = bool(inputs.get("gross_slip", False))
        if self.params.method == STRIP:
            archard, got = strip_step(self.depth, self.grid, self.jendel, s_start, s_end,
                                      *(inputs[name] for name in STRIP_INPUTS))
            item_volume = strip_volumes(self.jendel, abs(s_end - s_start), inputs["strip_w"], inputs["strip_work"],
                                        inputs["strip_p"], inputs["strip_vs"])
            item_region = self.jendel.region(inputs["strip_p"], inputs["strip_vs"])
            patch_volume = strip_volumes_by_patch(item_volume)
        else:
            archard, got = paper_step(self.depth, self.grid, self.jendel, h, s_start, s_end,
                                      *(inputs[name] for name in PATCH_INPUTS),
                                      volume_conserving=self.params.volume_conserving)
            item_volume = patch_volume = patch_volumes(self.jendel, h, inputs["patch_N"], inputs["patch_a"],
                                                       inputs["patch_b"], inputs["patch_p0"], inputs["patch_v_slide"])
            item_region = self.jendel.region(inputs["patch_p0"], inputs["patch_v_slide"])
        self.volume_archard += archard
        self.volume += got
        self.statistics.add_slip(h, gross_slip, archard)
        self.statistics.add(item_volume, item_region, patch_volume, inputs["patch_N"], inputs["patch_a"],
                            inputs["patch_b"], inputs["patch_p0"], inputs["patch_yc"])

    def outputs(self) -> dict[str, float | np.ndarray | bool]:
        """All outputs of the FMU at the current state."""
        p, grid = self.params, self.grid
        mean = self.depth.mean(axis=0)
        colmax = self.depth.max(axis=0)
        j_max = int(np.argmax(mean))
        statistics = self.statistics.outputs()
        sigma = statistics["yc_std"] if p.sigma_measured else p.sigma
        amplified, lost = amplify(self.depth, grid, p.amplification, p.N_amp, sigma, p.seed)
        update = profile_update(grid, amplified, np.array(p.wheel_dr), p.smoothing)
        return {
            "volume_archard": self.volume_archard,
            "volume": self.volume,
            "volume_lost": lost,
            "depth_max": float(mean[j_max]),
            "depth_max_y": grid.peak_position(mean),
            "depth_max_cell": float(colmax.max()),
            "depth_profile": grid.at_profile_points(mean),
            "depth_profile_max": grid.at_profile_points(colmax),
            "wheel_dr_new": update.wheel_dr_new,
            "out_of_roundness": update.out_of_roundness,
            "update_exceeds_limit": update.exceeds_limit,
            **statistics,
        }


__all__ = ["PAPER", "STRIP", "SCALAR_INPUTS", "PATCH_INPUTS", "STRIP_INPUTS", "WearModel", "WearParameters",
           "zero_inputs"]
