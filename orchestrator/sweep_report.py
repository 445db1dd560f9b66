"""The sweep report: maintenance planning over the cases, PNG plots and report.md.

Reads only the sweep's output folder (the dataset and manifest.json of orchestrator.dataset).
For each case and wheel the real work cycles until the maximum depth reaches the study's wear
limit come from the case's wear curve (iterations table: real_cycles against depth_max, the
new wheel (0, 0) in front), interpolated by components.wear.analysis.cycles_to_limit; a curve
that stays below the limit is extrapolated with its last rate, and the report says so.  Over
a Monte Carlo sweep of the stochastic seeds (rack placement, rail irregularity) the spread is
given as the median and the 5 - 95 % band.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from . import dataset
from .outdir import atomic, legend, save_figure, write_text
from .report import plot_profile_evolution

WHEELS = ("front", "rear")
BAND = (5.0, 95.0)


@dataclass(frozen=True)
class Reach:
    """Real work cycles to the wear limit and how they were found."""

    cycles: float | None
    extrapolated: bool
    how: str


def cycles_until_limit(real_cycles, depth_max, limit: float) -> Reach:
    """Work cycles until ``depth_max`` (m) reaches ``limit`` (m) on the curve that starts at the new
    wheel (0, 0); beyond the run, the last iteration's rate carries it on (linear extrapolation)."""
    from components.wear.analysis import cycles_to_limit

    if not limit > 0.0:
        raise ValueError(f"limit: must be positive, got {limit!r}")
    x = np.concatenate([[0.0], np.asarray(real_cycles, dtype=float)])
    z = np.concatenate([[0.0], np.asarray(depth_max, dtype=float)])
    reach = cycles_to_limit(x, z, limit)
    if reach is not None:
        return Reach(reach, False, "within the run")
    rate = (z[-1] - z[-2]) / (x[-1] - x[-2])
    if not rate > 0.0:
        return Reach(None, False, "no growth in the last iteration: not reached")
    return Reach(float(x[-1] + (limit - z[-1]) / rate), True, "extrapolated with the last iteration's rate")


def _variant(frame: pd.DataFrame) -> str:
    return "update" if (frame["variant"] == "update").any() else str(frame["variant"].iloc[0])


def planning(iterations: pd.DataFrame, limits: dict[int, float]) -> pd.DataFrame:
    """One row per case and wheel: cycles to the case's wear limit, whether extrapolated, final depth."""
    rows = []
    for case, g in (iterations.groupby("case") if len(iterations) else ()):
        variant = _variant(g)
        for wheel in WHEELS:
            w = g[(g["wheel"] == wheel) & (g["variant"] == variant)].sort_values("iteration")
            if w.empty:
                continue
            reach = cycles_until_limit(w["real_cycles"], w["depth_max"], limits[int(case)])
            rows.append({"case": int(case), "wheel": wheel, "variant": variant, "wear_limit": limits[int(case)],
                         "cycles_to_limit": reach.cycles, "extrapolated": reach.extrapolated, "how": reach.how,
                         "real_cycles_run": int(w["real_cycles"].iloc[-1]), "depth_max_mm": float(w["depth_max_mm"].iloc[-1])})
    return pd.DataFrame(rows, columns=["case", "wheel", "variant", "wear_limit", "cycles_to_limit", "extrapolated", "how",
                                       "real_cycles_run", "depth_max_mm"])


def load_planning(out: str | Path) -> pd.DataFrame:
    """The planning table of the finished cases of the sweep in ``out`` (each with its own wear limit)."""
    root = Path(out) / "dataset"
    it = dataset.read_table(root, "iterations")
    if it.empty:
        return planning(it, {})
    limits = {c: json.loads(m["cranewear.config"])["study"]["wear_limit"] for c, m in dataset.finished_cases(root).items()}
    return planning(it, limits)


def spread(plan: pd.DataFrame) -> pd.DataFrame:
    """Per wheel: number of cases, median and 5 - 95 % band of the cycles to the limit."""
    rows = []
    for wheel in WHEELS:
        g = plan[plan["wheel"] == wheel]
        values = g["cycles_to_limit"].dropna().to_numpy(float)
        lo, med, hi = (np.percentile(values, [BAND[0], 50.0, BAND[1]]) if values.size else (math.nan,) * 3)
        rows.append({"wheel": wheel, "cases": len(g), "reaching": int(values.size), "extrapolated": int(g["extrapolated"].sum()),
                     "median": med, "p5": lo, "p95": hi})
    return pd.DataFrame(rows)


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _cycles(x) -> str:
    return "not reached" if x is None or (isinstance(x, float) and not math.isfinite(x)) else f"{x:,.0f}"


