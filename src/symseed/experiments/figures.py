"""The report's figures (``symseed report``), like the paper's: evaluation reward and success over
training, visited-state heatmaps, success per ratio, Office World's curves; PNG files written
atomically."""

from __future__ import annotations

import io
import math
from collections.abc import Callable
from pathlib import Path
from types import ModuleType
from typing import TYPE_CHECKING, Any

import numpy as np
import pyarrow as pa

from symseed.experiments import analysis as an
from symseed.experiments.stats import curve_band
from symseed.experiments.tables import cell_title, pct, short_name
from symseed.io import atomic_write

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.colors import Colormap
    from matplotlib.figure import Figure


def _plt() -> ModuleType:
    """``matplotlib.pyplot`` on the Agg backend (imported on first use)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig: Figure, path: Path) -> None:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, bbox_inches="tight")
    _plt().close(fig)
    atomic_write(path, buf.getvalue())


_COLORS = {0.0: "tab:cyan", 1.0: "tab:red"}
_MIX_COLORS = ["tab:green", "tab:purple", "tab:orange", "tab:brown", "tab:olive", "tab:pink"]


def _color(p: float, rank: int) -> str:
    return _COLORS.get(p, _MIX_COLORS[rank % len(_MIX_COLORS)])


def _grid(n: int) -> tuple[int, int]:
    cols = min(4, n)
    return math.ceil(n / cols), cols


def plot_eval_reward(table: pa.Table, comps: list[an.Comparison], groups: an.Cells,
                     protocol: str, out: Path) -> Path | None:
    """Evaluation reward over training, mean with a 95% band: 0%, 100%, the two best mixtures."""
    if not comps:
        return None
    plt = _plt()
    rows, cols = _grid(len(comps))
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.2 * rows), squeeze=False)
    for ax, c in zip(axes.flat, comps, strict=False):
        curves = an.eval_curves(table, c.env_id, c.algo, protocol, "mean_reward", c.base)
        ranked = an.ranked_ratios(groups[(c.env_id, c.algo, c.base)])
        show = [p for p in (0.0, 1.0, *ranked[:2]) if p in curves]
        unit = "episode"
        for p in sorted(show):
            x, vals, unit = curves[p]
            m, lo, hi = curve_band(vals)
            col = _color(p, ranked.index(p) if p in ranked else 0)
            ax.plot(x, m, color=col, label=f"{pct(p)} (n={vals.shape[0]})", lw=1.5, marker="o",
                    ms=3)
            ax.fill_between(x, lo, hi, color=col, alpha=0.2, lw=0)
        ax.set_title(cell_title(c), fontsize=9)
        ax.set_xlabel(f"training {unit}s", fontsize=8)
        ax.set_ylabel("evaluation reward", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.legend(fontsize=7)
    for ax in list(axes.flat)[len(comps):]:
        ax.axis("off")
    fig.suptitle(f"Evaluation reward over training ({protocol} protocol), mean and 95% "
                 "bootstrap band over runs", fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.98))
    path = out / f"eval_reward_{protocol}.png"
    _save(fig, path)
    return path


def success_over_training(table: pa.Table, comps: list[an.Comparison],
                          groups: an.Cells, out: Path) -> Path | None:
    """Evaluation success over training on both protocols (the paper's Fig. 8 as curves): 0%,
    100% and the best mixture of each cell, mean with a 95% band."""
    if not comps:
        return None
    plt = _plt()
    fig, axes = plt.subplots(len(comps), 2, figsize=(9, 2.6 * len(comps)), squeeze=False)
    for row, c in zip(axes, comps, strict=True):
        ranked = an.ranked_ratios(groups[(c.env_id, c.algo, c.base)])
        for ax, protocol in zip(row, an.PROTOCOLS, strict=True):
            curves = an.eval_curves(table, c.env_id, c.algo, protocol, "success_rate", c.base)
            unit = "episode"
            for p in sorted(q for q in (0.0, 1.0, *ranked[:1]) if q in curves):
                x, vals, unit = curves[p]
                m, lo, hi = curve_band(vals)
                col = _color(p, 0)
                ax.plot(x, m, color=col, label=f"{pct(p)} (n={vals.shape[0]})", lw=1.3)
                ax.fill_between(x, lo, hi, color=col, alpha=0.2, lw=0)
            ax.set_ylim(-0.02, 1.02)
            ax.set_title(f"{cell_title(c)}: {protocol}", fontsize=8)
            ax.set_xlabel(f"training {unit}s", fontsize=7)
            ax.set_ylabel("eval success", fontsize=7)
            ax.tick_params(labelsize=6)
            ax.legend(fontsize=6)
    fig.suptitle("Evaluation success over training (mean, 95% bootstrap band over runs)",
                 fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.99))
    path = out / "success_over_training.png"
    _save(fig, path)
    return path


def plot_visits(results_dir: Path, env_id: str, algo: str, base: str, out: Path,
                records: str | Path | None = None) -> Path | None:
    """Visited-state heatmaps per mixing ratio (summed over runs, the records' coarse grid),
    log colour scale."""
    from symseed.experiments.runner import load_records

    grids: dict[float, np.ndarray] = {}
    meta: dict[str, Any] = {}
    for spec, rec in load_records(results_dir, records):
        if spec.env_id != env_id or spec.algo != algo or spec.base != base:
            continue
        g = (rec.get("visits") or {}).get("coarse")
        if not g:
            continue
        meta = g
        arr = grids.setdefault(spec.p_seed, np.zeros(tuple(g["bins"])))
        arr += np.asarray(g["counts"], dtype=float).reshape(tuple(g["bins"]))
    if not grids:
        return None
    plt = _plt()
    from matplotlib.colors import LogNorm

    ratios = sorted(grids)
    rows, cols = _grid(len(ratios))
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 2.6 * rows), squeeze=False)
    vmax = max(float(a.max()) for a in grids.values())
    names, low, high = meta["names"], meta["low"], meta["high"]
    im = None
    for ax, p in zip(axes.flat, ratios, strict=False):
        a = grids[p]
        im = ax.imshow(np.where(a > 0, a, np.nan).T, origin="lower", aspect="auto",
                       extent=(low[0], high[0], low[1], high[1]),
                       norm=LogNorm(vmin=1, vmax=max(vmax, 1)), cmap="viridis")
        ax.set_title(f"{pct(p)}: {int((a > 0).sum())} of {a.size} blocks", fontsize=8)
        ax.set_xlabel(names[0], fontsize=7)
        ax.set_ylabel(names[1], fontsize=7)
        ax.tick_params(labelsize=6)
    for ax in list(axes.flat)[len(ratios):]:
        ax.axis("off")
    if im is not None:
        fig.colorbar(im, ax=axes.ravel().tolist(), shrink=0.8, label="visits (all runs)")
    fig.suptitle(f"Visited states, {short_name(env_id)} / {algo} (base {base}), per mixing ratio",
                 fontsize=10, y=1.02)
    path = out / f"visits_{short_name(env_id)}_{algo}_{base}.png"
    _save(fig, path)
    return path


def plot_success_by_ratio(comps: list[an.Comparison], out: Path) -> Path | None:
    """Success rate per pair and ratio: final evaluation (standard, paper10) and training."""
    if not comps:
        return None
    plt = _plt()
    metrics = (("final_success_standard", "final eval success, standard starts"),
               ("final_success_paper10", "final eval success, paper's 10 states"),
               ("train_success", "success over training episodes (paper's Fig. 8 count)"))
    fig, axes = plt.subplots(len(metrics), 1, figsize=(min(26, max(8, 0.75 * len(comps))), 11),
                             squeeze=False)
    all_p = sorted({p for c in comps for p in c.ratios})
    width = 0.8 / max(len(all_p), 1)
    cmap = plt.get_cmap("coolwarm")
    for ax, (m, title) in zip(axes[:, 0], metrics, strict=True):
        for j, p in enumerate(all_p):
            xs, ys, lo, hi = [], [], [], []
            for i, c in enumerate(comps):
                e = c.means.get(m, {}).get(p)
                if e is None or not np.isfinite(e.value):
                    continue
                xs.append(i + (j - (len(all_p) - 1) / 2) * width)
                ys.append(e.value)
                lo.append(e.value - e.low)
                hi.append(e.high - e.value)
            ax.bar(xs, ys, width=width, yerr=[lo, hi], capsize=2, label=pct(p),
                   color=cmap(p), edgecolor="k", lw=0.3)
        ax.set_xticks(range(len(comps)))
        ax.set_xticklabels([cell_title(c) for c in comps], fontsize=7,
                           rotation=60, ha="right")
        ax.set_ylim(0, 1.05)
        ax.set_title(title, fontsize=9)
        ax.set_ylabel("success rate", fontsize=8)
    axes[0, 0].legend(fontsize=7, ncol=len(all_p), loc="upper right")
    fig.suptitle("Success rate (mean and 95% bootstrap interval over runs)", fontsize=10)
    fig.tight_layout()
    path = out / "success_by_ratio.png"
    _save(fig, path)
    return path


def _office(comps: list[an.Comparison]) -> list[an.Comparison]:
    return [c for c in comps if "OfficeWorld" in c.env_id]


def _officeworld_figure(comps: list[an.Comparison], out: Path, name: str, title: str,
                        panel: Callable[[Axes, an.Comparison, Colormap], None]) -> Path | None:
    """One panel per Office World cell of ``comps``, drawn by ``panel`` (every ratio in the
    colour the colour map gives it), under ``title``; written to ``out / name``."""
    ow = _office(comps)
    if not ow:
        return None
    plt = _plt()
    rows, cols = _grid(len(ow))
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.2 * rows), squeeze=False)
    cmap = plt.get_cmap("coolwarm")
    for ax, c in zip(axes.flat, ow, strict=False):
        panel(ax, c, cmap)
    for ax in list(axes.flat)[len(ow):]:
        ax.axis("off")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.96))
    path = out / name
    _save(fig, path)
    return path


def _office_curve(ax: Axes, x: np.ndarray, vals: np.ndarray, color: Any, label: str,
                  **line: Any) -> None:
    """The mean of ``vals`` (a row per run) over ``x``, with its 95% band."""
    m, lo, hi = curve_band(vals)
    ax.plot(x, m, color=color, label=label, lw=1.3, **line)
    ax.fill_between(x, lo, hi, color=color, alpha=0.15, lw=0)


def plot_officeworld_eval_reward(table: pa.Table, comps: list[an.Comparison], out: Path) -> Path | None:
    """Office World: evaluation reward on the paper's 10 states over training, every ratio."""
    def panel(ax: Axes, c: an.Comparison, cmap: Colormap) -> None:
        unit = "episode"
        for p, (x, vals, unit) in an.eval_curves(  # noqa: B007 (unit: the x label, below)
                table, c.env_id, c.algo, "paper10", "mean_reward", c.base).items():
            _office_curve(ax, x, vals, cmap(p), pct(p), marker="o", ms=2)
        ax.set_title(cell_title(c), fontsize=9)
        ax.set_xlabel(f"training {unit}s", fontsize=8)
        ax.set_ylabel("eval reward (paper's 10 states)", fontsize=8)
        ax.legend(fontsize=7)

    return _officeworld_figure(
        comps, out, "officeworld_eval_reward.png",
        "Office World: evaluation reward over training (mean, 95% band)", panel)


def plot_officeworld_train_success(table: pa.Table, comps: list[an.Comparison], out: Path) -> Path | None:
    """Office World: training success rate per block of episodes, every ratio."""
    def panel(ax: Axes, c: an.Comparison, cmap: Colormap) -> None:
        curves = an.train_curves(table, c.env_id, c.algo, "success_rate", c.base)
        for p, (x, vals) in curves.items():
            _office_curve(ax, x, vals, cmap(p), pct(p))
        ax.set_ylim(-0.02, 1.02)
        ax.set_title(cell_title(c), fontsize=9)
        ax.set_xlabel("training episodes (blocks between evaluation points)", fontsize=8)
        ax.set_ylabel("training success rate", fontsize=8)
        if curves:
            ax.legend(fontsize=7)

    return _officeworld_figure(
        comps, out, "officeworld_train_success.png",
        "Office World: success rate over training episodes (mean, 95% band)", panel)


def write_figures(table: pa.Table, comps: list[an.Comparison], groups: an.Cells,
                  results_dir: Path, od: Path, records: str | Path | None) -> dict[str, Path]:
    """Every figure the results allow, into ``od``; their paths by name."""
    files: dict[str, Path] = {}
    for proto in an.PROTOCOLS:
        f = plot_eval_reward(table, comps, groups, proto, od)
        if f:
            files[f"eval_reward_{proto}"] = f
    for pair in groups:
        if pair[0].endswith("SafariCar-v0") and pair[1] in ("cat-rl", "q-learning"):
            f = plot_visits(results_dir, pair[0], pair[1], pair[2], od, records)
            if f:
                files[f"visits_{pair[1]}_{pair[2]}"] = f
    for key, f in (("success_over_training", success_over_training(table, comps, groups, od)),
                   ("success_by_ratio", plot_success_by_ratio(comps, od)),
                   ("officeworld_eval_reward", plot_officeworld_eval_reward(table, comps, od)),
                   ("officeworld_train_success",
                    plot_officeworld_train_success(table, comps, od))):
        if f:
            files[key] = f
    return files
