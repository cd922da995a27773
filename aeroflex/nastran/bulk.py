"""NASTRAN bulk data as cards: the deck's lines, its INCLUDE files and its three field formats
(docs/nastran.md, "Reading a deck").

A deck is executive control up to ``CEND``, case control up to ``BEGIN BULK`` and bulk data up to
``ENDDATA``; a file without ``BEGIN BULK`` (an INCLUDE file) is bulk data throughout. Each bulk-data
card is read in whichever of the three formats it is written:

- small field: ten fields of 8 columns, the first the card's name, the tenth a continuation marker;
- large field: a name ending in ``*``, then four fields of 16 columns on each line, continued by lines
  starting with ``*``;
- free field: fields separated by commas (a name ending in ``*`` takes four fields a line).

A line whose first field is blank or starts with ``+`` or ``*`` continues the card before it. ``$``
starts a comment. The fields are kept as text (a blank field as None) and converted where a card is
interpreted (`Card.integer`, `Card.real`, `Card.word`), so that every error names the card, its id, the
field, the file and the line.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

from ..core.errors import ParameterError

__all__ = [
    "Card",
    "Deck",
    "read_deck",
    "nastran_real",
    "FORTRAN_REAL",
    "fortran_float",
    "MAX_INCLUDE_DEPTH",
    "MAX_DECK_LINES",
]

MAX_INCLUDE_DEPTH = 16
"""Most INCLUDE files nested in one another (a deck that includes itself is refused by name)."""

MAX_DECK_LINES = 5_000_000
"""Most lines of a deck with its INCLUDE files."""

FIELDS_PER_LINE = 8
"""Data fields of a small-field or free-field line (fields 2 to 9)."""


@dataclass(frozen=True)
class Card:
    """One bulk-data card.

    Attributes
    ----------
    name : str
        Its name, upper case, without the large-field ``*`` (``GRID``).
    fields : tuple of str or None
        Its data fields across its continuations, without the name and the continuation markers:
        ``fields[0]`` is field 2 of its first line, ``fields[8]`` field 2 of its first continuation.
        A blank field is None.
    source : str
        The file it was read from.
    line : int
        Its first line there (1-based).
    """

    name: str
    fields: tuple[str | None, ...]
    source: str
    line: int

    def __len__(self) -> int:
        return len(self.fields)

    def where(self, index: int | None = None) -> str:
        """``CAERO1 1001 (wing.bdf line 40)``, with ``field 4`` (its position on its line) for `index`."""
        ident = self.fields[0] if self.fields and self.fields[0] is not None else ""
        place = f"{Path(self.source).name} line {self.line}"
        if index is None:
            return f"{self.name} {ident} ({place})".replace("  ", " ")
        row, column = divmod(index, FIELDS_PER_LINE)
        on = f" of continuation {row}" if row else ""
        return f"{self.name} {ident} field {column + 2}{on} ({place})".replace("  ", " ")

    def _raw(self, index: int) -> str | None:
        return self.fields[index] if index < len(self.fields) else None

    def integer(self, index: int, default: int | None = None) -> int:
        """Data field `index` as an integer; `default` where it is blank (None: it must be given)."""
        text = self._raw(index)
        if text is None:
            return self._default(index, default, "an integer")
        if not re.fullmatch(r"[+-]?\d+", text):
            raise ParameterError(f"{self.where(index)} = {text!r}: must be an integer")
        return int(text)

    def real(self, index: int, default: float | None = None) -> float:
        """Data field `index` as a real number (NASTRAN's forms: ``1.5-3``, ``1.D+4``, ``.5``, ``7.``; an
        integer is taken as its value); `default` where it is blank (None: it must be given)."""
        text = self._raw(index)
        if text is None:
            return self._default(index, default, "a real number")
        value = nastran_real(text)
        if value is None:
            raise ParameterError(f"{self.where(index)} = {text!r}: must be a real number")
        if not math.isfinite(value):
            raise ParameterError(f"{self.where(index)} = {text!r}: must be a finite real number")
        return value

    def word(self, index: int, default: str | None = None) -> str:
        """Data field `index` as text, upper case; `default` where it is blank (None: it must be given)."""
        text = self._raw(index)
        if text is None:
            return self._default(index, default, "given")
        return text.upper()

    def listed(self, start: int, known) -> list[int]:
        """The ids in the fields from `start` on: each given one, or for ``ID1 THRU ID2`` those of
        `known` (the ids the deck has) from ID1 to ID2."""
        items = [self.fields[i] for i in range(start, len(self.fields)) if self.given(i)]
        if len(items) == 3 and items[1].upper() == "THRU":
            lo, hi = self.integer(start), self.integer(start + 2)
            return [int(i) for i in known if lo <= i <= hi]
        return [self.integer(i) for i in range(start, len(self.fields)) if self.given(i)]

    def given(self, index: int) -> bool:
        """Whether data field `index` is not blank."""
        return self._raw(index) is not None

    def _default(self, index: int, default, what: str):
        if default is None:
            raise ParameterError(f"{self.where(index)} is blank: must be {what}")
        return default


FORTRAN_REAL = r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[EeDd][+-]?\d+)?"
"""A real number as Fortran writes it in NASTRAN's output files (an E or D exponent): a regular expression."""


