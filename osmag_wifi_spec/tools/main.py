"""Entry point of ``osmag-tool`` and its single error boundary.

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
"""

from __future__ import annotations

import contextlib
import errno
import functools
import logging
import os
import signal
import sys
import traceback
from collections.abc import Callable, Iterator
from types import FrameType
from typing import Annotated, Any, TypeVar

import typer

from osmag_wifi_spec import __version__
from osmag_wifi_spec.errors import NoFixError, OsmAgError, clip

EXIT_OK, EXIT_FINDINGS, EXIT_INPUT, EXIT_INTERNAL = 0, 1, 2, 3
#: 128 + the signal's number, as a shell reports a process the signal ended.
EXIT_INTERRUPTED, EXIT_TERMINATED = 128 + signal.SIGINT, 128 + signal.SIGTERM
EXIT_BROKEN_PIPE = 128 + signal.SIGPIPE
_NO_SPACE = (errno.ENOSPC, errno.EDQUOT)

app = typer.Typer(
    name="osmag-tool",
    help=(
        "Validate osmAG indoor maps against the WiFi tag specification, and localize "
        "access points and robots from WiFi scans.\n\n"
        "Exit codes: 0 success; 1 errors found; 2 unreadable input or usage error; "
        "3 internal error (rerun with --debug); 130 interrupted (Ctrl-C); 143 terminated (SIGTERM)."
    ),
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    add_completion=False,
    context_settings={"help_option_names": ["-h", "--help"]},
)

_state = {"debug": False}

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
            if _state["debug"]:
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
    if _state["debug"]:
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


def _version(value: bool) -> None:
    if value:
        from osmag_wifi_spec.spec.keys import spec_version

        typer.echo(f"osmag-tool {__version__} (WiFi tag specification {spec_version()})")
        raise typer.Exit()


@app.callback()
def main(
    debug: Annotated[bool, typer.Option("--debug", help="Show tracebacks instead of one-line errors.")] = False,
    verbose: Annotated[int, typer.Option("--verbose", "-v", count=True, help="More log output (repeatable).")] = 0,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="Only errors on stderr.")] = False,
    version: Annotated[
        bool, typer.Option("--version", callback=_version, is_eager=True, help="Show the version and exit.")
    ] = False,
) -> None:
    """Validate and localize with osmAG WiFi maps."""
    _state["debug"] = debug
    level = logging.ERROR if quiet else logging.WARNING - 10 * min(verbose, 2)
    logging.basicConfig(stream=sys.stderr, level=level, format="%(levelname)s: %(message)s", force=True)
    _state["quiet"] = quiet


def is_quiet() -> bool:
    """Whether -q was given (commands then skip progress bars)."""
    return bool(_state.get("quiet"))


def _register() -> None:
    from osmag_wifi_spec.tools import (
        calibrate,
        compact,
        evaluate,
        fit_model,
        import_fingerprints,
        info,
        josm,
        localize_aps,
        localize_scan,
        normalize,
        plot,
        simulate,
        spec,
        validate,
    )

    app.command(name="validate")(error_boundary(validate.validate))
    app.command(name="localize-scan")(error_boundary(localize_scan.localize_scan))
    app.command(name="evaluate")(error_boundary(evaluate.evaluate))
    app.command(name="simulate")(error_boundary(simulate.simulate))
    app.command(name="fit-model")(error_boundary(fit_model.fit_model))
    app.command(name="localize-aps")(error_boundary(localize_aps.localize_aps))
    app.command(name="calibrate")(error_boundary(calibrate.calibrate))
    app.command(name="import-fingerprints")(error_boundary(import_fingerprints.import_fingerprints))
    app.command(name="compact")(error_boundary(compact.compact))
    app.command(name="info")(error_boundary(info.info))
    app.command(name="spec")(error_boundary(spec.spec))
    app.command(name="plot")(error_boundary(plot.plot))
    app.add_typer(josm.app, name="josm")
    app.command(name="normalize")(error_boundary(normalize.normalize))


_register()
