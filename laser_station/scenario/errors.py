"""The scenario's refusals: :class:`ScenarioError` and the helpers that keep an error one line.

Every command prints its failure as :func:`error_line`; a value quoted in a message is cut by
:func:`short_repr` (a repr) or :func:`cut_text` (a name, a path, a message).
"""

from __future__ import annotations

from typing import Any


class ScenarioError(ValueError):
    """A scenario key is unknown, of the wrong type or out of range (message: one line)."""


def short_repr(value: Any, limit: int = 60) -> str:
    """``repr(value)``, cut to ``limit`` characters (a value quoted in an error line)."""
    text = repr(value)
    return text if len(text) <= limit else text[:limit] + "..."


#: An error is one line of at most this many characters (a value in it is cut).
ERROR_LINE_CHARS = 300


def error_line(message) -> str:
    """``laser-station: error: MESSAGE`` as one line of at most :data:`ERROR_LINE_CHARS`
    (what every command prints on stderr when it fails)."""
    prefix = "laser-station: error: "
    return prefix + cut_text(message, ERROR_LINE_CHARS - len(prefix) - 3)


def cut_text(text, limit: int = 120) -> str:
    """A name, a path or a message on one line, cut to ``limit`` characters: the one helper
    that keeps every error line short (the scenario's, a bag's, a study's)."""
    text = " ".join(str(text).split())
    return text if len(text) <= limit else text[:limit] + "..."
