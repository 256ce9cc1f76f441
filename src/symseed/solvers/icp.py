"""Interval constraint propagation (dReal style): branch and prune over the variable box.

A path condition's literals are compiled once into one vectorised function over a batch of
boxes (:mod:`symseed.core.enclosures` gives every node a rigorous enclosure of the value a
float64 run of the program computes there). For each box it

1. evaluates every node forward; a literal that no value in its enclosures can make true prunes
   the box; when every literal is true for every value and every operation's enclosure is
   finite (an infinite one may hide a NaN, for which every comparison is false), every float
   point of the box follows the path (a *certain* box: its midpoint is a witness candidate);
2. contracts (HC4): a literal's comparison narrows its arguments (``a > b`` on float values:
   ``a >= nextafter(b)``), and that propagates backward through sums, differences, products,
   quotients, negations and float32 roundings (with a float32 value's grid) down to the
   variables; a second forward pass meets the narrowed nodes and checks the literals again.

Boxes neither pruned nor certain are bisected along their relatively widest variable, depth
first, until the boxes run out (every box pruned: no float64 run takes the path, a proof), a
certain box is found, or the budget is spent. Boxes that get too small to split (a few ulps)
are the delta-feasible ones: their midpoints are candidates too, and what stays of them is
reported, never dropped.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import numpy as np

from symseed.core import enclosures as E, terms as T
from symseed.solvers.centred import centred
from symseed.solvers.icp_forms import CMP as _CMP, OP_FORMS as _OP_FORMS
from symseed.solvers.numeric import Box

_UNARY = ("cos", "sin", "tan", "exp", "log", "sqrt", "atan", "tanh", "floor")


class _Compiler:
    """Emits the straight-line HC4 function of one conjunction of literals."""

    def __init__(self, lits: Sequence[T.Term], names: Sequence[str]) -> None:
        self.lits = list(lits)
        self.index = {n: i for i, n in enumerate(names)}
        self.order = T.postorder(self.lits)
        self.g: dict[str, Any] = {"np": np, "E": E, "INF": math.inf, **_OP_FORMS}
        self.lines: list[str] = ["def _hc4(VL, VH):", "    ones = np.ones(VL.shape[1])",
                                 "    empty = np.zeros(VL.shape[1], dtype=bool)"]
        self.unsupported: set[str] = set()

    # -------------------------------------------------------------- forward
    def forward(self, p: str, meet: set[int] | None) -> None:
        """One forward pass; node intervals are ``{p}L{id}``/``{p}H{id}`` (booleans: can be
        true ``{p}T``, can be false ``{p}F``). With ``meet``: intersect with the backward
        pass's ``BL/BH`` of those nodes."""
        out = self.lines
        for n in self.order:
            i, op = n.id, n.op
            L, H = f"{p}L{i}", f"{p}H{i}"
            kids = list(n.children())
            if n.sort == T.BOOL:
                self._bool(n, p)
                continue
            if op == "const":
                if p == "P":  # constants are the same in every pass
                    v = n.value
                    f = float(v)
                    exact = isinstance(v, bool) or Fraction(f) == v
                    lo, hi = (f, f) if exact else (-math.inf, math.inf)  # not a float: unknown rounding
                    self.g[f"K{i}"] = (lo, hi)
                    out.append(f"    CL{i} = K{i}[0] * ones; CH{i} = K{i}[1] * ones")
                out.append(f"    {L} = CL{i}; {H} = CH{i}")
                continue
            if op == "var":
                j = self.index.get(n.args[0])
                if j is None:
                    out.append(f"    {L} = -INF * ones; {H} = INF * ones")
                else:
                    out.append(f"    {L} = VL[{j}]; {H} = VH[{j}]")
            else:
                a = [f"{p}L{c.id}, {p}H{c.id}" for c in kids]
                if op in ("add", "sub", "mul", "div", "idiv", "mod"):
                    out.append(f"    {L}, {H} = I[{op!r}]({a[0]}, {a[1]})")
                elif op == "neg":
                    out.append(f"    {L}, {H} = I['neg']({a[0]})")
                elif op == "pow":
                    out.append(f"    {L}, {H} = I['pow']({a[0].split(', ')[0]}, "
                               f"{a[0].split(', ')[1]}, {int(n.args[1].value)})")
                elif op in _UNARY:
                    out.append(f"    {L}, {H} = I[{op!r}]({a[0]})")
                elif op in T.ROUNDING:
                    widen = kids[0].op in T.TRANSCENDENTAL
                    out.append(f"    {L}, {H} = R[{op!r}][0]({a[0]}, {widen})")
                elif op == "to_real":
                    out.append(f"    {L}, {H} = {p}L{kids[0].id}, {p}H{kids[0].id}")
                elif op == "ite":
                    c, x, y = kids
                    cT, cF = f"{p}T{c.id}", f"{p}F{c.id}"
                    xl, xh, yl, yh = f"{p}L{x.id}", f"{p}H{x.id}", f"{p}L{y.id}", f"{p}H{y.id}"
                    out.append(f"    {L} = np.where({cT} & {cF}, np.minimum({xl}, {yl}), "
                               f"np.where({cT}, {xl}, {yl}))")
                    out.append(f"    {H} = np.where({cT} & {cF}, np.maximum({xh}, {yh}), "
                               f"np.where({cT}, {xh}, {yh}))")
                else:  # an op without an enclosure: the whole line (sound, weak)
                    self.unsupported.add(op)
                    out.append(f"    {L} = -INF * ones; {H} = INF * ones")
            if meet is not None and i in meet:
                out.append(f"    {L} = np.maximum({L}, BL{i}); {H} = np.minimum({H}, BH{i})")
                if op in T.ROUNDING:
                    out.append(f"    {L}, {H} = R[{op!r}][1]({L}, {H})")
                out.append(f"    empty |= {L} > {H}")

    def _bool(self, n: T.Term, p: str) -> None:
        out, i, op = self.lines, n.id, n.op
        Tn, Fn = f"{p}T{i}", f"{p}F{i}"
        kids = list(n.children())
        if op == "const":
            out.append(f"    {Tn} = {bool(n.value)!r} & ones.astype(bool); {Fn} = {(not n.value)!r} & ones.astype(bool)")
        elif op in _CMP and kids[0].sort != T.BOOL:
            al, ah = f"{p}L{kids[0].id}", f"{p}H{kids[0].id}"
            bl, bh = f"{p}L{kids[1].id}", f"{p}H{kids[1].id}"
            if op == "lt":
                t, f = f"{al} < {bh}", f"{ah} >= {bl}"
            elif op == "le":
                t, f = f"{al} <= {bh}", f"{ah} > {bl}"
            elif op == "gt":
                t, f = f"{ah} > {bl}", f"{al} <= {bh}"
            elif op == "ge":
                t, f = f"{ah} >= {bl}", f"{al} < {bh}"
            else:
                meets = f"(({al} <= {bh}) & ({bl} <= {ah}))"
                point = f"~(({al} == {ah}) & ({bl} == {bh}) & ({al} == {bl}))"
                t, f = (meets, point) if op == "eq" else (point, meets)
            out.append(f"    {Tn} = {t}; {Fn} = {f}")
        elif op in ("eq", "ne"):  # booleans compared
            aT, aF, bT, bF = (f"{p}{s}{c.id}" for c in kids for s in ("T", "F"))
            same = f"(({aT} & {bT}) | ({aF} & {bF}))"
            diff = f"(({aT} & {bF}) | ({aF} & {bT}))"
            t, f = (same, diff) if op == "eq" else (diff, same)
            out.append(f"    {Tn} = {t}; {Fn} = {f}")
        elif op == "not":
            c = kids[0].id
            out.append(f"    {Tn} = {p}F{c}; {Fn} = {p}T{c}")
        elif op in ("and", "or"):
            a, b = kids[0].id, kids[1].id
            if op == "and":
                out.append(f"    {Tn} = {p}T{a} & {p}T{b}; {Fn} = {p}F{a} | {p}F{b}")
            else:
                out.append(f"    {Tn} = {p}T{a} | {p}T{b}; {Fn} = {p}F{a} & {p}F{b}")
        elif op == "ite":
            c, x, y = (k.id for k in kids)
            out.append(f"    {Tn} = ({p}T{c} & {p}T{x}) | ({p}F{c} & {p}T{y}); "
                       f"{Fn} = ({p}T{c} & {p}F{x}) | ({p}F{c} & {p}F{y})")
        else:  # a boolean variable or an unknown operator: either value
            out.append(f"    {Tn} = ones.astype(bool); {Fn} = ones.astype(bool)")

    # -------------------------------------------------------------- backward
    def backward(self) -> set[int]:
        """Contractions from the literals down to the variables; returns the touched nodes."""
        out = self.lines
        touched: set[int] = set()

        def touch(t: T.Term) -> bool:
            if t.op == "const" or t.sort == T.BOOL:
                return False
            if t.id not in touched:
                touched.add(t.id)
                out.append(f"    BL{t.id} = PL{t.id}; BH{t.id} = PH{t.id}")
            return True

        def contract(op: str, kids: list[T.Term], before: str, after: str) -> None:
            """Emits the call of ``op``'s backward rule: the operands' intervals between
            ``before`` and ``after`` in, the touched operands' out."""
            ins = [f"(BL{k.id}, BH{k.id})" if touch(k) else f"(PL{k.id}, PH{k.id})" for k in kids]
            outs = [f"(BL{k.id}, BH{k.id})" if k.id in touched else "_" for k in kids]
            if outs.count("_") < len(outs):
                out.append(f"    {', '.join(outs)}, = B[{op!r}]({before}{', '.join(ins)}{after})")

        def literal(l: T.Term) -> None:
            if l.op == "and":
                literal(l.args[0])
                literal(l.args[1])
                return
            if l.op not in _OP_FORMS["B"] or l.args[0].sort == T.BOOL:
                return
            a, b = l.args
            contract(l.op, [a, b], "", f", {a.sort == T.INT and b.sort == T.INT}")

        for l in self.lits:
            literal(l)
        for n in reversed(self.order):
            if n.id not in touched:
                continue
            i, op = n.id, n.op
            out.append(f"    empty |= BL{i} > BH{i}")
            kids = list(n.children())
            if op in _OP_FORMS["B"] and len({k.id for k in kids}) == len(kids):
                # the op's backward rule (an operand twice, x - x: each result would hold only
                # what its own side says, and the second would overwrite the first; skipped)
                contract(op, kids, f"(BL{i}, BH{i}), ", "")
            elif op in T.ROUNDING and kids[0].op not in T.TRANSCENDENTAL:
                a = kids[0]
                out.append(f"    BL{i}, BH{i} = R[{op!r}][1](BL{i}, BH{i})")
                out.append(f"    empty |= BL{i} > BH{i}")
                if touch(a):
                    out.append(f"    _l, _h = R[{op!r}][2](BL{i}, BH{i})")
                    out.append(f"    BL{a.id} = np.maximum(BL{a.id}, _l); BH{a.id} = np.minimum(BH{a.id}, _h)")
        return touched

    def build(self) -> Callable[..., Any]:
        self.forward("P", None)
        alive1 = " & ".join(f"PT{l.id}" for l in self.lits) or "ones.astype(bool)"
        certain = " & ".join(f"~PF{l.id}" for l in self.lits) or "ones.astype(bool)"
        self.lines.append(f"    alive = {alive1}")
        self.lines.append(f"    certain = {certain}")
        # an infinite enclosure may hide a NaN (0/0, inf - inf, 0 * inf), which no comparison
        # holds for: only boxes whose operations all have finite enclosures are certain
        for n in self.order:
            if n.sort != T.BOOL and n.op not in ("const", "var"):
                self.lines.append(f"    certain &= np.isfinite(PL{n.id}) & np.isfinite(PH{n.id})")
        touched = self.backward()
        nl, nh = [f"VL[{j}]" for j in range(len(self.index))], [f"VH[{j}]" for j in range(len(self.index))]
        for n in self.order:
            if n.op == "var" and n.id in touched and n.args[0] in self.index:
                j = self.index[n.args[0]]
                nl[j], nh[j] = f"BL{n.id}", f"BH{n.id}"
        self.lines.append(f"    NL = np.array([{', '.join(nl)}]); NH = np.array([{', '.join(nh)}])")
        self.lines.append("    empty |= np.any(NL > NH, axis=0)")
        self.lines.append("    VL, VH = np.maximum(VL, NL), np.minimum(VH, NH)")
        self.forward("M", touched)
        alive2 = " & ".join(f"MT{l.id}" for l in self.lits) or "ones.astype(bool)"
        self.lines.append(f"    alive &= ~empty & {alive2}")
        self.lines.append("    return alive, certain & alive, VL, VH")
        code = "\n".join(self.lines)
        exec(compile(code, "<icp contractor>", "exec"), self.g)  # noqa: S102 - our own terms
        hc4: Callable[..., Any] = self.g["_hc4"]
        return hc4