def fortran_float(text: str) -> float:
    """The value of a `FORTRAN_REAL` (``1.5D-03`` as ``1.5E-03``)."""
    return float(text.replace("D", "E").replace("d", "e"))


_REAL = re.compile(r"([+-]?(?:\d+\.?\d*|\.\d+))(?:[EeDd]?([+-]\d+)|[EeDd](\d+))?")


def nastran_real(text: str) -> float | None:
    """A real number in any of NASTRAN's forms (``1.5``, ``1.5E-3``, ``1.5-3``, ``1.5D-3``, ``.5``,
    ``7.``, ``7``), or None if `text` is not one."""
    match = _REAL.fullmatch(text.strip())
    if match is None:
        return None
    mantissa, signed, unsigned = match.groups()
    exponent = signed or unsigned
    return float(f"{mantissa}e{int(exponent)}") if exponent else float(mantissa)  # inf past the range


@dataclass(frozen=True)
class Deck:
    """A NASTRAN input file read whole.

    Attributes
    ----------
    cards : tuple of Card
        The bulk data, in the order read (INCLUDE files in place).
    executive, case_control : tuple of str
        The lines before ``CEND`` and between it and ``BEGIN BULK`` (comments removed).
    files : tuple of str
        The files read: the deck, then its INCLUDE files.
    """

    cards: tuple[Card, ...]
    executive: tuple[str, ...]
    case_control: tuple[str, ...]
    files: tuple[str, ...]

    def named(self, *names: str) -> list[Card]:
        """The cards of these names, in deck order."""
        wanted = {n.upper() for n in names}
        return [c for c in self.cards if c.name in wanted]

    def by_id(self, name: str) -> dict[int, Card]:
        """The cards of `name` by their id (field 2); an id given twice is one line naming both cards."""
        out: dict[int, Card] = {}
        for card in self.named(name):
            ident = card.integer(0)
            if ident in out:
                raise ParameterError(
                    f"{card.where(0)}: {name} {ident} is defined twice (also {out[ident].where()})"
                )
            out[ident] = card
        return out

    def selected(self, request: str) -> int | None:
        """The set the case control selects by `request` (``SPC = 1``, ``METHOD(SORT1) = 10``); None
        without one."""
        for line in self.case_control:
            match = re.fullmatch(rf"{request}\s*(\(\w+\))?\s*=\s*(\d+)", line.strip().upper())
            if match:
                return int(match.group(2))
        return None


def read_deck(path: str | Path) -> Deck:
    """Read a NASTRAN deck and its INCLUDE files (paths relative to the file that includes them).

    Returns
    -------
    Deck

    A missing or unreadable file, an INCLUDE cycle, a card whose continuation has no parent, or a
    line of more than ten free fields is one `ParameterError` naming the file and the line.
    """
    path = Path(path)
    lines: list[tuple[str, str, int]] = []  # (text, file, line)
    files: list[str] = []
    _read_lines(path, lines, files, [], None)
    executive, case_control, bulk = _sections(lines)
    return Deck(tuple(_cards(bulk)), tuple(executive), tuple(case_control), tuple(files))


