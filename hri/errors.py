"""User-facing errors.

Everything a user can get wrong (a scene id, an option, a scenario key, a file)
raises an :class:`HRIError` subclass whose message says what was wrong, where,
and what is expected. The CLI prints the message without a traceback and exits
with :attr:`HRIError.exit_code`.
"""

from __future__ import annotations

import logging

__all__ = [
    "HRIError",
    "OptionError",
    "PluginLoadError",
    "ScenarioError",
    "Terminated",
    "UnknownPluginError",
    "interrupt_status",
    "warn_once",
]


class HRIError(Exception):
    """Base class of errors caused by user input."""

    exit_code = 2


class UnknownPluginError(HRIError, KeyError):
    """A scene, tutor or learner id that no registry entry provides."""

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0])


class OptionError(HRIError, ValueError):
    """A scene, tutor or learner option that does not exist or has a wrong value."""


class PluginLoadError(HRIError, ImportError):
    """A plugin that cannot be imported or does not follow its protocol."""


class ScenarioError(HRIError, ValueError):
    """A scenario or study file that cannot be read or validated."""


class Terminated(KeyboardInterrupt):
    """Raised by the CLI's SIGTERM handler: unwinds like Ctrl-C (pools shut down, locks
    released, finished results kept); the exit status is ``128 + signum``."""

    #: the last signal a Terminated was raised for (a library such as Ray may turn the
    #: exception into a plain KeyboardInterrupt on its way up)
    last_signum: int | None = None

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum = signum
        Terminated.last_signum = signum


def interrupt_status(exc: BaseException) -> int:
    """The exit status for an interrupt: 128 + the signal (SIGTERM 143, else SIGINT 130)."""
    signum = getattr(exc, "signum", None) or Terminated.last_signum or 2
    return 128 + signum


#: the warnings given so far in this process, as (logger, message)
_warned: set[tuple[str, str]] = set()


def warn_once(logger: str, message: str) -> None:
    """Log ``message`` as a warning of ``logger``, once per process: a study validates its
    scenario and builds a session for every run, and would repeat it for every seed."""
    if (logger, message) not in _warned:
        _warned.add((logger, message))
        logging.getLogger(logger).warning(message)
