"""NASTRAN bulk data read as cards: the three field formats, continuations, INCLUDE files and the
messages of bad decks (docs/nastran.md)."""

from __future__ import annotations

import pytest

from aeroflex import ParameterError
from aeroflex.nastran.bulk import nastran_real, read_deck

# One CBAR (id 101, property 7, grids 1 and 2, orientation vector 0 0 1, pin flags 456 at end B, offsets
# on its continuation) written four ways. Columns: the name in 1-8, then fields of 8 (small) or 16
# (large) columns.
SMALL = """\
CBAR         101       7       1       2      0.      0.      1.           +B101
+B101                456            0.25      0.      0.    -.25
"""
LARGE = """\
CBAR*                101               7               1               2*B101
*B101                 0.              0.              1.                *B102
*B102                                456                            0.25*B103
*B103                 0.              0.          -2.5-1
"""
FREE = """\
CBAR,101,7,1,2,0.,0.,1.,,+B101
+B101,,456,,0.25,0.,0.,-.25
"""
FREE_LARGE = """\
CBAR*,101,7,1,2,*B101
*B101,0.,0.,1.0E0,,*B102
*B102,,456,,.25,*B103
*B103,0.,0.,-0.025+1
"""
EXPECTED = ("101", "7", "1", "2", "0.", "0.", "1.", None, None, "456", None, "0.25", "0.", "0.", "-.25")


def _card(tmp_path, text, name="deck.bdf"):
    path = tmp_path / name
    path.write_text(text)
    (card,) = read_deck(path).cards
    return card


@pytest.mark.parametrize(
    "text", [SMALL, LARGE, FREE, FREE_LARGE], ids=["small", "large", "free", "free-large"]
)
def test_one_card_in_every_field_format_reads_the_same(tmp_path, text):
    card = _card(tmp_path, text)
    assert card.name == "CBAR" and card.line == 1 and len(card) == len(EXPECTED)
    assert [card.integer(i) for i in range(4)] == [101, 7, 1, 2]
    assert [card.real(i) for i in (4, 5, 6)] == [0.0, 0.0, 1.0]
    assert not card.given(7) and card.word(9) == "456" and card.integer(8, default=0) == 0
    assert [card.real(i) for i in (11, 12, 13, 14)] == [0.25, 0.0, 0.0, -0.25]


def test_a_blank_first_field_continues_the_card_and_comments_go(tmp_path):
    text = (
        "$ a comment line\n"
        "GRID           1               0.      0.      0.              $ inline\n"
        "SPC1         100  123456       1\n"
        "                       2       3\n"
        "\n"
        "GRID           2              1.0      0.      0.\n"
    )
    (tmp_path / "d.bdf").write_text(text)
    cards = read_deck(tmp_path / "d.bdf").cards
    assert [c.name for c in cards] == ["GRID", "SPC1", "GRID"]
    assert cards[1].fields == ("100", "123456", "1", None, None, None, None, None, None, "2", "3")
    assert cards[2].line == 6 and cards[2].real(2) == 1.0


@pytest.mark.parametrize(
    "text, value",
    [
        ("1.5", 1.5),
        ("1.5E-3", 1.5e-3),
        ("1.5-3", 1.5e-3),
        ("1.5+3", 1.5e3),
        ("-2.D+2", -200.0),
        ("1.5e3", 1500.0),
        (".5", 0.5),
        ("-.5", -0.5),
        ("7.", 7.0),
        ("7", 7.0),
        ("  3.25  ", 3.25),
    ],
)
def test_nastrans_real_numbers(text, value):
    assert nastran_real(text) == pytest.approx(value, rel=1e-15)


@pytest.mark.parametrize("text", ["", "abc", "1.5.3", "1.5E", "nan", "inf", "1,5", "--1."])
def test_what_is_not_a_real_number(text):
    assert nastran_real(text) is None