def _representative(plan: pd.DataFrame) -> int:
    """The case whose front-wheel cycles to the limit are the median (the first case if none reaches it)."""
    g = plan[(plan["wheel"] == "front") & plan["cycles_to_limit"].notna()]
    if g.empty:
        return int(plan["case"].min())
    med = g["cycles_to_limit"].median()
    return int(g.iloc[int(np.argmin(np.abs(g["cycles_to_limit"].to_numpy() - med)))]["case"])


def _band_plot(plt, it: pd.DataFrame, plan: pd.DataFrame, limit_mm: float, path: Path) -> None:
    fig, axes = plt.subplots(2, 2, figsize=(11, 7.5))
    for col, wheel in enumerate(WHEELS):
        ax = axes[0, col]
        curves = []
        for case, g in it[it["wheel"] == wheel].groupby("case"):
            g = g[g["variant"] == _variant(g)].sort_values("iteration")
            x = np.concatenate([[0.0], g["real_cycles"].to_numpy(float)])
            z = np.concatenate([[0.0], g["depth_max_mm"].to_numpy()])
            curves.append((x, z))
            if len(curves) <= 40:
                ax.plot(x, z, color="grey", lw=0.5, alpha=0.6)
        grid = np.unique(np.concatenate([c[0] for c in curves]))
        stack = np.array([np.interp(grid, x, z, right=np.nan) for x, z in curves])
        lo, med, hi = (np.nanpercentile(stack, q, axis=0) for q in (BAND[0], 50.0, BAND[1]))
        ax.fill_between(grid, lo, hi, color="tab:blue", alpha=0.3, label=f"{BAND[0]:g} - {BAND[1]:g} % of {len(curves)} cases")
        ax.plot(grid, med, color="tab:blue", lw=1.6, label="median")
        title = f"{wheel} wheel: maximum wear depth"
        if np.nanmax(hi) >= 0.2 * limit_mm:
            ax.axhline(limit_mm, color="red", lw=0.8, ls="-.", label="wear limit")
        else:
            title += f" (limit {limit_mm:g} mm far above)"
        ax.set_title(title)
        ax.set_xlabel("real work cycles")
        ax.set_ylabel("accumulated maximum depth / mm")
        legend(ax, fontsize=8)
        ax = axes[1, col]
        g = plan[plan["wheel"] == wheel]
        values = g["cycles_to_limit"].dropna().to_numpy(float)
        if values.size:
            ax.hist(values, bins=max(5, min(30, values.size)), color="tab:green", alpha=0.7)
            for q in np.percentile(values, [BAND[0], 50.0, BAND[1]]):
                ax.axvline(q, color="k", lw=0.8, ls="--")
        ax.set_title(f"{wheel} wheel: cycles to the limit ({int(g['extrapolated'].sum())} of {len(g)} extrapolated)")
        ax.set_xlabel("real work cycles to the wear limit")
        ax.set_ylabel("cases")
    fig.tight_layout()
    save_figure(fig, path)
    plt.close(fig)


def _depth_plot(plt, it: pd.DataFrame, plan: pd.DataFrame, limit_mm: float, path: Path, most: int = 12) -> list[str]:
    """Maximum depth against real cycles per case with its fourth-degree fit (paper Fig. 8) and the limit."""
    from components.wear.analysis import fit_max_depth

    fits = []
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    cases = sorted(it["case"].unique())[:most]
    for ax, wheel in zip(axes, WHEELS):
        for k, case in enumerate(cases):
            g = it[(it["case"] == case) & (it["wheel"] == wheel)]
            g = g[g["variant"] == _variant(g)].sort_values("iteration")
            x = np.concatenate([[0.0], g["real_cycles"].to_numpy(float)])
            z = np.concatenate([[0.0], g["depth_max_mm"].to_numpy()])
            color = f"C{k % 10}"
            ax.plot(x, z, "o", ms=3, color=color, label=f"case {case}")
            degree = min(4, len(x) - 1)
            poly = fit_max_depth(x / 1e4, z, degree)
            xs = np.linspace(0.0, x[-1], 100)
            ax.plot(xs, poly(xs / 1e4), "-", lw=0.8, color=color)
            row = plan[(plan["case"] == case) & (plan["wheel"] == wheel)]
            reach = row["cycles_to_limit"].iloc[0] if len(row) else None
            if reach is not None and math.isfinite(reach) and reach > x[-1] and reach < 3 * x[-1]:
                ax.plot([x[-1], reach], [z[-1], limit_mm], ":", lw=0.8, color=color)
            coef = " ".join(f"{c:+.4g} n^{j}" for j, c in enumerate(poly.coef) if j)
            fits.append(f"- case {case}, {wheel}: z(n) = {poly.coef[0]:.4g} {coef} mm, n in 1e4 real cycles (degree {degree})")
        if ax.get_ylim()[1] >= 0.2 * limit_mm:
            ax.axhline(limit_mm, color="red", lw=0.8, ls="-.", label="wear limit")
        ax.set_title(f"{wheel} wheel: maximum depth, fits (lines), extrapolation (dotted)", fontsize=9)
        ax.set_xlabel("real work cycles")
        ax.set_ylabel("accumulated maximum depth / mm")
        legend(ax, fontsize=6, ncol=2)
    fig.tight_layout()
    save_figure(fig, path)
    plt.close(fig)
    return fits


