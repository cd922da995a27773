"""Report pages: a small writer for Markdown pages with PNG figures and CSV/Markdown tables, and
the runner that builds a whole report folder atomically.

A report is built in a staging folder beside the target and swapped in only when every study has
succeeded, so an interrupted or failed run leaves the last complete report in place.
"""

from __future__ import annotations

import importlib
import os
import shutil
import tempfile
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd

from . import __version__
from .io import write_text
from .model import DEFAULT_ORDER
from .parameters import Parameters
from .progress import progress_bar
from .spectrum import kelvin_voigt_cutoff

__all__ = ["ReportConfig", "Page", "run_report", "study_main", "STUDY_NAMES", "parameter_table"]

STUDY_NAMES = ("simulation", "spectrum", "loci", "flutter", "margins", "certificate", "gain_design")
"""Studies of the default report, in page order; each is the module ``studies.<name>``."""


@dataclass(frozen=True)
class ReportConfig:
    """What a report is computed for.

    Attributes
    ----------
    parameters : Parameters
    order : int
        Basis functions per field.
    quick : bool
        Coarser grids and shorter sweeps (for tests); the pages say so.
    """

    parameters: Parameters
    order: int = DEFAULT_ORDER
    quick: bool = False


def parameter_table(parameters: Parameters) -> str:
    """Markdown table of every parameter value, assumed values marked."""
    rows = [
        (name, f"{value:.6g}", "assumed" if name in parameters.assumed else "")
        for name, value in parameters.values().items()
    ]
    return pd.DataFrame(rows, columns=["parameter", "value (SI)", "provenance"]).to_markdown(index=False)


@dataclass
class Page:
    """One study page being written into a folder: text, figures and tables, in order."""

    name: str
    title: str
    folder: Path
    config: ReportConfig
    blocks: list[str] = field(default_factory=list)
    files: list[str] = field(default_factory=list)

    def text(self, markdown: str) -> None:
        """Append a paragraph of Markdown."""
        self.blocks.append(markdown.strip())

    def figure(self, fig, stem: str, caption: str) -> None:
        """Save a matplotlib figure as ``<page>_<stem>.png`` and show it on the page."""
        from .plots import save_figure

        filename = f"{self.name}_{stem}.png"
        save_figure(fig, self.folder / filename)
        self.files.append(filename)
        self.blocks.append(f"![{caption}]({filename})\n\n*{caption}*")

    def table(self, frame: pd.DataFrame, stem: str, caption: str, floatfmt: str = ".6g") -> None:
        """Write a table as ``<page>_<stem>.csv`` and show it on the page as Markdown."""
        filename = f"{self.name}_{stem}.csv"
        write_text(self.folder / filename, frame.to_csv(index=False))
        self.files.append(filename)
        shown = frame.to_markdown(index=False, floatfmt=floatfmt)
        self.blocks.append(f"*{caption}* ([CSV]({filename}))\n\n{shown}")

    def write(self) -> str:
        """Write ``<name>.md`` with the common header; returns its file name."""
        p, cfg = self.config.parameters, self.config
        cutoff = kelvin_voigt_cutoff(p)
        header = [
            f"# {self.title}",
            f"aeroflex {__version__} · preset/parameters: **{p.name}** · integrated-Legendre Galerkin basis, "
            f"N = {cfg.order} per field ({4 * cfg.order} states)"
            + (" · quick configuration" if cfg.quick else ""),
            f"> {p.note()}",
        ]
        if cutoff > -float("inf"):
            header.append(
                f"> Eigenvalues left of −1/(2η) = {cutoff:g} s⁻¹ lie by the Kelvin–Voigt accumulation "
                "point −1/η and are not converged one by one."
            )
        footer = ["## Parameters", parameter_table(p)]
        filename = f"{self.name}.md"
        write_text(self.folder / filename, "\n\n".join(header + self.blocks + footer) + "\n")
        return filename


def _study(name: str) -> Callable[[Page], None]:
    if name not in STUDY_NAMES:
        raise ValueError(f"study = {name!r}: known studies: {', '.join(STUDY_NAMES)}")
    return importlib.import_module(f"studies.{name}").run


def _index(folder: Path, config: ReportConfig, titles: dict[str, str]) -> None:
    p = config.parameters
    lines = [
        "# aeroflex report",
        f"aeroflex {__version__} · parameters **{p.name}** · N = {config.order} per field"
        + (" · quick configuration" if config.quick else ""),
        f"> {p.note()}",
        "",
    ]
    lines += [f"- [{titles[name]}]({name}.md)" for name in STUDY_NAMES if name in titles]
    write_text(folder / "index.md", "\n".join(lines) + "\n")


def _titles(folder: Path) -> dict[str, str]:
    """Titles of the study pages already in a report folder."""
    out = {}
    for name in STUDY_NAMES:
        page = folder / f"{name}.md"
        if page.exists():
            out[name] = page.read_text().splitlines()[0].lstrip("# ").strip()
    return out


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
        Run just these studies; the other pages of an existing report are kept.
    progress : bool
        Show a progress bar on a terminal.

    Returns
    -------
    Path of the report folder.
    """
    out = Path(out)
    names = list(only if only else STUDY_NAMES)
    runners = {name: _study(name) for name in names}
    out.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=out.parent))
    os.chmod(staging, 0o755)
    try:
        if only and out.exists():
            shutil.copytree(out, staging, dirs_exist_ok=True)
        for name in progress_bar(names, "report", progress):
            for old in staging.glob(f"{name}_*"):
                old.unlink()
            page = Page(name, name, staging, config)
            runners[name](page)
            page.write()
        _index(staging, config, _titles(staging))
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


def study_main(name: str, argv: Sequence[str] | None = None) -> None:
    """Run one study alone from the command line: ``python -m studies.<name> [--out DIR] ...``."""
    import argparse

    from .parameters import load_toml, preset

    parser = argparse.ArgumentParser(prog=f"python -m studies.{name}")
    parser.add_argument("--out", default="reports")
    parser.add_argument("--preset", default="paper")
    parser.add_argument("--params")
    parser.add_argument("--order", type=int, default=DEFAULT_ORDER)
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args(argv)
    params = load_toml(args.params) if args.params else preset(args.preset)
    print(run_report(ReportConfig(params, args.order, args.quick), args.out, only=[name]) / f"{name}.md")
