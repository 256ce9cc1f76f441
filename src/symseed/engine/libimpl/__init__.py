"""Symbolic models of library functions, one module per library (CrossHair's ``libimpl``
style): :mod:`.mathlib` (``math``), :mod:`.numpylib` (numpy conversions, ufuncs, argmax),
:mod:`.gymlib` (Gymnasium toy text's ``categorical_sample``, patched once its module is loaded),
:mod:`.randomlib` (random draws as inputs), :mod:`.oslib` (the calls that end the process:
``os._exit``, ``os.abort``, a signal to symseed's own process); numpy's array protocols and array constructors stay
in :mod:`symseed.engine.numpy_support`. A new function is one entry in its library's table.

How the models reach the step: **call-time patching**, as CrossHair's ``register_patch`` does,
not code rewriting as pytest's assertion rewriting does. While an analysis runs,
:func:`patched` replaces the functions on their modules (``math.atan2``, ``np.float32``,
``random.random``), replaces the names that modules bound with ``from math import atan2`` (in
every loaded module outside the standard library, numpy and symseed's own engine: the step's
callees in other modules included), and shadows the builtin ``float`` there (``float(x)`` cannot
be intercepted otherwise: ``__float__`` must return a plain float). Why patching: the code that
runs is the user's own, unchanged, already imported (Gymnasium envs are imported before symseed
sees them, and re-importing a rewritten copy would give their classes a second identity), with
its own line numbers in every message; each model calls the original on plain values, so outside
symbolic values nothing changes; and restoring is exact. The stand-ins for ``float``,
``np.float64`` and ``np.float32`` are subclasses whose ``isinstance``/``issubclass`` checks and
numpy dtype are the real type's; only an identity test (``type(x) is float``) in analysed code
sees the difference while an analysis runs.
"""

from __future__ import annotations

import builtins
import os
import sys
import sysconfig
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any, TypeAlias, TypedDict

from symseed.engine import numpy_support as nps
from symseed.engine.libimpl import gymlib, mathlib, numpylib, oslib, randomlib

nps._UFUNCS.update(numpylib.UFUNCS)

#: (owner, attribute, model, original)
PATCHES: list[tuple[Any, str, Any, Any]] = (
    mathlib.PATCHES + numpylib.PATCHES + randomlib.PATCHES + oslib.PATCHES
    + [(nps.np, name, f, nps._ORIG[name]) for name, f in nps._NP_PATCHES.items()])
_BY_ORIG = {id(orig): model for _owner, _name, model, orig in PATCHES}
_ORIG_OF = {id(model): orig for _owner, _name, model, orig in PATCHES}

#: top-level packages whose modules keep the originals (the engine, the numerical stack, tools)
_SKIP_PACKAGES = {"numpy", "scipy", "z3", "cvc5", "mpmath", "sympy", "torch", "pandas", "pyarrow",
                  "ray", "matplotlib", "pytest", "_pytest", "pluggy", "hypothesis", "tqdm", "rich",
                  "yaml", "jsonschema", "stable_baselines3", "importlib_metadata", "setuptools",
                  "pip", "pkg_resources", "typing_extensions", "xdist", "execnet", "coverage",
                  # the JAX stack (symseed[jax]): ~1,450 bindings that made every concolic run
                  # 20x dearer to patch once it was imported (benchmarks/results-patched.md)
                  "jax", "jaxlib", "flax", "optax", "chex", "distrax", "rejax", "gymnax",
                  "ml_dtypes", "opt_einsum", "orbax", "tensorstore", "etils", "absl", "msgpack",
                  "seaborn", "tensorflow_probability", "toolz",
                  # matplotlib's and the HTTP stack's dependencies
                  "PIL", "fontTools", "kiwisolver", "pyparsing", "dateutil", "mpl_toolkits",
                  "filelock", "wrapt", "charset_normalizer", "pygments"}
_STDLIB = tuple(os.path.abspath(p) + os.sep for p in {sysconfig.get_paths()["stdlib"],
                                                      sysconfig.get_paths()["platstdlib"]})
_SITE_MARKERS = (os.sep + "site-packages" + os.sep, os.sep + "dist-packages" + os.sep)

#: (globals, name, original, model) of a global bound to a modelled function
_Binding: TypeAlias = tuple[dict[str, Any], str, Any, Any]


class _BindingsCache(TypedDict):
    n: int  # len(sys.modules) when ``bindings`` were collected (-1: never)
    bindings: list[_Binding]


_cache: _BindingsCache = {"n": -1, "bindings": []}


def _analysed(name: str, module: Any) -> bool:
    top = name.partition(".")[0]
    if top in _SKIP_PACKAGES:
        return False
    if top == "symseed":
        return name.startswith("symseed.envs")
    fn = getattr(module, "__file__", None)
    if not fn:
        return False
    fn = os.path.abspath(fn)
    return not (fn.startswith(_STDLIB) and not any(m in fn for m in _SITE_MARKERS))


def _bindings(g: dict[str, Any]) -> list[_Binding]:
    """(globals, name, original, model) of the names ``g`` bound to modelled functions, and its
    builtin ``float`` (the original ``_MISSING``: not a global of its own)."""
    out = [(g, name, value, _BY_ORIG[id(value)]) for name, value in list(g.items())
           if id(value) in _BY_ORIG]
    if "float" not in g:
        out.append((g, "float", _MISSING, numpylib.BuiltinFloat))
    return out


def _module_bindings() -> list[_Binding]:
    """The bindings of every loaded module that models reach (cached until a module is loaded)."""
    if _cache["n"] != len(sys.modules):
        _cache["bindings"] = [b for n, m in list(sys.modules.items())
                              if m is not None and _analysed(n, m) for b in _bindings(m.__dict__)]
        _cache["n"] = len(sys.modules)
    return _cache["bindings"]


_MISSING = object()

#: the patches of functions found once their module is loaded (:func:`.gymlib.discover`)
_FOUND: list[tuple[Any, str, Any, Any]] = []


def _add_found(patches: list[tuple[Any, str, Any, Any]]) -> None:
    for p in patches:
        if id(p[3]) not in _BY_ORIG:
            _FOUND.append(p)
            _BY_ORIG[id(p[3])] = p[2]
            _ORIG_OF[id(p[2])] = p[3]
            _cache["n"] = -1  # (the modules' bindings of it are collected again)


@contextmanager
def patched(module_globals: list[dict[str, Any]]) -> Iterator[None]:
    """Route the modelled functions through their models while the analysis runs, including
    names that modules imported directly (``from math import cos``), and ``float`` (see the
    module's docstring). The models behave exactly like the originals on plain values."""
    saved: list[tuple[Any, str, Any]] = []
    _add_found(gymlib.discover())
    for owner, name, model, _orig in PATCHES + _FOUND:
        saved.append((owner, name, getattr(owner, name)))
        setattr(owner, name, model)
    for g, name, value, model in [b for mg in module_globals for b in _bindings(mg)] + _module_bindings():
        if g.get(name, _MISSING) is value:  # not patched already (a nested analysis, a duplicate)
            saved.append((g, name, value))
            g[name] = model
    try:
        with oslib.analysing():
            yield
    finally:
        for owner, name, value in reversed(saved):
            if isinstance(owner, dict):
                if value is _MISSING:
                    owner.pop(name, None)
                else:
                    owner[name] = value
            else:
                setattr(owner, name, value)


assert builtins.float is float
__all__ = ["patched", "PATCHES"]
