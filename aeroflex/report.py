"""The report runner: every study of `aeroflex.studies` into one folder, swapped in atomically.

A report is built in a staging folder beside the target and swapped in only when every study has
succeeded, so an interrupted or failed run leaves the last complete report in place.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import shutil
import signal
import tempfile
import threading
from collections.abc import Iterator, Sequence
from pathlib import Path

from . import __version__
from .core.errors import ParameterError
from .core.io import folder_mode, write_text
from .core.limits import check_integer
from .core.progress import progress_bar, progress_lines
from .reporting.config import ReportConfig

__all__ = ["run_report", "check_report_folder", "STUDY_NAMES"]

STUDY_NAMES = (
    "simulation",
    "spectrum",
    "loci",
    "flutter",
    "margins",
    "certificate",
    "gain_design",
    "unsteady",
    "doublet_lattice",
    "spanwise",
    "gusts",
    "synthesis",
    "flaps",
    "clearance",
    "optimization",
    "nastran",
)
"""The studies of `aeroflex.studies`, in page order (a test checks that the two lists agree). The process
that runs a report names them without importing the studies and the analyses under them: only the
processes that run the studies import those, so they start at once."""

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
        f"- [{_title(folder / f'{name}.md')}]({name}.md)"
        for name in STUDY_NAMES
        if (folder / f"{name}.md").exists()
    ]
    write_text(folder / "index.md", "\n".join(lines) + "\n")


def _title(page: Path) -> str:
    """A page's title: its first line without the heading's ``# `` (every page starts with its study's
    ``TITLE``)."""
    with page.open(encoding="utf-8") as text:
        return text.readline().removeprefix("# ").strip()


def run_report(
    config: ReportConfig,
    out: str | Path = "reports",
    *,
    only: Sequence[str] | None = None,
    progress: bool = True,
    workers: int | None = None,
) -> Path:
    """Run the studies and write the report folder `out` atomically.

    Parameters
    ----------
    config : ReportConfig
    out : path
        Report folder; replaced as a whole when every study has succeeded.
    only : sequence of str, optional
        Run just these studies (`STUDY_NAMES`); the other pages of an existing report
        are kept.
    progress : bool
        Show a progress bar on a terminal.
    workers : int, optional
        Processes that run studies side by side (default one per core, at most one per study); with 1
        the studies run in this process. Each study writes only its own files, so the pages do not
        depend on how many run at once.

    Returns
    -------
    Path of the report folder.
    """
    out = check_report_folder(out)
    names = list(only or STUDY_NAMES)
    for name in names:
        if name not in STUDY_NAMES:
            raise ParameterError(f"study = {name!r}: known studies: {', '.join(STUDY_NAMES)}")
    count = (os.cpu_count() or 1) if workers is None else check_integer("workers", workers)
    workers = min(count, len(names))
    out.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=out.parent))
    os.chmod(staging, folder_mode())
    try:
        if only and out.exists():
            shutil.copytree(out, staging, dirs_exist_ok=True)
        for name in names:
            for old in staging.glob(f"{name}_*"):
                old.unlink()
        jobs = [(name, staging, config) for name in sorted(names, key=_slowest_first)]
        if workers == 1:
            done = (_run_study(job) for job in progress_bar(jobs, "report", progress))
            for _ in progress_lines(done, "report", progress, len(jobs)):
                pass
        else:
            _run_in_processes(jobs, workers, progress)
        _index(staging, config)
        _swap(staging, out)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    return out


def _slowest_first(name: str) -> int:
    """Position of a study in `SLOWEST`, the others after them in page order."""
    return SLOWEST.index(name) if name in SLOWEST else len(SLOWEST)


SLOWEST = (
    "synthesis",
    "clearance",
    "optimization",
    "certificate",
    "unsteady",
    "flaps",
    "doublet_lattice",
    "spanwise",
    "margins",
    "gusts",
)
"""The studies that take longest, started first so that the workers finish together."""


def _run_study(job: tuple[str, Path, ReportConfig]) -> str:
    """Run one study into the staging folder and write its page; returns its name."""
    from .reporting.page import Page
    from .studies import STUDIES

    name, folder, config = job
    study = STUDIES[name]
    page = Page(name, study.TITLE, folder, config)
    study.run(page)
    page.write()
    return name


THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")
"""The environment that sets the threads of the linear algebra libraries."""


@contextlib.contextmanager
def _single_threaded_children() -> Iterator[None]:
    """Processes started in the block run their linear algebra on one thread: the studies already keep
    every core busy, and threads that wait for each other across processes only cost time."""
    saved = {name: os.environ.get(name) for name in THREAD_VARIABLES}
    os.environ.update(dict.fromkeys(THREAD_VARIABLES, "1"))
    try:
        yield
    finally:
        for name, value in saved.items():
            if value is None:
                os.environ.pop(name, None)
            else:
                os.environ[name] = value


POLL_SECONDS = 0.2
"""How often the main process wakes while it waits for the studies: a signal that another thread of it
received runs its handler (Ctrl-C, SIGTERM) only when the main thread runs."""


def _finished(results, count: int) -> Iterator[str]:
    """The names of the studies as they finish, waiting in short steps (`POLL_SECONDS`), so that an
    interrupt is handled at once and not when the next study ends."""
    for _ in range(count):
        while True:
            try:
                yield results.next(timeout=POLL_SECONDS)
                break
            except multiprocessing.TimeoutError:
                continue


@contextlib.contextmanager
def _interrupts_ignored() -> Iterator[None]:
    """Processes started in the block ignore Ctrl-C from their start (an ignored signal stays ignored
    across exec): SIGINT, which a terminal sends to the whole process group, is for the main process,
    which then terminates the pool. A worker that died of it would leave the pool waiting for its task
    for good, and print a traceback."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def _run_in_processes(jobs: list, workers: int, progress: bool) -> None:
    """The studies on a pool of fresh processes (spawned: nothing of this process's state is shared);
    the pool is terminated if a study fails or the run is interrupted."""
    with _single_threaded_children(), _interrupts_ignored():
        pool = multiprocessing.get_context("spawn").Pool(workers)
    try:
        results = progress_lines(
            _finished(pool.imap_unordered(_run_study, jobs), len(jobs)), "report", progress, len(jobs)
        )
        for _ in progress_bar(results, "report", progress, total=len(jobs)):
            pass
    except BaseException:
        pool.terminate()
        raise
    finally:
        pool.close()
        pool.join()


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
