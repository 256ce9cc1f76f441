"""The solver process: z3 (incremental, in DFS order) and cvc5, behind a hard deadline.

z3's timeout is advisory and cvc5 ignores its time limits on transcendental problems, so every
query runs in a child process; the parent waits at most the hard limit and kills and restarts the
child when it overruns. The child keeps an assertion stack that follows the explorer's path
prefixes (push/pop), which makes queries along one DFS branch incremental.
"""

from __future__ import annotations

import ctypes
import multiprocessing as mp
import os
import signal
import sys
import threading
import time
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any, Iterable

from symseed.engine import terms as T

Node = tuple[int, str, str, tuple]

#: z3 resource units per second of solver_timeout. The child's own limits are resource counts,
#: which are deterministic (the same query gives the same answer under any load); wall-clock
#: time only bounds the child from outside, by killing it.
RLIMIT_PER_SECOND = 2_000_000


@dataclass(frozen=True)
class SolverAnswer:
    status: str  # "sat" | "unsat" | "unknown"
    model: dict[str, Any] = field(default_factory=dict)  # name -> Fraction | int | bool
    reason: str = ""
    abstracted: bool = False  # the query abstracted transcendental functions
    seconds: float = 0.0


def _encode_node(t: T.Term, local: dict[int, int] | None = None) -> Node:
    """A node as the child gets it. ``local`` renumbers term ids in first-shipped order, so that
    what the child does (the order of its axioms, the names of its fresh variables) depends only
    on this analysis, not on the terms earlier analyses in the process created."""
    lid = (lambda i: local[i]) if local is not None else (lambda i: i)
    args: list[tuple] = []
    if t.op == "var":
        args.append(("n", t.args[0]))
    elif t.op == "const":
        v = t.value
        if isinstance(v, Fraction):
            args.append(("c", (v.numerator, v.denominator)))
        else:
            args.append(("c", v))
    else:
        args.extend(("t", lid(a.id)) for a in t.args if isinstance(a, T.Term))
    return (lid(t.id), t.op, t.sort, tuple(args))


# --------------------------------------------------------------------------- child side


def _die_with_parent(parent_pid: int) -> None:  # pragma: no cover - runs in the child process
    """Make the child exit when its parent goes, however it goes (SIGKILL included): Linux's
    PR_SET_PDEATHSIG, and a thread that watches the parent's pid, for other systems and for
    the race where the parent died before the prctl call."""
    if sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
        except (OSError, AttributeError):
            pass
    if os.getppid() != parent_pid:
        os._exit(0)

    def watch() -> None:
        while True:
            time.sleep(0.5)
            if os.getppid() != parent_pid:
                os._exit(0)

    threading.Thread(target=watch, name="symseed-parent-watch", daemon=True).start()


_PR_SET_PDEATHSIG = 1


