"""The solvers of one analysis: z3 in this process, cvc5 in a child process.

z3 answers in the analysing process (no pipe, no fork): its only limit is a resource count
(``rlimit``), so the same query gives the same answer under any machine load. A watchdog thread
interrupts it (``Context.interrupt``) after a wall-clock limit with ample headroom over what the
resource budget nominally takes; when that safety net fires the query is unknown, with the reason,
and counted in ``solver_kills``. The session keeps an assertion stack that follows the explorer's
path prefixes (push/pop), which makes queries along one DFS branch incremental. cvc5 ignores its
limits on transcendental problems and can only be stopped by killing it: it runs in a child
process that the parent kills and restarts when it overruns its hard limit.
"""

from __future__ import annotations

import contextlib
import multiprocessing as mp
import os
import signal
import sys
import threading
import time
from collections.abc import Iterable
from dataclasses import dataclass, field
from fractions import Fraction
from typing import TYPE_CHECKING, Any, TypeAlias

from symseed.core import ops, terms as T
from symseed.lifetime import die_with_parent
from symseed.solvers.nodes import Arg, Node, WireModel

if TYPE_CHECKING:
    from multiprocessing.connection import Connection

#: a request to the solvers: ``(kind, new nodes, literal ids, limit)``; the limit is an rlimit
#: (an int), or ``(rlimit, {node id: magnitude})`` for "float", or seconds for the test's "sleep"
Request: TypeAlias = tuple[str, list[Node], list[int], Any]
#: what a check finds: ``(status, model, reason, abstracted)``
Found: TypeAlias = tuple[str, WireModel, str, bool]
#: the answer to a request: ``(status, model, reason, abstracted, solver seconds)``
Reply: TypeAlias = tuple[str, WireModel, str, bool, float]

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
    args: list[Arg] = []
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




class _Session:
    """The solvers' state for one analysis: a z3 context, its translator and an assertion stack
    that follows the explorer's path prefixes. Runs in the parent (z3 queries, stopped by a
    watchdog) or in the child (cvc5, and anything sent there)."""

    def __init__(self) -> None:
        import z3

        from symseed.solvers.z3_backend import Z3Translator

        self.z3 = z3
        self.ctx = z3.Context()
        self.tr = Z3Translator(self.ctx)
        self.solver = z3.Solver(ctx=self.ctx)
        # models are only read for the inputs' values: compacting them (z3's default) costs
        # about as much as an easy check
        self.solver.set("model.compact", False)
        self.stack: list[int] = []  # literal ids, one push frame each
        self.frame_axioms: list[set[int]] = []
        self.current_budget = -1
        from z3 import z3core

        self._c_api = z3core

    def handle(self, msg: Request) -> Reply:
        kind = msg[0]
        _, nodes, lit_ids, limit = msg
        tr = self.tr
        tr.add_nodes(nodes)
        t0 = time.perf_counter()
        if kind == "check":
            out = self._check(lit_ids, int(limit))
        elif kind == "refine":
            from symseed.solvers.refine import refine_check

            out = (*refine_check(tr, lit_ids, limit), True)
        elif kind == "float":
            from symseed.solvers.float_shadow import float_check

            budget, mags = limit
            out = (*float_check(tr, lit_ids, budget, mags), True)
        elif kind == "fp":
            from symseed.solvers.fp_exact import fp_check

            out = (*fp_check(tr, lit_ids, limit), False)
        elif kind == "cvc5":
            from symseed.solvers.cvc5_backend import check_cvc5

            status, reason = check_cvc5(tr.ops, tr.var_sort, lit_ids, limit)
            out = (status, {}, reason, False)
        else:
            raise ValueError(f"unknown solver request {kind!r}")
        return (*out, time.perf_counter() - t0)

    def _check(self, lit_ids: list[int], budget: int) -> Found:
        z3, tr, solver, stack, frame_axioms = self.z3, self.tr, self.solver, self.stack, self.frame_axioms
        common = 0
        while common < len(stack) and common < len(lit_ids) and stack[common] == lit_ids[common]:
            common += 1
        # z3's C API directly: its Python wrappers (coercions, sort checks) cost more than
        # pushing and asserting one literal
        C, cref, sref = self._c_api, self.ctx.ref(), solver.solver
        if len(stack) > common:
            C.Z3_solver_pop(cref, sref, len(stack) - common)
            del stack[common:]
            del frame_axioms[common:]
        asserted = set().union(*frame_axioms) if frame_axioms else set()
        for lid in lit_ids[common:]:
            C.Z3_solver_push(cref, sref)
            new_ax: set[int] = set()
            for aid in tr.abstract_ids.get(lid, ()):
                if aid not in asserted:
                    for ax in tr.axioms[aid]:
                        solver.add(ax)
                    new_ax.add(aid)
                    asserted.add(aid)
            e = tr.expr[lid]
            if isinstance(e, z3.BoolRef):
                C.Z3_solver_assert(cref, sref, e.as_ast())
            else:
                solver.add(e)
            stack.append(lid)
            frame_axioms.append(new_ax)
        abstracted = any(ops.OPS[tr.ops[a][0]].z3_approximate for s in frame_axioms for a in s)
        if budget != self.current_budget:
            # only a resource count: the same query gives the same answer under any load
            # (a wall-clock limit is the caller's safety net, reported when it fires)
            self.current_budget = budget
            solver.set("rlimit", budget)
        r = solver.check()
        if r == z3.sat:
            from symseed.solvers.z3_backend import model_values

            return ("sat", model_values(solver.model(), tr), "", abstracted)
        if r == z3.unsat:
            return ("unsat", {}, "", abstracted)
        return ("unknown", {}, f"z3: {solver.reason_unknown()}", abstracted)


