"""Pictures of partitions, in the manner of the paper's Fig. 2 (matplotlib, optional extra ``[plot]``).

Two state variables span the picture (``x``, ``y``); every other symbolic variable (state, or
continuous action) is held at a value (``fix``, default the middle of its bounds). One panel per
enumerated action: a partition is a path for one action. Each panel is a dense grid of points
coloured by the partition whose path condition holds there (vectorised evaluation of the
conditions; grey where none does, e.g. outside every partition of an incomplete analysis). A
zero-measure partition (an equality of real terms) has no area: it is drawn as the zero line
of its equality where its other literals hold, and its witness as a red star. Seeds go on top:
witnesses as diamonds in their partition's colour, sampled states as black dots (seeds of
other values of a held integer variable are left out; held real variables are projected).
"""

from __future__ import annotations

import io
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from symseed.core import terms as T
from symseed.core.documents import read_json_file
from symseed.errors import UsageError
from symseed.io import atomic_write, check_can_create_in, check_replaceable
from symseed.partitioning import SCHEMA as PARTITIONING_SCHEMA, Partition, Partitioning
from symseed.seeding.condition import Condition, is_zero_measure, literals_of
from symseed.seeding.seedset import SCHEMA as SEEDS_SCHEMA, SeedSet
from symseed.solvers.compiled import values_fn


def _matplotlib() -> Any:
    try:
        import matplotlib
    except ImportError:
        raise UsageError("symseed plot needs matplotlib: pip install 'symseed[plot]'") from None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def load_for_plot(path: str | os.PathLike[str]) -> tuple[Partitioning, SeedSet | None]:
    """The partitioning (and seeds) of a ``symseed.partitioning/1`` or ``symseed.seeds/1`` file."""
    data = read_json_file(path)
    schema = data.get("schema") if isinstance(data, dict) else None
    source = repr(os.fspath(path))
    if schema == SEEDS_SCHEMA:
        seeds = SeedSet.from_json(data, source)
        return seeds.partitioning, seeds
    if schema == PARTITIONING_SCHEMA:
        return Partitioning.from_json(data, source), None
    raise UsageError(f"{os.fspath(path)!r} has schema {schema!r}: expected {PARTITIONING_SCHEMA} "
                     f"or {SEEDS_SCHEMA}")


def _axis_values(v: Any, resolution: int) -> np.ndarray:
    if v.type == "int":
        return np.arange(int(v.low), int(v.high) + 1, dtype=np.float64)
    return np.linspace(float(v.low), float(v.high), resolution)


def _panel_key(p: Partition, enumerated: Sequence[str]) -> tuple[tuple[str, Any], ...]:
    merged = {**p.witness, **p.action}
    return tuple((n, merged[n]) for n in enumerated)


