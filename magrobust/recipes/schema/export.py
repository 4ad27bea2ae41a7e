"""Recipe report and export sections: report options and controller export paths."""

from __future__ import annotations

from pathlib import PurePosixPath, PureWindowsPath
from typing import Annotated, Literal

from pydantic import AfterValidator, Field, model_validator

from magrobust.recipes.schema._base import _Model, at


class Report(_Model):
    title: Annotated[str, Field(max_length=200)] | None = None
    formats: list[Literal["html", "pdf"]] = Field(default=["html", "pdf"], max_length=2)
    paper_comparison: Literal["chen2009_table1", "madhana_mohan2023_table4", "none"] = "none"


def _check_relative_path(value: str) -> str:
    if "\x00" in value:
        raise ValueError("must not contain NUL characters")
    posix, windows = PurePosixPath(value), PureWindowsPath(value)
    if posix.is_absolute() or windows.is_absolute() or windows.drive:
        raise ValueError("must be a path relative to the report folder")
    depth = 0
    for part in posix.parts:
        depth += -1 if part == ".." else 0 if part == "." else 1
        if depth < 0:
            raise ValueError("escapes the report folder")
    if depth == 0:
        raise ValueError("must name a file inside the report folder")
    return value


RelativePath = Annotated[
    str, Field(min_length=1, max_length=200), AfterValidator(_check_relative_path)
]


MANIFEST_FILE = ".magrobust-manifest.json"
"""The list of magrobust's own files (with SHA-256) in every report folder it writes."""

REPORT_FOLDER_FILES = (
    "summary.json",
    "recipe.yaml",
    "report.html",
    "report.pdf",
    "interconnection.svg",
    "design_run.json",
    "design_run.npz",
    "design_run.pkl",
    "simulations",
    MANIFEST_FILE,
)
"""Names magrobust writes (or wrote, ``design_run.pkl``) at the top of a report folder."""


def _normalized(path: str) -> tuple[str, ...]:
    """The parts of a relative path with '.' and '..' resolved, case-folded."""
    parts: list[str] = []
    for part in PurePosixPath(path.replace("\\", "/")).parts:
        if part == "..":
            parts.pop()
        elif part != ".":
            parts.append(part.casefold())
    return tuple(parts)


class Export(_Model):
    """Controller exports, paths relative to the report folder (null: not written).

    An export may not name one of magrobust's own report files (:data:`REPORT_FOLDER_FILES`)
    nor the path of another export (``c99_dir`` is a folder: no file export inside it).
    """

    controller_json: RelativePath | None = "controller.json"
    controller_mat: RelativePath | None = "controller.mat"
    c99_dir: RelativePath | None = "flight_code"

    @model_validator(mode="after")
    def _distinct(self):
        reserved = {name.casefold() for name in REPORT_FOLDER_FILES}
        given = {key: value for key, value in self if value is not None}
        for key, value in given.items():
            parts = _normalized(value)
            if parts[0] in reserved:
                raise at(
                    f"export.{key}",
                    f"names magrobust's own report file {parts[0]!r} (got {value!r}); "
                    "choose another name",
                )
        for key, value in given.items():
            for other, other_value in given.items():
                if other == key:
                    continue
                mine, theirs = _normalized(value), _normalized(other_value)
                shorter = min(len(mine), len(theirs))
                if mine[:shorter] == theirs[:shorter]:  # the same path, or one inside the other
                    raise at(
                        f"export.{key}",
                        f"collides with export.{other} = {other_value!r} (got {value!r}); "
                        "give each export its own path",
                    )
        return self
