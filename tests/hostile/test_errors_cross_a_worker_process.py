"""Hostile: a sweep grid entry whose ``seeds_file`` is a damaged seed file (a k-step seed with
``k: 0``, edited by hand) ended ``symseed experiment`` in a traceback: the run's
FileFormatError could not be unpickled in the parent (its ``__init__`` takes four arguments),
so the process pool broke (``BrokenProcessPool``). Every symseed error now pickles whole: the
same class, message and attributes on the other side, whatever its ``__init__`` takes."""

from __future__ import annotations

import pickle

import pytest

from symseed.agents.run import EvalScheduleError
from symseed.errors import (
    BoundsError,
    EngineLimitError,
    FileFormatError,
    StepFunctionError,
    SymseedError,
    TargetError,
    UnsupportedConstruct,
    UsageError,
)

ERRORS: list[SymseedError] = [
    FileFormatError("'k.json': seeds[0].k must be an integer >= 1, got 0", "k.json",
                    "seeds[0].k", 0),
    StepFunctionError("step raised", "Traceback: ..."),
    EngineLimitError("recursion", "tb"),
    BoundsError("bounds of x are inverted", "inverted"),
    UnsupportedConstruct("a generator", "env.py", 12),
    EvalScheduleError("q-learning", 10, 64),
    UsageError("plain"),
    UsageError("`out` 'r' is a file, not a directory", param="out"),  # its params, for the CLI
    TargetError("`state_attr` s: no attribute 's'", param=("state_attr",)),
]


@pytest.mark.parametrize("error", ERRORS, ids=lambda e: type(e).__name__)
def test_every_error_pickles_whole(error: SymseedError) -> None:
    back = pickle.loads(pickle.dumps(error))
    assert type(back) is type(error)
    assert str(back) == str(error)
    assert back.args == error.args
    assert vars(back) == vars(error)
    assert back.params == error.params
