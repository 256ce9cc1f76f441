"""Variables of a step function, and the options of an analysis (resolved once, up front)."""

from __future__ import annotations

import math
import numbers
import re
from dataclasses import dataclass
from typing import Any, Literal

from symseed.core.bounds import Bounds, check_bounds
from symseed.errors import UsageError

VarType = Literal["real", "int"]

#: the longest budget of one solver query, in seconds (beyond it, set ``timeout`` instead)
MAX_SOLVER_TIMEOUT = 1000.0
#: the values of ``Options.mode``
MODES = ("auto", "enumerate", "symbolic")
#: mode "enumerate": the most points of one box (one assignment of the enumerated variables;
#: ``finite_reach.MAX_POINTS``) and the most inputs in all
MAX_BOX = 4096
MAX_INPUTS = 65_536

#: a variable's name: an identifier, optionally indexed (``pos[0]``, an element of an attribute)
_NAME = re.compile(r"[^\W\d]\w*(\[\d+\])*\Z")


def valid_name(name: str) -> bool:
    return bool(_NAME.match(name)) and name.split("[", 1)[0].isidentifier()


@dataclass(frozen=True)
class Var:
    """A state or action variable.

    ``values`` set: enumerated concretely (one exploration per value, e.g. a discrete action).
    Otherwise symbolic over ``[low, high]`` (integers take every whole value in the range).
    """

    name: str
    type: VarType = "real"
    low: float | None = None
    high: float | None = None
    values: tuple[Any, ...] | None = None

    def __post_init__(self) -> None:
        if not valid_name(self.name):
            raise UsageError(f"Variable names must be identifiers (or indexed ones such as "
                             f"pos[0]), got {self.name!r}")
        if self.type not in ("real", "int"):
            raise UsageError(f"Variable type must be 'real' or 'int', got {self.type!r} for {self.name!r}")
        if self.values is not None:
            if len(self.values) == 0:
                raise UsageError(f"An enumerated variable needs at least one value, got none for {self.name!r}")
            return
        check_bounds(self.name, self.low, self.high, self.type == "int")

    @property
    def bounds(self) -> Bounds:
        """The range of a symbolic variable (an enumerated one has none: ``values`` instead)."""
        if self.values is not None:
            raise ValueError(f"{self.name!r} is enumerated ({list(self.values)}): it has values, not bounds")
        return check_bounds(self.name, self.low, self.high, self.type == "int")

    @property
    def symbolic(self) -> bool:
        return self.values is None

    def to_json(self) -> dict[str, Any]:
        if self.values is not None:
            return {"name": self.name, "type": self.type, "values": list(self.values)}
        b = self.bounds  # ints for an integer variable, floats for a real one
        return {"name": self.name, "type": self.type, "low": b.low, "high": b.high}


