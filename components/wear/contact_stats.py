"""What the contact did on the tread during a run, seen from the wear it caused.

The wear FMU sees every contact patch (patch_*[i]) and every strip of a step; over the steps
that wear (after ``wear_from``, some patch or strip with Archard volume) it accumulates:

- ``volume_region[r]``: the Archard volume of the run worn in Jendel's region r + 1 (paper
  method: each patch's volume by the region of (p0_i, v_slide,i); strip method: each strip's
  volume by (p_j, v_s,j)); the regions come from :meth:`JendelMap.region
  <components.wear.archard.JendelMap.region>` (Jendel 2002; paper section 3.4.1), so they sum to
  ``volume_archard``;
- ``p0_max``: the largest peak pressure of a loaded patch (N_i > 0) in those steps;
- ``p0_mean``, ``a_mean``, ``b_mean``: the means of the patches' peak pressure and semi-axes
  weighted by the Archard volume each patch wore (strip method: the volume of its strip slots
  i STRIPS_PER_PATCH .. (i + 1) STRIPS_PER_PATCH - 1);
- ``multi_patch_share``: the share of the Archard volume worn in steps with two or more loaded
  patches (a two-point contact, e.g. on a grooved tread);
- ``yc_mean``, ``yc_std``: the mean and standard deviation of the patch centres' tread position
  yc_i weighted by the Archard volume each patch wore (strip method: by the volume of its strip
  slots, at the patch's yc, not at the strip positions, so that the spread is that of the
  contact's lateral position and not the width of the patches).  ``yc_std`` is the measured
  sigma of the paper's eq. (7): the spread of the lateral position at which the wheel wore.
  The sums are shifted by the first wearing patch's yc (K), var = S2 / W - (S1 / W)^2 with
  S1 = sum V_i (yc_i - K), S2 = sum V_i (yc_i - K)^2 (the shifted-data algorithm, Chan, Golub
  and LeVeque 1983), so the variance of a spread of 1e-4 m around 3e-2 m keeps its digits;
- ``gross_slip_time``, ``volume_gross_slip``: over the counted steps (after ``wear_from``,
  whether they wore or not), the time of those that ended with the contact in gross slip
  (input ``gross_slip``) and the Archard volume worn in them.

Means and the share are 0 while nothing has worn.  ``components/native/wear.c`` accumulates the
same sums in the same way.
"""

from __future__ import annotations

import numpy as np

from components.variables import MAX_PATCHES, STRIPS_PER_PATCH

#: Jendel's wear map has four regions (components.wear.archard.JendelMap).
JENDEL_REGIONS = 4


def region_volumes(volumes, regions) -> np.ndarray:
    """Volumes summed by Jendel region: entry r is the sum of ``volumes`` in region r + 1."""
    summed = np.bincount(np.asarray(regions, dtype=int), weights=np.asarray(volumes, dtype=float),
                         minlength=JENDEL_REGIONS + 1)
    return summed[1:]


def strip_volumes_by_patch(strip_volume) -> np.ndarray:
    """Archard volume of each patch from the volumes of its strip slots."""
    return np.asarray(strip_volume, dtype=float).reshape(MAX_PATCHES, STRIPS_PER_PATCH).sum(axis=1)


class ContactStatistics:
    """Sums over a run's wearing steps (see the module docstring)."""

    def __init__(self) -> None:
        self.volume_region = np.zeros(JENDEL_REGIONS)
        self.volume = 0.0           # Archard volume of the counted steps, the weight of the means
        self.volume_multi = 0.0
        self.p0_max = 0.0
        self.p0_volume = 0.0        # sum of p0_i V_i
        self.a_volume = 0.0
        self.b_volume = 0.0
        self.yc_shift: float | None = None  # K: the first wearing patch's yc
        self.yc_volume = 0.0        # S1 = sum V_i (yc_i - K)
        self.yc2_volume = 0.0       # S2 = sum V_i (yc_i - K)^2
        self.gross_slip_time = 0.0
        self.volume_gross_slip = 0.0

    def add_slip(self, h: float, gross_slip: bool, step_volume: float) -> None:
        """Count one step after wear_from of length h (s) that wore ``step_volume`` (m^3)."""
        if gross_slip:
            self.gross_slip_time += h
            self.volume_gross_slip += step_volume

    def add(self, item_volume, item_region, patch_volume, patch_N, patch_a, patch_b, patch_p0, patch_yc) -> None:
        """Count one step: Archard volumes (m^3) of its wearing items (patches or strips) with
        their Jendel regions, and each patch's volume with its load, semi-axes and peak pressure.
        A step that wore nothing is not counted."""
        item_volume = np.asarray(item_volume, dtype=float)
        if not np.any(item_volume != 0.0):
            return
        patch_volume = np.asarray(patch_volume, dtype=float)
        step_volume = float(np.sum(patch_volume))
        loaded = np.asarray(patch_N, dtype=float) > 0.0
        self.volume_region += region_volumes(item_volume, item_region)
        self.volume += step_volume
        if np.count_nonzero(loaded) >= 2:
            self.volume_multi += step_volume
        if loaded.any():
            self.p0_max = max(self.p0_max, float(np.max(np.asarray(patch_p0, dtype=float)[loaded])))
        self.p0_volume += float(np.dot(patch_volume, patch_p0))
        self.a_volume += float(np.dot(patch_volume, patch_a))
        self.b_volume += float(np.dot(patch_volume, patch_b))
        patch_yc = np.asarray(patch_yc, dtype=float)
        if self.yc_shift is None and np.any(patch_volume != 0.0):
            self.yc_shift = float(patch_yc[np.nonzero(patch_volume != 0.0)[0][0]])
        if self.yc_shift is not None:
            offset = patch_yc - self.yc_shift
            self.yc_volume += float(np.dot(patch_volume, offset))
            self.yc2_volume += float(np.dot(patch_volume, offset * offset))

    def outputs(self) -> dict[str, float | np.ndarray]:
        """The FMU outputs volume_region, p0_max, p0_mean, a_mean, b_mean, multi_patch_share,
        yc_mean, yc_std, gross_slip_time, volume_gross_slip."""
        weight = self.volume if self.volume != 0.0 else 1.0
        mean_offset = self.yc_volume / weight
        shift = self.yc_shift if self.yc_shift is not None and self.volume != 0.0 else 0.0
        return {
            "volume_region": self.volume_region.copy(),
            "p0_max": self.p0_max,
            "p0_mean": self.p0_volume / weight,
            "a_mean": self.a_volume / weight,
            "b_mean": self.b_volume / weight,
            "multi_patch_share": self.volume_multi / weight,
            "yc_mean": shift + mean_offset if self.volume != 0.0 else 0.0,
            "yc_std": float(np.sqrt(max(0.0, self.yc2_volume / weight - mean_offset * mean_offset))),
            "gross_slip_time": self.gross_slip_time,
            "volume_gross_slip": self.volume_gross_slip,
        }


__all__ = ["JENDEL_REGIONS", "ContactStatistics", "region_volumes", "strip_volumes_by_patch"]
