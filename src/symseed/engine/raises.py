"""The exception a step function raised, located in the target's own code.

A path whose run raises (an ``IndexError`` at a map edge, a ``ZeroDivisionError`` on a thin
slice, a failed ``assert``) is a partition of its own, marked with a :class:`Raised`: the
exception's type and message and the innermost frame of the target that raised it.

Only the target's own raises count. Engine signals are ``BaseException``\\ s and never get here;
an error of symseed's own (a :class:`~symseed.errors.SymseedError`) or one raised where no frame
of the target's code is on the traceback (symseed's plumbing: the engine, the models of
``math``/``numpy``/``random``, the state adapters) is :func:`target_raise`'s ``None``.
"""

from __future__ import annotations

import os
import sys
import sysconfig
from dataclasses import dataclass
from types import TracebackType
from typing import Any

from symseed.engine.signals import EngineSignal
from symseed.errors import SymseedError

_PKG_DIR = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
#: symseed's own environments are targets: their frames are the target's code
_ENVS_DIR = os.path.join(_PKG_DIR, "envs") + os.sep
#: ... except the module that writes a state into an environment
_STATE_WRITER = os.path.join(_PKG_DIR, "envs", "attributes.py")
_NUMPY_MARK = os.sep + "numpy" + os.sep
_SITE_MARKS = (os.sep + "site-packages" + os.sep, os.sep + "dist-packages" + os.sep)


def _stdlib_dirs() -> tuple[str, ...]:
    paths = sysconfig.get_paths()
    return tuple({os.path.join(os.path.abspath(paths[k]), "") for k in ("stdlib", "platstdlib")})


_STDLIB = _stdlib_dirs()


@dataclass(frozen=True)
class Raised:
    """What a step raised on a path: the exception's class name (``__qualname__``: the file
    says whose) and message, and the file and line of the innermost frame of the target's code
    on its traceback (the file relative to the
    working directory when inside it, else to the ``sys.path`` folder that holds it)."""

    type: str
    message: str
    file: str
    line: int

    @property
    def site(self) -> str:
        """``type at file:line``, as summaries group raising paths."""
        return f"{self.type} at {self.file}:{self.line}"

    def to_json(self) -> dict[str, Any]:
        return {"type": self.type, "message": self.message, "file": self.file, "line": self.line}


def target_raise(e: BaseException) -> Raised | None:
    """``e`` as the target's raise, or None when it is not the target's: symseed's own error,
    or no frame of the target's code on its traceback."""
    if isinstance(e, SymseedError):
        return None
    frame = _target_frame(e.__traceback__)
    if frame is None:
        return None
    filename, line = frame
    return Raised(type(e).__qualname__, _message(e), display_path(filename), line)


def _target_frame(tb: TracebackType | None) -> tuple[str, int] | None:
    """The innermost frame of the target's code, preferring one outside numpy and the standard
    library (``random.choice([])`` raises in ``random.py``, called from the target's line)."""
    own: list[tuple[str, int]] = []
    while tb is not None:
        filename = tb.tb_frame.f_code.co_filename
        if not is_symseed_plumbing(filename):
            own.append((filename, tb.tb_lineno))
        tb = tb.tb_next
    for filename, line in reversed(own):
        if not _is_library(filename):
            return filename, line
    return own[-1] if own else None


def is_symseed_plumbing(filename: str) -> bool:
    """Whether a frame of ``filename`` is symseed's own code rather than a target's (symseed's
    environments are targets)."""
    path = os.path.abspath(filename)
    if not path.startswith(_PKG_DIR + os.sep):
        return False
    return not path.startswith(_ENVS_DIR) or path == _STATE_WRITER


def _is_library(filename: str) -> bool:
    path = os.path.abspath(filename)
    if _NUMPY_MARK in path:
        return True
    return path.startswith(_STDLIB) and not any(m in path for m in _SITE_MARKS)


def display_path(filename: str) -> str:
    """``filename`` relative to the longest ``sys.path`` folder holding it other than the
    working directory (an installed package's module path, ``gymnasium/envs/...``, even when
    the virtual environment lives inside the working directory), else relative to the working
    directory when inside it (as the user named the target file), else as it is."""
    if filename.startswith("<"):  # <string>, <stdin>: code without a file
        return filename
    path = os.path.abspath(filename)
    cwd = os.getcwd()
    for root in [*sorted(_path_roots(cwd), key=len, reverse=True), cwd]:
        if root != os.sep and path.startswith(os.path.join(root, "")):
            return os.path.relpath(path, root)
    return filename


def _path_roots(cwd: str) -> list[str]:
    """The ``sys.path`` folders, without the working directory and the folders above it (a
    target file under the working directory is named from there)."""
    roots = [os.path.abspath(p) for p in sys.path if p and os.path.isdir(p)]
    return [r for r in roots if not cwd.startswith(os.path.join(r, "")) and r != cwd]


def _message(e: BaseException) -> str:
    """``str(e)``; a message that cannot be made (a symbolic real in its arguments, during a
    concolic run) says so instead."""
    try:
        return str(e)
    except (Exception, EngineSignal) as err:  # noqa: BLE001
        return f"<no text: str() of the exception raised {type(err).__name__}>"
