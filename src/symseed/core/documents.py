"""Reading the JSON documents symseed writes: the file, then its fields, each checked as it is
read. A bad field raises :class:`~symseed.errors.FileFormatError` naming the file, the field
(``partitions[3].witness.p``) and the value found there."""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Iterable
from typing import NoReturn, TypeVar

from symseed.errors import FileFormatError, UsageError
from symseed.io import parse_json, read_text

R = TypeVar("R")


def read_json_file(path: str | os.PathLike[str], what: str = "") -> object:
    """The JSON value in ``path``; a missing or unreadable file is a :class:`UsageError`
    (``what`` prefixes the message, e.g. ``"--from: "``)."""
    if not isinstance(path, (str, os.PathLike)):  # open(int) would read, then close, that fd
        raise UsageError(f"{what}a file path is needed, got {path!r}")
    try:
        return parse_json(read_text(path))
    except FileNotFoundError:
        raise UsageError(f"{what}no such file {os.fspath(path)!r}") from None
    except (OSError, ValueError) as e:  # not UTF-8, not JSON, nested too deeply
        raise UsageError(f"{what}{os.fspath(path)!r} is not a readable JSON file ({e})") from None


def wrong_schema(data: object, schema: str) -> str | None:
    """None when ``data`` is a JSON object of ``schema``; else what it is instead, for a
    message: ``"schema 'x'"`` (an object of another schema, or none: ``schema None``) or
    ``"schema 'list'"`` (not an object: its type)."""
    if isinstance(data, dict) and data.get("schema") == schema:
        return None
    got = data.get("schema") if isinstance(data, dict) else type(data).__name__
    return f"schema {got!r}"


def missing_keys(data: dict[str, object], keys: Iterable[str]) -> str:
    """The keys of ``keys`` that ``data`` lacks, comma-separated ('' when none)."""
    return ", ".join(k for k in keys if k not in data)


def _shown(value: object) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


class Field:
    """The value at ``path`` of the document read from ``source``; ``hint`` (how to get a good
    file) ends every error message."""

    __slots__ = ("value", "source", "path", "hint")

    def __init__(self, value: object, source: str, path: str = "", hint: str = "") -> None:
        self.value = value
        self.source = source
        self.path = path
        self.hint = hint

    # -- errors --------------------------------------------------------------------------
    def fail(self, problem: str, consequence: str = "") -> NoReturn:
        """Raise: this field ``problem`` (e.g. "must be an integer"), with the value found,
        then ``consequence`` (what that makes of the file) and the hint."""
        where = self.path or "the document"
        then = f"; {consequence}" if consequence else ""
        hint = f" ({self.hint})" if self.hint else ""
        raise FileFormatError(f"{self.source}: {where} {problem}, got {_shown(self.value)}"
                              f"{then}{hint}", self.source, self.path, self.value)

    def parsed(self, parse: Callable[[object], R]) -> R:
        """``parse(value)``, whose UsageError or ValueError becomes this field's error."""
        try:
            return parse(self.value)
        except FileFormatError:
            raise
        except (UsageError, ValueError) as e:
            self.fail(f"is not valid ({e})")

    # -- structure -----------------------------------------------------------------------
    def _child(self, value: object, step: str) -> Field:
        path = f"{self.path}.{step}" if self.path and not step.startswith("[") else self.path + step
        return Field(value, self.source, path, self.hint)

    def mapping(self) -> dict[str, object]:
        """This object as it is (a copy); its members unchecked."""
        return dict(self._object())

    def _object(self) -> dict[str, object]:
        if not isinstance(self.value, dict):
            self.fail("must be a JSON object")
        return self.value

    def __getitem__(self, key: str) -> Field:
        """The member ``key`` of this object; it must be there."""
        members = self._object()
        if key not in members:
            where = self.path or "the document"
            hint = f" ({self.hint})" if self.hint else ""
            path = f"{self.path}.{key}" if self.path else key
            raise FileFormatError(f"{self.source}: {path} is missing: {where} has no {key!r}{hint}",
                                  self.source, path, None)
        return self._child(members[key], key)

    def get(self, key: str) -> Field | None:
        """The member ``key`` of this object, or None when it is absent."""
        members = self._object()
        return self._child(members[key], key) if key in members else None

    def members(self) -> list[tuple[str, Field]]:
        """The members of this object, in order."""
        return [(k, self._child(v, k)) for k, v in self._object().items()]

    def elements(self) -> list[Field]:
        """The elements of this list, in order."""
        if not isinstance(self.value, list):
            self.fail("must be a JSON list")
        return [self._child(v, f"[{i}]") for i, v in enumerate(self.value)]

    # -- values --------------------------------------------------------------------------
    def string(self) -> str:
        if not isinstance(self.value, str):
            self.fail("must be a string")
        return self.value

    def choice(self, options: tuple[str, ...]) -> str:
        if self.value not in options:
            self.fail("must be one of " + ", ".join(repr(o) for o in options))
        return self.string()

    def boolean(self) -> bool:
        if not isinstance(self.value, bool):
            self.fail("must be true or false")
        return self.value

    def integer(self, minimum: int | None = None) -> int:
        v = self.value
        if isinstance(v, bool) or not isinstance(v, int):
            self.fail("must be an integer")
        if minimum is not None and v < minimum:
            self.fail(f"must be an integer >= {minimum}")
        return v

    def number(self, minimum: float | None = None) -> int | float:
        """A finite number (JSON has no NaN or infinities; symseed never writes them)."""
        v = self.value
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            self.fail("must be a finite number")
        if minimum is not None and v < minimum:
            self.fail(f"must be a number >= {minimum}")
        return v

    def numbers(self) -> dict[str, int | float]:
        """An object of names to finite numbers (an assignment: a witness, an action)."""
        return {k: f.number() for k, f in self.members()}


def document(value: object, source: str, schema: str, hint: str) -> Field:
    """The root of a document that must name ``schema`` in its ``schema`` field."""
    root = Field(value, source, "", hint)
    if not isinstance(value, dict):
        root.fail(f"is not a {schema} file: the document must be a JSON object")
    got = root["schema"]
    if got.value != schema:
        got.fail(f"must be {schema!r}", f"the file is not a {schema} file")
    return root