@dataclass(frozen=True)
class Options:
    """Limits and knobs of one analysis.

    max_paths: stop after this many partitions (the result says ``truncated``).
    timeout: wall-clock seconds for the whole analysis (``truncated`` when hit); None: no limit.
        Each action (enumerated value) gets an equal share of the time left in turn; those
        their share cut short then go on where they stopped, to the deadline.
    solver_timeout: the budget of one solver query: z3 gets a deterministic resource limit of
        about this many seconds of work, and the solver process is killed if a query runs past
        a few times this in wall-clock time (then the answer is "unknown", timing-dependent).
    max_depth: decisions on one path before it is cut (reported under ``unknown``).
    seed: seeds numeric search, so that the same inputs give the same partitions.
    numeric_rounds: sampling rounds of numeric search per unresolved path condition.
    cvc5_rlimit / cvc5_timeout: resource and hard time limits of cvc5 infeasibility proofs.
    validate: replay every witness concolically (non-determinism: the same path again) and
        once with plain values (the step's own returns). In the box pass of the enumeration
        mode, where the run that finds a path is the run at its witness, the concolic replay is
        made for the first path and one in 16 (:data:`symseed.engine.enumeration.REPLAY_EVERY`).
    sample_first: concrete runs from states drawn uniformly over the bounds (seeded by
        ``seed``: deterministic) that map the paths of positive measure, so that the solver
        handles only the branches no sample took (each still proved infeasible or reached);
        their witnesses are validated like any other. The pass runs in batches of 64 and ends
        after a batch in which fewer than a fifth of the runs found a new path. None (the
        default): automatic, a pass of up to 100,000 runs once the solver has found 64 paths
        for one action (many paths of positive measure: there a run is cheaper than a query;
        functions with few paths never sample); 0: never; N > 0: up to N runs before the
        solver is first asked. See benchmarks/README.md for what it saves where.
    assume_real_arithmetic: a branch infeasible over the reals is, by default, re-checked over
        float shadows (every operation within one rounding error: UNSAT proves that no float64
        run takes it), then searched for a float64 witness (neighbouring floats of the shadows'
        model, then numeric search over the program's float64 arithmetic); what stays unproven
        is listed under ``unknown``. True: such a branch is counted as infeasible instead
        (``stats.rounding_unverified``), which is faster but can drop real paths
        (``x * 0.7 / 0.7 != x``).
    mode: how the paths are found. "symbolic": goal after goal, each branch not yet taken
        reached or refuted by the strategies (solvers last). "enumerate": every input of a
        small finite box is run (:mod:`symseed.engine.enumeration`: every state and action
        variable an integer or enumerated, at most :data:`MAX_BOX` points per assignment of the
        enumerated ones and :data:`MAX_INPUTS` in all), skipping the inputs that an exact path
        condition already places; then every branch no input took is infeasible. "auto" (the
        default): "enumerate" where it applies, else "symbolic"; an enumeration whose runs stop
        finding new paths (conditions the grid cannot evaluate place no input) is left to the
        symbolic strategies after a batch of 64 runs.
    """

    max_paths: int | None = 100_000
    timeout: float | None = None
    solver_timeout: float = 2.0
    max_depth: int = 1000
    seed: int = 0
    numeric_rounds: int = 4
    cvc5_rlimit: int = 20_000
    cvc5_timeout: float = 2.0
    validate: bool = True
    assume_real_arithmetic: bool = False
    sample_first: int | None = None
    mode: str = "auto"

    def __post_init__(self) -> None:
        if self.max_paths is not None and self.max_paths < 1:
            raise UsageError(f"max_paths must be at least 1, got {self.max_paths!r}")
        if self.timeout is not None and not (self.timeout > 0 and math.isfinite(self.timeout)):
            raise UsageError(f"timeout must be positive, finite seconds (None for no limit), "
                             f"got {self.timeout!r}")
        for name, v in (("solver_timeout", self.solver_timeout), ("cvc5_timeout", self.cvc5_timeout)):
            if not 0 < v <= MAX_SOLVER_TIMEOUT:
                raise UsageError(f"{name} must be positive seconds, at most {MAX_SOLVER_TIMEOUT:g}, "
                                 f"got {v!r}")
        if self.sample_first is not None and self.sample_first < 0:
            raise UsageError("sample_first must be None (automatic), 0 (off) or a number of runs, "
                             f"got {self.sample_first!r}")
        if self.mode not in MODES:
            raise UsageError(f"mode must be one of {', '.join(MODES)}, got {self.mode!r}")
        if self.max_depth < 1:
            raise UsageError(f"max_depth must be at least 1, got {self.max_depth!r}")
        for name, n in (("seed", self.seed), ("numeric_rounds", self.numeric_rounds),
                        ("cvc5_rlimit", self.cvc5_rlimit)):
            if isinstance(n, bool) or not isinstance(n, numbers.Integral) or n < 0:
                raise UsageError(f"{name} must be a whole number >= 0, got {n!r}")