def _profile_plot(plt, prof: pd.DataFrame, case: int, path: Path) -> None:
    fig, axes = plt.subplots(2, 2, figsize=(11, 7.5))
    for col, wheel in enumerate(WHEELS):
        ax = axes[0, col]
        g = prof[(prof["case"] == case) & (prof["wheel"] == wheel)]
        g = g[g["variant"] == _variant(g)]
        plot_profile_evolution(ax, g, f"{wheel} wheel, case {case}: worn profile evolution")
        ax = axes[1, col]
        for k, (c, gc) in enumerate(prof[prof["wheel"] == wheel].groupby("case")):
            gc = gc[gc["variant"] == _variant(gc)]
            last = gc[gc["iteration"] == gc["iteration"].max()]
            ax.plot(last["y"] * 1e3, -last["wear"] * 1e3, lw=0.7, color=f"C{k % 10}" if k < 40 else "grey")
        ax.set_title(f"{wheel} wheel: final worn profile of every case")
        ax.set_xlabel("lateral position on the tread / mm")
        ax.set_ylabel("radius change / mm")
    fig.tight_layout()
    save_figure(fig, path)
    plt.close(fig)


def _sensitivity_plot(plt, plan: pd.DataFrame, params: pd.DataFrame, axes_names: list[str], path: Path) -> None:
    """Each swept axis against the cycles to the limit (filled: within the run, open: extrapolated)."""
    numeric = [a for a in axes_names if pd.api.types.is_numeric_dtype(params[a])] if len(params) else []
    n = max(1, len(numeric))
    fig, axes = plt.subplots(1, n, figsize=(4.2 * n, 3.8), squeeze=False)
    merged = plan.merge(params, on="case")
    for ax, name in zip(axes[0], numeric):
        for wheel, marker in zip(WHEELS, ("o", "s")):
            g = merged[(merged["wheel"] == wheel) & merged["cycles_to_limit"].notna()]
            for extra, face in ((False, None), (True, "none")):
                h = g[g["extrapolated"] == extra]
                if len(h):
                    ax.scatter(h[name], h["cycles_to_limit"], marker=marker, facecolors=face,
                               edgecolors=f"C{WHEELS.index(wheel)}", color=f"C{WHEELS.index(wheel)}",
                               label=f"{wheel}{' (extrapolated)' if extra else ''}")
        ax.set_yscale("log")
        ax.set_xlabel(name)
        ax.set_ylabel("real work cycles to the wear limit")
        legend(ax, fontsize=7)
    fig.tight_layout()
    save_figure(fig, path)
    plt.close(fig)


def _markdown(frame: pd.DataFrame) -> str:
    cols = list(frame.columns)
    out = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for row in frame.itertuples(index=False):
        out.append("| " + " | ".join(_cell(v) for v in row) + " |")
    return "\n".join(out)


def _cell(v) -> str:
    if isinstance(v, float):
        return "-" if not math.isfinite(v) else f"{v:.4g}"
    return str(v)


