"""The page model the template renders: sections holding tables, figures and text."""

from __future__ import annotations

from dataclasses import dataclass

from markupsafe import Markup

from magrobust.report import figures

__all__ = ["Figure", "FigureCounter", "Section", "Table"]


@dataclass(frozen=True)
class Figure:
    """One figure of the page: its anchor, inline SVG and caption."""

    id: str
    svg: Markup
    caption: str


@dataclass(frozen=True)
class Table:
    """A table: header cells and rows of cells (all rendered escaped)."""

    header: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]
    caption: str = ""
    widths: tuple[int, ...] | None = None  # column widths in % (fixed layout), else automatic

    @property
    def keep_together(self) -> bool:
        """True for a table short enough to move whole to the next page (never split).

        A long table (many rows, or long text) may split across pages row by row; one kept
        whole that is taller than the page space would leave its caption alone on a page.
        """
        text = sum(len(cell) for row in self.rows for cell in row)
        return len(self.rows) <= 20 and text <= 1200


@dataclass(frozen=True)
class Section:
    """One report section; ``omitted`` holds the one-line reason when it does not apply."""

    id: str
    title: str
    omitted: str | None = None
    paragraphs: tuple[str, ...] = ()
    items: tuple[tuple[str, str], ...] = ()  # definition list (term, value)
    tables: tuple[Table, ...] = ()
    figures: tuple[Figure, ...] = ()
    pre: str | None = None  # preformatted text (the recipe echo)


class FigureCounter:
    """Numbers figures in page order and gives each its own SVG id salt."""

    def __init__(self):
        self.count = 0

    def make(self, anchor: str, fig, caption: str) -> Figure:
        self.count += 1
        svg = figures.to_svg(fig, salt=f"{anchor}-{self.count}")
        return Figure(anchor, Markup(svg), f"Figure {self.count}. {caption}")