def plot_partitions(partitioning: Partitioning | Mapping[str, Any], out: str | os.PathLike[str], *,
                    seeds: SeedSet | None = None, x: str | None = None,
                    y: str | None = None, fix: Mapping[str, float] | None = None,
                    resolution: int = 400) -> Path:
    """Draw the partitions (and seeds) to the PNG ``out`` (written atomically); returns its path."""
    name = os.fspath(out)
    out = Path(name)
    if not name.lower().endswith(".png") or out.suffix.lower() != ".png":
        raise UsageError(f"`out` must name a .png file, got {name!r}", param="out")
    check_replaceable(out, "`out`", param="out")  # before the drawing: a link, a folder, a FIFO
    if not out.resolve().parent.is_dir():
        raise UsageError(f"the folder of {name!r} does not exist")
    check_can_create_in(out.resolve().parent, f"`out` {name!r}", param="out")  # read-only, /proc
    part = (partitioning if isinstance(partitioning, Partitioning)
            else Partitioning.from_json(partitioning))
    parts = list(part.partitions)
    if not parts:
        raise UsageError("the partitioning has no partitions: nothing to draw")
    svars, avars = part.state, part.action
    symbolic = {v.name: v for v in svars + avars if v.symbolic}
    enumerated = [v.name for v in svars + avars if not v.symbolic]
    x, y = _axes([v.name for v in svars if v.symbolic], x, y)
    fixed = _held(symbolic, x, y, fix)

    plt = _matplotlib()
    grid = _Grid.of(symbolic, {v.name: v.type for v in svars + avars}, x, y, fixed, resolution)
    panels: dict[tuple[tuple[str, Any], ...], list[Partition]] = {}
    for p in parts:
        panels.setdefault(_panel_key(p, enumerated), []).append(p)
    colours = (list(plt.get_cmap("tab20").colors) + list(plt.get_cmap("tab20b").colors)
               + list(plt.get_cmap("tab20c").colors))
    n = len(panels)
    cols = min(n, 3)
    rows = -(-n // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(5.2 * cols, 4.4 * rows), squeeze=False)
    by_pid = {} if seeds is None else {pid: seeds.seeds_of(pid) for pid in seeds.partition_ids}
    zero_total = 0
    for ax, (key, members) in zip(axes.ravel(), panels.items()):
        zero_total += _draw_panel(ax, key, members, grid, colours, by_pid)
    for ax in axes.ravel()[n:]:
        ax.axis("off")
    _legend_and_title(fig, part, seeds, zero_total, fixed)
    fig.tight_layout(rect=(0, 0.05, 1, 0.95))
    buf = io.BytesIO()
    try:
        fig.savefig(buf, dpi=110, format="png")
    finally:
        plt.close(fig)
    atomic_write(out, buf.getvalue(), what="`out`", param="out")
    return out


def _axes(state_sym: list[str], x: str | None, y: str | None) -> tuple[str, str]:
    """The two symbolic state variables that span the picture (``--x``, ``--y``; the only two
    when not given)."""
    if len(state_sym) < 2:  # "choose two with --x --y" of one variable could not be followed
        raise UsageError(f"the state has {len(state_sym)} symbolic variable"
                         f"{'' if len(state_sym) == 1 else 's'} ({', '.join(state_sym) or 'none'})"
                         ": a plot needs two (its axes); the partitions and seeds are in the "
                         "JSON file itself")
    if x is None and y is None:
        if len(state_sym) != 2:
            raise UsageError(f"the state has {len(state_sym)} symbolic variables "
                             f"({', '.join(state_sym)}): choose two with `x` NAME `y` NAME "
                             "(the others are fixed, see `fix`)", param=("x", "y", "fix"))
        x, y = state_sym
    if x is None or y is None:
        raise UsageError("give both `x` and `y`", param=("x", "y"))
    for name in (x, y):
        if name not in state_sym:
            raise UsageError(f"`x`/`y` {name!r} is not a symbolic state variable (they are: "
                             f"{', '.join(state_sym)})", param=("x", "y"))
    if x == y:
        raise UsageError(f"`x` and `y` must differ, got {x!r} twice", param=("x", "y"))
    return x, y


def _held(symbolic: Mapping[str, Any], x: str, y: str, fix: Mapping[str, float] | None
          ) -> dict[str, float]:
    """The value of every other symbolic variable: ``fix``'s, else the middle of its bounds."""
    fixed: dict[str, float] = {}
    for name, v in symbolic.items():
        if name in (x, y):
            continue
        mid = (float(v.bounds.low) + float(v.bounds.high)) / 2
        fixed[name] = round(mid) if v.type == "int" else mid
    for name, value in (fix or {}).items():
        if name not in fixed:
            raise UsageError(f"`fix` {name!r}: not a variable to fix (those are: "
                             f"{', '.join(fixed) or 'none'})", param="fix")
        v = symbolic[name]
        if not float(v.bounds.low) <= value <= float(v.bounds.high):
            raise UsageError(f"`fix` {name}={value} is outside its bounds [{v.low}, {v.high}]",
                             param="fix")
        fixed[name] = int(value) if v.type == "int" else float(value)
    return fixed


@dataclass(frozen=True)
class _Grid:
    """The points of a panel: the axes' values, every point's values of every symbolic
    variable (``pts``, flat), the picture's extent, and what is held."""

    x: str
    y: str
    xs: np.ndarray
    ys: np.ndarray
    shape: tuple[int, ...]
    pts: dict[str, np.ndarray]
    extent: tuple[float, float, float, float]
    reals: set[str]
    sorts: dict[str, str]
    fixed: dict[str, float]

    @classmethod
    def of(cls, symbolic: Mapping[str, Any], sorts: dict[str, str], x: str, y: str,
           fixed: dict[str, float], resolution: int) -> _Grid:
        reals = {n for n, v in symbolic.items() if v.type == "real"}
        xs, ys = _axis_values(symbolic[x], resolution), _axis_values(symbolic[y], resolution)
        gx, gy = np.meshgrid(xs, ys)
        pts: dict[str, np.ndarray] = {x: gx.ravel(), y: gy.ravel()}
        for name, value in fixed.items():
            pts[name] = np.full(gx.size, value, dtype=np.int64 if sorts[name] == "int" else np.float64)
        for name in (x, y):
            if sorts[name] == "int":
                pts[name] = pts[name].astype(np.int64)
        dx = (xs[-1] - xs[0]) / max(len(xs) - 1, 1)
        dy = (ys[-1] - ys[0]) / max(len(ys) - 1, 1)
        extent = (xs[0] - dx / 2, xs[-1] + dx / 2, ys[0] - dy / 2, ys[-1] + dy / 2)
        return cls(x, y, xs, ys, gx.shape, pts, extent, reals, sorts, fixed)

    @property
    def size(self) -> int:
        return int(np.prod(self.shape))


def _draw_panel(ax: Any, key: tuple[tuple[str, Any], ...], members: list[Partition], grid: _Grid,
                colours: list[Any], by_pid: Mapping[int, Sequence[Any]]) -> int:
    """One panel: its partitions coloured (numbered where large enough), its zero-measure ones
    as lines and stars, its seeds on top; the number of zero-measure partitions drawn."""
    from matplotlib.colors import ListedColormap

    x, y, pts = grid.x, grid.y, grid.pts
    label = np.full(grid.size, -1)
    zero_parts = []
    colour_of: dict[int, Any] = {}
    for i, p in enumerate(members):
        colour_of[p.id] = colours[i % len(colours)]
        lits = literals_of(p)
        if is_zero_measure(lits, grid.reals):
            zero_parts.append((p, lits))
            continue
        mask = Condition(lits)(pts) & (label == -1)
        label[mask] = i
    rgb = np.array([(0.88, 0.88, 0.88)] + [colours[i % len(colours)] for i in range(len(members))])
    ax.imshow((label + 1).reshape(grid.shape), origin="lower", extent=grid.extent, aspect="auto",
              cmap=ListedColormap(rgb), vmin=-0.5, vmax=len(members) + 0.5,
              interpolation="nearest")
    for i, p in enumerate(members):
        where = np.flatnonzero(label == i)
        if len(where) > 0.002 * grid.size:
            mid = where[len(where) // 2]
            ax.text(pts[x][mid], pts[y][mid], str(p.id), fontsize=7, ha="center",
                    va="center", color="black",
                    bbox={"boxstyle": "round,pad=0.1", "fc": "white", "alpha": 0.6, "lw": 0})
    for p, lits in zero_parts:
        _zero_line(ax, p, lits, pts, grid.shape, grid.xs, grid.ys, grid.reals)
        w = p.witness
        ax.plot([w[x]], [w[y]], marker="*", ms=13, color="red", mec="black", mew=0.6,
                zorder=6)
        ax.annotate(str(p.id), (w[x], w[y]), textcoords="offset points", xytext=(5, 5),
                    fontsize=7, color="red")
    for p in members:
        _draw_seeds(ax, p, by_pid.get(p.id, ()), grid, colour_of[p.id],
                    any(zp is p for zp, _ in zero_parts))
    title = ", ".join(f"{k} = {v}" for k, v in key) or "all partitions"
    ax.set_title(f"{title}: {len(members)} partitions", fontsize=10)
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    ax.set_xlim(grid.extent[0], grid.extent[1])
    ax.set_ylim(grid.extent[2], grid.extent[3])
    return len(zero_parts)


def _draw_seeds(ax: Any, p: Partition, seeds: Sequence[Any], grid: _Grid, colour: Any,
                zero_measure: bool) -> None:
    """The seeds of partition ``p`` on its panel: sampled ones as dots, witnesses as diamonds
    (a zero-measure partition's witness is its star)."""
    x, y, fixed = grid.x, grid.y, grid.fixed
    # seeds off the drawn slice of an integer variable belong to another picture
    ss = [s for s in seeds if all(
        s.state.get(k, v) == v for k, v in fixed.items() if grid.sorts[k] == "int")]
    sampled = [s for s in ss if s.origin != "witness"]
    if sampled:
        ax.scatter([s.state[x] for s in sampled], [s.state[y] for s in sampled], s=8,
                   color="black", edgecolors="white", linewidths=0.4, zorder=4)
    wit = [s for s in ss if s.origin == "witness"]
    if wit and not zero_measure:
        ax.scatter([s.state[x] for s in wit], [s.state[y] for s in wit], s=26, marker="D",
                   color=colour, edgecolors="black", linewidths=0.8, zorder=5)


def _legend_and_title(fig: Any, part: Partitioning, seeds: SeedSet | None, zero_total: int,
                      fixed: Mapping[str, float]) -> None:
    from matplotlib.lines import Line2D

    handles = [] if not zero_total else [
        Line2D([], [], marker="*", ls="", color="red", mec="black", ms=11,
               label="zero-measure partition (witness; line: its equality)")]
    if seeds is not None:
        handles += [Line2D([], [], marker="D", ls="", color="white", mec="black", label="witness seed"),
                    Line2D([], [], marker="o", ls="", color="black", mec="white", ms=4,
                           label=f"sampled seed ({seeds.sampler.get('method', '?')})")]
    if handles:
        fig.legend(handles=handles, loc="lower center", ncol=len(handles), fontsize=8,
                   frameon=False)
    held = ", ".join(f"{k} = {v:g}" for k, v in fixed.items())
    fig.suptitle(f"{part.target}: {len(part.partitions)} partitions, {zero_total} "
                 f"zero-measure" + (f"; {len(seeds)} seeds" if seeds is not None else "")
                 + (f" (held: {held})" if held else ""), fontsize=11)


def _zero_line(ax: Any, p: Partition, lits: list[T.Term], pts: Mapping[str, np.ndarray],
               shape: tuple[int, ...], xs: np.ndarray, ys: np.ndarray, reals: set[str]) -> None:
    """The zero set of the partition's equalities, where its other literals hold, as lines."""
    eqs = [l for l in lits if l.op == "eq" and l.args[0].sort == T.REAL and l.variables() & reals]
    rest = [l for l in lits if l not in eqs]
    with np.errstate(all="ignore"):
        mask = Condition(rest)(pts) if rest else np.ones(len(next(iter(pts.values()))), bool)
        for eq in eqs:
            lhs, rhs = values_fn(eq.args)(pts)
            f = np.asarray(lhs - rhs, dtype=float)
            f = np.broadcast_to(f, mask.shape).copy()
            if np.all(f == f.flat[0]):
                continue  # does not depend on the drawn variables: only the witness shows it
            f[~mask] = np.nan
            if np.isfinite(f).sum() < 4:
                continue
            ax.contour(xs, ys, f.reshape(shape), levels=[0.0], colors="red", linewidths=1.4,
                       zorder=5)