def _read_lines(path: Path, out: list, files: list, stack: list, where: str | None) -> None:
    """Append the lines of `path` to `out`, its INCLUDE files in place."""
    resolved = path.resolve()
    if resolved in stack:
        raise ParameterError(f"{where}: INCLUDE {str(path)!r} includes itself (through {len(stack)} files)")
    if len(stack) >= MAX_INCLUDE_DEPTH:
        raise ParameterError(
            f"{where}: INCLUDE {str(path)!r} nested more than {MAX_INCLUDE_DEPTH} files deep"
        )
    try:
        text = path.read_bytes().decode("utf-8", errors="replace")
    except OSError as exc:
        place = f"{where}: INCLUDE" if where else "deck"
        raise ParameterError(f"{place} {str(path)!r}: cannot be read ({exc.strerror or exc})") from None
    files.append(str(path))
    for number, raw in enumerate(text.splitlines(), start=1):
        if len(out) >= MAX_DECK_LINES:
            raise ParameterError(
                f"deck {files[0]!r}: more than {MAX_DECK_LINES} lines with its INCLUDE files"
            )
        include = re.match(r"\s*INCLUDE\s+(.*)$", raw, flags=re.IGNORECASE)
        if include:
            target = include.group(1).split("$", 1)[0].strip().strip("'\"")
            child = Path(target) if Path(target).is_absolute() else path.parent / target
            _read_lines(child, out, files, [*stack, resolved], f"{path.name} line {number}")
            continue
        out.append((raw, str(path), number))


def _sections(lines: list[tuple[str, str, int]]):
    """Executive control, case control and bulk data of the deck's lines; all bulk data without a
    ``BEGIN BULK``. Comments and blank lines go."""
    heads = [_strip_comment(t).strip().upper() for t, _, _ in lines]
    begin = next((i for i, h in enumerate(heads) if h.startswith("BEGIN") and "BULK" in h), None)
    if begin is None:
        bulk = lines
        executive, case = [], []
    else:
        cend = next((i for i, h in enumerate(heads[:begin]) if h == "CEND"), None)
        top = [h for h in heads[:begin] if h]
        executive = top if cend is None else [h for h in heads[:cend] if h]
        case = [] if cend is None else [h for h in heads[cend + 1 : begin] if h]
        bulk = lines[begin + 1 :]
    end = next(
        (i for i, (t, _, _) in enumerate(bulk) if _strip_comment(t).strip().upper() == "ENDDATA"), None
    )
    return executive, case, bulk if end is None else bulk[:end]


def _strip_comment(text: str) -> str:
    return text.split("$", 1)[0]


def _cards(lines: list[tuple[str, str, int]]) -> list[Card]:
    """The cards of bulk-data lines: each line's fields, its continuations joined to it."""
    cards: list[Card] = []
    name: str | None = None
    fields: list[str | None] = []
    start: tuple[str, int] = ("", 0)
    for raw, source, number in lines:
        text = _strip_comment(raw).expandtabs(8).rstrip()
        if not text.strip():
            continue
        head, data, large = _split(text, source, number)
        if head == "" or head.startswith(("+", "*")):  # a continuation
            if name is None:
                raise ParameterError(
                    f"{Path(source).name} line {number}: a continuation with no card before it"
                )
            if not large:  # a small or free line starts a line of eight fields, after half a large one too
                fields.extend([None] * (-len(fields) % FIELDS_PER_LINE))
            fields.extend(data)
            continue
        if name is not None:
            cards.append(Card(name, _trimmed(fields), *start))
        name, fields, start = head.rstrip("*").upper(), list(data), (source, number)
    if name is not None:
        cards.append(Card(name, _trimmed(fields), *start))
    return cards


def _trimmed(fields: list[str | None]) -> tuple[str | None, ...]:
    """The fields without their trailing blanks."""
    end = len(fields)
    while end and fields[end - 1] is None:
        end -= 1
    return tuple(fields[:end])


def _large(head: str) -> bool:
    """Whether a line's first field makes it a large-field line: a name ending in ``*`` or a
    continuation starting with it."""
    return head.endswith("*") or head.startswith("*")


def _split(text: str, source: str, number: int) -> tuple[str, list[str | None], bool]:
    """One line's first field (the name or a continuation marker), its data fields and whether they are
    large fields."""
    if "," in text:
        parts = [p.strip() for p in text.split(",")]
        head, rest = parts[0], parts[1:]
        large = _large(head)
        per_line = 4 if large else FIELDS_PER_LINE
        if len(rest) > per_line + 1:
            raise ParameterError(
                f"{Path(source).name} line {number}: {len(parts)} free fields; a line holds at most "
                f"{per_line + 2} (the name, {per_line} data fields and a continuation marker)"
            )
        data = rest[:per_line]
        data += [""] * (per_line - len(data))
    else:
        head = text[:8].strip()
        large = _large(head)
        width, count = (16, 4) if large else (8, FIELDS_PER_LINE)
        data = [text[8 + width * i : 8 + width * (i + 1)].strip() for i in range(count)]
    return head, [d if d else None for d in data], large