@dataclass
class Outcome:
    """How a search ended: ``infeasible`` (every box pruned: a proof), or ``open`` with what
    was left (boxes not yet decided, the smallest of them delta-feasible)."""

    status: str = "open"
    boxes: int = 0  # boxes evaluated
    open_boxes: int = 0  # boxes left undecided when the search stopped
    tiny_boxes: int = 0  # boxes too small to split that were neither pruned nor certain
    certain_boxes: int = 0
    unsupported: tuple[str, ...] = ()
    seconds: float = 0.0

    def describe(self) -> str:
        extra = f"; no interval enclosure for {', '.join(self.unsupported)}" if self.unsupported else ""
        if self.boxes == 1:  # the whole box only, not split
            return f"interval propagation (HC4) over the whole box leaves it non-empty{extra}"
        return (f"interval propagation: {self.boxes} boxes, {self.open_boxes} left undecided, "
                f"{self.tiny_boxes} delta-feasible boxes (a few ulps wide) whose midpoints do not "
                f"follow the path{extra}")


_CACHE: dict[tuple[tuple[T.Term, ...], tuple[str, ...]], tuple[Callable[..., Any], tuple[str, ...]]] = {}


def contractor(lits: Sequence[T.Term], names: Sequence[str]) -> tuple[Callable[..., Any], tuple[str, ...]]:
    key = (tuple(lits), tuple(names))
    got = _CACHE.get(key)
    if got is None:
        c = _Compiler(lits, names)
        got = (c.build(), tuple(sorted(c.unsupported)))
        if len(_CACHE) > 256:
            _CACHE.clear()
        _CACHE[key] = got
    return got


