"""Write a report: ``DIR/report.html`` (self-contained) and ``DIR/report.md`` (+ its PNGs).

:func:`write_report` takes runs already loaded (:class:`~mreseat.report.data.RunData`);
:func:`report_paths` loads RUN arguments first (``mreseat report``).
"""

from __future__ import annotations

import os
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from mreseat.report.analysis import Reference, ReportContent, analyse
from mreseat.report.data import RunData, load_run
from mreseat.report.extras import Extras
from mreseat.report.figures import draw_figures
from mreseat.report.html import render_html
from mreseat.report.markdown import render_markdown
from mreseat_core.errors import ConfigError

__all__ = ["WrittenReport", "report_paths", "write_report"]

FIGURE_DIR = "report_figures"


@dataclass(frozen=True, slots=True)
class WrittenReport:
    """Where the report went and what it found."""

    html: Path
    markdown: Path
    content: ReportContent


def _writable(out_dir: Path) -> None:
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        msg = (f"--out {str(out_dir)!r} cannot be created: {err.strerror}; expected a "
               "writable directory")
        raise ConfigError(msg) from err
    if not out_dir.is_dir() or not os.access(out_dir, os.W_OK):
        msg = f"--out {str(out_dir)!r} is not a writable directory"
        raise ConfigError(msg)


def write_report(runs: Sequence[RunData], out_dir: str | Path, *,
                 reference: Reference = "passive", extras: Extras | None = None,
                 title: str = "mreseat report", html_name: str = "report.html") -> WrittenReport:
    """Analyse ``runs`` and write the HTML page and the Markdown summary into ``out_dir``
    (no runs: a page of ``extras`` only).

    Raises
    ------
    ConfigError
        ``out_dir`` cannot be written, or an extra figure file cannot be read.
    mreseat_core.errors.ParameterError
        See :func:`~mreseat.report.analysis.analyse`.
    """
    out = Path(out_dir)
    _writable(out)
    if runs:
        content = analyse(runs, reference=reference)
        figures = draw_figures(content)
    else:  # a page of extras only (the demo without its graph stage)
        content = ReportContent((), (), (), "", (), (), {})
        figures = []
    if extras:
        missing = [str(f.path) for f in extras.figures if not f.path.is_file()]
        if missing:
            msg = f"report figure files {missing} do not exist; expected PNG files"
            raise ConfigError(msg)
    html_path = out / html_name
    md_path = html_path.with_suffix(".md")
    fig_dir = out / FIGURE_DIR
    fig_dir.mkdir(exist_ok=True)
    links = []
    for figure in figures:
        (fig_dir / f"{figure.figure_id}.png").write_bytes(figure.png)
        links.append((figure.title, f"{FIGURE_DIR}/{figure.figure_id}.png"))
    md_extras = extras
    if extras and extras.figures:
        from dataclasses import replace

        md_extras = replace(extras, figures=tuple(
            replace(f, path=Path(os.path.relpath(f.path.resolve(), out.resolve())))
            for f in extras.figures))
    html_path.write_text(render_html(content, figures, extras, title=title), encoding="utf-8")
    md_path.write_text(render_markdown(content, links, md_extras, title=title),
                       encoding="utf-8")
    return WrittenReport(html_path, md_path, content)


def report_paths(paths: Sequence[str | Path], out_dir: str | Path, *,
                 reference: Reference = "passive", progress: bool = False) -> WrittenReport:
    """Load each RUN (:func:`~mreseat.report.data.load_run`) and :func:`write_report`
    (``progress``: a tqdm bar over the runs on stderr, silent off a terminal)."""
    from tqdm import tqdm

    runs = [load_run(p) for p in tqdm(paths, desc="reading runs", unit="run", file=sys.stderr,
                                      leave=False, disable=None if progress else True)]
    labels = [r.label for r in runs]
    if len(set(labels)) != len(labels):  # two runs of the same name: number them
        runs = [load_run(p, label=f"{i + 1}: {r.label}") for i, (p, r) in
                enumerate(zip(paths, runs, strict=True))]
    return write_report(runs, out_dir, reference=reference)