def _child_main(conn, parent_conn=None, parent_pid: int = 0) -> None:  # pragma: no cover - runs in the child process
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    signal.signal(signal.SIGALRM, signal.SIG_IGN)  # the parent's deadline alarm is not ours
    if parent_conn is not None:  # the parent's end: closed here, so that recv() sees EOF
        parent_conn.close()
    if parent_pid:
        _die_with_parent(parent_pid)
    if hasattr(sys, "set_int_max_str_digits"):  # exact models of deep products have long numerals
        sys.set_int_max_str_digits(0)
    import z3

    from symseed.solvers.z3_backend import Z3Translator, model_values

    ctx = z3.Context()
    tr = Z3Translator(ctx)
    solver = z3.Solver(ctx=ctx)
    stack: list[int] = []  # literal ids, one push frame each
    frame_axioms: list[set[int]] = []
    current_budget = -1
    while True:
        try:
            msg = conn.recv()
        except EOFError:
            return
        kind = msg[0]
        if kind == "stop":
            return
        if kind == "sleep":  # lets tests check that the parent's hard limit kills a hung child
            time.sleep(msg[3])
            conn.send(("unknown", {}, "slept", False, msg[3]))
            continue
        if kind == "check":
            _, nodes, lit_ids, budget = msg
            tr.add_nodes(nodes)
            common = 0
            while common < len(stack) and common < len(lit_ids) and stack[common] == lit_ids[common]:
                common += 1
            if len(stack) > common:
                solver.pop(len(stack) - common)
                del stack[common:]
                del frame_axioms[common:]
            asserted = set().union(*frame_axioms) if frame_axioms else set()
            for lid in lit_ids[common:]:
                solver.push()
                new_ax: set[int] = set()
                for aid in tr.abstract_ids.get(lid, ()):
                    if aid not in asserted:
                        for ax in tr.axioms[aid]:
                            solver.add(ax)
                        new_ax.add(aid)
                        asserted.add(aid)
                solver.add(tr.expr[lid])
                stack.append(lid)
                frame_axioms.append(new_ax)
            abstracted = any(tr.ops[a][0] not in ("sqrt",) for s in frame_axioms for a in s)
            if int(budget) != current_budget:
                current_budget = int(budget)
                solver.set("rlimit", current_budget)
                # z3's nonlinear core checks its resource count rarely: a soft wall-clock stop
                # too (only such heavy queries can then answer differently under load)
                solver.set("timeout", int(1000 * current_budget / RLIMIT_PER_SECOND))
            t0 = time.perf_counter()
            r = solver.check()
            dt = time.perf_counter() - t0
            if r == z3.sat:
                conn.send(("sat", model_values(solver.model(), tr), "", abstracted, dt))
            elif r == z3.unsat:
                conn.send(("unsat", {}, "", abstracted, dt))
            else:
                conn.send(("unknown", {}, f"z3: {solver.reason_unknown()}", abstracted, dt))
        elif kind == "refine":
            _, nodes, lit_ids, budget = msg
            tr.add_nodes(nodes)
            from symseed.solvers.refine import refine_check

            t0 = time.perf_counter()
            status, model, reason = refine_check(tr, lit_ids, budget)
            conn.send((status, model, reason, True, time.perf_counter() - t0))
        elif kind == "float":
            _, nodes, lit_ids, (budget, mags) = msg
            tr.add_nodes(nodes)
            from symseed.solvers.float_shadow import float_check

            t0 = time.perf_counter()
            status, model, reason = float_check(tr, lit_ids, budget, mags)
            conn.send((status, model, reason, True, time.perf_counter() - t0))
        elif kind == "fp":
            _, nodes, lit_ids, budget = msg
            tr.add_nodes(nodes)
            from symseed.solvers.fp_exact import fp_check

            t0 = time.perf_counter()
            status, model, reason = fp_check(tr, lit_ids, budget)
            conn.send((status, model, reason, False, time.perf_counter() - t0))
        elif kind == "cvc5":
            _, nodes, lit_ids, rlimit = msg
            tr.add_nodes(nodes)
            from symseed.solvers.cvc5_backend import check_cvc5

            t0 = time.perf_counter()
            status, reason = check_cvc5(tr.ops, tr.var_sort, lit_ids, rlimit)
            conn.send((status, {}, reason, False, time.perf_counter() - t0))


# --------------------------------------------------------------------------- parent side


