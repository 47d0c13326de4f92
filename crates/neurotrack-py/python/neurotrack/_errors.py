"""The exceptions of neurotrack (raised by the native module with their fields)."""

from __future__ import annotations

from typing import Any, Dict, Optional


class NeurotrackError(Exception):
    """Base class of every neurotrack exception."""


class ConfigError(NeurotrackError, ValueError):
    """A configuration breaks a rule (the CLI's exit code 2).

    ``field`` is the dotted path of the offending field (e.g. ``disturbance.d1``) and ``rule``
    the rule that is broken, in words; ``str(e)`` is the message the CLI prints after ``error:``.
    """

    def __init__(self, message: str, field: Optional[str], rule: str) -> None:
        super().__init__(message)
        self.field = field
        self.rule = rule


class ParseError(ConfigError):
    """A scenario or sweep could not be parsed (unknown key, wrong type; exit code 2).

    ``what`` names the source (file name, preset, ``scenario``); ``field`` is None and ``rule`` is
    the parser's message, which names the key.
    """

    def __init__(self, message: str, what: str, parser_message: str) -> None:
        super().__init__(message, None, parser_message)
        self.what = what


class OutputError(NeurotrackError, OSError):
    """A file or folder could not be read or written (exit code 1); ``path`` names it. An
    ``OSError``, so that ``except OSError`` catches it as it catches Python's own I/O errors."""

    def __init__(self, message: str, path: str, reason: str) -> None:
        super().__init__(message)
        self.path = path
        self.reason = reason


class DesignInfeasible(NeurotrackError):
    """An LMI design is infeasible or failed (exit code 3).

    ``design`` is the design report (the dict ``neurotrack design --json`` prints) when there is
    one.
    """

    def __init__(self, message: str, design: Optional[Dict[str, Any]] = None) -> None:
        super().__init__(message)
        self.design = design


class RunStopped(NeurotrackError):
    """A run stopped before its horizon (status ``barrier_violated`` or ``diverged``).

    Raised only by :meth:`RunResult.raise_for_status`; ``result`` is the run.
    """

    def __init__(self, message: str, result: object) -> None:
        super().__init__(message)
        self.result = result
        self.status = getattr(result, "status", None)


class LoopError(NeurotrackError):
    """A :class:`ControlLoop` refused an update; its state is unchanged.

    ``kind`` is one of ``non_monotonic``, ``step_too_large``, ``non_finite``, ``controller``,
    ``diverged`` (the variants of the Rust ``LoopError``); ``t`` is the time given.
    """

    def __init__(self, message: str, kind: str, t: Optional[float]) -> None:
        super().__init__(message)
        self.kind = kind
        self.t = t


class NeurotrackWarning(UserWarning):
    """A configuration warning (the ``warnings`` of metrics.json and of a :class:`ControlLoop`):
    the run goes ahead, but something in the scenario deserves a look. Raised through
    :func:`warnings.warn`, so the usual filters apply (``warnings.simplefilter("error",
    neurotrack.NeurotrackWarning)`` makes them errors)."""
