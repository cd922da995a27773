"""Progress bars for long sweeps: shown on a terminal, switched off with ``progress=False``."""

from __future__ import annotations

from collections.abc import Iterable
from typing import TypeVar

from tqdm.auto import tqdm

T = TypeVar("T")

__all__ = ["progress_bar", "progress_counter"]


def progress_bar(
    items: Iterable[T], desc: str, enabled: bool = True, total: int | None = None
) -> Iterable[T]:
    """Wrap `items` in a tqdm bar; with ``enabled`` it still hides itself when stderr is no terminal."""
    return tqdm(items, desc=desc, total=total, disable=None if enabled else True, leave=False)


def progress_counter(desc: str, total: int | None, enabled: bool = True) -> tqdm:
    """A tqdm counter to ``update(n)`` by hand (a context manager); hidden like `progress_bar`."""
    return tqdm(desc=desc, total=total, disable=None if enabled else True, leave=False)
