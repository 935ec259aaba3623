"""The ``granflow`` logger and progress reports.

Messages go through Python :mod:`logging` under the ``granflow`` logger (module loggers such as
``granflow.assembly`` are its children). The command line sets its level: ``-v`` shows DEBUG,
the default INFO (progress and what a command is doing), ``-q`` only warnings and errors.

A :class:`Progress` is a tqdm bar with an ETA when stderr is a terminal, and otherwise (a log
file, a batch job, a pipe) plain INFO lines every 10 % or every 30 s, so that a log holds
readable lines instead of a bar redrawn with carriage returns.
"""
from __future__ import annotations

import logging
import sys
import time
from collections.abc import Callable

LOGGER = logging.getLogger("granflow")

#: plain progress lines: one each time another this fraction of the work is done ...
LINE_FRACTION = 0.1
#: ... or when this many seconds passed since the last line
LINE_SECONDS = 30.0


class _StderrHandler(logging.StreamHandler):
    """Writes to whatever ``sys.stderr`` is at the time of each record (tests swap it)."""

    def __init__(self) -> None:
        super().__init__(sys.stderr)

    def emit(self, record: logging.LogRecord) -> None:
        if self.stream is not sys.stderr:
            # the stream swapped out may be closed already (setStream would flush it)
            self.stream = sys.stderr
        super().emit(record)


def configure_logging(verbosity: int = 0) -> None:
    """Send the ``granflow`` logger's messages to stderr as ``granflow: message`` lines.

    Parameters
    ----------
    verbosity : int
        > 0: DEBUG (with the module name), 0: INFO, < 0: WARNING. Calling again replaces the
        handler installed before.
    """
    level = logging.DEBUG if verbosity > 0 else (logging.INFO if verbosity == 0 else logging.WARNING)
    for h in list(LOGGER.handlers):
        if isinstance(h, _StderrHandler):
            LOGGER.removeHandler(h)
    handler = _StderrHandler()
    fmt = "granflow: %(name)s: %(message)s" if verbosity > 0 else "granflow: %(message)s"
    handler.setFormatter(logging.Formatter(fmt))
    LOGGER.addHandler(handler)
    LOGGER.setLevel(level)
    LOGGER.propagate = False


def progress_wanted(logger: logging.Logger = LOGGER) -> bool:
    """True unless ``logger`` or one of its parents below the root was set above INFO (as
    ``granflow -q`` sets the ``granflow`` logger); a library use that configured no logging
    gets progress.
    """
    lg: logging.Logger | None = logger
    while lg is not None and lg.parent is not None:
        if lg.level != logging.NOTSET:
            return lg.level <= logging.INFO
        lg = lg.parent
    return True


def format_seconds(s: float) -> str:
    """A duration for a progress line: ``42 s``, ``12 min``, ``3.5 h``."""
    if not s == s or s == float("inf"):
        return "?"
    if s < 120:
        return f"{s:.0f} s"
    if s < 7200:
        return f"{s / 60:.0f} min"
    return f"{s / 3600:.1f} h"


class Progress:
    """Progress of a piece of work measured as a fraction done.

    Parameters
    ----------
    desc : str
        What is being done (the bar's label, the start of each plain line).
    enabled : bool
        False: report nothing. Also off when ``logger`` is set above INFO
        (:func:`progress_wanted`).
    tty : bool, optional
        Draw a bar (True) or write plain lines (False); default: whether stderr is a terminal.
    logger : logging.Logger, optional
        Where plain lines go (at INFO); default the ``granflow`` logger.
    clock : callable, optional
        Seconds since an arbitrary origin (default :func:`time.monotonic`; tests pass a fake).

    Notes
    -----
    The ETA is the elapsed time scaled by the fraction still to do, (1 - f)/f.
    """

    def __init__(self, desc: str, enabled: bool = True, tty: bool | None = None,
                 logger: logging.Logger | None = None,
                 clock: Callable[[], float] = time.monotonic) -> None:
        self.desc = desc
        self.log = logger or LOGGER
        self.enabled = enabled and progress_wanted(self.log)
        self.tty = sys.stderr.isatty() if tty is None else tty
        self.clock = clock
        self.t0 = clock()
        self._last_line = self.t0
        self._last_fraction = 0.0
        self._bar = None
        self._closed = False
        if self.enabled and self.tty:
            from tqdm.auto import tqdm

            self._bar = tqdm(total=1.0, desc=desc, file=sys.stderr,
                             bar_format="{desc} {percentage:3.0f}%|{bar}| {postfix}")

    def eta(self, fraction: float) -> float:
        """Seconds still to go if the rest goes as fast as the part done so far."""
        if fraction <= 0:
            return float("inf")
        return (self.clock() - self.t0) * (1.0 - fraction) / fraction

    def update(self, fraction: float, text: str = "") -> None:
        """Report that ``fraction`` (0–1) of the work is done; ``text`` says where it stands."""
        if not self.enabled or self._closed:
            return
        fraction = min(max(float(fraction), 0.0), 1.0)
        eta = format_seconds(self.eta(fraction))
        if self._bar is not None:
            self._bar.n = fraction
            self._bar.set_postfix_str(f"{text}, ETA {eta}" if text else f"ETA {eta}",
                                      refresh=False)
            self._bar.refresh()
            return
        now = self.clock()
        if (fraction - self._last_fraction >= LINE_FRACTION - 1e-12
                or now - self._last_line >= LINE_SECONDS):
            self._line(fraction, text, f"ETA {eta}")
            self._last_line = now
            self._last_fraction = fraction

    def _line(self, fraction: float, text: str, tail: str) -> None:
        parts = [f"{self.desc}: {100 * fraction:.0f} %"] + ([text] if text else []) + [tail]
        self.log.info(", ".join(parts))

    def close(self, text: str = "", status: str = "done") -> None:
        """End the report: the bar is closed; a plain report ends with a line saying ``status``
        ("done", "stopped", ...), ``text`` and the total time.
        """
        if self._closed:
            return
        self._closed = True
        if self._bar is not None:
            self._bar.close()
        elif self.enabled:
            self.log.info(", ".join([f"{self.desc}: {status}"] + ([text] if text else [])
                                    + [f"in {format_seconds(self.clock() - self.t0)}"]))
