"""The report's view of a design's loop: the Δ structure table and the interconnection diagram.

The diagram is the DOT text the pipeline stored (every label escaped there) rendered by
Graphviz ``dot -Tsvg`` (Debian package ``graphviz``); dot writes the labels XML-escaped into
the SVG.  Without ``dot`` the report says so instead of failing.
"""

from __future__ import annotations

import re
import shutil
import subprocess

from markupsafe import Markup

from magrobust.report.layout import Figure, Table
from magrobust.report.text import fmt

__all__ = ["DIAGRAM_FILE", "delta_table", "diagram_svg", "loop_parts"]

DIAGRAM_FILE = "interconnection.svg"
"""The diagram's file in the report folder (written next to report.html)."""

_DOT_SECONDS = 30


def diagram_svg(dot_text: str) -> str | None:
    """SVG of DOT text by Graphviz ``dot``; None when dot is not installed or fails."""
    program = shutil.which("dot")
    if program is None:
        return None
    try:
        done = subprocess.run(
            [program, "-Tsvg"],
            input=dot_text.encode("utf-8"),
            capture_output=True,
            timeout=_DOT_SECONDS,
            check=False,
        )
    except (OSError, subprocess.TimeoutExpired):
        return None
    if done.returncode != 0:
        return None
    svg = done.stdout.decode("utf-8", errors="replace")
    start = svg.find("<svg")
    return svg[start:] if start >= 0 else None


def _scalable(svg: str) -> str:
    """The inline copy: width/height dropped so that the viewBox scales it to the page."""
    head, _, tail = svg.partition(">")
    head = re.sub(r'\s(width|height)="[^"]*"', "", head, count=2)
    tail = re.sub(r'\bid="', 'id="interconnection-', tail)  # unique beside the other figures
    return f'{head} style="max-width: 100%; height: auto">{tail}'


def _range_text(row) -> str:
    if row.kind == "ureal":
        return f"[{fmt(row.range[0])}, {fmt(row.range[1])}]"
    if row.kind == "ucomplex":
        return f"|δ − {fmt(row.nominal)}| ≤ {fmt(row.range[1])}"
    return f"‖Δ‖∞ ≤ {fmt(row.bound)}"


def delta_table(analysis) -> Table:
    """Name, kind, size, nominal, range, repetitions and blocks of every Δ block."""
    rows = tuple(
        (
            row.name,
            row.kind,
            f"{row.size[0]}×{row.size[1]}",
            "—" if row.nominal is None else fmt(row.nominal),
            _range_text(row),
            str(row.repetitions),
            fmt(list(row.analysis_block)),
            fmt(list(row.synthesis_block)),
        )
        for row in analysis.delta
    )
    return Table(
        ("name", "kind", "size", "nominal", "range", "repetitions", "block", "musyn block"),
        rows,
        "Δ structure (normalized |δ| ≤ 1, ‖Δ‖∞ ≤ 1; blocks in MATLAB mussv format)",
    )


def loop_parts(run) -> tuple[tuple, tuple, tuple, str | None]:
    """(paragraphs, tables, figures, pre) of the loop for the augmented-plant section."""
    analysis = getattr(run, "uncertainty", None)
    if analysis is None:
        return (), (), (), None
    paragraphs = []
    if analysis.shorthand:
        paragraphs.append(
            f"interconnection: {analysis.shorthand} is a shorthand; it expands into the general "
            "form printed below, which is what was built (connect + lftdata)."
        )
    else:
        paragraphs.append(
            "The loop is the recipe's general interconnection, built by connect + lftdata."
        )
    if analysis.real_covered:
        names = ", ".join(analysis.real_covered)
        paragraphs.append(
            f"musyn covers the real parameter(s) {names} by complex discs (mixed real "
            "μ-synthesis is not implemented): the certified μ bounds that complex problem, "
            "which bounds the real one from above."
        )
    if analysis.mu_real is not None:
        mu = analysis.mu_real
        paragraphs.append(
            f"μ analysis with the parameters kept real (mussv, blocks {fmt(mu['blocks'])}) on "
            f"the closed loop: upper bound {fmt(mu['upper_peak'])} at "
            f"{fmt(mu['frequency_rad_s'])} rad/s, lower bound {fmt(mu['lower_peak'])}, peaks "
            f"over a grid of {mu['grid_points']} frequencies (not a certificate between them)."
        )
    if not analysis.delta:
        paragraphs.append("The loop has no uncertain element (no Δ block).")
    tables = (delta_table(analysis),) if analysis.delta else ()
    svg = diagram_svg(analysis.diagram_dot)
    figures = ()
    if svg is None:
        paragraphs.append(
            "The interconnection diagram is not drawn: Graphviz dot is not installed "
            "(Debian package graphviz)."
        )
    else:
        # unnumbered (a diagram of the recipe, not a result), so the result figures keep
        # their numbers whatever the loop
        caption = (
            "The interconnection: systems (boxes; dashed: uncertain elements), sums (Σ) and "
            f"signals [size]; w, u enter, z, y leave (also {DIAGRAM_FILE})."
        )
        figures = (Figure("fig-interconnection", Markup(_scalable(svg)), caption),)
    # a general recipe is echoed whole under Recipe text; a shorthand's expansion is shown here
    expansion = analysis.expansion_yaml if analysis.shorthand else None
    return tuple(paragraphs), tables, figures, expansion
