"""Where the time goes: exclusive wall time per engine component, from instrumented re-runs
(monkeypatched timers; not part of the timings), and cProfile's top functions
(benchmarks/README.md, "Where the time goes"). Part of ``run.py``."""

from __future__ import annotations

import contextlib
import cProfile
import io
import pstats
import time
from collections import Counter, defaultdict
from collections.abc import Callable
from typing import Any

from benchlib import fmt_s, log, timed

CHILD = "solver: {} (inside the solver)"


class _ConnSpy:
    """Wraps the parent end of the solver pipe to add up the solver time the child reports, by
    query kind (the first element of the message sent: check, refine, float, cvc5, ...)."""

    def __init__(self, conn: Any, sink: dict[str, float], calls: Counter) -> None:
        self._conn, self._sink, self._calls = conn, sink, calls
        self._kind = "?"

    def send(self, msg: Any) -> Any:
        try:
            self._kind = str(msg[0])
        except (TypeError, IndexError):
            self._kind = "?"
        return self._conn.send(msg)

    def recv(self) -> Any:
        msg = self._conn.recv()
        try:
            label = CHILD.format(_QUERY_NAMES.get(self._kind, self._kind))
            self._sink[label] += float(msg[4])
            self._calls[label] += 1
        except (TypeError, IndexError, ValueError):
            pass
        return msg

    def __getattr__(self, name: str) -> Any:
        return getattr(self._conn, name)


_QUERY_NAMES = {"check": "z3 check", "refine": "z3 interval refinement", "float": "z3 float-shadow check",
                "fp": "z3 bit-exact float64 check", "cvc5": "cvc5 infeasibility proof"}


class Attribution:
    """Exclusive wall time of a few engine functions, by monkeypatching them for one analysis.

    Labels: solver: <query kind> — the solver's own work on each kind of query (z3 check, interval
    refinement, float-shadow check, cvc5 proof), as the solver session measured it (in this
    process for z3, in the child for cvc5);
    solver query overhead — the rest of a query's round trip (term encoding and pickling in the
    parent, the pipe, translation to z3 terms, push/pop and model extraction in the child, process
    wake-ups); concolic run (explore / replay);
    exact check (mpmath evaluation of every path condition at its witness); plain replay; tree
    bookkeeping (Explorer.record); explorer / validation / run_analysis other — the rest.
    """

    def __init__(self) -> None:
        self.excl: dict[str, float] = defaultdict(float)
        self.calls: Counter[str] = Counter()
        self._stack: list[list[Any]] = []  # [label, child seconds]
        self._restore: list[tuple[Any, str, Any]] = []

    def _wrap(self, owner: Any, name: str, label: Callable[[list[str]], str]) -> None:
        orig = getattr(owner, name)
        me = self

        def wrapper(*a: Any, **kw: Any) -> Any:
            lab = label([s[0] for s in me._stack])
            t0 = time.perf_counter()
            me._stack.append([lab, 0.0])
            try:
                return orig(*a, **kw)
            finally:
                dt = time.perf_counter() - t0
                _, child = me._stack.pop()
                me.excl[lab] += dt - child
                me.calls[lab] += 1
                if me._stack:
                    me._stack[-1][1] += dt

        setattr(owner, name, wrapper)
        self._restore.append((owner, name, orig))

    @contextlib.contextmanager
    def installed(self):
        from symseed.engine import explorer as ex_mod, validation as val_mod
        from symseed.solvers import worker as w_mod

        E, S = ex_mod.Explorer, w_mod.SolverProcess
        in_val = lambda st: "validation" in st  # noqa: E731
        self._wrap(E, "explore", lambda st: "explorer other (DFS, literals, numeric search)")
        self._wrap(E, "validate_leaf", lambda st: "validation other")
        self._wrap(E, "run", lambda st: "concolic run (validation replay)" if in_val(st) else "concolic run (explore)")
        self._wrap(E, "plain_run", lambda st: "validation: plain replay")
        self._wrap(E, "record", lambda st: "tree bookkeeping (record)")
        self._wrap(val_mod, "exact_delta", lambda st: "validation: exact check (mpmath)")
        self._wrap(S, "_ask", lambda st: "solver query overhead (encode, pipe, translate, push/pop, model)")
        orig_ensure = S._ensure
        sink, calls = self.excl, self.calls

        def _ensure(sp: Any) -> None:
            orig_ensure(sp)
            if sp._conn is not None and not isinstance(sp._conn, _ConnSpy):
                sp._conn = _ConnSpy(sp._conn, sink, calls)

        S._ensure = _ensure
        self._restore.append((S, "_ensure", orig_ensure))
        session = getattr(w_mod, "_Session", None)
        if session is not None:  # z3 answered in this process
            orig_handle = session.handle

            def handle(se: Any, msg: Any) -> Any:
                got = orig_handle(se, msg)
                label = CHILD.format(_QUERY_NAMES.get(str(msg[0]), str(msg[0])))
                sink[label] += float(got[4])
                calls[label] += 1
                return got

            session.handle = handle
            self._restore.append((session, "handle", orig_handle))
        try:
            yield self
        finally:
            for owner, name, orig in reversed(self._restore):
                setattr(owner, name, orig)
            self._restore.clear()

    def report(self, total: float, paths: int) -> dict[str, Any]:
        ex = dict(self.excl)
        children = {k: ex.pop(k) for k in list(ex) if k.startswith("solver: ") and k.endswith("(inside the solver)")}
        rt = ex.pop("solver query overhead (encode, pipe, translate, push/pop, model)", 0.0)
        parts = {**children,
                 "solver query overhead (encode, pipe, translate, push/pop, model)": max(rt - sum(children.values()), 0.0),
                 **ex}
        parts["run_analysis other (setup, solver start, results)"] = max(total - sum(parts.values()), 0.0)
        return {"total_s": total, "paths": paths,
                "components": {k: {"s": round(v, 4), "share": round(v / total, 4) if total else None,
                                   "us_per_path": round(v / paths * 1e6, 1) if paths else None}
                               for k, v in sorted(parts.items(), key=lambda kv: -kv[1])},
                "calls": dict(self.calls)}


