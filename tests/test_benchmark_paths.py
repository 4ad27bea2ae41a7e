"""Issue 13 E: the benchmarks name no one machine's folders (checkout, venvs)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"
# An absolute path into a home, a /work or /opt checkout, or a venv outside the repository.
MACHINE_PATH = re.compile(r"(?<![\w.~])/(?:work|home|Users|opt|root|srv)/|(?<![\w.])/\S*\.venv")


@pytest.mark.parametrize(
    "path", [*sorted(BENCHMARKS.glob("*.py")), BENCHMARKS / "README.md"], ids=lambda p: p.name
)
def test_no_absolute_machine_paths(path):
    hits = [
        f"{path.name}:{number}: {line.strip()}"
        for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1)
        if MACHINE_PATH.search(line)
    ]
    assert not hits, "\n".join(hits)


def test_the_peer_venvs_are_documented():
    text = (BENCHMARKS / "README.md").read_text(encoding="utf-8")
    for variable, venv in (
        ("MAGROBUST_DKPY_PYTHON", ".venv-dkpy"),
        ("MAGROBUST_BSK_PYTHON", ".venv-bsk"),
    ):
        assert variable in text and f"python3 -m venv {venv}" in text
