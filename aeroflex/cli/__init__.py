"""The ``aeroflex`` command line: thin subcommands over the Python API.

The contract others script against (README, "Command line"): valid input exits 0; bad input prints
one line on stderr naming the option or parameter, its value and what is allowed, and exits 2 with
no traceback; every ``--json`` is strict JSON (``null`` for infinite or undefined numbers); every
output file is checked before the work starts and written only when the command succeeds, so a
failed run leaves existing files as they were. Heavy modules (numpy's linear algebra, python-control,
matplotlib) are imported only after the environment has been checked.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import os
import re
import signal
import sys
import threading
from collections.abc import Iterator, Sequence

import numpy as np

from .. import __version__
from ..core.errors import ParameterError, one_line
from ..core.io import COMMITTED
from . import (
    cache,
    certify,
    design,
    envelope,
    explore,
    flutter,
    gust,
    locus,
    margins,
    nastran,
    report,
    reversal,
    robust,
    spectrum,
)
from .options import CLIError, OneLineParser
from .report import STUDY_NAMES

__all__ = ["main", "CLIError", "OneLineParser", "build_parser", "STUDY_NAMES"]

COMMANDS = (
    spectrum,
    locus,
    flutter,
    envelope,
    reversal,
    margins,
    certify,
    gust,
    design,
    robust,
    nastran,
    report,
    explore,
    cache,
)
"""The subcommand modules, in the order of ``aeroflex --help``."""

DRAWING_COMMANDS = ("explore",)
"""Subcommands that open a window and so need the matplotlib backend the environment names; the
others draw, if at all, into files with the Agg backend."""


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``aeroflex`` command."""
    parser = OneLineParser(
        prog="aeroflex", description="Control engineering of a flexible wing with a tip store."
    )
    parser.add_argument("--version", action="version", version=f"aeroflex {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=OneLineParser)
    for command in COMMANDS:
        command.add_parser(sub)
    return parser


def _check_backend(command: str) -> None:
    """A bad ``MPLBACKEND`` is one line for the commands that open windows; the others draw into
    files with Agg and ignore it."""
    backend = os.environ.get("MPLBACKEND")
    if not backend:
        return
    try:
        importlib.import_module("matplotlib")
    except ValueError:
        for name in [m for m in sys.modules if m == "matplotlib" or m.startswith("matplotlib.")]:
            del sys.modules[name]
        if command in DRAWING_COMMANDS:
            raise CLIError(
                f"MPLBACKEND = {backend!r}: not a matplotlib backend; unset it or name one"
            ) from None
        os.environ["MPLBACKEND"] = "Agg"
    if command not in DRAWING_COMMANDS:
        import matplotlib

        matplotlib.use("Agg")


class _Terminated(KeyboardInterrupt):
    """SIGTERM, raised where the program is, so that staged outputs are discarded as on Ctrl-C."""


def _terminate(signum, frame) -> None:
    raise _Terminated


@contextlib.contextmanager
def _sigterm_discards() -> Iterator[None]:
    """While the command runs (in the main thread), SIGTERM unwinds it like Ctrl-C."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGTERM, _terminate)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def _parse(parser: argparse.ArgumentParser, argv: Sequence[str] | None) -> argparse.Namespace:
    """The arguments; an unknown one is named by the subcommand's parser (``aeroflex gust: error: ...``)."""
    args, extra = parser.parse_known_args(argv)
    if extra:
        args.parser.error(f"unrecognized arguments: {' '.join(extra)}")
    return args


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status (2 for bad input)."""
    try:
        args = _parse(build_parser(), argv)
    except SystemExit as exc:  # argparse has printed its one-line error, or --help / --version
        return int(exc.code or 0)
    except KeyboardInterrupt:
        print("aeroflex: interrupted; no output file was changed", file=sys.stderr)
        return 130
    COMMITTED.clear()
    try:
        with _sigterm_discards():
            _check_backend(args.command)
            args.run(args)
            sys.stdout.flush()
    except ParameterError as exc:
        return _fail(args.command, _as_option(str(exc), args))
    except (ArithmeticError, np.linalg.LinAlgError) as exc:
        what = f"the parameter set is numerically degenerate here ({type(exc).__name__}: {one_line(exc)})"
        return _fail(args.command, what)
    except MemoryError:
        return _fail(
            args.command,
            "this run needs more memory than the machine has; use a lower order or a smaller grid",
        )
    except RecursionError:
        return _fail(args.command, "the input is nested too deeply to read")
    except BrokenPipeError:  # output piped into a reader that stopped early (e.g. head)
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1
    except _Terminated:
        _fail(args.command, f"terminated; {_written()}")
        return 143
    except KeyboardInterrupt:
        _fail(args.command, f"interrupted; {_written()}")
        return 130
    except OSError as exc:  # the output device: a full disk, a closed stream
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return _fail(args.command, f"cannot write the output ({exc.strerror or one_line(exc)})")
    return 0


def _written() -> str:
    """What an interrupted command says of its outputs: none changed, or those already in place."""
    if not COMMITTED:
        return "no output file was changed"
    return f"its output files were already written ({', '.join(COMMITTED)})"


def _as_option(message: str, args: argparse.Namespace) -> str:
    """A library message names the keywords the command line spells as options by their options
    (``samples = 10: …`` becomes ``--samples = 10: …``)."""
    options = set(vars(args)) - {"command", "run", "parser"}

    def option(match: re.Match) -> str:
        name = match.group(1)
        return f"--{name.replace('_', '-')} = " if name in options else match.group(0)

    return re.sub(r"(?<![\w.\-])([A-Za-z_]\w*) = ", option, message)


def _fail(command: str, message: str) -> int:
    """Print one error line on stderr (if stderr can take it); status 2."""
    with contextlib.suppress(OSError):
        print(f"aeroflex {command}: error: {message}", file=sys.stderr)
    return 2
