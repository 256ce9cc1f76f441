"""Writing symseed's files: atomically, with the mode ``open`` would give them, never through a
link, and with a full disk or a read-only folder reported as one line.

Every file symseed writes goes through :func:`atomic_write`: the data goes to a temporary file in
the destination's folder, which is renamed over the destination, so a reader sees the old file or
the new one and never a part, and nothing is left behind on any failure (an interrupt included).
A new file gets 0666 less the umask, a replaced file keeps its own mode. A destination that is a
symbolic link, a directory, a FIFO or any other non-regular file is refused, not replaced.
"""

from __future__ import annotations

import contextlib
import errno
import os
import stat
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

from symseed.errors import UsageError

#: the errors of a destination that cannot take the file (reported, not raised as tracebacks)
_UNWRITABLE = (errno.ENOSPC, errno.EDQUOT, errno.EROFS, errno.EACCES, errno.EPERM)


def current_umask() -> int:
    """The process's umask (read from ``/proc`` where it can be, without changing it)."""
    with contextlib.suppress(OSError, ValueError), open("/proc/self/status") as f:
        for line in f:
            if line.startswith("Umask:"):
                return int(line.split()[1], 8)
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def new_file_mode(directory: bool = False) -> int:
    """The mode ``open`` (``mkdir`` for a directory) gives a new file under the umask."""
    return (0o777 if directory else 0o666) & ~current_umask()


def make_public(path: str | os.PathLike[str], directory: bool = False) -> None:
    """Give a file or folder made by ``mkstemp``/``mkdtemp`` (0600/0700) the usual mode."""
    os.chmod(path, new_file_mode(directory))


def check_replaceable(path: str | os.PathLike[str], what: str, fifo_hint: str = "", *,
                      param: str = "") -> None:
    """UsageError if ``path`` exists and is not a regular file (a link, a folder, a FIFO);
    ``fifo_hint`` ends the message for a FIFO (e.g. how to write to a pipe instead). ``param``:
    the library's parameter ``what`` names as `name` (:mod:`symseed.errors`)."""
    try:
        st = os.lstat(path)
    except FileNotFoundError:
        return
    except OSError as e:
        raise UsageError(f"{what} {os.fspath(path)!r} cannot be written: {e.strerror}",
                         param=param) from None
    name = os.fspath(path)
    if stat.S_ISLNK(st.st_mode):
        raise UsageError(f"{what} {name!r} is a symbolic link: symseed does not replace links "
                         "(give the file it points to, or another name)", param=param)
    if stat.S_ISDIR(st.st_mode):
        raise UsageError(f"{what} {name!r} is a directory: give a file name", param=param)
    if not stat.S_ISREG(st.st_mode):
        kind = "a FIFO" if stat.S_ISFIFO(st.st_mode) else "not a regular file"
        raise UsageError(f"{what} {name!r} is {kind}: symseed writes regular files only"
                         + (f" ({fifo_hint})" if fifo_hint and stat.S_ISFIFO(st.st_mode) else ""),
                         param=param)


def atomic_write(path: str | os.PathLike[str], data: str | bytes, *, what: str = "file",
                 param: str = "") -> None:
    """Write ``data`` to ``path`` atomically (see the module docstring). ``what`` names the
    file in errors (e.g. ``"--json"``, ``"run file"``), ``param`` the library's parameter it
    names as `name` (:mod:`symseed.errors`)."""
    path = Path(path)
    check_replaceable(path, what, param=param)
    try:
        mode = stat.S_IMODE(os.stat(path).st_mode)
    except FileNotFoundError:
        mode = new_file_mode()
    try:
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}-", suffix=".tmp")
    except OSError as e:
        raise _unwritable(path, what, e, param) from None
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data.encode() if isinstance(data, str) else data)
            fh.flush()
            os.fchmod(fh.fileno(), mode)
        check_replaceable(path, what, param=param)  # again, just before the rename
        os.replace(tmp, path)
    except BaseException as e:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        if isinstance(e, OSError):
            raise _unwritable(path, what, e, param) from None
        raise


def _unwritable(path: Path, what: str, e: OSError, param: str) -> Exception:
    if e.errno in _UNWRITABLE or isinstance(e, FileNotFoundError):
        return UsageError(f"{what} {os.fspath(path)!r} could not be written: {e.strerror}",
                          param=param)
    return e