def test_sections_include_files_and_enddata(tmp_path):
    (tmp_path / "parts").mkdir()
    (tmp_path / "parts" / "grids.bdf").write_text("GRID,1,,0.,0.,0.\nINCLUDE 'more.bdf'\n")
    (tmp_path / "parts" / "more.bdf").write_text("GRID,2,,1.,0.,0.\n")
    (tmp_path / "deck.bdf").write_text(
        "SOL 145\nCEND\nTITLE = A WING\nMETHOD = 10\nBEGIN BULK\n"
        "INCLUDE 'parts/grids.bdf'\nGRID,3,,2.,0.,0.\nENDDATA\nGRID,4,,3.,0.,0.\n"
    )
    deck = read_deck(tmp_path / "deck.bdf")
    assert [c.integer(0) for c in deck.named("grid")] == [1, 2, 3]  # nothing after ENDDATA
    assert deck.executive == ("SOL 145",) and deck.case_control == ("TITLE = A WING", "METHOD = 10")
    assert [c.source.rsplit("/", 1)[-1] for c in deck.cards] == ["grids.bdf", "more.bdf", "deck.bdf"]
    assert len(deck.files) == 3


@pytest.mark.parametrize(
    "files, message",
    [
        (
            {"deck.bdf": "GRID,1\nINCLUDE 'gone.bdf'\n"},
            r"^deck.bdf line 2: INCLUDE '.*gone.bdf': cannot be read",
        ),
        ({"deck.bdf": "INCLUDE 'deck.bdf'\n"}, r"^deck.bdf line 1: INCLUDE '.*deck.bdf' includes itself"),
        ({"deck.bdf": "+C1,1,2\n"}, r"^deck.bdf line 1: a continuation with no card before it$"),
        (
            {"deck.bdf": "GRID,1,,0.,0.,0.,,,,,7\n"},
            r"^deck.bdf line 1: 11 free fields; a line holds at most 10",
        ),
    ],
)
def test_a_bad_deck_is_one_line_naming_the_file_and_the_line(tmp_path, files, message):
    for name, text in files.items():
        (tmp_path / name).write_text(text)
    with pytest.raises(ParameterError, match=message):
        read_deck(tmp_path / "deck.bdf")


def test_a_missing_deck_and_bad_fields_name_the_card_and_the_field(tmp_path):
    with pytest.raises(ParameterError, match=r"^deck '.*nowhere.bdf': cannot be read"):
        read_deck(tmp_path / "nowhere.bdf")
    card = _card(tmp_path, "CBAR,101,7.5,1,2,,,,,+\n+,,,,x\n")
    with pytest.raises(
        ParameterError, match=r"^CBAR 101 field 3 \(deck.bdf line 1\) = '7.5': must be an integer$"
    ):
        card.integer(1)
    with pytest.raises(
        ParameterError, match=r"^CBAR 101 field 5 of continuation 1 \(deck.bdf line 1\) = 'x'"
    ):
        card.real(11)
    with pytest.raises(
        ParameterError, match=r"^CBAR 101 field 6 \(deck.bdf line 1\) is blank: must be a real"
    ):
        card.real(4)


def test_id_lists_and_thru_ranges(tmp_path):
    (tmp_path / "d.bdf").write_text("SET1,1,3,THRU,7\nSET1,2,4,9,2\n")
    thru, listed = read_deck(tmp_path / "d.bdf").cards
    assert thru.listed(1, [1, 3, 4, 6, 7, 8]) == [3, 4, 6, 7]  # the deck's ids between, not every integer
    assert listed.listed(1, []) == [4, 9, 2]


def test_a_number_beyond_floating_point_is_refused(tmp_path):
    card = _card(tmp_path, "GRID,1,,1e400,0.,0.\n")
    with pytest.raises(
        ParameterError, match=r"^GRID 1 field 4 \(deck.bdf line 1\) = '1e400': must be a finite"
    ):
        card.real(2)
