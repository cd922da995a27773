"""Progress bars for long sweeps: shown on a terminal, switched off with ``progress=False``."""

from __future__ import annotations

from collections.abc import Iterable
from typing import TypeVar

from tqdm.auto import tqdm

T = TypeVar("T")

__all__ = ["progress_bar", "progress_counter", "progress_lines"]


def progress_bar(
    items: Iterable[T], desc: str, enabled: bool = True, total: int | None = None
) -> Iterable[T]:
    """Wrap `items` in a tqdm bar; with ``enabled`` it still hides itself when stderr is no terminal."""
    return tqdm(items, desc=desc, total=total, disable=None if enabled else True, leave=False)


def progress_counter(desc: str, total: int | None, enabled: bool = True) -> tqdm:
    """A tqdm counter to ``update(n)`` by hand (a context manager); hidden like `progress_bar`."""
    return tqdm(desc=desc, total=total, disable=None if enabled else True, leave=False)


def progress_lines(
    items: Iterable[T], desc: str, enabled: bool = True, total: int | None = None
) -> Iterable[T]:
    """`items`, with one line on stderr as each arrives (``desc: item done (i/total)``) where a bar would
    not show, stderr being no terminal: a log of long steps that each take a while."""
    import sys

    quiet = not enabled or sys.stderr.isatty()
    for i, item in enumerate(items, 1):
        if not quiet:
            print(
                f"{desc}: {item} done ({i}/{total if total is not None else '?'})",
                file=sys.stderr,
                flush=True,
            )
        yield item
