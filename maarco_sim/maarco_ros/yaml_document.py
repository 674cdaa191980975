"""YAML documents that users write (scenario and world files), ROS-free: read with the line of each
key, so that a bad value is one error naming the file, the key and the line.

    document = read_document(text, "mine.yaml", MyFileError)
    r = document.reader
    data = r.mapping(document.data, (), {"name", "ground"})
    slope = r.numbers(data["ground"]["slope"], ("ground", "slope"), 2)

A number may be written as an arithmetic expression of numbers and pi ("-pi/4", "2*pi").
"""

from __future__ import annotations

import ast
import dataclasses
import difflib
import math
import operator
from collections.abc import Callable
from pathlib import Path
from typing import Any

import yaml

LISTED_KEYS = 12  # an unknown key's error lists the allowed ones up to this many


def known_keys(key: str, allowed: set[str]) -> str:
    """'did you mean X?' for a misspelt key, and the allowed keys where they are few."""
    close = difflib.get_close_matches(key, sorted(allowed), n=1)
    hint = [f"did you mean {close[0]}?"] if close else []
    if len(allowed) <= LISTED_KEYS:
        hint.append(f"expected one of: {', '.join(sorted(allowed))}")
    elif not close:
        hint.append("see `maarco params` for the node's parameters")
    return " ".join(hint)


class Lines:
    """The line of each key of the YAML document, by its path of keys and indices."""

    def __init__(self, node: yaml.Node | None) -> None:
        self.lines: dict[tuple[Any, ...], int] = {}
        if node is not None:
            self._walk(node, ())

    def _walk(self, node: yaml.Node, path: tuple[Any, ...]) -> None:
        self.lines[path] = node.start_mark.line + 1
        if isinstance(node, yaml.MappingNode):
            for key, value in node.value:
                self.lines[(*path, key.value)] = key.start_mark.line + 1
                self._walk(value, (*path, key.value))
        elif isinstance(node, yaml.SequenceNode):
            for k, item in enumerate(node.value):
                self._walk(item, (*path, k))

    def of(self, path: tuple[Any, ...]) -> int | None:
        while path and path not in self.lines:
            path = path[:-1]
        return self.lines.get(path)


_OPERATORS: dict[type, Callable[..., float]] = {
    ast.Add: operator.add,
    ast.Sub: operator.sub,
    ast.Mult: operator.mul,
    ast.Div: operator.truediv,
    ast.USub: operator.neg,
    ast.UAdd: operator.pos,
}


def expression(text: str) -> float:
    """A number written as an arithmetic expression of numbers and pi ("-pi/4", "2*pi")."""

    def value(node: ast.AST) -> float:
        if isinstance(node, ast.Constant) and isinstance(node.value, int | float):
            return float(node.value)
        if isinstance(node, ast.Name) and node.id == "pi":
            return math.pi
        if isinstance(node, ast.BinOp) and type(node.op) in _OPERATORS:
            return _OPERATORS[type(node.op)](value(node.left), value(node.right))
        if isinstance(node, ast.UnaryOp) and type(node.op) in _OPERATORS:
            return _OPERATORS[type(node.op)](value(node.operand))
        raise ValueError(text)

    return value(ast.parse(text, mode="eval").body)


class DocumentReader:
    """Checks a document's values, each error (of the file's own error type) naming the key and its line."""

    def __init__(self, source: str, lines: Lines, error: type[ValueError]) -> None:
        self.source = source
        self.lines = lines
        self.error = error

    def fail(self, path: tuple[Any, ...], message: str) -> ValueError:
        key = ".".join(str(p) if isinstance(p, str) else f"[{p}]" for p in path).replace(".[", "[")
        line = self.lines.of(path)
        where = f"{self.source}, line {line}" if line is not None else self.source
        return self.error(f"{where}: {key or 'the file'}: {message}")

    def number(self, value: Any, path: tuple[Any, ...]) -> float:
        if isinstance(value, bool):
            raise self.fail(path, f"expected a number, got {value!r}")
        if isinstance(value, int | float):
            number = float(value)
        elif isinstance(value, str):
            try:
                number = expression(value)
            except (ValueError, SyntaxError, ZeroDivisionError):
                raise self.fail(path, f"expected a number (or an expression of pi), got {value!r}") from None
        else:
            raise self.fail(path, f"expected a number, got {value!r}")
        if not math.isfinite(number):
            raise self.fail(path, f"expected a finite number, got {value!r}")
        return number

    def numbers(self, value: Any, path: tuple[Any, ...], length: int) -> tuple[float, ...]:
        if not isinstance(value, list) or len(value) != length:
            raise self.fail(path, f"expected a list of {length} numbers, got {value!r}")
        return tuple(self.number(v, (*path, k)) for k, v in enumerate(value))

    def mapping(self, value: Any, path: tuple[Any, ...], allowed: set[str]) -> dict[str, Any]:
        if not isinstance(value, dict):
            raise self.fail(path, f"expected a mapping, got {value!r}")
        for key in value:
            if key not in allowed:
                raise self.fail((*path, key), f"unknown key; {known_keys(str(key), allowed)}")
        return value


@dataclasses.dataclass(frozen=True)
class Document:
    """A parsed YAML document and the reader that checks its values."""

    data: Any
    reader: DocumentReader


def read_text(path: Path, error: type[ValueError]) -> str:
    """The text of a user's file; `error` naming it and why if it cannot be read."""
    try:
        return path.read_text()
    except OSError as problem:
        raise error(f"{path}: cannot read: {problem.strerror}") from None


def read_document(text: str, source: str, error: type[ValueError]) -> Document:
    """The YAML document of `text` (from `source`, for the messages); `error` if it is not YAML."""
    try:
        node = yaml.compose(text, Loader=yaml.SafeLoader)
        data = yaml.safe_load(text)
    except yaml.YAMLError as problem:
        mark = getattr(problem, "problem_mark", None)
        line = f", line {mark.line + 1}" if mark is not None else ""
        raise error(f"{source}{line}: not valid YAML: {getattr(problem, 'problem', problem)}") from None
    return Document(data, DocumentReader(source, Lines(node), error))
