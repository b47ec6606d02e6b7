"""What every command shares at run time: exit codes, the -q/--debug state, the error boundary.

Exit codes (the same for every command):

* 0: success (validate: no errors);
* 1: the command ran and found errors (validate: errors, or warnings with --strict);
* 2: unreadable input or a usage error (missing file, malformed XML, bad option);
* 3: an internal error, a bug in osmag-wifi (rerun with --debug for a traceback);
* 130: interrupted (Ctrl-C, SIGINT); 143: terminated (SIGTERM). Either way the
  output being written is not, and its temporary file is removed.
* 141: the reader of standard output went away (``| head``), with no message, as
  a command stopped by SIGPIPE exits in the shell (128 + 13).

A full disk is the environment, not a bug: exit 2 with one line.

Commands import this module, never :mod:`osmag_wifi_spec.tools.main`, which imports them.
"""

from __future__ import annotations

import contextlib
import errno
import functools
import os
import signal
import sys
import traceback
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from types import FrameType
from typing import Any, TypeVar

import typer

from osmag_wifi_spec.errors import NoFixError, OsmAgError, SurveyOutsideError, clip

EXIT_OK, EXIT_FINDINGS, EXIT_INPUT, EXIT_INTERNAL = 0, 1, 2, 3
#: 128 + the signal's number, as a shell reports a process the signal ended.
EXIT_INTERRUPTED, EXIT_TERMINATED = 128 + signal.SIGINT, 128 + signal.SIGTERM
EXIT_BROKEN_PIPE = 128 + signal.SIGPIPE
_NO_SPACE = (errno.ENOSPC, errno.EDQUOT)


@dataclass
class RunState:
    """The global options of one ``osmag-tool`` run, set by the app's callback."""

    debug: bool = False
    quiet: bool = False


#: The options of the current run; :func:`reset` puts them back (tests call it).
state = RunState()


def configure(*, debug: bool, quiet: bool) -> None:
    """Record the global options (the app's callback calls this before the command runs)."""
    state.debug = debug
    state.quiet = quiet


def reset() -> None:
    """Back to the defaults, as before any run."""
    configure(debug=False, quiet=False)


def is_quiet() -> bool:
    """Whether -q was given (commands then skip progress bars)."""
    return state.quiet


F = TypeVar("F", bound=Callable[..., Any])


class Terminated(BaseException):
    """SIGTERM, raised where the command is, as Python raises KeyboardInterrupt for SIGINT.

    A BaseException, so that no ``except Exception`` stops it, while every
    ``finally`` on the way (the removal of a temporary file) runs.
    """


def _raise_terminated(signum: int, frame: FrameType | None) -> None:
    raise Terminated


@contextlib.contextmanager
def _sigterm_raises() -> Iterator[None]:
    """While a command runs, SIGTERM unwinds it instead of ending the process on the spot."""
    try:
        previous = signal.signal(signal.SIGTERM, _raise_terminated)
    except ValueError:  # not the main thread (an embedding program's worker): leave its signals alone
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, signal.SIG_DFL if previous is None else previous)


#: Exit code of each kind of expected error: the first class of an error's MRO listed here wins.
EXIT_CODES: dict[type[OsmAgError], int] = {
    NoFixError: EXIT_FINDINGS,  # localize-scan ran and found no position
    SurveyOutsideError: EXIT_FINDINGS,  # import-fingerprints joined the survey, and it lies off the map
    OsmAgError: EXIT_INPUT,
}

#: The flag that sets each library argument an error's ``param`` names (where its hint says ``{flag}``).
FLAGS: dict[str, str] = {
    "overwrite": "--overwrite",
    "strict": "--strict",
    "level": "--level N",
    "max_speed": "--max-speed",
    "window_s": "--window",
    "radius_m": "--radius",
    "format": "--scan-format",  # read_scans(format=)
    "scan_time_ns": "--scan-time SECONDS",
    "folds": "--cv",
    "k": "--k",
    "allow_outside": "--allow-outside",
}


def exit_code_of(exc: OsmAgError) -> int:
    """The documented exit code of an expected error (:data:`EXIT_CODES`)."""
    return next(EXIT_CODES[c] for c in type(exc).__mro__ if c in EXIT_CODES)  # OsmAgError is listed


def flag_of(param: str) -> str:
    """The flag that sets the library argument ``param``: ``max_speed`` is ``--max-speed``."""
    return FLAGS.get(param, "--" + param.replace("_", "-"))


def error_boundary(func: F) -> F:
    """Turn expected errors into one ``Error:`` line and an exit code, never a traceback."""

    @functools.wraps(func)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            with _sigterm_raises():
                try:
                    return func(*args, **kwargs)
                finally:
                    sys.stdout.flush()  # a full disk or a closed pipe shows here, inside the boundary
        except (typer.Exit, typer.Abort, typer.TyperException):
            raise  # exits and usage errors (exit 2) are Typer's to render
        except OsmAgError as exc:
            if state.debug:
                traceback.print_exc()  # and still the documented exit code
            fail(exc.render(flag_of), exit_code_of(exc))
        except KeyboardInterrupt:
            fail("interrupted", EXIT_INTERRUPTED)
        except Terminated:
            fail("terminated", EXIT_TERMINATED)
        except BrokenPipeError:
            # The reader went away (``| head``): stop quietly, as Unix tools do.
            _drop_stdout()
            raise typer.Exit(EXIT_BROKEN_PIPE) from None
        except OSError as exc:
            if exc.errno not in _NO_SPACE:
                _internal(exc)
            if exc.filename is None:  # a write to a file descriptor: the files we write name themselves
                _drop_stdout()
            fail(f"no space left writing {exc.filename or 'standard output'} ({exc.strerror}; free some space "
                 "or write elsewhere)", EXIT_INPUT)
        except Exception as exc:
            _internal(exc)

    return wrapper  # type: ignore[return-value]


def _internal(exc: Exception) -> None:
    if state.debug:
        raise exc
    fail(
        f"internal error: {type(exc).__name__}: {clip(str(exc), 300)} "
        "(a bug in osmag-wifi; rerun with --debug and report the traceback)",
        EXIT_INTERNAL,
    )


def _drop_stdout() -> None:
    """Point standard output at /dev/null, so that Python's flush at exit cannot fail again."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):  # no file descriptor (a test's captured output): nothing to flush at exit
        pass


def fail(message: str, code: int = EXIT_INPUT) -> None:
    """Print ``Error: message`` to stderr and exit with ``code``."""
    typer.echo(f"Error: {message}", err=True)
    raise typer.Exit(code)
