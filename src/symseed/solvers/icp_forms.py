"""What the vectorised code that branch and prune generates (:mod:`symseed.solvers.icp`, its
centred form :mod:`symseed.solvers.centred`) is written in: bounds arrays, the comparisons, and
the ops' vectorised forms."""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

from symseed.core import ops

#: the bounds the generated code works on: one row per variable or term, one column per box
Arr = npt.NDArray[np.float64]

CMP = ("lt", "le", "gt", "ge", "eq", "ne")
#: the ops' vectorised forms from the op table, by name, for the generated code: enclosures
#: ``I[op]``, backward contractions ``B[op]``, roundings ``R[op]``
OP_FORMS: dict[str, Any] = {
    "I": {n: op.enclosure for n, op in ops.OPS.items() if op.enclosure is not None},
    "B": {n: op.backward for n, op in ops.OPS.items() if op.backward is not None},
    "R": {n: op.rounders for n, op in ops.OPS.items() if op.rounders is not None},
}
