"""A model of Gymnasium's toy-text ``categorical_sample(prob_n, np_random)`` (Taxi, FrozenLake,
CliffWalking draw their transitions with it): ``np.argmax(np.cumsum(np.asarray(prob_n)) >
np_random.random())``, its three numpy calls and its comparison taken straight to what the
engine's models of them do (``numpy_support``'s comparison of a plain array with one proxy,
``numpylib``'s argmax of booleans), without the dispatch of each through numpy's protocols; the
draw is named where the original draws (its file and line), so the draws, paths and witnesses
are the original's.

It stands in only for that very function: a ``categorical_sample`` whose source is
:data:`_REFERENCE`, with numpy as its ``np``
(:func:`discover`), and only on a list or tuple of plain floats drawn from symseed's generator
while a run's draws are active; on anything else it calls the original.
"""

from __future__ import annotations

import dis
import inspect
import sys
import textwrap
from collections.abc import Callable
from typing import Any

import numpy as np

from symseed.engine import numpy_support as nps
from symseed.engine.libimpl import numpylib, randomlib
from symseed.engine.proxy import is_symbolic

#: the module that defines it, and the function's source as Gymnasium 1.x has it
MODULE = "gymnasium.envs.toy_text.utils"
_REFERENCE = '''
def categorical_sample(prob_n, np_random: np.random.Generator):
    """Sample from categorical distribution where each row specifies class probabilities."""
    prob_n = np.asarray(prob_n)
    csprob_n = np.cumsum(prob_n)
    return np.argmax(csprob_n > np_random.random())
'''

_asarray, _cumsum, _argmax = np.asarray, np.cumsum, np.argmax
_argmax_model = numpylib.MODELS["argmax"]
_PLAIN_PROB = frozenset({float, np.float64})


def _same_source(fn: Callable[..., Any]) -> bool:
    try:
        text = inspect.getsource(fn)
    except (OSError, TypeError):
        return False
    return textwrap.dedent(text).strip() == _REFERENCE.strip()


def _draw_line(code: Any) -> int | None:
    """The line of the original's ``np_random.random()``: where its draw is named."""
    lines = {i.positions.lineno for i in dis.get_instructions(code)
             if i.argval == "random" and i.positions is not None}
    return lines.pop() if len(lines) == 1 else None


def model_of(orig: Callable[..., Any]) -> Callable[..., Any] | None:
    """The model of ``orig`` when it is the reference function (None: it is not)."""
    code = getattr(orig, "__code__", None)
    if (code is None or getattr(orig, "__globals__", {}).get("np") is not np
            or not _same_source(orig)):
        return None
    if orig.__defaults__ or orig.__kwdefaults__:
        return None
    line = _draw_line(code)
    if line is None:
        return None
    filename = code.co_filename

    def categorical_sample(prob_n: Any, np_random: Any) -> Any:
        src = randomlib.current()
        if (src is None or type(np_random) is not randomlib.SymbolicGenerator
                or type(prob_n) not in (list, tuple) or not _plain_probs(prob_n)):
            return orig(prob_n, np_random)
        single = len(prob_n) == 1  # (the cumulative sum of one number is that number)
        csprob_n = _asarray(prob_n) if single else _cumsum(_asarray(prob_n))
        u = src.draw("random", "real", 0.0, randomlib.BELOW_ONE, at=(filename, line))
        if not is_symbolic(u):
            return np.intp(0) if single else _argmax(csprob_n > u)
        return _argmax_model(nps._compare_plain_array(np.greater, (csprob_n, u)))

    categorical_sample.__wrapped__ = orig  # type: ignore[attr-defined]  # inspect.unwrap's link
    return categorical_sample


def _plain_probs(prob_n: list[Any] | tuple[Any, ...]) -> bool:
    """Whether ``prob_n`` is one or more plain floats."""
    return bool(prob_n) and set(map(type, prob_n)) <= _PLAIN_PROB


#: id -> (the function, its model or None), for every function :func:`discover` looked at
_seen: dict[int, tuple[Any, Callable[..., Any] | None]] = {}


def discover() -> list[tuple[Any, str, Any, Any]]:
    """The patch (owner, name, model, original) of the loaded module's ``categorical_sample``,
    if it is the reference one (as :data:`symseed.engine.libimpl.PATCHES` lists them; none
    while it is patched already)."""
    mod = sys.modules.get(MODULE)
    fn = getattr(mod, "categorical_sample", None) if mod is not None else None
    if fn is None:
        return []
    got = _seen.get(id(fn))
    if got is None or got[0] is not fn:
        got = _seen[id(fn)] = (fn, model_of(fn))
    model = got[1]
    return [] if model is None else [(mod, "categorical_sample", model, fn)]
