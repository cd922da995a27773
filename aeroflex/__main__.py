"""The command line's entry: ``aeroflex`` (the console script) and ``python -m aeroflex``.

Loading the command line takes a few tenths of a second (numpy and the subcommands); a Ctrl-C in that
time ends it in one line with exit status 130, as one later does, instead of a traceback.
"""

import os
import signal
import sys


def _interrupted_while_loading(signum, frame) -> None:
    os.write(2, b"aeroflex: interrupted while starting; no output file was changed\n")
    os._exit(130)


def run() -> int:
    """Load the command line with Ctrl-C handled, then run it; returns the exit status."""
    previous = signal.signal(signal.SIGINT, _interrupted_while_loading)
    from .cli import main

    signal.signal(signal.SIGINT, previous)
    return main()


if __name__ == "__main__":
    sys.exit(run())