class Search:
    """Branch and prune over ``box`` for ``lits``; iterate for witness candidates (points of
    certain boxes first as found, then of delta-feasible ones); ``outcome`` tells the end."""

    def __init__(self, lits: Sequence[T.Term], box: Box, max_boxes: int = 200_000,
                 seconds: float = 5.0, batch: int = 2048, stop: Callable[[], bool] | None = None,
                 max_candidates: int = 16, rng: np.random.Generator | None = None,
                 probe_every: int = 16, probe_points: int = 4096, centred: bool = True) -> None:
        self.lits = list(lits)
        self.box = box
        self.max_boxes = max_boxes
        self.seconds = seconds
        self.batch = batch
        self.stop = stop or (lambda: False)
        self.max_candidates = max_candidates
        self.rng = rng if rng is not None else np.random.default_rng(0)
        self.probe_every = probe_every
        self.centred = centred
        self.probe_points = probe_points
        self.outcome = Outcome()

    def _probe(self, lo: np.ndarray, hi: np.ndarray, span: np.ndarray) -> list[dict[str, Any]]:
        """Points drawn in the undecided boxes (by relative volume) where the compiled
        condition holds in float64: what pruning leaves is where thin paths are found."""
        from symseed.solvers.compiled import violation_fn

        with np.errstate(all="ignore"):
            vol = np.prod(np.maximum((hi - lo) / span, 1e-300), axis=0)
            p = vol / vol.sum() if np.isfinite(vol.sum()) and vol.sum() > 0 else None
        pick = self.rng.choice(lo.shape[1], size=self.probe_points, p=p)
        u = self.rng.uniform(0.0, 1.0, (lo.shape[0], self.probe_points))
        a, b = lo[:, pick], hi[:, pick]
        x = np.clip(a + (b - a) * u, a, b)
        pts = {}
        for j, name in enumerate(self.box.names):
            pts[name] = np.rint(x[j]).astype(np.int64) if self.box.integer[j] else x[j]
        score = violation_fn(self.lits)(pts)
        out = []
        for i in np.flatnonzero(score == 0.0)[:4]:
            out.append({k: (int(v[i]) if self.box.integer[j] else float(v[i]))
                        for j, (k, v) in enumerate(pts.items())})
        return out

    def _point(self, lo: np.ndarray, hi: np.ndarray) -> dict[str, Any]:
        pt: dict[str, Any] = {}
        for j, name in enumerate(self.box.names):
            m = lo[j] / 2 + hi[j] / 2
            m = min(max(m, lo[j]), hi[j])
            pt[name] = int(math.floor(m)) if self.box.integer[j] else float(m)
        return pt

    def __iter__(self) -> Iterator[dict[str, Any]]:
        t0 = time.monotonic()
        fn, unsupported = contractor(self.lits, self.box.names)
        cfn = centred(self.lits, self.box.names) if self.centred else None
        out = self.outcome
        out.unsupported = unsupported
        lo0 = np.array(self.box.low, dtype=float)[:, None]
        hi0 = np.array(self.box.high, dtype=float)[:, None]
        span = np.where(hi0 > lo0, hi0 - lo0, 1.0)
        span = np.where(np.isfinite(span), span, np.finfo(float).max)
        is_int = np.array(self.box.integer, dtype=bool)
        stack_lo, stack_hi = lo0, hi0
        yielded = 0
        tiny: list[tuple[np.ndarray, np.ndarray]] = []
        rounds = 0
        while stack_lo.shape[1]:
            rounds += 1
            if rounds % self.probe_every == 0 and yielded < self.max_candidates:
                for q in self._probe(stack_lo, stack_hi, span):
                    yielded += 1
                    yield q
            if (out.boxes >= self.max_boxes or time.monotonic() - t0 > self.seconds
                    or self.stop()):
                out.open_boxes = stack_lo.shape[1] + len(tiny)
                break
            k = min(self.batch, stack_lo.shape[1])
            lo, hi = stack_lo[:, -k:], stack_hi[:, -k:]
            stack_lo, stack_hi = stack_lo[:, :-k], stack_hi[:, :-k]
            out.boxes += k
            with np.errstate(all="ignore"):
                alive, certain, lo, hi = fn(lo, hi)
            if is_int.any():
                int_lo = np.where(is_int[:, None], np.ceil(lo), lo)
                int_hi = np.where(is_int[:, None], np.floor(hi), hi)
                narrowed = np.any((int_lo != lo) | (int_hi != hi), axis=0)
                lo, hi = int_lo, int_hi
                alive &= ~np.any(lo > hi, axis=0)
                # the literals were checked on the contracted box, not on the integers inside
                # it: such a box is checked again (its integer ends only narrow: this ends)
                again = alive & ~certain & narrowed
                stack_lo = np.concatenate([stack_lo, lo[:, again]], axis=1)
                stack_hi = np.concatenate([stack_hi, hi[:, again]], axis=1)
                alive &= ~again
            for c in np.flatnonzero(certain):
                out.certain_boxes += 1
                if yielded < self.max_candidates:
                    yielded += 1
                    yield self._point(lo[:, c], hi[:, c])
            rest = alive & ~certain
            lo, hi = lo[:, rest], hi[:, rest]
            if cfn is not None and lo.shape[1]:
                with np.errstate(all="ignore"):
                    keep = cfn(lo, hi)
                lo, hi = lo[:, keep], hi[:, keep]
            if not lo.shape[1]:
                continue
            rel = (hi - lo) / span
            # a dimension can be split when it holds a float strictly between its ends
            splittable = np.where(is_int[:, None], hi - lo >= 1,
                                  np.nextafter(lo, math.inf) < hi)
            rel = np.where(splittable, rel, -1.0)
            dim = np.argmax(rel, axis=0)
            cols = np.arange(lo.shape[1])
            small = rel[dim, cols] < 1e-13  # a few ulps of the box: delta-feasible, not split
            for c in np.flatnonzero(small):
                tiny.append((lo[:, c], hi[:, c]))
            keep = ~small
            lo, hi, dim = lo[:, keep], hi[:, keep], dim[keep]
            if not lo.shape[1]:
                continue
            cols = np.arange(lo.shape[1])
            a, b = lo[dim, cols], hi[dim, cols]
            mid = a / 2 + b / 2
            mid = np.where(is_int[dim], np.floor(mid), mid)
            mid = np.clip(mid, a, b)
            left_hi, right_lo = hi.copy(), lo.copy()
            left_hi[dim, cols] = mid
            right_lo[dim, cols] = np.where(is_int[dim], mid + 1, np.where(mid < b, mid, b))
            # the right half last: it is popped first (depth first, a fixed order)
            stack_lo = np.concatenate([stack_lo, lo, right_lo], axis=1)
            stack_hi = np.concatenate([stack_hi, left_hi, hi], axis=1)
        out.tiny_boxes = len(tiny)
        for tlo, thi in tiny[: self.max_candidates]:
            yield self._point(tlo, thi)
        if not stack_lo.shape[1] and out.open_boxes == 0 and not tiny and out.certain_boxes == 0:
            out.status = "infeasible"
        out.seconds = time.monotonic() - t0