def check_writable_folder(path: str | os.PathLike[str], what: str, *, param: str = "") -> None:
    """UsageError unless files can be made in folder ``path``, or, if it does not exist yet,
    in its nearest existing ancestor (where it would be made). Nothing is left behind.
    ``param``: the library's parameter ``what`` names as `name` (:mod:`symseed.errors`)."""
    p = Path(os.path.abspath(path))
    if p.exists() and not p.is_dir():
        raise UsageError(f"{what} {os.fspath(path)!r} exists and is not a folder", param=param)
    probe_dir = p
    while not probe_dir.exists():
        probe_dir = probe_dir.parent
    if not probe_dir.is_dir():
        raise UsageError(f"{what} {os.fspath(path)!r} cannot be made: {str(probe_dir)!r} is "
                         "not a folder", param=param)
    check_can_create_in(probe_dir, f"{what} {os.fspath(path)!r}", param=param)


def check_can_create_in(folder: str | os.PathLike[str], subject: str, *, param: str = "") -> None:
    """UsageError naming ``subject`` unless a file can be made in ``folder``: the only reliable
    test (permissions, read-only and virtual file systems). Nothing is left behind. ``param``:
    the library's parameter ``subject`` names as `name` (:mod:`symseed.errors`)."""
    try:
        fd, probe = tempfile.mkstemp(dir=folder, prefix=".symseed-", suffix=".probe")
    except OSError as e:
        raise UsageError(f"{subject} cannot be written: cannot create a file in "
                         f"{os.fspath(folder)!r} ({e.strerror})", param=param) from None
    os.close(fd)
    os.unlink(probe)


# -- reading ------------------------------------------------------------------------------------
class DocumentError(ValueError):
    """A text that is not the JSON or YAML it should be: the problem in one line (where a
    parser's own message spans several, as YAML's do, they are joined)."""


#: the most values a YAML document may hold once its aliases are expanded (a sweep or a run
#: config holds hundreds; "a billion laughs" holds 10**9, and would take the memory with it)
YAML_MAX_VALUES = 200_000


#: the largest file symseed reads (a partitioning of 100,000 partitions is about 200 MB)
MAX_READ_BYTES = 2**30


def _not_readable(mode: int, path: str | os.PathLike[str]) -> str:
    """'' when a node of ``mode`` at ``path`` is read as a file: a regular file, or a pipe a
    shell hands over (``/dev/stdin``, ``<(...)``, ``/dev/fd/N``: no node of its own in a file
    system); else what it is instead, in a few words."""
    if stat.S_ISREG(mode):
        return ""
    if stat.S_ISDIR(mode):
        return "a directory, not a file"
    if stat.S_ISFIFO(mode):
        with contextlib.suppress(OSError):  # a named FIFO would block the open until a writer
            if stat.S_ISFIFO(os.lstat(os.path.realpath(path)).st_mode):  # came
                return "a FIFO, not a regular file"
        return ""  # an anonymous pipe: its writer is the user's command
    return "a device or socket, not a file"  # /dev/zero would be read until the memory is gone


def unreadable_reason(path: str | os.PathLike[str]) -> str:
    """'' when :func:`read_bytes` reads ``path`` as a file (links followed); else why not, in a
    few words for a one-line message: ``no such file``, ``a directory, not a file``, ``a FIFO,
    not a regular file``, ``a device or socket, not a file``, or the system's reason. The path
    is never opened (a FIFO would block)."""
    try:
        st = os.stat(path)
    except FileNotFoundError:
        return "no such file"
    except OSError as e:
        return f"cannot be read ({e.strerror})"
    return _not_readable(st.st_mode, path)


def read_bytes(path: str | os.PathLike[str], limit: int = MAX_READ_BYTES) -> bytes:
    """The content of ``path``, a regular file or a pipe a shell hands over (``/dev/stdin``,
    ``<(...)``) of at most ``limit`` bytes; :class:`DocumentError` (a ValueError) for a
    directory, a named FIFO, a device or a socket (refused before they are opened: a FIFO would
    block the open, ``/dev/zero`` be read until the memory is gone) or a larger file; OSError
    as ``open`` raises it."""
    try:
        st: os.stat_result | None = os.stat(path)
    except OSError:
        st = None  # the open below says why
    problem = _not_readable(st.st_mode, path) if st is not None else ""
    if problem:
        raise DocumentError(problem)
    # never blocks at the open, even if a FIFO took the file's place since: checked again
    fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
    with os.fdopen(fd, "rb") as f:
        mode = os.fstat(fd).st_mode
        if not (stat.S_ISREG(mode) or stat.S_ISFIFO(mode)):
            raise DocumentError(_not_readable(mode, path))
        os.set_blocking(fd, True)  # a pipe's writer may still be writing
        data = f.read(limit + 1)
    if len(data) > limit:
        raise DocumentError(f"larger than {limit // 2**20:,} MB, which no file of symseed is")
    return data


def read_text(path: str | os.PathLike[str]) -> str:
    """The text of ``path`` (:func:`read_bytes`) as UTF-8; :class:`DocumentError` (a
    ValueError) if it is not UTF-8 text; OSError (FileNotFoundError included) as ``open``
    raises it."""
    return decode_text(read_bytes(path))


