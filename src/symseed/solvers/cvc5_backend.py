"""cvc5 with real transcendental functions, used only to prove a path condition infeasible.

On satisfiable transcendental problems cvc5 answers unknown or runs on (ignoring its time limits),
so it is called under a small resource limit, inside the killable solver process.
"""

from __future__ import annotations

from collections.abc import Callable
from fractions import Fraction
from typing import Any

import cvc5
from cvc5 import Kind

from symseed.solvers.nodes import Args, OpsTable, children_first


class _Ctx:
    """What a builder needs besides its operands: the term manager and the node table."""

    def __init__(self, tm: Any, ops_table: OpsTable) -> None:
        self.tm = tm
        self.ops = ops_table
        self.integer = tm.getIntegerSort()

    def real(self, t: Any) -> Any:
        return self.tm.mkTerm(Kind.TO_REAL, t) if t.getSort() == self.integer else t

    def same(self, a: Any, b: Any) -> tuple[Any, Any]:
        return (self.real(a), self.real(b)) if a.getSort() != b.getSort() else (a, b)


_Build = Callable[[_Ctx, list[Any], Args], Any]


def _kind(kind: Kind, real: bool = False) -> _Build:
    """``kind`` applied to the operands, of one sort (integers lifted where sorts differ; all of
    them when ``real``)."""
    def f(c: _Ctx, kids: list[Any], args: Args) -> Any:
        if real:
            kids = [c.real(k) for k in kids]
        elif len(kids) == 2 and kids[0].getSort() != c.tm.getBooleanSort():
            kids = list(c.same(*kids))
        return c.tm.mkTerm(kind, *kids)
    return f


def _pow(c: _Ctx, kids: list[Any], args: Args) -> Any:
    t = kids[0]
    for _ in range(int(c.ops[args[1][1]][1][0][1]) - 1):
        t = c.tm.mkTerm(Kind.MULT, t, kids[0])
    return t


def _int_div(op: str) -> _Build:
    def f(c: _Ctx, kids: list[Any], args: Args) -> Any:
        a, b = kids
        q = c.tm.mkTerm(Kind.TO_INTEGER, c.tm.mkTerm(Kind.DIVISION, c.real(a), c.real(b)))
        return q if op == "idiv" else c.tm.mkTerm(Kind.SUB, a, c.tm.mkTerm(Kind.MULT, b, q))
    return f


def _ite(c: _Ctx, kids: list[Any], args: Args) -> Any:
    cond, a, b = kids
    return c.tm.mkTerm(Kind.ITE, cond, *c.same(a, b))


#: cvc5's form of the ops of :data:`symseed.core.ops.OPS` whose ``cvc5`` flag is set (keyed by
#: the same names); the others answer unknown
CVC5_FORMS: dict[str, _Build] = {
    "add": _kind(Kind.ADD), "sub": _kind(Kind.SUB), "mul": _kind(Kind.MULT),
    "div": _kind(Kind.DIVISION, real=True), "neg": _kind(Kind.NEG), "pow": _pow,
    "to_real": lambda c, kids, args: c.real(kids[0]),
    "floor": _kind(Kind.TO_INTEGER, real=True), "idiv": _int_div("idiv"), "mod": _int_div("mod"),
    "ite": _ite, "lt": _kind(Kind.LT), "le": _kind(Kind.LEQ), "gt": _kind(Kind.GT),
    "ge": _kind(Kind.GEQ), "eq": _kind(Kind.EQUAL), "ne": _kind(Kind.DISTINCT),
    "not": _kind(Kind.NOT), "and": _kind(Kind.AND), "or": _kind(Kind.OR),
    "cos": _kind(Kind.COSINE, real=True), "sin": _kind(Kind.SINE, real=True),
    "tan": _kind(Kind.TANGENT, real=True), "exp": _kind(Kind.EXPONENTIAL, real=True),
    "atan": _kind(Kind.ARCTANGENT, real=True), "sqrt": _kind(Kind.SQRT, real=True),
}


def check_cvc5(ops: OpsTable, var_sorts: dict[str, str], lit_ids: list[int],
               rlimit: int) -> tuple[str, str]:
    """(status, reason) of the conjunction of ``lit_ids`` over the node table ``ops``."""
    tm = cvc5.TermManager()
    slv = cvc5.Solver(tm)
    slv.setLogic("ALL")
    slv.setOption("rlimit-per", str(int(rlimit)))
    real, integer, boolean = tm.getRealSort(), tm.getIntegerSort(), tm.getBooleanSort()
    memo: dict[int, Any] = {}
    c = _Ctx(tm, ops)

    def build(nid: int) -> Any:
        children_first(ops, nid, memo, build_one)
        return memo[nid]

    def build_one(nid: int) -> Any:
        op, args = ops[nid]
        kids = [memo[a[1]] for a in args if a[0] == "t"]
        if op == "const":
            v = args[0][1]
            if isinstance(v, bool):
                t = tm.mkBoolean(v)
            elif isinstance(v, int):
                t = tm.mkInteger(v)
            else:
                t = tm.mkReal(str(Fraction(v[0], v[1])))
        elif op == "var":
            name = args[0][1]
            sort = {"Real": real, "Int": integer, "Bool": boolean}[var_sorts.get(name, "Real")]
            t = tm.mkConst(sort, name)
        elif op in CVC5_FORMS:
            t = CVC5_FORMS[op](c, kids, args)
        else:
            raise _Unsupported(op)
        memo[nid] = t
        return t

    try:
        for lid in lit_ids:
            slv.assertFormula(build(lid))
        r = slv.checkSat()
    except _Unsupported as e:
        return "unknown", f"cvc5: no encoding for {e.args[0]}"
    except RuntimeError as e:  # cvc5 reports resource-outs and internal limits this way
        return "unknown", f"cvc5: {e}"
    if r.isUnsat():
        return "unsat", ""
    if r.isSat():
        return "sat", ""
    return "unknown", f"cvc5: {r.getUnknownExplanation()}"


class _Unsupported(Exception):
    pass