def write_sweep_report(out: str | Path) -> Path:
    """Plots and report.md of the sweep in ``out``; returns the report's path."""
    out = Path(out)
    root = out / "dataset"
    manifest = dataset.read_manifest(out)
    if not manifest:
        raise FileNotFoundError(f"{out}: no {dataset.MANIFEST} (not a sweep's output folder)")
    metas = dataset.finished_cases(root)
    it = dataset.read_table(root, "iterations")
    prof = dataset.read_table(root, "profiles")
    entries = manifest["cases"]
    axes_names = manifest.get("axes", [])
    status = pd.Series({e["case"]: e["status"] for e in entries.values()})
    lines = [f"# Sweep: {manifest['sweep']}", "",
             f"- source `{manifest['source']}`, mode `{manifest['mode']}`"
             + (f", {manifest['samples']} samples, seed {manifest['seed']}" if manifest.get("samples") else ""),
             f"- axes: {', '.join(f'`{a}`' for a in axes_names)}",
             f"- {len(entries)} cases: {int((status == 'done').sum())} done, {int((status == 'failed').sum())} failed, "
             f"{int((status == 'pending').sum())} pending",
             "- dataset: `dataset/iterations/case=NNNN/part-0.parquet`, `dataset/profiles/...` (hive partitions), `manifest.json`", ""]
    if it.empty:
        lines += ["No finished case yet.", ""]
        path = out / "report.md"
        write_text(path, "\n".join(lines))
        return path
    limits = {c: json.loads(m["cranewear.config"])["study"]["wear_limit"] for c, m in metas.items()}
    plan = planning(it, limits)
    params = pd.DataFrame([{"case": e["case"], **e["parameters"]} for e in entries.values()])
    limit_values = sorted(set(limits.values()))
    limit_mm = limit_values[0] * 1e3
    plt = _plt()

    summary = spread(plan)
    lines += ["## Maintenance planning", "",
              f"Wear limit {', '.join(f'{v * 1e3:g}' for v in limit_values)} mm of maximum depth; variant "
              f"`{plan['variant'].iloc[0]}`. Real work cycles until the limit, over the finished cases "
              f"(median and {BAND[0]:g} - {BAND[1]:g} % band; a case whose curve stays below the limit is extrapolated "
              "with its last iteration's rate):", "",
              "| wheel | cases | with a value | of them extrapolated | median | 5 % | 95 % |", "|---|---|---|---|---|---|---|"]
    for r in summary.itertuples(index=False):
        lines.append(f"| {r.wheel} | {r.cases} | {r.reaching} | {r.extrapolated} | {_cycles(r.median)} | {_cycles(r.p5)} | {_cycles(r.p95)} |")
    _band_plot(plt, it, plan, limit_mm, out / "maintenance_band.png")
    lines += ["", "![maintenance band](maintenance_band.png)", ""]

    fits = _depth_plot(plt, it, plan, limit_mm, out / "depth_cycles.png")
    lines += ["## Maximum depth against cycles", "", "![depth against cycles](depth_cycles.png)", "",
              "Fourth-degree fits (paper Fig. 8; lower degree when the run has fewer points):", "", *fits, ""]

    case = _representative(plan)
    _profile_plot(plt, prof, case, out / "profiles.png")
    lines += ["## Worn profile evolution", "", f"Case {case} (median front-wheel cycles to the limit) and the final profile of every case.",
              "", "![profiles](profiles.png)", ""]

    if axes_names:
        _sensitivity_plot(plt, plan, params, axes_names, out / "sensitivity.png")
        lines += ["## Sensitivity", "", "Each swept axis against the real work cycles to the wear limit (open markers: extrapolated).",
                  "", "![sensitivity](sensitivity.png)", ""]

    table = params.copy()
    table["status"] = table["case"].map(status)
    for wheel in WHEELS:
        g = plan[plan["wheel"] == wheel].set_index("case")
        table[f"{wheel} depth / mm"] = table["case"].map(g["depth_max_mm"])
        table[f"{wheel} cycles to limit"] = table["case"].map(
            lambda c, g=g: "-" if c not in g.index else _cycles(g.loc[c, "cycles_to_limit"]) + (" (extrapolated)" if g.loc[c, "extrapolated"] else ""))
    if "update_exceeds_0_1mm" in it.columns:
        table["updates above 0.1 mm"] = table["case"].map(it.groupby("case")["update_exceeds_0_1mm"].sum().astype(int))
    lines += ["## Cases", "", "The last column counts the iterations and wheels whose profile update exceeds Braghin et al.'s "
              "0.1 mm: there fewer cycles per iteration or a smaller N would follow the wear more closely.", "",
              _markdown(table.sort_values("case")), ""]
    failed = [e for e in entries.values() if e["status"] == "failed"]
    if failed:
        lines += ["## Failed cases", ""] + [f"- case {e['case']}: {e['error']}" for e in failed] + [""]
    with atomic(out / "maintenance.csv") as tmp:
        plan.to_csv(tmp, index=False)
    path = out / "report.md"
    write_text(path, "\n".join(lines))
    return path


__all__ = ["Reach", "cycles_until_limit", "planning", "spread", "write_sweep_report"]