def breakdown(label: str, fn: Callable[[], Any]) -> dict[str, Any] | None:
    att = Attribution()
    try:
        with att.installed():
            t, r = timed(fn)
    except AttributeError as e:  # the engine's internals moved: skip rather than fail
        log(f"breakdown {label}: skipped ({e})")
        return None
    rep = att.report(t, len(r.partitions))
    rep["stats"] = r.stats.to_json()
    top = list(rep["components"].items())[:3]
    log(f"breakdown {label}: {t:.3f} s; " + ", ".join(f"{k} {v['share']:.0%}" for k, v in top))
    return {"label": label, **rep}


def cprofile_top(label: str, fn: Callable[[], Any], n: int = 15) -> dict[str, Any]:
    pr = cProfile.Profile()
    pr.enable()
    fn()
    pr.disable()
    buf = io.StringIO()
    st = pstats.Stats(pr, stream=buf)
    st.sort_stats("tottime").print_stats(n)
    return {"label": label, "text": buf.getvalue()}


def markdown(res: dict[str, Any]) -> list[str]:
    """The components' table and the solver queries by kind."""
    L: list[str] = []
    if res.get("breakdown"):
        L.append("Where the time goes (exclusive wall time per component, instrumented re-runs):")
        L.append("")
        labels = [b["label"] for b in res["breakdown"]]
        comps: list[str] = []
        for b in res["breakdown"]:
            for k in b["components"]:
                if k not in comps:
                    comps.append(k)
        L.append("| Component | " + " | ".join(f"{lab} ({fmt_s(b['total_s'])})" for lab, b in zip(labels, res["breakdown"])) + " |")
        L.append("|---|" + "---:|" * len(labels))
        for k in comps:
            cells = []
            for b in res["breakdown"]:
                c = b["components"].get(k)
                cells.append(f"{c['share']:.0%} ({c['us_per_path']:,.0f} µs/path)" if c else "—")
            L.append(f"| {k} | " + " | ".join(cells) + " |")
        L.append("")
        L.append("Solver queries by kind: " + "; ".join(
            f"{b['label']}: " + ", ".join(f"{k[len('solver: '):-len(' (inside the solver)')]} {v}"
                                          for k, v in b["calls"].items() if k.startswith("solver: "))
            for b in res["breakdown"]) + ".")
        L.append("")
    return L