def decode_text(data: bytes) -> str:
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise DocumentError(f"not UTF-8 text (byte {data[e.start]:#04x} at offset "
                            f"{e.start})") from None


def parse_json(data: str | bytes, parse_constant: Callable[[str], object] | None = None
               ) -> Any:
    """``json.loads(data)`` with every way a damaged or hostile text can fail a
    :class:`DocumentError` (a ValueError) in one line: empty, not UTF-8, not JSON, nested too
    deeply for the parser (a RecursionError otherwise). ``parse_constant`` as for
    ``json.loads``."""
    import json

    text = decode_text(data) if isinstance(data, bytes) else data
    _check_not_empty(text)
    try:
        if parse_constant is None:
            return json.loads(text)
        return json.loads(text, parse_constant=parse_constant)
    except RecursionError:
        raise DocumentError("nested too deeply to be a symseed file") from None
    except json.JSONDecodeError as e:
        raise DocumentError(str(e)) from None


def _check_not_empty(text: str) -> None:
    """No symseed document is empty: a file of 0 bytes (or of blanks alone) is one that was
    never written whole (a crash or a full disk while it was written, a truncation)."""
    if not text.strip():
        raise DocumentError("empty (0 bytes)" if not text else "empty (only blank space)")


def load_yaml(text: str) -> Any:
    """A YAML document read safely (no tags that construct objects: ``!!python/...`` is
    refused), with what ``yaml.safe_load`` lets pass refused too: a key given twice in one
    mapping (the second would silently win), more than :data:`YAML_MAX_VALUES` values once
    aliases are expanded, an alias that contains itself, nesting too deep for the parser, and
    an empty text. Every failure is a :class:`DocumentError` (a ValueError) in one line."""
    import yaml

    _check_not_empty(text)
    try:
        data = yaml.load(text, Loader=_strict_loader())
    except RecursionError:
        raise DocumentError("nested too deeply to be a symseed file") from None
    except yaml.YAMLError as e:
        raise DocumentError(yaml_problem(e)) from None
    _check_size(data)
    return data


def yaml_problem(e: BaseException) -> str:
    """A YAML error in one line: its problem and where (``line L, column C``)."""
    problem = getattr(e, "problem", None)
    mark = getattr(e, "problem_mark", None)
    if problem is None:
        return " ".join(str(e).split())
    context = getattr(e, "context", None)
    where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
    text = f"{problem}{where}" + (f" ({context})" if context else "")
    return " ".join(text.split())


_LOADER: type | None = None


def _strict_loader() -> type:
    global _LOADER
    if _LOADER is None:
        import yaml

        class StrictLoader(yaml.SafeLoader):
            def construct_mapping(self, node: yaml.MappingNode, deep: bool = False
                                  ) -> dict[object, object]:
                seen: set[object] = set()
                for key_node, _ in node.value:
                    if key_node.tag == "tag:yaml.org,2002:merge":  # `<<: *base`, overridable
                        continue
                    key = self.construct_object(key_node, deep=True)
                    try:
                        repeated = key in seen
                        seen.add(key)
                    except TypeError:  # an unhashable key: the constructor refuses it below
                        continue
                    if repeated:
                        raise yaml.constructor.ConstructorError(
                            "while constructing a mapping", node.start_mark,
                            f"key {key!r} is given twice", key_node.start_mark)
                return super().construct_mapping(node, deep=deep)

        _LOADER = StrictLoader
    return _LOADER


def _check_size(data: object) -> None:
    """DocumentError if ``data`` holds more than YAML_MAX_VALUES values counted with repeats
    (a shared list counts each time it appears) or contains itself."""
    count = 0
    stack: list[tuple[object, tuple[int, ...]]] = [(data, ())]
    while stack:
        value, path = stack.pop()
        count += 1
        if count > YAML_MAX_VALUES:
            raise DocumentError(f"more than {YAML_MAX_VALUES:,} values once its aliases are "
                                "expanded (an alias bomb?)")
        if isinstance(value, (list, tuple, dict)):
            if id(value) in path:
                raise DocumentError("an alias refers to a value that contains it")
            inner = (*path, id(value))
            items = (list(value.keys()) + list(value.values()) if isinstance(value, dict)
                     else list(value))
            stack.extend((v, inner) for v in items)



def from_working_directory(path: str) -> str:
    """For a message about a missing relative ``path``: where it was looked for (a config's
    paths are read from the working directory, as the command that wrote them was run)."""
    return "" if os.path.isabs(path) else f" (a relative path is read from the working " \
        f"directory, {os.getcwd()!r})"
