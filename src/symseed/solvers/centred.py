"""The centred (mean-value / slope) form of a path condition's literals, for branch and prune
(:mod:`symseed.solvers.icp`): compiled once per condition into one vectorised function that
prunes boxes where interval evaluation alone is too wide."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from fractions import Fraction
from typing import Any

import numpy as np

from symseed.core import enclosures as E, terms as T
from symseed.solvers.icp_forms import CMP as _CMP, OP_FORMS as _OP_FORMS, Arr as _Arr


class _Centered:
    """The centred (mean-value / slope) form, for the literals' arguments: every node as
    ``c + sum_j S_j * (x_j - m_j) + R`` over the box (``m`` its midpoint, ``c`` an enclosure
    of a value at ``m``, ``S_j`` slopes enclosed over the box, ``R`` the float rounding errors
    met on the way). Over a small box its overestimation is quadratic in the width, where plain
    interval evaluation of a long computation (RK4's four stages) is linear with a large
    constant. Only forward, only to prune: a literal refuted on it prunes the box."""

    def __init__(self, lits: Sequence[T.Term], names: Sequence[str]) -> None:
        self.lits = [l for l in lits if l.op in _CMP and l.args[0].sort != T.BOOL]
        self.index = {n: i for i, n in enumerate(names)}
        self.order = T.postorder([a for l in self.lits for a in l.args])
        self.lines = ["def _centered(VL, VH):", "    V, B = VL.shape",
                      "    ones = np.ones(B); zs = np.zeros((V, B))",
                      "    M = np.clip(VL / 2 + VH / 2, VL, VH)",
                      "    DL = E.sum_down(VL, -M); DH = E.sum_up(VH, -M)",
                      "    alive = np.ones(B, dtype=bool)"]
        self.g: dict[str, Any] = {"np": np, "E": E, "INF": math.inf, **_OP_FORMS, "_slope_sum": _slope_sum,
                                  "_unary_slope": _unary_slope, "_round_err": _round_err,
                                  "_float_err": _float_err}

    def build(self) -> Callable[..., Any]:
        for n in self.order:
            self._node(n)
        for l in self.lits:
            self._literal(l)
        self.lines.append("    return alive")
        exec(compile("\n".join(self.lines), "<icp centred form>", "exec"), self.g)  # noqa: S102
        centered: Callable[..., Any] = self.g["_centered"]
        return centered

    def _node(self, n: T.Term) -> None:
        """The lines of node ``n``: its natural range A, centre C, slope S (V x B) and
        remainder R."""
        out = self.lines
        i, op = n.id, n.op
        kids = list(n.children())
        if op == "const":
            v = n.value
            f = float(v)
            exact = isinstance(v, bool) or Fraction(f) == v
            lo, hi = (f, f) if exact else (-math.inf, math.inf)
            self.g[f"K{i}"] = (lo, hi)
            out.append(f"    AL{i} = K{i}[0] * ones; AH{i} = K{i}[1] * ones; CL{i} = AL{i}; CH{i} = AH{i}")
            out.append(f"    SL{i} = zs; SH{i} = zs; RL{i} = 0 * ones; RH{i} = 0 * ones")
            return
        if op == "var" and n.args[0] in self.index:
            j = self.index[n.args[0]]
            out.append(f"    AL{i} = VL[{j}]; AH{i} = VH[{j}]; CL{i} = M[{j}]; CH{i} = M[{j}]")
            out.append(f"    SL{i} = zs.copy(); SL{i}[{j}] = 1.0; SH{i} = SL{i}; RL{i} = 0 * ones; RH{i} = 0 * ones")
            return
        # n itself stands in for a missing child: only the no-slope branch runs without one
        a = kids[0] if kids else n
        b = kids[1] if len(kids) > 1 else n
        if op in ("add", "sub"):
            form = f"I[{op!r}]"
            out.append(f"    AL{i}, AH{i} = {form}(AL{a.id}, AH{a.id}, AL{b.id}, AH{b.id})")
            out.append(f"    CL{i}, CH{i} = {form}(CL{a.id}, CH{a.id}, CL{b.id}, CH{b.id})")
            out.append(f"    SL{i}, SH{i} = {form}(SL{a.id}, SH{a.id}, SL{b.id}, SH{b.id})")
            out.append(f"    RL{i}, RH{i} = {form}(RL{a.id}, RH{a.id}, RL{b.id}, RH{b.id})")
        elif op == "neg":
            out.append(f"    AL{i}, AH{i} = -AH{a.id}, -AL{a.id}; CL{i}, CH{i} = -CH{a.id}, -CL{a.id}")
            out.append(f"    SL{i}, SH{i} = -SH{a.id}, -SL{a.id}; RL{i}, RH{i} = -RH{a.id}, -RL{a.id}")
        elif op == "to_real":
            out.append(f"    AL{i}, AH{i}, CL{i}, CH{i} = AL{a.id}, AH{a.id}, CL{a.id}, CH{a.id}")
            out.append(f"    SL{i}, SH{i}, RL{i}, RH{i} = SL{a.id}, SH{a.id}, RL{a.id}, RH{a.id}")
        elif op == "mul":
            # a*b = ca*cb + (ca*Sb + Sa*B) dx + ca*Rb + Ra*B
            out.append(f"    AL{i}, AH{i} = E.i_mul(AL{a.id}, AH{a.id}, AL{b.id}, AH{b.id})")
            out.append(f"    CL{i}, CH{i} = E.i_mul(CL{a.id}, CH{a.id}, CL{b.id}, CH{b.id})")
            out.append(f"    _1 = E.i_mul(CL{a.id}, CH{a.id}, SL{b.id}, SH{b.id}); _2 = E.i_mul(SL{a.id}, SH{a.id}, AL{b.id}, AH{b.id})")
            out.append(f"    SL{i}, SH{i} = E.i_add(*_1, *_2)")
            out.append(f"    _1 = E.i_mul(CL{a.id}, CH{a.id}, RL{b.id}, RH{b.id}); _2 = E.i_mul(RL{a.id}, RH{a.id}, AL{b.id}, AH{b.id})")
            out.append(f"    RL{i}, RH{i} = E.i_add(*_1, *_2)")
        elif op == "div":
            # 1/b by its slope -1/b^2, then the product rule
            out.append(f"    IAL, IAH = E.i_div(ones, ones, AL{b.id}, AH{b.id}); ICL, ICH = E.i_div(ones, ones, CL{b.id}, CH{b.id})")
            out.append(f"    _hl, _hh = np.minimum(AL{b.id}, CL{b.id}), np.maximum(AH{b.id}, CH{b.id})")
            out.append("    _dl, _dh = E.i_mul(_hl, _hh, _hl, _hh); _dl, _dh = E.i_div(-ones, -ones, _dl, _dh)")
            out.append(f"    ISL, ISH = E.i_mul(_dl, _dh, SL{b.id}, SH{b.id}); IRL, IRH = E.i_mul(_dl, _dh, RL{b.id}, RH{b.id})")
            out.append(f"    AL{i}, AH{i} = E.i_div(AL{a.id}, AH{a.id}, AL{b.id}, AH{b.id})")
            out.append(f"    CL{i}, CH{i} = E.i_mul(CL{a.id}, CH{a.id}, ICL, ICH)")
            out.append(f"    _1 = E.i_mul(CL{a.id}, CH{a.id}, ISL, ISH); _2 = E.i_mul(SL{a.id}, SH{a.id}, IAL, IAH)")
            out.append(f"    SL{i}, SH{i} = E.i_add(*_1, *_2)")
            out.append(f"    _1 = E.i_mul(CL{a.id}, CH{a.id}, IRL, IRH); _2 = E.i_mul(RL{a.id}, RH{a.id}, IAL, IAH)")
            out.append(f"    RL{i}, RH{i} = E.i_add(*_1, *_2)")
        elif op in ("cos", "sin", "exp", "sqrt", "pow"):
            extra = int(n.args[1].value) if op == "pow" else 0
            out.append(f"    (AL{i}, AH{i}, CL{i}, CH{i}, SL{i}, SH{i}, RL{i}, RH{i}) = _unary_slope("
                       f"{op!r}, {extra}, AL{a.id}, AH{a.id}, CL{a.id}, CH{a.id}, SL{a.id}, SH{a.id}, RL{a.id}, RH{a.id})")
        elif op in T.ROUNDING:
            widen = a.op in T.TRANSCENDENTAL
            out.append(f"    AL{i}, AH{i} = R[{op!r}][0](AL{a.id}, AH{a.id}, {widen})")
            out.append(f"    CL{i}, CH{i}, SL{i}, SH{i} = CL{a.id}, CH{a.id}, SL{a.id}, SH{a.id}")
            out.append(f"    RL{i}, RH{i} = _round_err({op!r}, {widen}, AL{a.id}, AH{a.id}, RL{a.id}, RH{a.id})")
        else:  # no slope: the whole range as remainder around the centre of the range
            out.append(f"    AL{i} = -INF * ones; AH{i} = INF * ones; CL{i} = 0 * ones; CH{i} = 0 * ones")
            out.append(f"    SL{i} = zs; SH{i} = zs; RL{i} = -INF * ones; RH{i} = INF * ones")
        if op in ("add", "sub", "mul", "div", "cos", "sin", "exp", "sqrt", "pow"):
            # the program rounds this result (float64; libm within a few ulps): the slope
            # form follows exact values, so the rounding error joins the remainder
            k = 1 if op in ("add", "sub", "mul", "div") else 8
            out.append(f"    RL{i}, RH{i} = _float_err({k}, AL{i}, AH{i}, RL{i}, RH{i})")

    def _literal(self, l: T.Term) -> None:
        """The lines that prune the boxes where literal ``l`` fails on the centred forms of its
        arguments (met with their natural ranges)."""
        out = self.lines
        x, y = l.args
        for t in (x, y):
            out.append(f"    _l, _h = _slope_sum(CL{t.id}, CH{t.id}, SL{t.id}, SH{t.id}, RL{t.id}, RH{t.id}, DL, DH)")
            out.append(f"    GL{t.id} = np.maximum(_l, AL{t.id}); GH{t.id} = np.minimum(_h, AH{t.id})")
        al, ah, bl, bh = f"GL{x.id}", f"GH{x.id}", f"GL{y.id}", f"GH{y.id}"
        cond = {"lt": f"{al} < {bh}", "le": f"{al} <= {bh}", "gt": f"{ah} > {bl}",
                "ge": f"{ah} >= {bl}", "eq": f"({al} <= {bh}) & ({bl} <= {ah})",
                "ne": "ones.astype(bool)"}[l.op]
        out.append(f"    alive &= ({cond}) | np.isnan({al}) | np.isnan({bl})")


def _slope_sum(cl: _Arr, ch: _Arr, sl: _Arr, sh: _Arr, rl: _Arr, rh: _Arr, dl: _Arr, dh: _Arr
               ) -> tuple[_Arr, _Arr]:
    """c + sum_j S_j * D_j + R, rounded outward."""
    pl, ph = E.i_mul(sl, sh, dl, dh)
    lo, hi = E.i_add(cl, ch, rl, rh)
    for j in range(pl.shape[0]):
        lo, hi = E.i_add(lo, hi, pl[j], ph[j])
    return lo, hi


def _unary_slope(op: str, n: int, al: _Arr, ah: _Arr, cl: _Arr, ch: _Arr, sl: _Arr, sh: _Arr,
                 rl: _Arr, rh: _Arr) -> tuple[_Arr, _Arr, _Arr, _Arr, _Arr, _Arr, _Arr, _Arr]:
    """g(a) = g(c) + g'(xi) * (S dx + R), xi anywhere between the centre and the range."""
    xl, xh = np.minimum(al, cl), np.maximum(ah, ch)
    if op == "cos":
        dl, dh = E.i_sin(xl, xh)
        dl, dh = -dh, -dl
        A, C = E.i_cos(al, ah), E.i_cos(cl, ch)
    elif op == "sin":
        dl, dh = E.i_cos(xl, xh)
        A, C = E.i_sin(al, ah), E.i_sin(cl, ch)
    elif op == "exp":
        dl, dh = E.i_exp(xl, xh)
        A, C = E.i_exp(al, ah), E.i_exp(cl, ch)
    elif op == "sqrt":
        sl_, sh_ = E.i_sqrt(xl, xh)
        dl, dh = E.i_div(0.5 * np.ones_like(sl_), 0.5 * np.ones_like(sl_), sl_, sh_)
        A, C = E.i_sqrt(al, ah), E.i_sqrt(cl, ch)
    else:  # pow n: n * x^(n-1)
        if n - 1 >= 1:
            dl, dh = E.i_pow(xl, xh, n - 1) if n - 1 > 1 else (xl, xh)
        else:
            dl, dh = np.ones_like(xl), np.ones_like(xl)
        dl, dh = E.i_mul(dl, dh, float(n) * np.ones_like(dl), float(n) * np.ones_like(dl))
        A, C = E.i_pow(al, ah, n), E.i_pow(cl, ch, n)
    SL, SH = E.i_mul(dl, dh, sl, sh)
    RL, RH = E.i_mul(dl, dh, rl, rh)
    return A[0], A[1], C[0], C[1], SL, SH, RL, RH


_UNIT = {"float32": (2.0**-24, 2.0**-149), "float16": (2.0**-11, 2.0**-24)}


def _float_err(k: int, al: _Arr, ah: _Arr, rl: _Arr, rh: _Arr) -> tuple[_Arr, _Arr]:
    """R plus k float64 rounding errors of a value in [al, ah] (inf where it is unbounded)."""
    m = np.maximum(np.abs(al), np.abs(ah))
    e = E.up(m * (k * 2.0**-53 * (1 + 2.0**-40)) + 5e-324)
    return E.sum_down(rl, -e), E.sum_up(rh, e)


def _round_err(op: str, widen: bool, al: _Arr, ah: _Arr, rl: _Arr, rh: _Arr) -> tuple[_Arr, _Arr]:
    """R plus the error of rounding a value of [al, ah] to the format (and, after a library
    function of the format, a few of its ulps more)."""
    u, tiny = _UNIT[op]
    if widen:
        u *= 10
    m = np.maximum(np.abs(al), np.abs(ah))
    e = E.up(m * (u * (1 + 2.0**-40)) + tiny)
    return E.sum_down(rl, -e), E.sum_up(rh, e)


_CENTRED: dict[tuple[tuple[T.Term, ...], tuple[str, ...]], Callable[..., Any]] = {}


def centred(lits: Sequence[T.Term], names: Sequence[str]) -> Callable[..., Any]:
    key = (tuple(lits), tuple(names))
    got = _CENTRED.get(key)
    if got is None:
        got = _Centered(lits, names).build()
        if len(_CENTRED) > 256:
            _CENTRED.clear()
        _CENTRED[key] = got
    return got