def _hard(seconds: float) -> float:
    return max(HARD_MIN_SECONDS, HARD_HEADROOM * seconds)


def _child_main(conn: Connection, parent_conn: Connection | None = None,  # pragma: no cover - runs in the child process
                parent_pid: int = 0) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    signal.signal(signal.SIGALRM, signal.SIG_IGN)  # the parent's deadline alarm is not ours
    if parent_conn is not None:  # the parent's end: closed here, so that recv() sees EOF
        parent_conn.close()
    if parent_pid:
        die_with_parent(parent_pid)
    if hasattr(sys, "set_int_max_str_digits"):  # exact models of deep products have long numerals
        sys.set_int_max_str_digits(0)
    session = _Session()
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
        conn.send(session.handle(msg))


# --------------------------------------------------------------------------- parent side


#: how much longer than its resource budget nominally lasts a z3 query may run before the
#: wall-clock safety net stops it: ample, so that load on the machine does not make it fire
#: (when it does, the query is unknown and the stats count it in ``solver_kills``)
HARD_HEADROOM = 10.0
HARD_MIN_SECONDS = 5.0

class _Watchdog:
    """One thread that interrupts the z3 context it is armed with once its time is up. Arming
    does not wake the thread unless the new limit comes before its next wake-up (it polls once
    a second): a wake-up per query would cost more than an easy query."""

    _POLL = 1.0

    def __init__(self) -> None:
        self._cond = threading.Condition()
        self._ctx: Any = None
        self._until = 0.0
        self._wake_at = 0.0
        self._fired = False
        self._closed = False
        threading.Thread(target=self._run, name="symseed-z3-watchdog", daemon=True).start()

    def arm(self, ctx: Any, seconds: float) -> None:
        with self._cond:
            self._ctx, self._until, self._fired = ctx, time.monotonic() + seconds, False
            if self._until < self._wake_at:
                self._cond.notify()

    def disarm(self) -> bool:
        """Stop watching; whether the time was up (the query was interrupted)."""
        with self._cond:
            self._ctx = None
            return self._fired

    def close(self) -> None:
        with self._cond:
            self._closed, self._ctx = True, None
            self._cond.notify()

    def _run(self) -> None:
        with self._cond:
            while not self._closed:
                now = time.monotonic()
                if self._ctx is not None and now >= self._until:
                    self._fired = True
                    self._ctx.interrupt()
                    self._ctx = None
                nxt = now + self._POLL
                if self._ctx is not None:
                    nxt = min(nxt, self._until)
                self._wake_at = nxt
                self._cond.wait(max(nxt - now, 0.0))


