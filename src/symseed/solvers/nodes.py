"""The shapes in which terms and answers travel between the explorer and the solvers.

A term goes to the solvers as a table of nodes, each ``(id, op, sort, args)``, its ``args``
tagged pairs: ``("t", node id)`` for a subterm, ``("c", value)`` for the value of a constant
(``bool``, ``int`` or an exact real as ``(numerator, denominator)``), ``("n", name)`` for the
name of a variable. What follows the tag depends on it, so an argument's payload is typed
``Any``: the code reads it only after testing the tag (or where the op fixes it).
"""

from __future__ import annotations

from collections.abc import Callable, Container
from typing import Any, TypeAlias

#: one tagged argument of a node: ``("t", id) | ("c", value) | ("n", name)``
Arg: TypeAlias = tuple[str, Any]
Args: TypeAlias = tuple[Arg, ...]
#: a node as it travels: ``(id, op, sort, args)``
Node: TypeAlias = tuple[int, str, str, Args]
#: the solver side's table of the nodes it has: id -> ``(op, args)``
OpsTable: TypeAlias = dict[int, tuple[str, Args]]

#: a variable's value in a model as it travels: a bool, an int, or an exact real
#: ``(numerator, denominator)``
WireValue: TypeAlias = bool | int | tuple[int, int]
WireModel: TypeAlias = dict[str, WireValue]
#: what a check answers: ``(status, model, reason)``, status "sat" | "unsat" | "unknown"
Verdict: TypeAlias = tuple[str, WireModel, str]


def children_first(ops: OpsTable, root: int, done: Container[int],
                   visit: Callable[[int], None]) -> None:
    """``visit`` every node below ``root`` not ``done`` yet (``visit`` makes it done), each
    after its subterms: iteratively, as terms can be very deep."""
    stack: list[tuple[int, bool]] = [(root, False)]
    while stack:
        n, expanded = stack.pop()
        if n in done:
            continue
        if expanded:
            visit(n)
            continue
        stack.append((n, True))
        stack.extend((a[1], False) for a in ops[n][1] if a[0] == "t" and a[1] not in done)
