"""The report runner: every study of `aeroflex.studies` into one folder, swapped in atomically.

A report is built in a staging folder beside the target and swapped in only when every study has
succeeded, so an interrupted or failed run leaves the last complete report in place.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Sequence
from pathlib import Path

from . import __version__
from .core.errors import ParameterError
from .core.io import folder_mode, write_text
from .core.progress import progress_bar
from .reporting.page import Page, ReportConfig
from .studies import STUDIES

__all__ = ["run_report", "check_report_folder"]

REPORT_HEADING = "# aeroflex report"
"""First line of every report's index.md: what marks a folder as one `run_report` may replace."""


def check_report_folder(out: str | Path, name: str = "out") -> Path:
    """The report folder resolved, or a `ParameterError` naming `name`.

    A report replaces its folder as a whole, so the folder must be new, empty, or an earlier
    aeroflex report (its ``index.md`` starts with `REPORT_HEADING`); it must not be the working
    folder or one that holds it, and its parent must exist.
    """
    text = str(out)
    if not text.strip():
        raise ParameterError(f"{name} = {text!r}: an empty path; give a folder name")
    folder = Path(os.path.realpath(os.path.expanduser(text)))
    if folder == Path.cwd() or folder in Path.cwd().parents:
        raise ParameterError(
            f"{name} = {text!r}: is the working folder or holds it; give a folder of its own"
        )
    if not folder.parent.is_dir():
        raise ParameterError(f"{name} = {text!r}: its parent folder {str(folder.parent)!r} does not exist")
    if folder.exists() and not folder.is_dir():
        raise ParameterError(f"{name} = {text!r}: exists and is not a folder")
    if folder.is_dir() and any(folder.iterdir()):
        index = folder / "index.md"
        try:
            first = index.read_text(encoding="utf-8").splitlines()[:1]
        except (OSError, UnicodeDecodeError):
            first = []
        if first != [REPORT_HEADING]:
            raise ParameterError(
                f"{name} = {text!r}: exists and is not an aeroflex report folder (the report replaces its "
                "folder whole); give a new or empty folder"
            )
    if not os.access(folder.parent, os.W_OK | os.X_OK):
        raise ParameterError(f"{name} = {text!r}: cannot write in {str(folder.parent)!r}")
    return folder


def _index(folder: Path, config: ReportConfig) -> None:

    p = config.parameters
    lines = [
        REPORT_HEADING,
        f"aeroflex {__version__} · parameters **{p.name}** · N = {config.order} per field"
        + (" · quick configuration" if config.quick else ""),
        f"> {p.note()}",
        "",
    ]
    lines += [
        f"- [{study.TITLE}]({name}.md)" for name, study in STUDIES.items() if (folder / f"{name}.md").exists()
    ]
    write_text(folder / "index.md", "\n".join(lines) + "\n")


def run_report(
    config: ReportConfig,
    out: str | Path = "reports",
    *,
    only: Sequence[str] | None = None,
    progress: bool = True,
) -> Path:
    """Run the studies and write the report folder `out` atomically.

    Parameters
    ----------
    config : ReportConfig
    out : path
        Report folder; replaced as a whole when every study has succeeded.
    only : sequence of str, optional
        Run just these studies (names of `aeroflex.studies.STUDIES`); the other pages of an existing report
        are kept.
    progress : bool
        Show a progress bar on a terminal.

    Returns
    -------
    Path of the report folder.
    """

    out = check_report_folder(out)
    names = list(only or STUDIES)
    for name in names:
        if name not in STUDIES:
            raise ParameterError(f"study = {name!r}: known studies: {', '.join(STUDIES)}")
    out.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=out.parent))
    os.chmod(staging, folder_mode())
    try:
        if only and out.exists():
            shutil.copytree(out, staging, dirs_exist_ok=True)
        for name in progress_bar(names, "report", progress):
            for old in staging.glob(f"{name}_*"):
                old.unlink()
            study = STUDIES[name]
            page = Page(name, study.TITLE, staging, config)
            study.run(page)
            page.write()
        _index(staging, config)
        _swap(staging, out)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    return out


def _swap(staging: Path, out: Path) -> None:
    """Replace `out` by `staging`: two renames, the old report removed only after."""
    old = None
    if out.exists():
        old = Path(tempfile.mkdtemp(prefix=f".{out.name}.old.", dir=out.parent))
        os.rmdir(old)
        os.replace(out, old)
    os.replace(staging, out)
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)