#: queries answered by z3 in this process (no IPC, no fork); cvc5 ignores its limits on
#: transcendental problems and can only be stopped by killing it, so it runs in the child
_IN_PROCESS = frozenset({"check", "refine", "float", "fp"})


class SolverProcess:
    """The solvers of one analysis: z3 in this process (a resource limit makes its answers
    deterministic; a watchdog thread interrupts it after a generous wall-clock limit), cvc5 in
    a child process that is killed and restarted when it overruns its hard limit."""

    def __init__(self, deadline: float | None = None, in_process: bool = True) -> None:
        #: ``time.monotonic()`` after which no call waits for an answer (the analysis' deadline)
        self.deadline = deadline
        self.in_process = in_process
        self._ctx = mp.get_context("fork")
        self._proc: Any = None
        self._conn: Any = None
        self._known: set[int] = set()  # local ids of the nodes the child has
        self._local: dict[int, int] = {}  # term id -> analysis-local id (kept for the analysis)
        self._session: _Session | None = None
        self._watchdog: _Watchdog | None = None
        self._known_here: set[int] = set()  # local ids of the nodes the in-process session has
        self.calls = 0
        self.kills = 0
        self.solver_seconds = 0.0  # time spent inside the solvers (the rest is IPC)
        #: the in-process state of every stream but the current one (``use``)
        self._stream: Any = None
        self._streams: dict[Any, tuple[_Session | None, set[int]]] = {}

    def use(self, stream: Any) -> None:
        """Answer the following queries from ``stream``'s own z3 state: each explorer has one,
        so that its answers (models included) do not depend on what other explorers asked in
        between (a paused explorer resumes exactly as if it had not stopped)."""
        if stream == self._stream:
            return
        self._streams[self._stream] = (self._session, self._known_here)
        self._session, self._known_here = self._streams.pop(stream, (None, set()))
        self._stream = stream

    def forget(self, stream: Any) -> None:
        """Drop ``stream``'s state (its explorer is done)."""
        if stream == self._stream:
            self._drop_session()
        else:
            self._streams.pop(stream, None)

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

    def _kill(self) -> None:
        if self._proc is not None:
            with contextlib.suppress(ProcessLookupError, TypeError):
                os.kill(self._proc.pid, signal.SIGKILL)
            self._proc.join(0.5)
        self._proc = None
        self._conn = None
        self._known = set()

    def _nodes_for(self, lits: Iterable[T.Term], known: set[int]) -> list[Node]:
        # a known node's whole subtree is known: only walk from the unknown roots
        local = self._local
        new = [n for n in T.postorder([l for l in lits if local.get(l.id) not in known])
               if local.get(n.id) not in known]
        for n in new:
            if n.id not in local:
                local[n.id] = len(local)
        known.update(local[n.id] for n in new)
        return [_encode_node(n, local) for n in new]

    def _limits(self, hard_seconds: float) -> tuple[float, bool] | None:
        if self.deadline is None:
            return hard_seconds, False
        left = self.deadline - time.monotonic()
        if left <= 0:
            return None
        return (left, True) if left < hard_seconds else (hard_seconds, False)

    def _ask(self, msg_kind: str, lits: list[T.Term], limit: Any, hard_seconds: float) -> SolverAnswer:
        lim = self._limits(hard_seconds)
        if lim is None:
            return SolverAnswer("unknown", reason="deadline (timeout) reached")
        hard_seconds, at_deadline = lim
        self.calls += 1
        here = self.in_process and msg_kind in _IN_PROCESS
        if here:
            nodes = self._nodes_for(lits, self._known_here)
        else:
            self._ensure()
            nodes = self._nodes_for(lits, self._known)
        if msg_kind == "float":  # magnitudes come keyed by term id
            budget, mags = limit
            limit = (budget, {self._local[k]: v for k, v in mags.items() if k in self._local})
        msg = (msg_kind, nodes, [self._local[l.id] for l in lits], limit)
        if here:
            return self._ask_here(msg, hard_seconds, at_deadline)
        t0 = time.perf_counter()
        try:
            self._conn.send(msg)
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
            got = self._conn.recv()
        except (EOFError, OSError):
            self._kill()
            return SolverAnswer("unknown", reason="solver process died", seconds=time.perf_counter() - t0)
        return self._answer(got, time.perf_counter() - t0)

    def _ask_here(self, msg: Request, hard_seconds: float, at_deadline: bool) -> SolverAnswer:
        if self._session is None:
            self._session = _Session()
        session = self._session
        if self._watchdog is None:
            self._watchdog = _Watchdog()
        dog = self._watchdog
        t0 = time.perf_counter()
        dog.arm(session.ctx, hard_seconds)
        try:
            got = session.handle(msg)
        except BaseException as e:  # an interrupted query may leave the session half-updated
            fired = dog.disarm()
            self._drop_session()
            import z3

            if not (isinstance(e, z3.Z3Exception) and fired):
                raise
            got = None
        else:
            fired = dog.disarm()
        seconds = time.perf_counter() - t0
        if fired:
            self._drop_session()
            if at_deadline:
                return SolverAnswer("unknown", reason="deadline (timeout) reached during a solver query",
                                    seconds=seconds)
            self.kills += 1
            return SolverAnswer("unknown", reason=f"solver timeout (stopped after {hard_seconds:g} s)",
                                seconds=seconds)
        assert got is not None
        return self._answer(got, seconds)

    def _drop_session(self) -> None:
        self._session = None
        self._known_here = set()

    def _answer(self, got: Reply, seconds: float) -> SolverAnswer:
        status, model, reason, abstracted, dt = got
        self.solver_seconds += dt
        conv: dict[str, Any] = {}
        for k, v in model.items():
            conv[k] = Fraction(v[0], v[1]) if isinstance(v, tuple) else v
        return SolverAnswer(status, conv, reason, abstracted, seconds)

    def check(self, lits: list[T.Term], timeout: float) -> SolverAnswer:
        """Satisfiability of the conjunction of ``lits`` (z3; transcendental functions abstracted).

        Keep a common prefix between consecutive calls: the child reuses it incrementally."""
        return self._ask("check", lits, int(timeout * RLIMIT_PER_SECOND), hard_seconds=_hard(timeout))

    def check_refined(self, lits: list[T.Term], timeout: float) -> SolverAnswer:
        """Like :meth:`check`, with each abstracted function narrowed to its range over the
        interval its argument can take (found by optimisation), repeated while it tightens. Sound:
        UNSAT is a proof of infeasibility."""
        return self._ask("refine", lits, int(timeout * RLIMIT_PER_SECOND), hard_seconds=_hard(2 * timeout))

    def check_float(self, lits: list[T.Term], timeout: float,
                    box: dict[str, tuple[float, float]] | None = None) -> SolverAnswer:
        """The query over float shadows (every operation within one rounding error): UNSAT means
        no float64 execution takes the path. ``box``: variable bounds, whose interval
        magnitudes keep the error bounds constant. See :mod:`symseed.solvers.float_shadow`."""
        from symseed.solvers.intervals import magnitudes

        mags = magnitudes(lits, box) if box else {}
        return self._ask("float", lits, (int(timeout * RLIMIT_PER_SECOND), mags),
                         hard_seconds=_hard(2 * timeout))

    def check_fp(self, lits: list[T.Term], timeout: float) -> SolverAnswer:
        """The query in float64 exactly (z3's floating-point theory, bit-precise): UNSAT means no
        float64 run takes the path; a model is a float64 point. "unknown" for terms without an
        exact IEEE encoding. See :mod:`symseed.solvers.fp_exact`."""
        return self._ask("fp", lits, int(timeout * RLIMIT_PER_SECOND), hard_seconds=_hard(timeout))

    def check_cvc5(self, lits: list[T.Term], rlimit: int, timeout: float) -> SolverAnswer:
        """cvc5 with real transcendental functions, to prove infeasibility; bounded by resources
        (cvc5's only reliable limit here) and by the hard wall-clock limit."""
        return self._ask("cvc5", lits, rlimit, hard_seconds=timeout)

    def close(self) -> None:
        self._drop_session()
        if self._watchdog is not None:
            self._watchdog.close()
            self._watchdog = None
        if self._proc is not None and self._proc.is_alive():
            try:
                self._conn.send(("stop",))
                self._proc.join(0.2)
            except (BrokenPipeError, OSError):
                pass
        self._kill()

    def __enter__(self) -> SolverProcess:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
