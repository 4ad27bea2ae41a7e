"""The design report: report.html and report.pdf of a DesignRun, and the comparison table.

The report only reads result objects (:class:`magrobust.pipeline.DesignRun`); it never
recomputes a result (it only evaluates stored systems on a frequency grid for Bode plots).
"""

from __future__ import annotations

from pathlib import Path

from magrobust.report.compare import load_summary, render_comparison, write_comparison
from magrobust.report.figures import save_png
from magrobust.report.files import ReportFiles, write_page
from magrobust.report.html import FIGURE_NAMES, SECTION_IDS, render_html, run_figure
from magrobust.report.interconnection import DIAGRAM_FILE, diagram_svg

__all__ = [
    "FIGURE_NAMES",
    "SECTION_IDS",
    "ReportFiles",
    "load_summary",
    "render_comparison",
    "render_html",
    "run_figure",
    "save_figure_png",
    "write_comparison",
    "write_report",
]


def write_report(run, out_dir: str | Path, *, pdf: bool = True) -> ReportFiles:
    """Write ``report.html`` and ``report.pdf`` of a design run into ``out_dir``.

    Parameters
    ----------
    run : DesignRun
        The finished design run (only read).
    out_dir : str or pathlib.Path
        Folder to write into (created if missing); existing reports are replaced.
    pdf : bool
        Also print ``report.pdf`` with WeasyPrint (default True).

    Returns
    -------
    ReportFiles
    """
    files = write_page(render_html(run), out_dir, "report", pdf=pdf)
    analysis = getattr(run, "uncertainty", None)
    svg = None if analysis is None else diagram_svg(analysis.diagram_dot)
    if svg is not None:
        (Path(out_dir) / DIAGRAM_FILE).write_text(svg, encoding="utf-8")
    return files


def save_figure_png(run, name: str, path: str | Path, *, dpi: int = 150) -> Path:
    """Write one figure of the report of ``run`` to a PNG file (e.g. for the README).

    Parameters
    ----------
    run : DesignRun
    name : str
        One of :data:`FIGURE_NAMES` (``"mu_bounds"``, ``"simulation"``, ...).
    path : str or pathlib.Path
        The PNG file to write.
    dpi : int
        Pixels per inch; figures are 7 in wide (1050 px at the default 150).
    """
    return save_png(run_figure(run, name), path, dpi=dpi)
