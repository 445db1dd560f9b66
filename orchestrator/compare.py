"""``cranewear compare RESULTS...``: several studies' accumulated maximum depth against real work
cycles in one plot and one table (issue 13: brute force against the amplified variants).

Each study folder's ``iterations.parquet`` gives one curve per variant (with and without profile
update) of one wheel: the depth after each iteration over the real cycles it stands for, from
(0, 0).  The curves are read at common real cycle counts (inside the range every curve covers,
linear interpolation between iterations) and each is divided by the first curve there.  Every
label comes from the table and its metadata (the study's name, the variant, the amplification
and the N the iterations ran with), the same variables as the data.

Writes ``compare.png``, ``compare.md`` and ``compare.csv`` into the output folder.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from .engine.errors import ConfigError
from .outdir import atomic, legend, save_figure, write_text
from .results import read_meta

#: Real cycle counts that are always in the table when the common range reaches them (issue 13:
#: the ratio to brute force at 10,000 and 20,000 cycles).
MARKS = (1e4, 2e4)
FILES = ("compare.png", "compare.md", "compare.csv")


@dataclass(frozen=True)
class Curve:
    folder: Path
    study: str
    variant: str
    label: str
    cycles: np.ndarray  # real cycles, from 0
    depth: np.ndarray   # accumulated maximum depth, m, from 0

    def at(self, cycles: np.ndarray) -> np.ndarray:
        return np.interp(cycles, self.cycles, self.depth)


def _label(config: dict, variant: str, n_amp: np.ndarray, scheme: str = "paper") -> str:
    """A curve's legend: the study, the variant, and how its wear was extrapolated (the paper
    scheme's amplification and N; a life's integrator and step sizes)."""
    update = "without update" if "no_update" in variant else "with update"
    if scheme != "paper":
        sigma = f", eq. (7) sigma = {config['evolution']['sensitivity_sigma'] * 1e3:g} mm" if variant == "update_sigma" else ""
        return (f"{config['study']['name']}: life ({scheme}), {update}{sigma}, steps {n_amp.min():,.0f}-"
                f"{n_amp.max():,.0f} cycles")
    wear = config["wear"]
    mode = wear["amplification"]
    lo, hi = int(n_amp.min()), int(n_amp.max())
    n = f"N = {lo}" if lo == hi else f"N = {lo}-{hi}"
    scheme_text = "paper scheme, " if variant.startswith("paper_") else ""
    return f"{config['study']['name']}: {scheme_text}{update}, {mode} {n}"


def read_curves(folders: list[str | Path], wheel: str = "front") -> list[Curve]:
    """Every variant's curve of ``wheel`` in each results folder, in the order given; every folder
    that is missing, not a study's results or without that wheel is a problem, all listed in one
    ConfigError (nothing is read further)."""
    problems: list[str] = []
    curves: list[Curve] = []
    for folder in map(Path, folders):
        table = folder / "iterations.parquet"
        if not folder.exists():
            problems.append(f"{folder}: no such folder")
            continue
        if not folder.is_dir():
            problems.append(f"{folder}: not a folder")
            continue
        if not table.is_file():
            problems.append(f"{folder}: no iterations.parquet (not a study's results; a sweep's are compared by its "
                            "own report)")
            continue
        try:
            it = pd.read_parquet(table)
            config = json.loads(read_meta(table)["cranewear.config"])
        except (OSError, ValueError, KeyError) as e:
            problems.append(f"{folder}: iterations.parquet cannot be read ({e})")
            continue
        mine = it[it["wheel"] == wheel] if "wheel" in it.columns else it.iloc[0:0]
        if mine.empty:
            problems.append(f"{folder}: no finished iteration of the {wheel} wheel")
            continue
        for variant, g in mine.groupby("variant", sort=False):
            g = g.sort_values("iteration")
            cycles = np.concatenate([[0.0], g["real_cycles"].to_numpy(float)])
            depth = np.concatenate([[0.0], g["depth_max"].to_numpy(float)])
            scheme = str(g["scheme"].iloc[0]) if "scheme" in g.columns and isinstance(g["scheme"].iloc[0], str) else "paper"
            curves.append(Curve(folder, config["study"]["name"], str(variant),
                                _label(config, str(variant), g["amplification"].to_numpy(), scheme), cycles, depth))
    if problems:
        raise ConfigError(problems, "cranewear compare")
    return curves


def common_cycles(curves: list[Curve], points: int = 10) -> np.ndarray:
    """Round real cycle counts (1, 2 or 5 times a power of ten apart, whole cycles, at least
    ``points`` of them where the range has as many cycles)
    inside the range every curve covers, with MARKS where they fall inside it."""
    top = min(float(c.cycles[-1]) for c in curves)
    if not top > 0.0:
        return np.array([0.0])
    raw = top / points
    power = 10.0 ** math.floor(math.log10(raw))
    step = max(1.0, max(m * power for m in (1, 2, 5) if m * power <= raw))  # whole cycles
    grid = np.arange(step, top * (1 + 1e-12), step)
    return np.unique(np.concatenate([grid, [m for m in MARKS if m <= top]]))


def compare_table(curves: list[Curve], cycles: np.ndarray) -> pd.DataFrame:
    """Long table: per curve and cycle count its depth (mm) and its ratio to the first curve."""
    first = curves[0].at(cycles)
    rows = []
    for c in curves:
        depth = c.at(cycles)
        for n, d, d0 in zip(cycles, depth, first):
            rows.append({"real_cycles": float(n), "study": c.study, "variant": c.variant, "label": c.label,
                         "folder": str(c.folder), "depth_max_mm": d * 1e3,
                         "ratio_to_first": d / d0 if d0 > 0.0 else math.nan})
    return pd.DataFrame(rows)


def _markdown(table: pd.DataFrame, curves: list[Curve], wheel: str) -> str:
    labels = [c.label for c in curves]
    head = ["# Comparison of accumulated maximum wear depth", "",
            f"The {wheel} wheel's accumulated maximum depth at common real cycle counts (linear between "
            f"iterations), each curve's ratio to the first one ({labels[0]}) in brackets.", "",
            "| curve | results |", "|---|---|", *(f"| {c.label} | `{c.folder}` |" for c in curves), "",
            "| real cycles | " + " | ".join(f"{lab} / mm" for lab in labels) + " |",
            "|---|" + "---|" * len(labels)]
    for n, g in table.groupby("real_cycles", sort=True):
        cells = []
        for k, r in enumerate(g.itertuples()):
            ratio = "" if k == 0 else (f" ({r.ratio_to_first:.3g})" if math.isfinite(r.ratio_to_first) else " (-)")
            cells.append(f"{r.depth_max_mm:.4g}{ratio}")
        head.append(f"| {n:,.0f} | " + " | ".join(cells) + " |")
    return "\n".join(head + ["", "![comparison](compare.png)", ""])


def write_comparison(folders: list[str | Path], out: str | Path, wheel: str = "front") -> Path:
    """Read, check, then write compare.png, compare.md and compare.csv into ``out``; returns the
    markdown file's path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    curves = read_curves(folders, wheel)
    cycles = common_cycles(curves)
    table = compare_table(curves, cycles)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    for k, c in enumerate(curves):
        ax.plot(c.cycles, c.depth * 1e3, "o-" if "no_update" not in c.variant else "s--", ms=3, color=f"C{k}", label=c.label)
    ax.axvline(cycles[-1], color="grey", lw=0.7, ls=":", label=f"common range: up to {cycles[-1]:,.0f} cycles")
    ax.set_xlabel("real work cycles")
    ax.set_ylabel(f"accumulated maximum wear depth ({wheel} wheel) / mm")
    legend(ax)
    fig.tight_layout()
    save_figure(fig, out / "compare.png")
    plt.close(fig)
    with atomic(out / "compare.csv") as tmp:
        table.to_csv(tmp, index=False)
    return write_text(out / "compare.md", _markdown(table, curves, wheel))


__all__ = ["Curve", "read_curves", "common_cycles", "compare_table", "write_comparison"]
