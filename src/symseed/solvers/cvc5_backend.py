"""cvc5 with real transcendental functions, used only to prove a path condition infeasible.

On satisfiable transcendental problems cvc5 answers unknown or runs on (ignoring its time limits),
so it is called under a small resource limit, inside the killable solver process.
"""

from __future__ import annotations

from fractions import Fraction
from typing import Any

import cvc5
from cvc5 import Kind

_FN = {"cos": Kind.COSINE, "sin": Kind.SINE, "tan": Kind.TANGENT, "exp": Kind.EXPONENTIAL,
       "atan": Kind.ARCTANGENT, "sqrt": Kind.SQRT}
_BIN = {"add": Kind.ADD, "sub": Kind.SUB, "mul": Kind.MULT, "div": Kind.DIVISION,
        "lt": Kind.LT, "le": Kind.LEQ, "gt": Kind.GT, "ge": Kind.GEQ, "and": Kind.AND,
        "or": Kind.OR}


def check_cvc5(ops: dict[int, tuple[str, tuple]], var_sorts: dict[str, str], lit_ids: list[int],
               rlimit: int) -> tuple[str, str]:
    """(status, reason) of the conjunction of ``lit_ids`` over the node table ``ops``."""
    tm = cvc5.TermManager()
    slv = cvc5.Solver(tm)
    slv.setLogic("ALL")
    slv.setOption("rlimit-per", str(int(rlimit)))
    real, integer, boolean = tm.getRealSort(), tm.getIntegerSort(), tm.getBooleanSort()
    memo: dict[int, Any] = {}
    sorts: dict[int, str] = {}

    def to_real(t: Any) -> Any:
        return tm.mkTerm(Kind.TO_REAL, t) if t.getSort() == integer else t

    def build(nid: int) -> Any:  # iterative: children first (terms can be very deep)
        stack: list[tuple[int, bool]] = [(nid, False)]
        while stack:
            n, expanded = stack.pop()
            if n in memo:
                continue
            if expanded:
                build_one(n)
                continue
            stack.append((n, True))
            stack.extend((a[1], False) for a in ops[n][1] if a[0] == "t" and a[1] not in memo)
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
        elif op in _FN:
            t = tm.mkTerm(_FN[op], to_real(kids[0]))
        elif op == "tanh":
            raise _Unsupported("tanh")
        elif op in _BIN:
            a, b = kids
            if op in ("and", "or"):
                t = tm.mkTerm(_BIN[op], a, b)
            else:
                if a.getSort() != b.getSort() or op == "div":
                    a, b = to_real(a), to_real(b)
                t = tm.mkTerm(_BIN[op], a, b)
        elif op in ("eq", "ne"):
            a, b = kids
            if a.getSort() != b.getSort():
                a, b = to_real(a), to_real(b)
            t = tm.mkTerm(Kind.EQUAL if op == "eq" else Kind.DISTINCT, a, b)
        elif op == "not":
            t = tm.mkTerm(Kind.NOT, kids[0])
        elif op == "neg":
            t = tm.mkTerm(Kind.NEG, kids[0])
        elif op == "pow":
            t = kids[0]
            n = ops[args[1][1]][1][0][1]
            for _ in range(int(n) - 1):
                t = tm.mkTerm(Kind.MULT, t, kids[0])
        elif op == "to_real":
            t = to_real(kids[0])
        elif op == "floor":
            t = tm.mkTerm(Kind.TO_INTEGER, to_real(kids[0]))
        elif op == "ite":
            c, a, b = kids
            if a.getSort() != b.getSort():
                a, b = to_real(a), to_real(b)
            t = tm.mkTerm(Kind.ITE, c, a, b)
        elif op in ("idiv", "mod"):
            a, b = kids
            q = tm.mkTerm(Kind.TO_INTEGER, tm.mkTerm(Kind.DIVISION, to_real(a), to_real(b)))
            t = q if op == "idiv" else tm.mkTerm(Kind.SUB, a, tm.mkTerm(Kind.MULT, b, q))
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