class SolverProcess:
    """A solver child process; every call is bounded by a hard wall-clock limit."""

    def __init__(self, deadline: float | None = None) -> None:
        #: ``time.monotonic()`` after which no call waits for an answer (the analysis' deadline)
        self.deadline = deadline
        self._ctx = mp.get_context("fork")
        self._proc: Any = None
        self._conn: Any = None
        self._known: set[int] = set()
        self._local: dict[int, int] = {}
        self.calls = 0
        self.kills = 0
        self.solver_seconds = 0.0  # time spent inside the solvers (the rest is IPC)

    def _ensure(self) -> None:
        if self._proc is not None and self._proc.is_alive():
            return
        parent, child = self._ctx.Pipe()
        self._proc = self._ctx.Process(target=_child_main, args=(child, parent, os.getpid()),
                                       daemon=True)
        self._proc.start()
        child.close()
        self._conn = parent
        self._known = set()
        self._local: dict[int, int] = {}

    def _kill(self) -> None:
        if self._proc is not None:
            try:
                os.kill(self._proc.pid, signal.SIGKILL)
            except (ProcessLookupError, TypeError):
                pass
            self._proc.join(0.5)
        self._proc = None
        self._conn = None
        self._known = set()
        self._local = {}

    def _nodes_for(self, lits: Iterable[T.Term]) -> list[Node]:
        # a known node's whole subtree is known: only walk from the unknown roots
        new = [n for n in T.postorder([l for l in lits if l.id not in self._known])
               if n.id not in self._known]
        self._known.update(n.id for n in new)
        for n in new:
            self._local[n.id] = len(self._local)
        return [_encode_node(n, self._local) for n in new]

    def _ask(self, msg_kind: str, lits: list[T.Term], limit: Any, hard_seconds: float) -> SolverAnswer:
        at_deadline = False
        if self.deadline is not None:
            left = self.deadline - time.monotonic()
            if left <= 0:
                return SolverAnswer("unknown", reason="deadline (timeout) reached")
            if left < hard_seconds:
                hard_seconds, at_deadline = left, True
        self._ensure()
        self.calls += 1
        nodes = self._nodes_for(lits)
        if msg_kind == "float":  # magnitudes come keyed by term id
            budget, mags = limit
            limit = (budget, {self._local[k]: v for k, v in mags.items() if k in self._local})
        t0 = time.perf_counter()
        try:
            self._conn.send((msg_kind, nodes, [self._local[l.id] for l in lits], limit))
            ready = self._conn.poll(hard_seconds)
        except (BrokenPipeError, EOFError, OSError):
            self._kill()
            return SolverAnswer("unknown", reason="solver process died", seconds=time.perf_counter() - t0)
        if not ready:
            self._kill()
            if at_deadline:
                return SolverAnswer("unknown", reason="deadline (timeout) reached during a solver query",
                                    seconds=time.perf_counter() - t0)
            self.kills += 1
            return SolverAnswer("unknown", reason=f"solver timeout (killed after {hard_seconds:g} s)",
                                seconds=time.perf_counter() - t0)
        try:
            status, model, reason, abstracted, dt = self._conn.recv()
            self.solver_seconds += dt
        except (EOFError, OSError):
            self._kill()
            return SolverAnswer("unknown", reason="solver process died", seconds=time.perf_counter() - t0)
        conv: dict[str, Any] = {}
        for k, v in model.items():
            conv[k] = Fraction(v[0], v[1]) if isinstance(v, tuple) else v
        return SolverAnswer(status, conv, reason, abstracted, time.perf_counter() - t0)

    def check(self, lits: list[T.Term], timeout: float) -> SolverAnswer:
        """Satisfiability of the conjunction of ``lits`` (z3; transcendental functions abstracted).

        Keep a common prefix between consecutive calls: the child reuses it incrementally."""
        return self._ask("check", lits, int(timeout * RLIMIT_PER_SECOND), hard_seconds=timeout * 3 + 1)

    def check_refined(self, lits: list[T.Term], timeout: float) -> SolverAnswer:
        """Like :meth:`check`, with each abstracted function narrowed to its range over the
        interval its argument can take (found by optimisation), repeated while it tightens. Sound:
        UNSAT is a proof of infeasibility."""
        return self._ask("refine", lits, int(timeout * RLIMIT_PER_SECOND), hard_seconds=timeout * 6 + 1)

    def check_float(self, lits: list[T.Term], timeout: float,
                    box: dict[str, tuple[float, float]] | None = None) -> SolverAnswer:
        """The query over float shadows (every operation within one rounding error): UNSAT means
        no float64 execution takes the path. ``box``: variable bounds, whose interval
        magnitudes keep the error bounds constant. See :mod:`symseed.solvers.float_shadow`."""
        from symseed.solvers.intervals import magnitudes

        mags = magnitudes(lits, box) if box else {}
        return self._ask("float", lits, (int(timeout * RLIMIT_PER_SECOND), mags),
                         hard_seconds=timeout * 6 + 1)

    def check_fp(self, lits: list[T.Term], timeout: float) -> SolverAnswer:
        """The query in float64 exactly (z3's floating-point theory, bit-precise): UNSAT means no
        float64 run takes the path; a model is a float64 point. "unknown" for terms without an
        exact IEEE encoding. See :mod:`symseed.solvers.fp_exact`."""
        return self._ask("fp", lits, int(timeout * RLIMIT_PER_SECOND), hard_seconds=timeout * 3 + 1)

    def check_cvc5(self, lits: list[T.Term], rlimit: int, timeout: float) -> SolverAnswer:
        """cvc5 with real transcendental functions, to prove infeasibility; bounded by resources
        (cvc5's only reliable limit here) and by the hard wall-clock limit."""
        return self._ask("cvc5", lits, rlimit, hard_seconds=timeout)

    def close(self) -> None:
        if self._proc is not None and self._proc.is_alive():
            try:
                self._conn.send(("stop",))
                self._proc.join(0.2)
            except (BrokenPipeError, OSError):
                pass
        self._kill()

    def __enter__(self) -> "SolverProcess":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
