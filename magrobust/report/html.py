"""report.html: the sections of a design report rendered with Jinja2 from a DesignRun.

Everything that comes from the recipe (its name, text, assumptions, signal and weight names)
reaches the page through Jinja2's autoescaping; only the SVG figures, which matplotlib writes
with their text XML-escaped, are inserted as markup.  The section contents are built in
:mod:`magrobust.report.sections`.

The page is the same for the browser and for WeasyPrint (:mod:`magrobust.report.pdf`): its
stylesheet carries the paged-media rules (A4, page numbers, figures kept whole).
"""

from __future__ import annotations

from datetime import UTC, datetime

import jinja2
from markupsafe import Markup

from magrobust.pipeline.display import gate_passed, headline_rows
from magrobust.report.sections import SECTION_IDS, recipe_field, report_sections
from magrobust.report.selection import FIGURE_NAMES, run_figure
from magrobust.report.text import fmt, transfer_text

__all__ = [
    "FIGURE_NAMES",
    "SECTION_IDS",
    "fmt",
    "render_html",
    "report_sections",
    "run_figure",
    "transfer_text",
]

_ENVIRONMENT = jinja2.Environment(
    loader=jinja2.PackageLoader("magrobust.report", "templates"),
    autoescape=True,
    undefined=jinja2.StrictUndefined,
    trim_blocks=True,
    lstrip_blocks=True,
)


def render_html(run, *, generated_at: datetime | None = None) -> str:
    """The report page of ``run`` (a DesignRun) as one self-contained HTML string.

    Parameters
    ----------
    run : DesignRun
    generated_at : datetime, optional
        Time stamp printed in the footer (default: now, UTC).
    """
    generated_at = generated_at or datetime.now(UTC)
    template = _ENVIRONMENT.get_template("report.html.j2")
    return template.render(
        name=run.name,
        title=recipe_field(run, "report", "title"),
        source=recipe_field(run, "source"),
        sha256=run.recipe_sha256,
        passed=gate_passed(run.summary) and run.gate.passed,
        headline=[row for row in headline_rows(run.summary) if row[0] != "gate"],
        sections=report_sections(run),
        generated_at=generated_at.strftime("%Y-%m-%d %H:%M UTC"),
        stylesheet=Markup(_ENVIRONMENT.loader.get_source(_ENVIRONMENT, "report.css")[0]),
    )
